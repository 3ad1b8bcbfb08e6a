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
#include <utility>

namespace navmc {

namespace {

constexpr double kEpochTimeTolerance = 1e-6;       // s: truth.t must sit on the GPS epoch grid
constexpr double kScheduleTolerance = 1e-9;        // s: outage/jamming edges vs epoch times
// Light-time error left by the iteration in above_mask(): moves the satellite by < 1e-9 m.
constexpr double kLightTimeError = 1e-13;  // s
constexpr int kMaxLightTimeIterations = 8;
constexpr double kApproxLightTime = 0.075;         // s, start of the light-time iteration
constexpr double kVisibilityMargin = 1.0 * units::kDeg;  // pre-screen before the light-time loop
// Pre-screen decisions on sin(elevation) are taken only outside this band (far above the ~1e-16
// rounding of either form); inside it elevation_azimuth() decides.
constexpr double kSinMargin = 1e-9;
constexpr double kNoJammer = -std::numeric_limits<double>::infinity();
// Receiver envelope under which a satellite found below the pre-screen threshold may skip the
// pre-screen for a while (below_prescreen()). Outside it every satellite is screened every epoch.
constexpr double kSkipMaxSpeed = 8000.0;       // m/s, |v_eb_e|
constexpr double kSkipMaxHeight = 1.0e6;       // m, geodetic height
constexpr double kSkipMinHeight = -1.0e5;      // m
constexpr double kSkipElevationMargin = 1e-6;  // rad, covers rounding and the 1 us epoch-time slack

// The simulator keeps one process per satellite and source; a source common to all satellites
// would need a state propagated every epoch (like the receiver clock) and its own substream.
static_assert(std::all_of(kGpsErrorSources.begin(), kGpsErrorSources.end(),
                          [](const GpsErrorSourceSpec& e) { return e.scope == ErrorScope::kPerSatellite; }),
              "GnssSimulator simulates per-satellite error sources only");

double gm_drive(double phi) { return std::sqrt(std::max(0.0, 1.0 - phi * phi)); }

template <std::size_t... I>
std::array<SlantMap, kGpsErrorSourceCount> make_slant_maps(std::index_sequence<I...>) {
  return {SlantMap(kGpsErrorSources[I])...};
}

// Driving-noise cursors of one satellite's error streams, continuing after the initial-state
// sample 0: propagate_satellite() reads them strictly in epoch order.
template <std::size_t... I>
std::array<NormalCursor, kGpsErrorSourceCount> make_gm_cursors(const std::array<PhiloxStream, kGpsErrorSourceCount>& s,
                                                               std::index_sequence<I...>) {
  return {NormalCursor(s[I], 1)...};
}

template <std::size_t... I>
std::array<PhiloxStream, kGpsErrorSourceCount> make_gm_streams(std::uint64_t seed, std::uint32_t run,
                                                               std::uint16_t prn, std::index_sequence<I...>) {
  return {PhiloxStream(seed, run, kGpsErrorSources[I].stream, prn)...};
}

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
      clock_stream_(campaign_seed, run_index, NoiseSource::kClock, 1),
      maps_(make_slant_maps(std::make_index_sequence<kGpsErrorSourceCount>{})) {
  if (auto err = config_.validate()) throw std::invalid_argument("gnss config: " + *err);
  dt_ = 1.0 / config_.rate_hz;
  constexpr auto kSources = std::make_index_sequence<kGpsErrorSourceCount>{};
  const std::size_t n = constellation_.satellites.size();
  tk0_.resize(n);
  orbits_.reserve(n);
  elevation_rate_bound_.resize(n);
  next_screen_.assign(n, 0);
  sin_el_.reserve(n);
  state_.resize(n);
  streams_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const OrbitElements& el = constellation_.satellites[i];
    tk0_[i] = seconds_between(config_.start_time, el.t_ref) + config_.epoch_offset;
    orbits_.emplace_back(el);
    // Pre-screen elevation el = pi/2 - angle(up, u), u the unit line of sight, up the geodetic
    // normal; |d el/dt| <= |du/dt| + |d up/dt| (triangle inequality on the sphere) with
    //   |du/dt| <= (|v_ej_e| + |v_eb_e|) / range,  range >= A (1 - e) - (a + h_max),
    //   |d up/dt| <= |v_eb_e| / (M + h),  M >= a (1 - e^2) (meridian radius at the equator),
    // for any receiver inside the skip envelope (speed, height).
    const double range_min = orbits_[i].min_radius() - (earth_->a() + kSkipMaxHeight);
    const double radius_min = earth_->a() * (1.0 - earth_->e2()) + kSkipMinHeight;
    elevation_rate_bound_[i] = range_min > 0.0
                                   ? (orbits_[i].max_speed() + kSkipMaxSpeed) / range_min + kSkipMaxSpeed / radius_min
                                   : std::numeric_limits<double>::infinity();
    const auto prn = static_cast<std::uint16_t>(el.prn);
    const std::array<PhiloxStream, kGpsErrorSourceCount> gm = make_gm_streams(seed_, run_, prn, kSources);
    // Stationary start: sample 0 of each Gauss-Markov stream.
    SatState& s = state_[i];
    for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
      const GaussMarkovConfig& c = config_.errors[e];
      s.gm[e] = c.enabled ? maps_[e].state_scale(c.sigma) * gm[e].normal(0) : 0.0;
    }
    streams_.push_back(SatStreams{PhiloxStream(seed_, run_, NoiseSource::kGnssCode, prn),
                                  PhiloxStream(seed_, run_, NoiseSource::kGnssRate, prn),
                                  PhiloxStream(seed_, run_, NoiseSource::kGnssDropout, prn),
                                  make_gm_cursors(gm, kSources), NormalChunk{}, NormalChunk{}});
  }
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
    const GaussMarkovConfig& c = config_.errors[e];
    phi_[e] = std::exp(-dt_ / c.tau);
    drive_[e] = maps_[e].state_scale(c.sigma) * gm_drive(phi_[e]);
  }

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

