#include "navmc/lincov/nominal.hpp"

#include "navmc/gnss/gnss_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace navmc::lincov {

namespace {

NominalSatellite nominal_satellite(const SatelliteObservation& obs, const GnssConfig& cfg,
                                   const std::array<SlantMap, kGpsErrorSourceCount>& maps) {
  NominalSatellite s;
  s.obs = obs;
  const double sin_el = std::sin(obs.elevation);
  const double cos2_el = 1.0 - sin_el * sin_el;
  double correlated_var = 0.0;
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
    const GaussMarkovConfig& c = cfg.errors[e];
    if (!c.enabled || !(c.sigma > 0.0)) continue;
    s.slant[e] = kGpsErrorSources[e].pseudorange_sign *
                 maps[e].slant_value(maps[e].state_scale(c.sigma), c.sigma, sin_el, cos2_el);
    correlated_var = maps[e].add_slant_variance(correlated_var, c.sigma, sin_el, cos2_el);
  }
  if (cfg.tracking.noise_enabled) {
    const double reported = obs.sigma_pseudorange * obs.sigma_pseudorange;
    // A UERE receiver reports the tracking variance plus the correlated slant variances; only the
    // tracking part is white.
    s.tracking_var_rho = cfg.reported_sigma == ReportedSigma::kUere
                             ? std::max(reported - correlated_var, 0.0)
                             : reported;
    s.tracking_var_rate = obs.sigma_pseudorange_rate * obs.sigma_pseudorange_rate;
  }
  return s;
}

// Sums of one IMU step into the interval accumulators (ErrorStateCore::propagate's C_mid form).
struct IntervalAccumulator {
  NominalInterval iv;
  Eigen::Vector3d C_dv = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C_dt = Eigen::Matrix3d::Zero();

  void add(const NavState& a, const NavState& b, const ImuIncrement& imu) {
    const Eigen::Matrix3d C_mid = 0.5 * (a.C_b_e + b.C_b_e);
    C_dv += C_mid * imu.dv_ib_b;
    C_dt += C_mid * imu.dt;
    iv.T += imu.dt;
    for (int i = 0; i < 3; ++i) iv.sum_CC_dt[static_cast<std::size_t>(i)] += C_mid.col(i) * C_mid.col(i).transpose() * imu.dt;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        iv.sum_C_dv.col(3 * i + j) += C_mid.col(i) * imu.dv_ib_b(j);
        iv.sum_C_dtheta.col(3 * i + j) += C_mid.col(i) * imu.dtheta_ib_b(j);
      }
  }
  NominalInterval finish(const NavState& end, const EarthModel& earth,
                         filter::GravityGradientCache& gamma) {
    NominalInterval out = iv;
    out.lp.r_eb_e = end.r_eb_e;
    if (out.T > 0.0) {
      out.lp.C_b_e = C_dt / out.T;
      out.lp.f_ib_e = C_dv / out.T;
    } else {
      out.lp.C_b_e = end.C_b_e;
    }
    out.lp.gravity_gradient = gamma.at(earth, end.r_eb_e);
    *this = IntervalAccumulator{};
    return out;
  }
};

}  // namespace

NominalPass build_nominal(const PreparedScenario& prep, const EarthModel& earth) {
  const Scenario& sc = prep.scenario;
  const Trajectory& truth = prep.truth;
  NominalPass nom;
  nom.gps_interval = 1.0 / sc.gnss.rate_hz;
  std::array<SlantMap, kGpsErrorSourceCount> maps = [] {
    return std::array<SlantMap, kGpsErrorSourceCount>{
        SlantMap(kGpsErrorSources[0]), SlantMap(kGpsErrorSources[1]), SlantMap(kGpsErrorSources[2]),
        SlantMap(kGpsErrorSources[3])};
  }();
  static_assert(kGpsErrorSourceCount == 4, "extend the SlantMap list above");

  GnssSimulator gnss(sc.gnss, prep.constellation, sc.seed, 0, earth);
  GnssEpoch epoch;
  const bool aided = sc.coupling != Coupling::kInsOnly;
  const std::size_t n_imu = truth.imu.size();
  const auto per_gps = static_cast<std::size_t>(prep.imu_per_gps);
  filter::GravityGradientCache gamma;
  IntervalAccumulator acc;
  nom.epochs.reserve(n_imu / per_gps + 2);
  for (std::size_t k = 0;; ++k) {
    if (k % per_gps == 0) {
      const NavState& x = truth.states[k];
      gnss.simulate_epoch(x, epoch, nullptr);
      NominalEpoch ne;
      ne.t = x.t;
      ne.index = static_cast<std::int64_t>(k / per_gps);
      ne.events = epoch.events;
      ne.record = ne.index % sc.record.every_n_gps_epochs == 0 || k == n_imu;
      ne.truth = x;
      ne.interval = acc.finish(x, earth, gamma);
      // An INS-only run with init = "lsq" uses the receiver at t = 0 for its initial fix.
      if (aided || (sc.init == InitMode::kLeastSquares && ne.index == 0)) {
        ne.sats.reserve(epoch.sats.size());
        for (const SatelliteObservation& o : epoch.sats) ne.sats.push_back(nominal_satellite(o, sc.gnss, maps));
      }
      nom.epochs.push_back(std::move(ne));
    }
    if (k == n_imu) break;
    acc.add(truth.states[k], truth.states[k + 1], truth.imu[k]);
  }
  int max_prn = 0;
  for (const NominalEpoch& e : nom.epochs)
    for (const NominalSatellite& s : e.sats) max_prn = std::max(max_prn, s.obs.prn);
  nom.last_observed.assign(static_cast<std::size_t>(max_prn) + 1, -1);
  for (const NominalEpoch& e : nom.epochs)
    for (const NominalSatellite& s : e.sats) nom.last_observed[static_cast<std::size_t>(s.obs.prn)] = e.index;
  return nom;
}

}  // namespace navmc::lincov
