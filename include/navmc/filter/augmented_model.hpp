#pragma once
/// @file
/// The per-block model of the augmented tightly coupled filter (augmented_tc_ekf.hpp): bounded
/// dense storage types, the block offsets of a configuration, and F, Qc and their
/// discretisation. The 17 base states take F and Qc from process_model.hpp
/// (error_dynamics(), continuous_process_noise()); each optional block adds its columns:
///   accel scale factor ds_a: F(v, ds_a) = -C_b_e diag(f_ib_b), F(ds_a, ds_a) = -beta I,
///                            Qc(ds_a, ds_a) = driving_psd I
///   gyro scale factor  ds_g: F(psi, ds_g) = +C_b_e diag(omega_ib_b), F(ds_g, ds_g) = -beta I,
///                            Qc(ds_g, ds_g) = driving_psd I
///   accel misalignment dm_a: F(v, dm_a_xy) = -C_b_e e_x f_y (f = f_ib_b), F(dm_a, dm_a) = -beta I,
///                            Qc(dm_a, dm_a) = driving_psd I
///   gyro misalignment  dm_g: F(psi, dm_g_xy) = +C_b_e e_x omega_y (omega = omega_ib_b),
///                            F(dm_g, dm_g) = -beta I, Qc(dm_g, dm_g) = driving_psd I
/// (all times process_noise_scale for Qc, like the base states). A misalignment state m_xy is the
/// element (x, y) of M (measured = (I + S + M) true): it couples the true axis y into the
/// measured axis x, so it enters like a scale factor of axis x on the rate of axis y; the six
/// states of a block are in kMisalignmentElements order.

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/process_model.hpp"

#include <Eigen/Core>

namespace navmc::filter {

/// Largest dense core of the augmented filter: 17 base states + 2 x 3 scale factors + 2 x 6
/// misalignments = 35, every optional core block on. The per-satellite range-error states are
/// not part of it (they live in their own block beside the core, augmented_tc_ekf.hpp), so the
/// bound does not grow with the satellites tracked.
inline constexpr int kMaxAugmentedStates = state::kNx + 2 * 3 + 2 * 6;

/// The off-diagonal elements (row, col) of a cross-coupling matrix M, in the order of a
/// misalignment block's states: xy, xz, yx, yz, zx, zy (row-major; also the order in which the
/// IMU simulator draws them).
inline constexpr int kMisalignmentElements[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};

/// Scale-factor and misalignment estimates (or truth), body axes. Sign: measured =
/// (I + diag(s) + M) true + bias.
struct ImuScaleFactors {
  Eigen::Vector3d s_a = Eigen::Vector3d::Zero();  ///< accelerometer scale factors (-)
  Eigen::Vector3d s_g = Eigen::Vector3d::Zero();  ///< gyro scale factors (-)
  /// Accelerometer cross-coupling M_a (rad), zero diagonal; used when accel misalignment is estimated.
  Eigen::Matrix3d m_a = Eigen::Matrix3d::Zero();
  /// Gyro cross-coupling M_g (rad), zero diagonal; used when gyro misalignment is estimated.
  Eigen::Matrix3d m_g = Eigen::Matrix3d::Zero();
};

using AugVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAugmentedStates, 1>;
using AugRow = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxAugmentedStates>;
using AugMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAugmentedStates,
                             kMaxAugmentedStates>;

/// Where the optional blocks of a configuration sit (state::Layout::tightly_coupled_augmented()
/// order); -1 for a block that is off.
struct AugmentedOffsets {
  int n = state::kNx;  ///< state dimension
  int accel_sf = -1;   ///< accel scale-factor block
  int gyro_sf = -1;    ///< gyro scale-factor block
  int accel_misalignment = -1;  ///< accel misalignment block (6 states)
  int gyro_misalignment = -1;   ///< gyro misalignment block (6 states)

  static AugmentedOffsets of(const FilterConfig& cfg);
};

/// Linearisation of the augmented error dynamics: the base point plus the scale-factor and
/// misalignment columns, averaged over the propagation interval.
struct AugmentedLinearization {
  LinearizationPoint base;
  Eigen::Matrix3d C_diag_f = Eigen::Matrix3d::Zero();      ///< C_b_e diag(f_ib_b) (m/s^2)
  Eigen::Matrix3d C_diag_omega = Eigen::Matrix3d::Zero();  ///< C_b_e diag(omega_ib_b) (rad/s)
  /// Column k: C_b_e e_x f_y for (x, y) = kMisalignmentElements[k] (m/s^2); misalignment only.
  Eigen::Matrix<double, 3, 6> C_M_f = Eigen::Matrix<double, 3, 6>::Zero();
  /// Column k: C_b_e e_x omega_y (rad/s); misalignment only.
  Eigen::Matrix<double, 3, 6> C_M_omega = Eigen::Matrix<double, 3, 6>::Zero();
};

/// Continuous-time F (n x n, 1/s) of the augmented error state (file comment).
AugMat augmented_error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                                const AugmentedOffsets& off, const AugmentedLinearization& lin);

/// Continuous-time process-noise PSD matrix Qc (n x n), scaled by cfg.process_noise_scale.
AugMat augmented_process_noise(const FilterConfig& cfg, const AugmentedOffsets& off);

/// Phi = I + F T + (F T)^2/2 and Q_d = Qc T + A T^2/2 + (F A + A F^T) T^3/6, A = F Qc + Qc F^T
/// (discretize() of process_model.hpp for bounded dynamic sizes; no heap allocation).
void discretize_augmented(const AugMat& F, const AugMat& Qc, double T, AugMat& Phi, AugMat& Qd);

}  // namespace navmc::filter
