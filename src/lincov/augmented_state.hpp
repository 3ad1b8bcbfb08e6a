#pragma once
// Private to src/lincov: the layout of LinCov's augmented state z = [eps; u; r] (lincov.hpp) and
// the per-scenario truth description it is built from.

#include "navmc/gnss/gps_error_sources.hpp"
#include "navmc/imu/imu_linear_model.hpp"
#include "navmc/lincov/source_groups.hpp"
#include "navmc/run/scenario.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace navmc::lincov::detail {

/// One IMU error component as LinCov uses it.
struct UComponent {
  ImuComponent c;
  SourceGroup random_group = SourceGroup::kAccelTurnOn;  ///< group of `variance` (and of the PSD)
  int eps_row = -1;       ///< first eps row it drives: kBa/kBg + axis (bias), kVel/kAtt (others)
  double coupling = 0.0;  ///< bias: beta_c - beta_f; others: +1 (accel, into dv), -1 (gyro, psi)
  bool kept = false;      ///< needs a u state (bias column non-zero, or a matrix term)
};

/// The truth error description of a scenario, independent of the source mask.
struct TruthDescription {
  int n_f = 17;
  std::vector<UComponent> imu;  ///< every non-zero IMU component
  Eigen::Vector3d accel_white_psd = Eigen::Vector3d::Zero();  ///< truth (m/s^2)^2/Hz per axis
  Eigen::Vector3d gyro_white_psd = Eigen::Vector3d::Zero();   ///< truth (rad/s)^2/Hz per axis
  double clock_sf = 0.0;  ///< truth receiver clock PSDs (m^2/s, m^2/s^3); 0 if clock noise is off
  double clock_sg = 0.0;
  /// Per GPS source: active (enabled, sigma > 0), tau (s).
  std::array<bool, kGpsErrorSourceCount> gps_active{};
  std::array<double, kGpsErrorSourceCount> gps_tau{};
};

TruthDescription describe_truth(const Scenario& s);

/// Budget group of a GPS error source.
SourceGroup gps_group(std::size_t source);

}  // namespace navmc::lincov::detail
