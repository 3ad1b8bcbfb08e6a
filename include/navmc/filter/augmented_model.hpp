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
/// (all times process_noise_scale for Qc, like the base states).

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/filter_config.hpp"
#include "navmc/filter/process_model.hpp"

#include <Eigen/Core>

namespace navmc::filter {

/// Largest state the augmented filter holds: 17 + 3 + 3 scale factors, with room for the two
/// six-state misalignment blocks.
inline constexpr int kMaxAugmentedStates = 35;

/// Scale-factor estimates (or truth), body axes (-). Sign: measured = (1 + s) true + bias.
struct ImuScaleFactors {
  Eigen::Vector3d s_a = Eigen::Vector3d::Zero();  ///< accelerometers (-)
  Eigen::Vector3d s_g = Eigen::Vector3d::Zero();  ///< gyros (-)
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

  static AugmentedOffsets of(const FilterConfig& cfg);
};

/// Linearisation of the augmented error dynamics: the base point plus the scale-factor columns,
/// averaged over the propagation interval.
struct AugmentedLinearization {
  LinearizationPoint base;
  Eigen::Matrix3d C_diag_f = Eigen::Matrix3d::Zero();      ///< C_b_e diag(f_ib_b) (m/s^2)
  Eigen::Matrix3d C_diag_omega = Eigen::Matrix3d::Zero();  ///< C_b_e diag(omega_ib_b) (rad/s)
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
