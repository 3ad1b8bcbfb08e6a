#pragma once
/// @file
/// Loosely coupled, closed-loop, 15-state error-state EKF fed by least-squares GPS position and
/// velocity fixes, and the INS-only navigator (same propagation core, no updates).
/// Conventions: error_state_core.hpp (dx = x_hat - x; z = predicted - measured).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/error_state_core.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/ins/nav_state.hpp"

#include <Eigen/Core>

namespace navmc::filter {

using InertialStateVec = Eigen::Matrix<double, state::kNxInertial, 1>;
using InertialStateCov = Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>;

/// GPS position/velocity fix as the loosely coupled filter consumes it (antenna = IMU point).
struct PositionVelocityFix {
  bool valid = false;       ///< solver converged
  int n_satellites = 0;     ///< satellites used; the filter updates only with >= 4
  double t = 0.0;           ///< time of validity (s since run start)
  Eigen::Vector3d r_eb_e = Eigen::Vector3d::Zero();  ///< position (m, ECEF)
  Eigen::Vector3d v_eb_e = Eigen::Vector3d::Zero();  ///< velocity (m/s, ECEF)
  /// Covariance of [r_eb_e; v_eb_e] (m^2, m^2/s, m^2/s^2), symmetric positive definite.
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity();
};

/// Minimum satellites for a loosely coupled update.
inline constexpr int kMinSatellitesLc = 4;

/// The whitened measurement of a fix with covariance `cov` (R = L L^T, L lower): L and the rows
/// Hw = L^-1 [I6 0] (position, velocity) that update() processes as six scalars with R = 1.
/// Shared with linear covariance analysis. @return false if `cov` is not positive definite
bool whitened_fix_rows(const Eigen::Matrix<double, 6, 6>& cov, Eigen::Matrix<double, 6, 6>& L,
                       Eigen::Matrix<double, 6, state::kNxInertial>& Hw);

class LooselyCoupledEkf {
 public:
  /// @param[in] P0 15x15 initial error covariance (SPD), e.g.
  ///               cfg.initial_covariance().topLeftCorner<15, 15>()
  LooselyCoupledEkf(const FilterConfig& cfg, const EarthModel& earth,
                    const NavState& initial_estimate, const InertialBiases& initial_biases,
                    const InertialStateCov& P0);

  void propagate(const ImuIncrement& measured) { core_.propagate(measured); }

  /// Update with one fix if valid and n_satellites >= 4, else no-op (performed = false).
  /// The correlated 6x6 R is whitened (R = L L^T, z' = L^-1 z, H' = L^-1 H) and the six
  /// decorrelated components are processed as sequential scalars with R = 1 (kind kPosition,
  /// normalized = innovation / sqrt(S)); gating applies per whitened component. A fix whose
  /// covariance is not positive definite is rejected (performed = false, n_rejected = 6).
  UpdateResult update(const PositionVelocityFix& fix);

  void flush_covariance() { core_.flush_covariance(); }

  const NavState& nav() const { return core_.nav(); }
  const InertialBiases& biases() const { return core_.biases(); }
  const InertialStateCov& P() const { return core_.P(); }
  double covariance_time() const { return core_.covariance_time(); }
  const FilterHealth& health() const { return core_.health(); }
  const FilterConfig& config() const { return core_.config(); }

 private:
  ErrorStateCore<state::kNxInertial> core_;
};

/// Free-inertial navigation with the filter's initial errors: mechanization on bias-corrected
/// increments (biases follow their mean dynamics) and 15-state covariance propagation, no updates.
class InsOnlyNavigator {
 public:
  InsOnlyNavigator(const FilterConfig& cfg, const EarthModel& earth,
                   const NavState& initial_estimate, const InertialBiases& initial_biases,
                   const InertialStateCov& P0);

  void propagate(const ImuIncrement& measured) { core_.propagate(measured); }
  void flush_covariance() { core_.flush_covariance(); }

  const NavState& nav() const { return core_.nav(); }
  const InertialBiases& biases() const { return core_.biases(); }
  const InertialStateCov& P() const { return core_.P(); }
  double covariance_time() const { return core_.covariance_time(); }
  const FilterHealth& health() const { return core_.health(); }

 private:
  ErrorStateCore<state::kNxInertial> core_;
};

}  // namespace navmc::filter
