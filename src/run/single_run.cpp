#include "navmc/run/single_run.hpp"

#include "navmc/attitude/rotation.hpp"
#include "navmc/config/toml_table.hpp"
#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/filter/consistency.hpp"
#include "navmc/filter/loosely_coupled_ekf.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"
#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/gnss/lsq_solution.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/random/philox_stream.hpp"
#include "navmc/run/recorded_states.hpp"
#include "navmc/trajectory/profile_import.hpp"
#include "navmc/units.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <variant>

namespace navmc {

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kOk: return "ok";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kFailed: return "failed";
  }
  return "?";
}

PreparedScenario prepare_scenario(const Scenario& scenario, const EarthModel& earth) {
  if (auto m = scenario.validate()) throw ConfigError("scenario '" + scenario.name + "': " + *m);
  PreparedScenario p;
  p.scenario = scenario;
  switch (scenario.trajectory.source) {
    case TrajectorySource::kSegments: {
      SegmentTrajectoryConfig c = scenario.trajectory.segments;
      c.imu_rate = scenario.imu_rate_hz;
      p.truth = generate_segment_trajectory(earth, c);
      break;
    }
    case TrajectorySource::kStationary: {
      StationaryConfig c = scenario.trajectory.stationary;
      c.imu_rate = scenario.imu_rate_hz;
      p.truth = generate_stationary(earth, c);
      break;
    }
    case TrajectorySource::kProfile: {
      ProfileImportOptions o;
      o.imu_rate = scenario.imu_rate_hz;
      ProfileImport imp = import_profile_csv(earth, scenario.trajectory.profile_file, o);
      p.truth = std::move(imp.trajectory);
      p.profile_max_drift = imp.consistency.max_drift;
      break;
    }
  }
  if (auto i = scenario.gnss.check_for_duration(p.truth.duration())) {
    if (!scenario.source.file.empty()) scenario.source.fail({"gnss." + i->key, i->message});
    throw ConfigError("scenario '" + scenario.name + "': gnss." + i->key + ": " + i->message);
  }
  p.imu_per_gps = scenario.gnss.imu_samples_per_epoch(scenario.imu_rate_hz);
  p.constellation = make_constellation(scenario.gnss);
  return p;
}

