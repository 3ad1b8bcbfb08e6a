#include "navmc/gnss/gnss_simulator.hpp"

#include "navmc/gnss/geometry.hpp"
#include "navmc/gnss/orbit.hpp"
#include "navmc/gnss/receiver_clock.hpp"
#include "navmc/gnss/signal_model.hpp"
#include "navmc/gnss/sky.hpp"
#include "navmc/units.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace navmc {

namespace {

constexpr double kEpochTimeTolerance = 1e-6;       // s: truth.t must sit on the GPS epoch grid
constexpr double kScheduleTolerance = 1e-9;        // s: outage/jamming edges vs epoch times
// Light-time fixed point contracts by |rhodot|/c < 3e-6 per step, so a step below 1e-7 s leaves
// an error below 3e-13 s (0.1 mm of range): stop there instead of iterating to 1e-12 s.
constexpr double kLightTimeStep = 1e-7;  // s
constexpr double kApproxLightTime = 0.075;         // s, start of the light-time iteration
constexpr double kVisibilityMargin = 1.0 * units::kDeg;  // pre-screen before the light-time loop
constexpr double kMultipathMinElevation = 5.0 * units::kDeg;  // caps the 1/sin(el) growth
// Groves ch. 9 obliquity factors: (R_E / (R_E + h))^2 for h = 350 km (iono) and ~1.001 (tropo).
constexpr double kIonoObliquity = 0.899;
constexpr double kTropoObliquity = 0.998;
constexpr double kNoJammer = -std::numeric_limits<double>::infinity();

double gm_drive(double phi) { return std::sqrt(std::max(0.0, 1.0 - phi * phi)); }

}  // namespace

GnssSimulator::GnssSimulator(const GnssConfig& config, Constellation constellation,
                             std::uint64_t campaign_seed, std::uint32_t run_index,
                             const EarthModel& earth)
    : config_(config),
      constellation_(std::move(constellation)),
      earth_(&earth),
      seed_(campaign_seed),
      run_(run_index),
      dt_(0.0),
      clock_stream_(campaign_seed, run_index, NoiseSource::kClock, 1) {
  if (auto err = config_.validate()) throw std::invalid_argument("gnss config: " + *err);
  dt_ = 1.0 / config_.rate_hz;
  const std::size_t n = constellation_.satellites.size();
  tk0_.resize(n);
  state_.resize(n);
  streams_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const OrbitElements& el = constellation_.satellites[i];
    tk0_[i] = seconds_between(config_.start_time, el.t_ref) + config_.epoch_offset;
    const auto prn = static_cast<std::uint16_t>(el.prn);
    const PhiloxStream iono(seed_, run_, NoiseSource::kGnssIono, prn);
    const PhiloxStream tropo(seed_, run_, NoiseSource::kGnssTropo, prn);
    const PhiloxStream sat(seed_, run_, NoiseSource::kGnssSatellite, prn);
    const PhiloxStream mp(seed_, run_, NoiseSource::kGnssMultipath, prn);
    // Stationary start: sample 0 of each Gauss-Markov stream; cursors continue at sample 1, and
    // propagate_to() reads them strictly in epoch order (each Philox block serves two epochs).
    SatState& s = state_[i];
    s.iono = config_.iono.enabled ? config_.iono.sigma * iono.normal(0) : 0.0;
    s.tropo = config_.tropo.enabled ? config_.tropo.sigma * tropo.normal(0) : 0.0;
    s.sat = config_.satellite.enabled ? config_.satellite.sigma * sat.normal(0) : 0.0;
    s.mp = config_.multipath.enabled ? mp.normal(0) : 0.0;
    streams_.push_back(SatStreams{PhiloxStream(seed_, run_, NoiseSource::kGnssCode, prn),
                                  PhiloxStream(seed_, run_, NoiseSource::kGnssRate, prn),
                                  PhiloxStream(seed_, run_, NoiseSource::kGnssDropout, prn),
                                  NormalCursor(iono, 1), NormalCursor(tropo, 1), NormalCursor(sat, 1),
                                  NormalCursor(mp, 1)});
  }
  phi_iono_ = std::exp(-dt_ / config_.iono.tau);
  phi_tropo_ = std::exp(-dt_ / config_.tropo.tau);
  phi_sat_ = std::exp(-dt_ / config_.satellite.tau);
  phi_mp_ = std::exp(-dt_ / config_.multipath.tau);

  const PhiloxStream init(seed_, run_, NoiseSource::kClock, 0);
  clock_ = Eigen::Vector2d(config_.clock.initial_bias + config_.clock.initial_bias_sigma * init.normal(0),
                           config_.clock.initial_drift + config_.clock.initial_drift_sigma * init.normal(1));
  if (config_.clock.enabled) {
    const Eigen::Matrix2d Q = clock_process_noise(config_.clock.oscillator, dt_);
    // 2x2 Cholesky by hand: Q may be (numerically) singular for near-ideal oscillators.
    const double l00 = std::sqrt(std::max(0.0, Q(0, 0)));
    const double l10 = l00 > 0.0 ? Q(1, 0) / l00 : 0.0;
    const double l11 = std::sqrt(std::max(0.0, Q(1, 1) - l10 * l10));
    clock_chol_ << l00, 0.0, l10, l11;
  }
  partial_keep_.resize(config_.outages.size());
  partial_chosen_.assign(config_.outages.size(), false);
}

