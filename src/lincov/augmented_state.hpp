#pragma once
// Private to src/lincov: the layout of LinCov's augmented state z = [eps; u; r] (lincov.hpp) and
// the per-scenario truth description it is built from.

#include "navmc/filter/augmented_model.hpp"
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
  /// The filter estimates it (a bias, or a scale factor with the filter's scale-factor block):
  /// eps_row is then its own estimation error (estimate - truth), eps(0) = -its value.
  bool estimated = false;
  int eps_row = -1;       ///< estimated: its eps state; others: first eps row driven (kVel/kAtt)
  double coupling = 0.0;  ///< estimated: beta_c - beta_f; others: +1 (accel, into dv), -1 (gyro, psi)
  bool kept = false;      ///< needs a u state (estimated with a non-zero column, or a matrix term)
};

/// The truth error description of a scenario, independent of the source mask.
struct TruthDescription {
  int n_base = 17;  ///< the recorded base states: 17 (tight) or 15 (loose, INS-only)
  int n_f = 17;     ///< the filter's states: n_base plus its optional blocks (augmented_model.hpp)
  filter::AugmentedOffsets offsets;  ///< where the optional blocks sit (n = n_f)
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