namespace {

using filter::ClockState;
using filter::InertialBiases;
using state::StateCov;
using state::StateVec;

// One of the four navigators behind a common face, so the run loop is written once. The
// augmented filter is recorded by every state of its layout (recorded_layout()); its nuisance
// range-error states are marginalised out (P of the recorded states only), so the record's
// NEES stays chi-square(layout size) for a consistent filter.
class Navigator {
 public:
  using Impl = std::variant<filter::TightlyCoupledEkf, filter::LooselyCoupledEkf,
                            filter::InsOnlyNavigator, filter::AugmentedTcEkf>;
  // b0: the initial bias estimate, zero (the filter does not know the biases) unless
  // `[filter.initial_error]` fixes the bias errors.
  Navigator(const Scenario& s, const EarthModel& earth, const NavState& nav0, const InertialBiases& b0,
            const ClockState& clock0, const StateCov& P0)
      : impl_(make(s, earth, nav0, b0, clock0, P0)) {}
  static Impl make(const Scenario& s, const EarthModel& earth, const NavState& nav0, const InertialBiases& b0,
                   const ClockState& clock0, const StateCov& P0) {
    switch (s.coupling) {
      case Coupling::kLoose:
        return Impl(std::in_place_type<filter::LooselyCoupledEkf>, s.filter, earth, nav0, b0,
                    P0.topLeftCorner<15, 15>());
      case Coupling::kInsOnly:
        return Impl(std::in_place_type<filter::InsOnlyNavigator>, s.filter, earth, nav0, b0,
                    P0.topLeftCorner<15, 15>());
      case Coupling::kTight:
        break;
    }
    if (s.filter.has_augmented_states()) {
      // Optional blocks start at zero (the filter knows no scale factor), their spread in P0.
      filter::AugMat P0_aug = filter::AugmentedTcEkf::initial_covariance(s.filter);
      P0_aug.topLeftCorner<state::kNx, state::kNx>() = P0;
      return Impl(std::in_place_type<filter::AugmentedTcEkf>, s.filter, earth, nav0, b0, clock0,
                  filter::ImuScaleFactors{}, P0_aug);
    }
    return Impl(std::in_place_type<filter::TightlyCoupledEkf>, s.filter, earth, nav0, b0, clock0, P0);
  }
  // The augmented filter, or nullptr.
  const filter::AugmentedTcEkf* augmented() const { return std::get_if<filter::AugmentedTcEkf>(&impl_); }
  void propagate(const ImuIncrement& imu) {
    std::visit([&](auto& f) { f.propagate(imu); }, impl_);
  }
  // Aided navigators only: for INS-only the run loop calls flush() instead.
  filter::UpdateResult update(const GnssEpoch& epoch, const EarthModel& earth) {
    if (auto* tc = std::get_if<filter::TightlyCoupledEkf>(&impl_)) return tc->update(epoch);
    if (auto* aug = std::get_if<filter::AugmentedTcEkf>(&impl_)) return aug->update(epoch);
    if (auto* lc = std::get_if<filter::LooselyCoupledEkf>(&impl_)) {
      filter::PositionVelocityFix fix;
      fix.t = epoch.t;
      fix.n_satellites = static_cast<int>(epoch.sats.size());
      if (fix.n_satellites >= filter::kMinSatellitesLc) {
        const PositionSolution pos = solve_position(epoch.sats, lc->nav().r_eb_e, 0.0, {}, earth);
        if (pos.status == LsqStatus::kOk) {
          const VelocitySolution vel = solve_velocity(epoch.sats, pos.r_eb_e);
          if (vel.status == LsqStatus::kOk) {
            fix.valid = true;
            fix.r_eb_e = pos.r_eb_e;
            fix.v_eb_e = vel.v_eb_e;
            fix.cov.setZero();
            fix.cov.topLeftCorner<3, 3>() = pos.covariance.topLeftCorner<3, 3>();
            fix.cov.bottomRightCorner<3, 3>() = vel.covariance.topLeftCorner<3, 3>();
          }
        }
      }
      return lc->update(fix);
    }
    throw std::logic_error("Navigator::update called for an INS-only run");
  }
  void flush() { std::visit([](auto& f) { f.flush_covariance(); }, impl_); }
  const NavState& nav() const { return std::visit([](const auto& f) -> const NavState& { return f.nav(); }, impl_); }
  const InertialBiases& biases() const {
    return std::visit([](const auto& f) -> const InertialBiases& { return f.biases(); }, impl_);
  }
  ClockState clock() const {
    if (auto* tc = std::get_if<filter::TightlyCoupledEkf>(&impl_)) return tc->clock();
    if (auto* aug = std::get_if<filter::AugmentedTcEkf>(&impl_)) return aug->clock();
    return {};
  }
  StateCov P() const {
    StateCov P = StateCov::Constant(std::numeric_limits<double>::quiet_NaN());
    std::visit([&](const auto& f) {
      using F = std::decay_t<decltype(f)>;
      if constexpr (std::is_same_v<F, filter::TightlyCoupledEkf>) P = f.P();
      else if constexpr (std::is_same_v<F, filter::AugmentedTcEkf>) P = f.P().template topLeftCorner<state::kNx, state::kNx>();
      else P.template topLeftCorner<15, 15>() = f.P();
    }, impl_);
    return P;
  }
  const filter::FilterHealth& health() const {
    return std::visit([](const auto& f) -> const filter::FilterHealth& { return f.health(); }, impl_);
  }

