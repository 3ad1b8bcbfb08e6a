#include "navmc/filter/loosely_coupled_ekf.hpp"

#include <Eigen/Cholesky>

namespace navmc::filter {

bool whitened_fix_rows(const Eigen::Matrix<double, 6, 6>& cov, Eigen::Matrix<double, 6, 6>& L,
                       Eigen::Matrix<double, 6, state::kNxInertial>& Hw) {
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(0.5 * (cov + cov.transpose()));
  if (!cov.allFinite() || llt.info() != Eigen::Success) return false;
  L = llt.matrixL();
  Eigen::Matrix<double, 6, state::kNxInertial> H = Eigen::Matrix<double, 6, state::kNxInertial>::Zero();
  H.block<3, 3>(0, state::kPos).setIdentity();
  H.block<3, 3>(3, state::kVel).setIdentity();
  // Whitening with the lower Cholesky factor: L^-1 H (triangular solve, no inverse).
  Hw = llt.matrixL().solve(H);
  return true;
}

LooselyCoupledEkf::LooselyCoupledEkf(const FilterConfig& cfg, const EarthModel& earth,
                                     const NavState& initial_estimate,
                                     const InertialBiases& initial_biases,
                                     const InertialStateCov& P0)
    : core_(cfg, earth, initial_estimate, initial_biases, ClockState{}, P0) {}

UpdateResult LooselyCoupledEkf::update(const PositionVelocityFix& fix) {
  UpdateResult res;
  res.n_satellites = fix.n_satellites;
  if (!fix.valid || fix.n_satellites < kMinSatellitesLc) {
    res.health = core_.health();
    return res;
  }
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6xN = Eigen::Matrix<double, 6, state::kNxInertial>;
  Mat6 L;
  Mat6xN Hw;
  if (!whitened_fix_rows(fix.cov, L, Hw) || !fix.r_eb_e.allFinite() || !fix.v_eb_e.allFinite()) {
    res.n_rejected = 6;
    res.health = core_.health();
    return res;
  }
  // The whitened rows L^-1 [I6 0] touch position and velocity only.
  using Core = ErrorStateCore<state::kNxInertial>;
  if (!core_.begin_update(Core::state_mask(state::kPos, 3) | Core::state_mask(state::kVel, 3))) {
    res.health = core_.health();
    return res;
  }
  Vec6 z;
  z.head<3>() = core_.nav().r_eb_e - fix.r_eb_e;
  z.tail<3>() = core_.nav().v_eb_e - fix.v_eb_e;
  const Vec6 zw = L.triangularView<Eigen::Lower>().solve(z);
  res.scalars.reserve(6);
  for (int i = 0; i < 6; ++i) {
    const ScalarInnovation s = core_.process_scalar(Hw.row(i), zw(i), 1.0);
    res.add(s, s.prn, MeasurementKind::kPosition);
  }
  core_.finish_update();
  res.performed = true;
  res.health = core_.health();
  return res;
}

InsOnlyNavigator::InsOnlyNavigator(const FilterConfig& cfg, const EarthModel& earth,
                                   const NavState& initial_estimate,
                                   const InertialBiases& initial_biases,
                                   const InertialStateCov& P0)
    : core_(cfg, earth, initial_estimate, initial_biases, ClockState{}, P0) {}

}  // namespace navmc::filter