double GnssSimulator::NormalChunk::normal(const PhiloxStream& s, std::uint64_t k) {
  const std::uint64_t c = k / kSize;
  if (c != chunk) {
    s.normal_blocks(c * (kSize / 2), z);
    chunk = c;
  }
  return z[k % kSize];
}

SatelliteState GnssSimulator::satellite_state(std::size_t index, double t) const {
  return orbits_.at(index).evaluate(tk0_.at(index) + t);
}

void GnssSimulator::propagate_to(std::int64_t k) {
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
    state_k_ = j;
  }
}

void GnssSimulator::propagate_satellite(std::size_t i, std::int64_t k) {
  // The same steps in the same order as an every-epoch update, so the states are bitwise equal;
  // deferring them until the satellite is above the mask saves the draws of satellites that never
  // rise again during the run.
  SatState& s = state_[i];
  SatStreams& st = streams_[i];
  for (; s.k < k; ++s.k) {
    for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
      if (config_.errors[e].enabled) s.gm[e] = phi_[e] * s.gm[e] + drive_[e] * st.gm[e].next();
    }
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
  const std::int64_t k = epoch_index(t);
  propagate_to(k);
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
  sin_el_.clear();  // parallel to tr.sats; capacity reserved in the constructor

  const ReceiverFrame frame = receiver_frame(truth);
  for (std::size_t i = 0; i < constellation_.satellites.size(); ++i) {
    if (!constellation_.satellites[i].healthy) continue;
    // Skipped: still below, and its lock state was cleared when it was last screened.
    if (frame.may_skip && k < next_screen_[i]) continue;
    // Pre-screen with an approximate light time; iterate only for candidates.
    const SatelliteJet jet = orbits_[i].jet(tk0_[i] + t - kApproxLightTime);
    if (below_prescreen(i, k, truth, frame, jet)) continue;
    SatelliteTruth s;
    double sin_el = 0.0;
    if (!above_mask(i, truth, frame, jet, s, sin_el)) continue;
    signal_and_lock(state_[i], t, tr.js_db, warm_start, s);
    error_terms(i, k, sin_el, s);
    tr.sats.push_back(s);
    sin_el_.push_back(sin_el);
  }

  out.t = t;
  out.events = kEventNone;
  out.n_visible = static_cast<int>(tr.sats.size());
  if (std::isfinite(tr.js_db) && tr.js_db > 0.0) out.events |= kEventJamming;
  for (const SatelliteTruth& s : tr.sats) {
    if (s.status == SatelliteStatus::kLossOfLock) out.events |= kEventLossOfLock;
  }
  apply_outages(t, tr, out);
  assemble_observations(static_cast<std::uint64_t>(k), tr, out);
  next_k_ = k + 1;
}