SatelliteState GnssSimulator::satellite_state(std::size_t index, double t) const {
  return evaluate_orbit(constellation_.satellites.at(index), tk0_.at(index) + t);
}

void GnssSimulator::propagate_to(std::int64_t k) {
  const double d_iono = config_.iono.sigma * gm_drive(phi_iono_);
  const double d_tropo = config_.tropo.sigma * gm_drive(phi_tropo_);
  const double d_sat = config_.satellite.sigma * gm_drive(phi_sat_);
  const double d_mp = gm_drive(phi_mp_);
  const Eigen::Matrix2d F = clock_transition(dt_);
  while (state_k_ < k) {
    const std::int64_t j = state_k_ + 1;
    const auto uj = static_cast<std::uint64_t>(j);
    Eigen::Vector2d w = Eigen::Vector2d::Zero();
    if (config_.clock.enabled) {
      double z[2];
      clock_stream_.normals(2 * uj, z);  // samples 2j, 2j+1: one Philox block
      w = clock_chol_ * Eigen::Vector2d(z[0], z[1]);
    }
    clock_ = F * clock_ + w;
    for (std::size_t i = 0; i < state_.size(); ++i) {
      SatState& s = state_[i];
      SatStreams& st = streams_[i];
      if (config_.iono.enabled) s.iono = phi_iono_ * s.iono + d_iono * st.iono.next();
      if (config_.tropo.enabled) s.tropo = phi_tropo_ * s.tropo + d_tropo * st.tropo.next();
      if (config_.satellite.enabled) s.sat = phi_sat_ * s.sat + d_sat * st.sat.next();
      if (config_.multipath.enabled) s.mp = phi_mp_ * s.mp + d_mp * st.mp.next();
    }
    state_k_ = j;
  }
}

double GnssSimulator::profile_js(double t) const {
  const auto& p = config_.jamming.profile;
  if (p.empty() || t < p.front().t - kScheduleTolerance || t > p.back().t + kScheduleTolerance) {
    return kNoJammer;
  }
  if (p.size() == 1) return p.front().js_db;
  auto it = std::upper_bound(p.begin(), p.end(), t,
                             [](double tt, const JammingPoint& q) { return tt < q.t; });
  if (it == p.end()) return p.back().js_db;
  if (it == p.begin()) return p.front().js_db;
  const JammingPoint& b = *it;
  const JammingPoint& a = *(it - 1);
  const double f = (t - a.t) / (b.t - a.t);
  return a.js_db + f * (b.js_db - a.js_db);
}

GnssEpoch GnssSimulator::simulate_epoch(const NavState& truth, GnssEpochTruth* truth_out) {
  GnssEpoch out;
  simulate_epoch(truth, out, truth_out);
  return out;
}

std::vector<GnssEpoch> GnssSimulator::simulate_run(std::span<const NavState> truth_at_epochs,
                                                   std::vector<GnssEpochTruth>* truth_out) {
  std::vector<GnssEpoch> epochs(truth_at_epochs.size());
  if (truth_out) truth_out->resize(truth_at_epochs.size());
  for (std::size_t i = 0; i < truth_at_epochs.size(); ++i) {
    simulate_epoch(truth_at_epochs[i], epochs[i], truth_out ? &(*truth_out)[i] : nullptr);
  }
  return epochs;
}

