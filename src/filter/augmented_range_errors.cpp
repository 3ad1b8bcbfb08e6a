// The per-satellite range-error block of AugmentedTcEkf (augmented_tc_ekf.hpp): set-up,
// propagation with diagonal dynamics, admission and retirement of satellites, and accessors.
#include "navmc/filter/augmented_tc_ekf.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace navmc::filter {

int range_error_sources(const RangeErrorStates& r, std::array<RangeErrorSourceModel, kGpsErrorSourceCount>& out) {
  int n = 0;
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
    const GaussMarkovConfig& g = r.sources[e];
    if (!(g.enabled && g.sigma > 0.0)) continue;
    const GpsErrorSourceSpec& spec = kGpsErrorSources[e];
    // Common-scope sources would map onto one shared state; the table has none today.
    if (spec.scope != ErrorScope::kPerSatellite) {
      throw std::invalid_argument(std::string("range_errors: source ") + spec.key +
                                  " is common to all satellites; only per-satellite sources are modelled");
    }
    out[static_cast<std::size_t>(n)] = {e, spec.pseudorange_sign, g.sigma, g.tau, SlantMap(spec)};
    ++n;
  }
  return n;
}

void AugmentedTcEkf::setup_range_block() {
  if (!cfg_.range_errors.estimated) return;
  n_src_ = range_error_sources(cfg_.range_errors, src_);
  const int max_r = kMaxRangeSatellites * n_src_;
  r_hat_ = Eigen::VectorXd::Zero(max_r);
  dx_r_ = Eigen::VectorXd::Zero(max_r);
  P_cr_ = Eigen::MatrixXd::Zero(kMaxAugmentedStates, max_r);
  P_rr_ = Eigen::MatrixXd::Zero(max_r, max_r);
  work_ = Eigen::MatrixXd::Zero(kMaxAugmentedStates, max_r);
}

void AugmentedTcEkf::propagate_range_block(const AugMat& Phi, double T) {
  const int m = n_range();
  if (m == 0) return;
  double phi[kGpsErrorSourceCount], q[kGpsErrorSourceCount];
  for (int e = 0; e < n_src_; ++e) {
    const RangeSource& s = src_[static_cast<std::size_t>(e)];
    phi[e] = s.phi(T);
    q[e] = s.q(phi[e]);
  }
  // P_cr' = Phi P_cr diag(phi), P_rr' = (phi phi^T) o P_rr + Q_r.
  work_.topLeftCorner(n_, m).noalias() = Phi * P_cr_.topLeftCorner(n_, m);
  for (int b = 0; b < m; ++b) {
    const double pb = phi[b % n_src_];
    P_cr_.col(b).head(n_) = pb * work_.col(b).head(n_);
    for (int a = 0; a < m; ++a) P_rr_(a, b) *= phi[a % n_src_] * pb;
    r_hat_(b) *= pb;
  }
  // Free slots inside the range hold inert stationary states (see admit_satellites()).
  for (int b = 0; b < m; ++b) P_rr_(b, b) += q[b % n_src_];
}

int AugmentedTcEkf::slot_of(int prn) const {
  for (int s = 0; s < n_slots_; ++s)
    if (slots_[static_cast<std::size_t>(s)].prn == prn) return s;
  return -1;
}

void AugmentedTcEkf::admit_satellites(const GnssEpoch& epoch) {
  const double t = nav_.t;
  // (Re)sets a slot's states to zero estimate, stationary variance, uncorrelated with everything:
  // a new satellite's states, and a retired slot's, which then stays inert (its gain is zero).
  auto reset = [&](int s) {
    const int m = n_range();
    for (int e = 0; e < n_src_; ++e) {
      const int c = range_column(s, e);
      r_hat_(c) = 0.0;
      P_cr_.col(c).setZero();
      P_rr_.col(c).head(m).setZero();
      P_rr_.row(c).head(m).setZero();
      const double sg = src_[static_cast<std::size_t>(e)].sigma;
      P_rr_(c, c) = sg * sg;
    }
  };
  // Retire satellites untracked for longer than the hold time (epoch.sats are the tracked ones).
  for (int s = 0; s < n_slots_; ++s) {
    Slot& sl = slots_[static_cast<std::size_t>(s)];
    if (sl.prn != 0 && t - sl.last_tracked > cfg_.range_errors.hold_s) {
      sl.prn = 0;
      reset(s);
    }
  }
  for (const SatelliteObservation& sat : epoch.sats) {
    int s = slot_of(sat.prn);
    if (s < 0) {
      for (s = 0; s < kMaxRangeSatellites && slots_[static_cast<std::size_t>(s)].prn != 0; ++s) {
      }
      if (s == kMaxRangeSatellites) {
        throw std::runtime_error("AugmentedTcEkf: more than " + std::to_string(kMaxRangeSatellites) +
                                 " satellites with range-error states (lower range_error_hold_s)");
      }
      slots_[static_cast<std::size_t>(s)].prn = sat.prn;
      if (s >= n_slots_) n_slots_ = s + 1;
      reset(s);
    }
    slots_[static_cast<std::size_t>(s)].last_tracked = t;
  }
  while (n_slots_ > 0 && slots_[static_cast<std::size_t>(n_slots_ - 1)].prn == 0) --n_slots_;
}

double AugmentedTcEkf::range_prediction(int slot, double elevation, double* h_r) const {
  const double sin_el = std::sin(elevation), cos2_el = 1.0 - sin_el * sin_el;
  double sum = 0.0;
  for (int e = 0; e < n_src_; ++e) {
    const RangeSource& s = src_[static_cast<std::size_t>(e)];
    h_r[e] = s.h(sin_el, cos2_el);
    sum += h_r[e] * r_hat_(range_column(slot, e));
  }
  return sum;
}

bool AugmentedTcEkf::range_error(int prn, GpsErrorSource source, double& estimate, double& sigma) const {
  const int s = slot_of(prn);
  if (s < 0) return false;
  for (int e = 0; e < n_src_; ++e) {
    if (src_[static_cast<std::size_t>(e)].table_index != static_cast<std::size_t>(source)) continue;
    const int c = range_column(s, e);
    estimate = r_hat_(c);
    sigma = std::sqrt(P_rr_(c, c));
    return true;
  }
  return false;
}

int AugmentedTcEkf::range_satellites() const {
  int n = 0;
  for (int s = 0; s < n_slots_; ++s) n += slots_[static_cast<std::size_t>(s)].prn != 0 ? 1 : 0;
  return n;
}

Eigen::MatrixXd AugmentedTcEkf::joint_covariance() const {
  const int m = n_range();
  Eigen::MatrixXd J(n_ + m, n_ + m);
  J.topLeftCorner(n_, n_) = P_;
  if (m > 0) {
    J.topRightCorner(n_, m) = P_cr_.topLeftCorner(n_, m);
    J.bottomLeftCorner(m, n_) = P_cr_.topLeftCorner(n_, m).transpose();
    J.bottomRightCorner(m, m) = P_rr_.topLeftCorner(m, m);
  }
  return J;
}

int AugmentedTcEkf::joint_index(int prn, GpsErrorSource source) const {
  const int s = slot_of(prn);
  if (s < 0) return -1;
  for (int e = 0; e < n_src_; ++e)
    if (src_[static_cast<std::size_t>(e)].table_index == static_cast<std::size_t>(source)) return n_ + range_column(s, e);
  return -1;
}

}  // namespace navmc::filter