std::int64_t GnssSimulator::epoch_index(double t) const {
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
  return k;
}

GnssSimulator::ReceiverFrame GnssSimulator::receiver_frame(const NavState& truth) {
  const Geodetic g = earth_->ecef_to_geodetic(truth.r_eb_e);
  ReceiverFrame f;
  f.C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  f.up_e = -f.C_n_e.col(2);
  // Pre-screen without asin/atan2: sin(elevation) = up . u. Only a clear margin decides there;
  // the rare case near the threshold falls back to elevation_azimuth(), so the decisions, and
  // every result, are those of screening on the elevation itself.
  f.prescreen = config_.elevation_mask - kVisibilityMargin;
  f.sin_prescreen = std::sin(f.prescreen);
  // A satellite found below the pre-screen threshold by D (rad) cannot reach it within
  // D / elevation_rate_bound_ seconds while the receiver stays inside the skip envelope, so its
  // pre-screen is skipped until then (next_screen_): the same decisions, hence bitwise the same
  // results, for a fraction of the orbit evaluations. The envelope is checked at every epoch on the
  // truth, including the average speed since the previous epoch (a jump in the trajectory); outside
  // it every satellite is screened again.
  f.may_skip = truth.v_eb_e.squaredNorm() <= kSkipMaxSpeed * kSkipMaxSpeed && g.h <= kSkipMaxHeight &&
               g.h >= kSkipMinHeight;
  if (have_previous_) {
    f.may_skip = f.may_skip && (truth.r_eb_e - r_previous_).norm() <= kSkipMaxSpeed * (truth.t - t_previous_);
  }
  have_previous_ = true;
  r_previous_ = truth.r_eb_e;
  t_previous_ = truth.t;
  return f;
}

// The per-satellite steps below_prescreen(), above_mask(), signal_and_lock() and error_terms() are
// `inline` so that GCC folds them back into simulate_epoch()'s loop: out of line, an epoch took
// ~4% longer (BM_GnssEpoch).
inline bool GnssSimulator::below_prescreen(std::size_t i, std::int64_t k, const NavState& truth, const ReceiverFrame& f,
                                    const SatelliteJet& jet) {
  const Eigen::Vector3d u0 = (jet.state.r_ej_e - truth.r_eb_e).normalized();
  const double sin_el0 = f.up_e.dot(u0);
  const bool below = sin_el0 < f.sin_prescreen - kSinMargin ||
                     (sin_el0 <= f.sin_prescreen + kSinMargin &&
                      elevation_azimuth(f.C_n_e, u0).elevation < f.prescreen);
  if (!below) return false;
  SatState& st = state_[i];
  st.locked = false;
  st.above_since = -1.0;
  next_screen_[i] = k + 1;
  const double rate = elevation_rate_bound_[i];
  if (f.may_skip && std::isfinite(rate)) {
    const double depth = f.prescreen - std::asin(std::clamp(sin_el0, -1.0, 1.0)) - kSkipElevationMargin;
    // Safe for epochs k + j with j dt rate < depth.
    const double epochs = std::min(depth / (rate * dt_), 1e9);
    if (epochs > 1.0) next_screen_[i] = k + static_cast<std::int64_t>(std::ceil(epochs));
  }
  return true;
}

