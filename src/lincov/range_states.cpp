// The per-satellite r states of a LinCov pass (pass.hpp): the truth GPS error states and the
// augmented filter's range-error channels, with the filter's admission, hold and removal rules.
#include "pass.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/filter/augmented_tc_ekf.hpp"

#include <algorithm>
#include <string>

namespace navmc::lincov::detail {

// Before the block transition of propagate(): a channel e = r_hat - c x moves as
// e' = phi_f e + (phi_f - phi_t) c x - c w (the filter's estimate decays with its own tau, the
// truth with its own), i.e. the transition is (diag(d)) (I + B) with B(e, x) = (phi_f - phi_t) c / phi_f;
// (I + B) is applied here, diag(d) with the others.
void Pass::propagate_channels(double T) {
  for (std::size_t j = 0; j < r_.size(); ++j) {
    const RangeSlot& ch = r_[j];
    if (!ch.channel || ch.c == 0.0) continue;
    const filter::RangeErrorSourceModel& fs = fsrc_[static_cast<std::size_t>(ch.source)];
    const int k = truth_slot(ch.prn, fs.table_index);
    if (k < 0) continue;
    const double phi_f = fs.phi(T), phi_t = gps_phi_[fs.table_index];
    const double a = (phi_f - phi_t) * ch.c / phi_f;
    if (a == 0.0) continue;
    const int zj = nf_ + nu_ + static_cast<int>(j), zk = nf_ + nu_ + k;
    C_.row(zj) += a * C_.row(zk);
    C_.col(zj) += a * C_.col(zk);
    m_(zj) += a * m_(zk);
  }
}

int Pass::truth_slot(int prn, std::size_t source) const {
  for (std::size_t k = 0; k < r_.size(); ++k)
    if (!r_[k].channel && r_[k].prn == prn && r_[k].source == static_cast<int>(source)) return static_cast<int>(k);
  return -1;
}

void Pass::refresh_channels() {
  ch_z_.clear();
  for (std::size_t k = 0; k < r_.size(); ++k)
    if (r_[k].channel) ch_z_.push_back(nf_ + nu_ + static_cast<int>(k));
}

// The augmented filter's admission rule (AugmentedTcEkf::admit_satellites): a satellite's channels
// are retired after range_error_hold_s untracked, and a tracked satellite without channels gets
// new ones (estimate 0, P = sigma^2, uncorrelated in the filter; true error -c x).
void Pass::admit_channels(const NominalEpoch& ep) {
  if (n_fsrc_ == 0) return;
  std::vector<bool> keep(r_.size(), true);
  bool retire = false;
  for (std::size_t k = 0; k < r_.size(); ++k)
    if (r_[k].channel && ep.t - r_[k].last_tracked > s_.filter.range_errors.hold_s) keep[k] = !(retire = true);
  if (retire) keep_range_states(keep);
  std::vector<int> prns;
  for (const RangeSlot& r : r_)
    if (r.channel && std::find(prns.begin(), prns.end(), r.prn) == prns.end()) prns.push_back(r.prn);
  for (const NominalSatellite& sat : ep.sats) {
    bool has = false;
    for (RangeSlot& r : r_)
      if (r.channel && r.prn == sat.obs.prn) {
        r.last_tracked = ep.t;
        has = true;
      }
    if (has) continue;
    if (static_cast<int>(prns.size()) >= filter::AugmentedTcEkf::kMaxRangeSatellites)
      throw ConfigError("scenario '" + s_.name + "': more than " +
                        std::to_string(filter::AugmentedTcEkf::kMaxRangeSatellites) +
                        " satellites with range-error states at t = " + std::to_string(ep.t) +
                        " s (lower filter.range_error_hold_s; the Monte Carlo runs fail too)");
    prns.push_back(sat.obs.prn);
    for (int fs = 0; fs < n_fsrc_; ++fs) add_channel(sat.obs.prn, fs, ep.t);
  }
  refresh_channels();
}

void Pass::add_channel(int prn, int fs, double t) {
  const std::size_t e = fsrc_[static_cast<std::size_t>(fs)].table_index;
  const int x = truth_slot(prn, e);
  const double c = x >= 0 ? s_.gnss.errors[e].sigma : 0.0;
  const int k = n();
  C_.conservativeResize(k + 1, k + 1);
  m_.conservativeResize(k + 1);
  if (x >= 0) {
    const int zx = nf_ + nu_ + x;
    C_.row(k).head(k) = -c * C_.row(zx).head(k);
    C_.col(k).head(k) = -c * C_.col(zx).head(k);
    C_(k, k) = c * c * C_(zx, zx);
    m_(k) = -c * m_(zx);
  } else {
    C_.row(k).setZero();
    C_.col(k).setZero();
    m_(k) = 0.0;
  }
  r_.push_back({prn, fs, true, c, t});
  const int nfj = static_cast<int>(Pf_.rows());
  Pf_.conservativeResize(nfj + 1, nfj + 1);
  Pf_.row(nfj).setZero();
  Pf_.col(nfj).setZero();
  const double sg = fsrc_[static_cast<std::size_t>(fs)].sigma;
  Pf_(nfj, nfj) = sg * sg;
}

void Pass::add_range_states(const NominalEpoch& ep) {
  for (const NominalSatellite& s : ep.sats)
    for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
      if (!gps_on_[e]) continue;
      bool found = false;
      for (const RangeSlot& r : r_) found = found || (r.prn == s.obs.prn && r.source == static_cast<int>(e));
      if (found) continue;
      // First measurement of this satellite's process: stationary, independent of everything.
      const int k = n();
      C_.conservativeResize(k + 1, k + 1);
      C_.row(k).setZero();
      C_.col(k).setZero();
      C_(k, k) = 1.0;
      m_.conservativeResize(k + 1);
      m_(k) = 0.0;
      r_.push_back({s.obs.prn, static_cast<int>(e)});
    }
  admit_channels(ep);
}

// A satellite's truth states and the filter's channels of it go after its last measurement: exact
// for the recorded states (never observed again, they no longer reach them).
void Pass::drop_range_states(std::int64_t epoch_index) {
  std::vector<bool> keep(r_.size());
  for (std::size_t k = 0; k < r_.size(); ++k) keep[k] = nom_.last_observed[static_cast<std::size_t>(r_[k].prn)] > epoch_index;
  keep_range_states(keep);
}

void Pass::keep_range_states(const std::vector<bool>& keep) {
  std::vector<int> zk, fk;
  std::vector<RangeSlot> kept;
  for (int i = 0; i < nf_ + nu_; ++i) zk.push_back(i);
  for (int i = 0; i < nf_; ++i) fk.push_back(i);
  int ch = 0;
  for (std::size_t k = 0; k < r_.size(); ++k) {
    if (r_[k].channel && keep[k]) fk.push_back(nf_ + ch);
    ch += r_[k].channel ? 1 : 0;
    if (!keep[k]) continue;
    zk.push_back(nf_ + nu_ + static_cast<int>(k));
    kept.push_back(r_[k]);
  }
  if (kept.size() == r_.size()) return;
  for (int i = nf_ + nu_ + static_cast<int>(r_.size()); i < n(); ++i) zk.push_back(i);
  C_ = C_(zk, zk).eval();
  m_ = m_(zk).eval();
  Pf_ = Pf_(fk, fk).eval();
  r_ = std::move(kept);
  refresh_channels();
}

}  // namespace navmc::lincov::detail