 private:
  Impl impl_;
};

// Initial estimate = truth + dx, dx ~ N(0, P0) drawn from the kInitialError stream (index = state).
void draw_initial_error(const StateCov& P0, std::uint64_t seed, std::uint32_t run, StateVec& dx) {
  const PhiloxStream s(seed, run, NoiseSource::kInitialError);
  StateVec z;
  for (int i = 0; i < state::kNx; ++i) z(i) = s.normal(static_cast<std::uint64_t>(i));
  const Eigen::LLT<StateCov> llt(P0);
  dx = llt.matrixL() * z;
}

NavState apply_error(const NavState& truth, const StateVec& dx) {
  NavState nav = truth;
  nav.r_eb_e += dx.segment<3>(state::kPos);
  nav.v_eb_e += dx.segment<3>(state::kVel);
  // C_hat = (I - [psi x]) C to first order; exp keeps it a rotation and matches
  // estimation_error()'s e_psi = -log(C_hat C^T) exactly.
  nav.C_b_e = exp_so3(-dx.segment<3>(state::kAtt)) * truth.C_b_e;
  return nav;
}

// `[filter.initial_error]`: the fixed blocks replace the drawn ones (position, velocity, attitude,
// clock in dx; the bias estimates in b0, whose drawn value the filter never used: it starts at 0).
void apply_fixed_initial_error(const InitialErrorSpec& fix, const EarthModel& earth, const NavState& truth,
                               const InertialBiases& b_true, StateVec& dx, InertialBiases& b0) {
  const Geodetic g = earth.ecef_to_geodetic(truth.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  if (fix.position_ned) dx.segment<3>(state::kPos) = C_n_e * *fix.position_ned;
  if (fix.velocity_ned) dx.segment<3>(state::kVel) = C_n_e * *fix.velocity_ned;
  if (fix.attitude_ned) dx.segment<3>(state::kAtt) = C_n_e * *fix.attitude_ned;
  if (fix.attitude_rpy) {
    const Euler t = dcm_to_euler(C_n_e.transpose() * truth.C_b_e);
    const Eigen::Matrix3d C_hat_b_e =
        C_n_e * euler_to_dcm({t.roll + (*fix.attitude_rpy)(0), t.pitch + (*fix.attitude_rpy)(1),
                              t.yaw + (*fix.attitude_rpy)(2)});
    // apply_error() sets C_hat = exp(-[psi x]) C, so psi = -log(C_hat C^T) exactly.
    dx.segment<3>(state::kAtt) = -log_so3(C_hat_b_e * truth.C_b_e.transpose());
  }
  if (fix.accel_bias) b0.b_a = b_true.b_a + *fix.accel_bias;
  if (fix.gyro_bias) b0.b_g = b_true.b_g + *fix.gyro_bias;
  if (fix.clock_bias) dx(state::kClkBias) = *fix.clock_bias;
  if (fix.clock_drift) dx(state::kClkDrift) = *fix.clock_drift;
}

Eigen::Vector3d attitude_error_rpy_deg(const Eigen::Matrix3d& C_n_e, const NavState& est,
                                       const NavState& truth) {
  const Euler e = dcm_to_euler(C_n_e.transpose() * est.C_b_e);
  const Euler t = dcm_to_euler(C_n_e.transpose() * truth.C_b_e);
  return Eigen::Vector3d(wrap_pi(e.roll - t.roll), e.pitch - t.pitch, wrap_pi(e.yaw - t.yaw)) /
         units::kDeg;
}

// Navigation state in human units (NavComponent order); clock NaN when `has_clock` is false.
NavComponents nav_components(const EarthModel& earth, const NavState& x, const InertialBiases& b,
                             const ClockState& clock, bool has_clock) {
  NavComponents c = nan_nav_components();
  const Geodetic g = earth.ecef_to_geodetic(x.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  const Eigen::Vector3d v_eb_n = C_n_e.transpose() * x.v_eb_e;
  const Euler e = dcm_to_euler(C_n_e.transpose() * x.C_b_e);
  c[kNavLat] = g.lat / units::kDeg;
  c[kNavLon] = g.lon / units::kDeg;
  c[kNavHeight] = g.h;
  for (int i = 0; i < 3; ++i) {
    c[static_cast<std::size_t>(kNavVelN + i)] = v_eb_n(i);
    c[static_cast<std::size_t>(kNavAccelBiasX + i)] = b.b_a(i);
    c[static_cast<std::size_t>(kNavGyroBiasX + i)] = b.b_g(i) / units::kDegPerHour;
  }
  c[kNavRoll] = wrap_pi(e.roll) / units::kDeg;
  c[kNavPitch] = e.pitch / units::kDeg;
  c[kNavYaw] = wrap_pi(e.yaw) / units::kDeg;
  if (has_clock) {
    c[kNavClockBias] = clock.bias;
    c[kNavClockDrift] = clock.drift;
  }
  return c;
}

// Block NEES of every layout block into r.block_nees (NaN for the base blocks a 15-state
// filter lacks); `n` recorded states.
template <class Vec, class Mat>
void fill_block_nees(const state::Layout& layout, const Vec& e, const Mat& P, int n, EpochRecord& r) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.block_nees.setConstant(recorded_block_width(static_cast<int>(layout.blocks().size())), nan);
  int i = 0;
  for (const state::LayoutBlock& b : layout.blocks())
    r.block_nees(i++) = b.offset + b.size <= n ? filter::block_nees(e, P, b.offset, b.size).value_or(nan) : nan;
}

// One record of the state after the epoch's update (an empty `upd` between GPS epochs: no NIS, no
// innovations); `ns` and `events` are the last GPS epoch's. False (and `res` marked diverged) when
// the error or P is not finite or P not positive definite. The 17/15-state filters take the
// fixed-size path; the augmented one records its whole layout.
bool append_record(const Navigator& nav, const state::Layout& layout, const EarthModel& earth, const NavState& x,
                   const InertialBiases& b_true, const ImuRunErrors& imu_truth, const ClockState& c_true,
                   const filter::UpdateResult& upd, int ns, std::uint32_t events, bool full_covariance,
                   RunResult& res) {
  const int n = res.n_states;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  StateVec e = filter::estimation_error(nav.nav(), nav.biases(), nav.clock(), x, b_true, c_true);
  EpochRecord r;
  if (const filter::AugmentedTcEkf* aug = nav.augmented()) {
    RecordVec ea(n);
    ea.head<state::kNx>() = e;
    optional_block_errors(layout, *aug, imu_truth, ea);
    const filter::AugMat P = aug->P().topLeftCorner(n, n);
    const filter::FilterHealth h = filter::assess_estimation_error(ea, P, true);
    if (!h.ok()) {
      res.status = RunStatus::kDiverged;
      res.reason = h.reason;
      return false;
    }
    r.error = ea;
    r.sigma = P.diagonal().cwiseSqrt();
    r.nees = filter::nees(ea, P).value_or(nan);
    fill_block_nees(layout, ea, P, n, r);
    if (full_covariance) res.covariances.emplace_back(P);
  } else {
    const StateCov P = nav.P();
    if (n == 15) e.tail<2>().setConstant(nan);
    // The filters factorise P after every update themselves; the full positive-definiteness
    // test here matters for INS-only (no updates), at the record epochs, where NEES
    // factorises P anyway (at every GPS epoch it cost ~5 % of a run).
    const filter::FilterHealth h = filter::assess_estimation_error(e.head(n), P.topLeftCorner(n, n), true);
    if (!h.ok()) {
      res.status = RunStatus::kDiverged;
      res.reason = h.reason;
      return false;
    }
    r.error = e;
    r.sigma = P.diagonal().cwiseSqrt();
    r.nees = filter::nees(e.head(n), P.topLeftCorner(n, n)).value_or(nan);
    fill_block_nees(layout, e.head(n), P.topLeftCorner(n, n), n, r);
    if (full_covariance) res.covariances.emplace_back(P);
  }
  r.t = x.t;
  r.nees_dof = n;
  r.nis = upd.nis;
  r.nis_dof = upd.n_accepted;
  r.n_satellites = ns;
  r.n_rejected = upd.n_rejected;
  r.events = events;
  const Geodetic g = earth.ecef_to_geodetic(x.r_eb_e);
  const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(g.lat, g.lon);
  r.pos_error_ned = C_n_e.transpose() * e.segment<3>(state::kPos);
  r.vel_error_ned = C_n_e.transpose() * e.segment<3>(state::kVel);
  r.att_error_rpy_deg = attitude_error_rpy_deg(C_n_e, nav.nav(), x);
  r.att_error_ned_deg = C_n_e.transpose() * e.segment<3>(state::kAtt) / units::kDeg;
  r.innovations.reserve(upd.scalars.size());
  for (const auto& s : upd.scalars) r.innovations.push_back({s.prn, s.kind, static_cast<float>(s.normalized), s.accepted});
  r.truth_states = nav_components(earth, x, b_true, c_true, true);
  r.estimate_states = nav_components(earth, nav.nav(), nav.biases(), nav.clock(), n != state::kNxInertial);
  res.records.push_back(std::move(r));
  return true;
}

}  // namespace

RunResult run_single(const PreparedScenario& prep, std::uint32_t run_index,
                     const EarthModel& earth) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario& sc = prep.scenario;
  const Trajectory& truth = prep.truth;
  RunResult res;
  res.seed = sc.seed;
  res.run_index = run_index;
  try {
    ImuSimulator imu(sc.imu, sc.seed, run_index);
    const bool needs_gnss = sc.coupling != Coupling::kInsOnly;
    GnssEpoch epoch;
    GnssEpochTruth epoch_truth;
    auto gnss = std::make_unique<GnssSimulator>(sc.gnss, prep.constellation, sc.seed, run_index, earth);
    gnss->simulate_epoch(truth.states[0], epoch, &epoch_truth);

    const StateCov P0 = sc.filter.initial_covariance();
    StateVec dx0;
    draw_initial_error(P0, sc.seed, run_index, dx0);
    InertialBiases b0;
    if (sc.initial_error.any())
      apply_fixed_initial_error(sc.initial_error, earth, truth.states[0], {imu.accel_bias(), imu.gyro_bias()}, dx0, b0);
    NavState nav0 = apply_error(truth.states[0], dx0);
    ClockState clock0{epoch_truth.clock_bias + dx0(state::kClkBias),
                      epoch_truth.clock_drift + dx0(state::kClkDrift)};
    if (sc.init == InitMode::kLeastSquares) {
      const PositionSolution pos = solve_position(epoch.sats, Eigen::Vector3d::Zero(), 0.0, {}, earth);
      if (pos.status != LsqStatus::kOk) {
        res.status = RunStatus::kFailed;
        res.reason = std::string("initial least-squares fix failed: ") + to_string(pos.status);
        return res;
      }
      const VelocitySolution vel = solve_velocity(epoch.sats, pos.r_eb_e);
      nav0.r_eb_e = pos.r_eb_e;
      clock0.bias = pos.clock_bias;
      if (vel.status == LsqStatus::kOk) {
        nav0.v_eb_e = vel.v_eb_e;
        clock0.drift = vel.clock_drift;
      }
    }
    Navigator nav(sc, earth, nav0, b0, clock0, P0);
    const state::Layout layout = recorded_layout(sc);
    res.n_states = layout.size();

    const std::size_t n_imu = truth.imu.size();
    const int per_gps = prep.imu_per_gps;
    const auto imu_every = static_cast<std::size_t>(sc.record.every_n_imu_steps);  // 0: GPS-rate records
    long long sat_sum = 0;
    // One allocation for the records (their count is known): no regrowth copies of the records.
    res.records.reserve(imu_every > 0 ? n_imu / imu_every + 2
                                      : n_imu / static_cast<std::size_t>(per_gps) /
                                                static_cast<std::size_t>(sc.record.every_n_gps_epochs) + 2);
    WhitenessTracker whiteness;  // fixed storage, allocated once per run
    GpsDenialWindow denial;
    res.min_satellites = std::numeric_limits<int>::max();

    for (std::size_t k = 0;; ++k) {
      // GPS epoch at IMU sample k (k = 0 is the initial epoch).
      if (k % static_cast<std::size_t>(per_gps) == 0) {
        const std::int64_t gps_k = static_cast<std::int64_t>(k) / per_gps;
        const NavState& x = truth.states[k];
        // INS-only runs simulate the receiver too (its outage flags and clock truth line up with
        // the aided runs of the same cell), they just never use it.
        if (k > 0) gnss->simulate_epoch(x, epoch, &epoch_truth);
        filter::UpdateResult upd;
        if (needs_gnss) {
          upd = nav.update(epoch, earth);
        } else {
          nav.flush();
        }
        ++res.gps_epochs;
        const int ns = static_cast<int>(epoch.sats.size());
        denial.observe(x.t, gps_epoch_denied(epoch.events, ns));
        sat_sum += ns;
        res.min_satellites = std::min(res.min_satellites, ns);
        res.max_satellites = std::max(res.max_satellites, ns);
        if (upd.performed) ++res.updates;
        res.measurements += upd.n_accepted + upd.n_rejected;
        res.rejected += upd.n_rejected;
        int component = 0;  // loosely coupled fix components are channels by position
        for (const filter::ScalarInnovation& s : upd.scalars) {
          const int kind = static_cast<int>(s.kind);
          const int channel = s.kind == filter::MeasurementKind::kPosition ? component++ : s.prn;
          if (s.accepted) whiteness.add(gps_k, kind, channel, s.normalized);
        }

        if (!nav.health().ok()) {
          res.status = RunStatus::kDiverged;
          res.reason = nav.health().reason;
          break;
        }
        // A large error is flagged at every GPS epoch (one norm) and the run goes on. Between
        // record epochs nothing else is tested: the filter's own health check already guarantees a
        // finite state and covariance there, and the full error (attitude logarithm, copy of P) is
        // needed only where it is recorded.
        const bool record_now =
            (imu_every > 0 ? k % imu_every == 0 : gps_k % sc.record.every_n_gps_epochs == 0) || k == n_imu;
        if (!res.large_error && (nav.nav().r_eb_e - x.r_eb_e).norm() > sc.record.large_error_position) {
          res.large_error = true;
          res.large_error_time = x.t;
        }
        if (record_now) {
          const ClockState c_true{epoch_truth.clock_bias, epoch_truth.clock_drift};
          if (!append_record(nav, layout, earth, x, {imu.accel_bias(), imu.gyro_bias()}, imu.run_errors(), c_true,
                             upd, ns, epoch.events, sc.record.full_covariance, res))
            break;
        }
      } else if (imu_every > 0 && (k % imu_every == 0 || k == n_imu)) {
        // Between GPS epochs the receiver clock is not simulated: its truth is the last epoch's
        // propagated deterministically (montecarlo/SCHEMA.md, "IMU-rate records"); drawing its
        // random walk here would shift every later draw of the clock stream.
        const NavState& x = truth.states[k];
        const double dt = x.t - truth.states[k - k % static_cast<std::size_t>(per_gps)].t;
        const ClockState c_true{epoch_truth.clock_bias + epoch_truth.clock_drift * dt, epoch_truth.clock_drift};
        if (!append_record(nav, layout, earth, x, {imu.accel_bias(), imu.gyro_bias()}, imu.run_errors(), c_true,
                           filter::UpdateResult{}, static_cast<int>(epoch.sats.size()), epoch.events,
                           sc.record.full_covariance, res))
          break;
      }
      if (k == n_imu) break;
      nav.propagate(imu.measure(truth.imu[k]));
    }
    res.whiteness = whiteness.sums();
    denial.finish(1.0 / sc.gnss.rate_hz);
    res.denial_start = denial.start();
    res.denial_end = denial.end();
    res.mean_satellites = res.gps_epochs > 0 ? static_cast<double>(sat_sum) / res.gps_epochs : 0.0;
    if (res.gps_epochs == 0) res.min_satellites = 0;
  } catch (const std::exception& ex) {
    res.status = RunStatus::kFailed;
    res.reason = ex.what();
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace navmc