inline bool GnssSimulator::above_mask(std::size_t i, const NavState& truth, const ReceiverFrame& f,
                               const SatelliteJet& jet, SatelliteTruth& s, double& sin_el) {
  // Light-time fixed point tau = |C_sagnac(tau) r_ej_e(t - tau) - r_eb_e(t)| / c, satellite motion
  // and Sagnac rotation together (Groves 2nd ed. eqs. 8.35-8.36). The orbit is evaluated once, at
  // t - kApproxLightTime; the state at t - tau comes from its third-order Taylor series
  // (SatelliteJet::at(), dt = kApproxLightTime - tau, |dt| < 0.03 s: truncation < 1e-15 m and
  // < 1e-13 m/s, below the ~1e-7 m rounding of an orbit evaluation itself). The map contracts by
  // q <= (|v_ej_e| + w |r_ej_e|) / c (2e-5 for GPS), so a step d leaves an error <= q d / (1 - q):
  // three steps from the approximate start. The result depends on t and the truth only.
  const double c = units::kSpeedOfLight;
  const SatelliteState& sv0 = jet.state;
  const double q = (sv0.v_ej_e.norm() + kOmegaIeGps * sv0.r_ej_e.norm()) / c;
  double tau = kApproxLightTime;
  for (int it = 0; it < kMaxLightTimeIterations; ++it) {
    const double tau_new = sagnac_range(jet.at(kApproxLightTime - tau).r_ej_e, truth.r_eb_e, tau) / c;
    const bool done = std::abs(tau_new - tau) * q <= kLightTimeError * (1.0 - q);
    tau = tau_new;
    if (done) break;
  }
  const SatelliteState sv = jet.at(kApproxLightTime - tau);
  const LineOfSight los = line_of_sight_for_light_time(sv.r_ej_e, sv.v_ej_e, truth.r_eb_e, truth.v_eb_e, tau);
  const ElevationAzimuth ea = elevation_azimuth(f.C_n_e, los.u_bj_e);
  if (ea.elevation < config_.elevation_mask) {
    state_[i].locked = false;
    state_[i].above_since = -1.0;
    return false;
  }
  // sin(el) from the line of sight, as elevation_azimuth() forms el = asin(up . u): the
  // elevation-dependent factors need only sin(el) and cos^2(el) = 1 - sin^2(el).
  sin_el = f.up_e.dot(los.u_bj_e);
  s.prn = constellation_.satellites[i].prn;
  s.elevation = ea.elevation;
  s.azimuth = ea.azimuth;
  s.r_ej_e = sv.r_ej_e;
  s.v_ej_e = sv.v_ej_e;
  s.light_time = tau;
  s.range = los.range;
  s.sagnac = los.range - (sv.r_ej_e - truth.r_eb_e).norm();
  s.range_rate = los.range_rate;
  s.sat_clock_broadcast = units::kSpeedOfLight * sv.clock_bias;
  return true;
}

inline void GnssSimulator::signal_and_lock(SatState& st, double t, double js_zenith_db, bool warm_start,
                                    SatelliteTruth& s) const {
  const TrackingConfig& tc = config_.tracking;
  // Antenna roll-off lowers C/N0 and raises J/S for low satellites (docs/gnss-models.md#jamming).
  const double gain = antenna_gain_db(s.elevation, tc.antenna_rolloff_db);
  s.js_db = std::isfinite(js_zenith_db) ? js_zenith_db - gain : kNoJammer;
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
    if (s.cn0_dbhz >= tc.loss_threshold_dbhz + tc.reacquisition_hysteresis_db) {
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
}

inline void GnssSimulator::error_terms(std::size_t i, std::int64_t k, double sin_el, SatelliteTruth& s) {
  propagate_satellite(i, k);
  const double cos2_el = 1.0 - sin_el * sin_el;
  const SatState& st = state_[i];
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
    s.errors[e] = maps_[e].slant_value(st.gm[e], config_.errors[e].sigma, sin_el, cos2_el);
    // The configured-unit value: the state itself, but the unit-variance one of kInverseSine.
    s.errors_configured[e] = kGpsErrorSources[e].mapping == SlantMapping::kInverseSine
                                 ? config_.errors[e].sigma * st.gm[e]
                                 : st.gm[e];
  }
}

void GnssSimulator::apply_outages(double t, GnssEpochTruth& tr, GnssEpoch& out) {
  // Validated not to overlap, so at most one is active.
  for (std::size_t o = 0; o < config_.outages.size(); ++o) {
    const OutageConfig& oc = config_.outages[o];
    if (!(t >= oc.start - kScheduleTolerance && t < oc.start + oc.duration - kScheduleTolerance)) continue;
    if (oc.kind == OutageKind::kFull) {
      out.events |= kEventFullOutage;
      for (SatelliteTruth& s : tr.sats) {
        if (s.status == SatelliteStatus::kTracked) s.status = SatelliteStatus::kFullOutage;
      }
      return;
    }
    out.events |= kEventPartialOutage;
    if (!partial_chosen_[o]) {
      partial_keep_[o] = choose_partial_keep(o, tr);
      partial_chosen_[o] = true;
    }
    const std::vector<int>& keep = partial_keep_[o];
    for (SatelliteTruth& s : tr.sats) {
      if (s.status == SatelliteStatus::kTracked && !std::binary_search(keep.begin(), keep.end(), s.prn)) {
        s.status = SatelliteStatus::kPartialOutage;
      }
    }
    return;
  }
}