void GnssSimulator::simulate_epoch(const NavState& truth, GnssEpoch& out, GnssEpochTruth* truth_out) {
  const double t = truth.t;
  const std::int64_t k = std::llround(t * config_.rate_hz);
  if (std::abs(t - static_cast<double>(k) * dt_) > kEpochTimeTolerance) {
    throw std::invalid_argument("GnssSimulator: t = " + std::to_string(t) +
                                " s is not on the GPS epoch grid (gps_rate_hz = " +
                                std::to_string(config_.rate_hz) + ")");
  }
  if (k < next_k_) {
    throw std::invalid_argument("GnssSimulator: epoch " + std::to_string(k) +
                                " requested after epoch " + std::to_string(next_k_ - 1));
  }
  propagate_to(k);
  const auto uk = static_cast<std::uint64_t>(k);
  const bool warm_start = !started_;
  started_ = true;

  GnssEpochTruth& tr = truth_out ? *truth_out : scratch_truth_;
  tr.t = t;
  tr.epoch_index = k;
  tr.clock_bias = clock_(0);
  tr.clock_drift = clock_(1);
  tr.js_db = profile_js(t);
  tr.sats.clear();
  tr.sats.reserve(constellation_.satellites.size());

  const Geodetic g = earth_->ecef_to_geodetic(truth.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const TrackingConfig& tc = config_.tracking;
  const double mask = config_.elevation_mask;
  const double reacq_level = tc.loss_threshold_dbhz + tc.reacquisition_hysteresis_db;
  // Pre-screen without asin/atan2: sin(elevation) = up . u. Only a clear margin (1e-9, far
  // above the ~1e-16 rounding of either form) decides here; the rare case near the threshold
  // falls back to elevation_azimuth(), so the decisions, and every result, are unchanged.
  const double prescreen = mask - kVisibilityMargin;
  const double sin_prescreen = std::sin(prescreen);
  const Eigen::Vector3d up_e = -C_n_e.col(2);
  constexpr double kSinMargin = 1e-9;

  for (std::size_t i = 0; i < constellation_.satellites.size(); ++i) {
    const OrbitElements& el = constellation_.satellites[i];
    SatState& st = state_[i];
    if (!el.healthy) continue;
    // Pre-screen with an approximate light time; iterate only for candidates.
    double tau = kApproxLightTime;
    SatelliteState sv = evaluate_orbit(el, tk0_[i] + t - tau);
    const Eigen::Vector3d u0 = (sv.r_ej_e - truth.r_eb_e).normalized();
    const double sin_el0 = up_e.dot(u0);
    const bool below = sin_el0 < sin_prescreen - kSinMargin ||
                       (sin_el0 <= sin_prescreen + kSinMargin &&
                        elevation_azimuth(C_n_e, u0).elevation < prescreen);
    if (below) {
      st.locked = false;
      st.above_since = -1.0;
      continue;
    }
    LineOfSight los;
    for (int it = 0; it < 5; ++it) {
      los = line_of_sight(sv.r_ej_e, sv.v_ej_e, truth.r_eb_e, truth.v_eb_e);
      const double tau_new = los.range / units::kSpeedOfLight;
      const bool done = std::abs(tau_new - tau) < kLightTimeStep;
      tau = tau_new;
      sv = evaluate_orbit(el, tk0_[i] + t - tau);
      if (done) break;
    }
    los = line_of_sight(sv.r_ej_e, sv.v_ej_e, truth.r_eb_e, truth.v_eb_e);
    const ElevationAzimuth ea = elevation_azimuth(C_n_e, los.u_bj_e);
    if (ea.elevation < mask) {
      st.locked = false;
      st.above_since = -1.0;
      continue;
    }

    SatelliteTruth s;
    s.prn = el.prn;
    s.elevation = ea.elevation;
    s.azimuth = ea.azimuth;
    s.r_ej_e = sv.r_ej_e;
    s.v_ej_e = sv.v_ej_e;
    s.light_time = tau;
    s.range = los.range;
    s.sagnac = los.range - (sv.r_ej_e - truth.r_eb_e).norm();
    s.range_rate = los.range_rate;
    s.sat_clock_broadcast = units::kSpeedOfLight * sv.clock_bias;

    // Signal: antenna roll-off lowers C/N0 and raises J/S for low satellites (gnss.md §3.4).
    const double gain = antenna_gain_db(ea.elevation, tc.antenna_rolloff_db);
    s.js_db = std::isfinite(tr.js_db) ? tr.js_db - gain : kNoJammer;
    s.cn0_dbhz = effective_cn0_dbhz(tc.cn0_zenith_dbhz + gain, s.js_db, config_.jamming.q_factor);

    // Lock state machine: lost below the threshold; reacquired after reacquisition_delay of
    // continuous C/N0 >= threshold + hysteresis. Satellites rising above the mask acquire the same
    // way; at the first epoch of a run every satellite above the threshold is already tracked.
    if (warm_start) {
      st.locked = s.cn0_dbhz >= tc.loss_threshold_dbhz;
      st.above_since = -1.0;
    } else if (st.locked && s.cn0_dbhz < tc.loss_threshold_dbhz) {
      st.locked = false;
      st.above_since = -1.0;
    }
    if (!st.locked) {
      if (s.cn0_dbhz >= reacq_level) {
        if (st.above_since < 0.0) st.above_since = t;
        if (t - st.above_since >= tc.reacquisition_delay - kScheduleTolerance) {
          st.locked = true;
          st.above_since = -1.0;
        }
      } else {
        st.above_since = -1.0;
      }
    }
    s.status = st.locked ? SatelliteStatus::kTracked : SatelliteStatus::kLossOfLock;

    const double cos_el = std::cos(ea.elevation);
    s.iono = st.iono / std::sqrt(1.0 - kIonoObliquity * cos_el * cos_el);
    s.tropo = st.tropo / std::sqrt(1.0 - kTropoObliquity * cos_el * cos_el);
    s.sat_clock_residual = st.sat;
    s.multipath = config_.multipath.sigma / std::sin(std::max(ea.elevation, kMultipathMinElevation)) * st.mp;
    tr.sats.push_back(s);
  }

  // Tracking-noise sigmas and draws are made only for satellites that deliver a measurement, but
  // each draw is indexed by (PRN, epoch), so the set of other satellites never changes them.
  out.t = t;
  out.events = kEventNone;
  out.n_visible = static_cast<int>(tr.sats.size());
  if (std::isfinite(tr.js_db) && tr.js_db > 0.0) out.events |= kEventJamming;
  for (const SatelliteTruth& s : tr.sats) {
    if (s.status == SatelliteStatus::kLossOfLock) out.events |= kEventLossOfLock;
  }

  // Scheduled outages (validated not to overlap, so at most one is active).
  for (std::size_t o = 0; o < config_.outages.size(); ++o) {
    const OutageConfig& oc = config_.outages[o];
    if (!(t >= oc.start - kScheduleTolerance && t < oc.start + oc.duration - kScheduleTolerance)) continue;
    if (oc.kind == OutageKind::kFull) {
      out.events |= kEventFullOutage;
      for (SatelliteTruth& s : tr.sats) {
        if (s.status == SatelliteStatus::kTracked) s.status = SatelliteStatus::kFullOutage;
      }
      break;
    }
    out.events |= kEventPartialOutage;
    if (!partial_chosen_[o]) {
      std::vector<const SatelliteTruth*> cand;
      for (const SatelliteTruth& s : tr.sats) {
        if (s.status == SatelliteStatus::kTracked) cand.push_back(&s);
      }
      std::vector<int> keep;
      if (oc.rule == SelectionRule::kList) {
        keep = oc.prns;
      } else {
        if (oc.rule == SelectionRule::kHighest) {
          std::stable_sort(cand.begin(), cand.end(), [](const SatelliteTruth* a, const SatelliteTruth* b) {
            return a->elevation > b->elevation;
          });
        } else {  // random: partial Fisher-Yates over the PRN-sorted candidates
          const PhiloxStream sel(seed_, run_, NoiseSource::kGnssSelection, static_cast<std::uint16_t>(o));
          for (std::size_t a = 0; a + 1 < cand.size(); ++a) {
            const double u = sel.uniform(a);
            const std::size_t b = a + std::min(cand.size() - a - 1,
                                               static_cast<std::size_t>(u * static_cast<double>(cand.size() - a)));
            std::swap(cand[a], cand[b]);
          }
        }
        const std::size_t n_keep = std::min(cand.size(), static_cast<std::size_t>(oc.keep));
        for (std::size_t a = 0; a < n_keep; ++a) keep.push_back(cand[a]->prn);
      }
      std::sort(keep.begin(), keep.end());
      partial_keep_[o] = std::move(keep);
      partial_chosen_[o] = true;
    }
    const std::vector<int>& keep = partial_keep_[o];
    for (SatelliteTruth& s : tr.sats) {
      if (s.status == SatelliteStatus::kTracked && !std::binary_search(keep.begin(), keep.end(), s.prn)) {
        s.status = SatelliteStatus::kPartialOutage;
      }
    }
    break;
  }

  out.sats.clear();
  out.sats.reserve(tr.sats.size());
  const double p_drop = config_.dropout_probability;
  std::size_t idx = 0;
  for (SatelliteTruth& s : tr.sats) {
    // Locate this PRN's streams (both lists are PRN-sorted, so a forward scan suffices).
    while (constellation_.satellites[idx].prn != s.prn) ++idx;
    const SatStreams& st = streams_[idx];
    if (s.status == SatelliteStatus::kTracked && p_drop > 0.0 && st.dropout.uniform(uk) < p_drop) {
      s.status = SatelliteStatus::kRandomDropout;
      out.events |= kEventRandomDropout;
    }
    if (s.status != SatelliteStatus::kTracked) continue;

    double sigma_rho = tc.code_sigma;
    double sigma_rate = tc.rate_sigma;
    if (tc.model == TrackingNoiseModel::kElevation) {
      const double f = std::sqrt((1.0 + 1.0 / std::sin(s.elevation)) / 2.0);
      sigma_rho *= f;
      sigma_rate *= f;
    } else if (tc.model == TrackingNoiseModel::kCn0) {
      sigma_rho = dll_sigma_m(s.cn0_dbhz, tc.dll_bandwidth_hz, tc.dll_spacing_chips, tc.dll_integration);
      sigma_rate = fll_sigma_mps(s.cn0_dbhz, tc.fll_bandwidth_hz, tc.fll_integration);
    }
    if (tc.noise_enabled) {
      s.code_noise = sigma_rho * st.code.normal(uk);
      s.rate_noise = sigma_rate * st.rate.normal(uk);
    }
    SatelliteObservation obs;
    obs.prn = s.prn;
    obs.r_ej_e = s.r_ej_e;
    obs.v_ej_e = s.v_ej_e;
    obs.pseudorange = s.range + tr.clock_bias - s.sat_clock_residual + s.iono + s.tropo + s.multipath +
                      s.code_noise;
    obs.pseudorange_rate = s.range_rate + tr.clock_drift + s.rate_noise;
    if (config_.reported_sigma == ReportedSigma::kUere) {
      const double cos_el = std::cos(s.elevation);
      double var = sigma_rho * sigma_rho;
      if (config_.satellite.enabled) var += config_.satellite.sigma * config_.satellite.sigma;
      if (config_.iono.enabled)
        var += config_.iono.sigma * config_.iono.sigma / (1.0 - kIonoObliquity * cos_el * cos_el);
      if (config_.tropo.enabled)
        var += config_.tropo.sigma * config_.tropo.sigma / (1.0 - kTropoObliquity * cos_el * cos_el);
      if (config_.multipath.enabled) {
        const double m = config_.multipath.sigma / std::sin(std::max(s.elevation, kMultipathMinElevation));
        var += m * m;
      }
      sigma_rho = std::sqrt(var);
    }
    obs.sigma_pseudorange = sigma_rho;
    obs.sigma_pseudorange_rate = sigma_rate;
    obs.cn0_dbhz = s.cn0_dbhz;
    obs.elevation = s.elevation;
    obs.azimuth = s.azimuth;
    out.sats.push_back(obs);
  }
  next_k_ = k + 1;
}

}  // namespace navmc