std::vector<int> GnssSimulator::choose_partial_keep(std::size_t o, const GnssEpochTruth& tr) const {
  const OutageConfig& oc = config_.outages[o];
  std::vector<int> keep;
  if (oc.rule == SelectionRule::kList) {
    keep = oc.prns;
  } else {
    std::vector<const SatelliteTruth*> cand;
    for (const SatelliteTruth& s : tr.sats) {
      if (s.status == SatelliteStatus::kTracked) cand.push_back(&s);
    }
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
  return keep;
}

void GnssSimulator::assemble_observations(std::uint64_t uk, GnssEpochTruth& tr, GnssEpoch& out) {
  // Tracking-noise sigmas and draws are made only for satellites that deliver a measurement, but
  // each draw is indexed by (PRN, epoch), so the set of other satellites never changes them.
  const TrackingConfig& tc = config_.tracking;
  out.sats.clear();
  out.sats.reserve(tr.sats.size());
  const double p_drop = config_.dropout_probability;
  std::size_t idx = 0;
  for (std::size_t j = 0; j < tr.sats.size(); ++j) {
    SatelliteTruth& s = tr.sats[j];
    const double sin_el = sin_el_[j];
    // Locate this PRN's streams (both lists are PRN-sorted, so a forward scan suffices).
    while (constellation_.satellites[idx].prn != s.prn) ++idx;
    SatStreams& st = streams_[idx];
    if (s.status == SatelliteStatus::kTracked && p_drop > 0.0 && st.dropout.uniform(uk) < p_drop) {
      s.status = SatelliteStatus::kRandomDropout;
      out.events |= kEventRandomDropout;
    }
    if (s.status != SatelliteStatus::kTracked) continue;

    double sigma_rho = tc.code_sigma;
    double sigma_rate = tc.rate_sigma;
    if (tc.model == TrackingNoiseModel::kElevation) {
      const double f = std::sqrt((1.0 + 1.0 / sin_el) / 2.0);
      sigma_rho *= f;
      sigma_rate *= f;
    } else if (tc.model == TrackingNoiseModel::kCn0) {
      sigma_rho = dll_sigma_m(s.cn0_dbhz, tc.dll_bandwidth_hz, tc.dll_spacing_chips, tc.dll_integration);
      sigma_rate = fll_sigma_mps(s.cn0_dbhz, tc.fll_bandwidth_hz, tc.fll_integration);
    }
    if (tc.noise_enabled) {
      s.code_noise = sigma_rho * st.code_chunk.normal(st.code, uk);
      s.rate_noise = sigma_rate * st.rate_chunk.normal(st.rate, uk);
    }
    SatelliteObservation obs;
    obs.prn = s.prn;
    obs.r_ej_e = s.r_ej_e;
    obs.v_ej_e = s.v_ej_e;
    double rho = s.range + tr.clock_bias;
    for (std::size_t e : kGpsErrorSumOrder) rho += kGpsErrorSources[e].pseudorange_sign * s.errors[e];
    obs.pseudorange = rho + s.code_noise;
    obs.pseudorange_rate = s.range_rate + tr.clock_drift + s.rate_noise;
    obs.sigma_pseudorange_tracking = sigma_rho;
    if (config_.reported_sigma == ReportedSigma::kUere) {
      const double cos2_el = 1.0 - sin_el * sin_el;
      double var = sigma_rho * sigma_rho;
      for (std::size_t e : kGpsErrorSumOrder) {
        const GaussMarkovConfig& c = config_.errors[e];
        if (c.enabled) var = maps_[e].add_slant_variance(var, c.sigma, sin_el, cos2_el);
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
}

}  // namespace navmc
