#pragma once
/// @file
/// The single-run engine: truth -> IMU and GPS simulation -> filter -> per-epoch record.

#include "navmc/earth/earth_model.hpp"
#include "navmc/gnss/constellation.hpp"
#include "navmc/run/run_record.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/trajectory/trajectory.hpp"

#include <cstdint>

namespace navmc {

/// The parts of a scenario that are identical for every run (truth trajectory, constellation),
/// built once and shared read-only by all runs of a cell (common random numbers vary only the
/// noise, never the truth motion).
struct PreparedScenario {
  Scenario scenario;
  Trajectory truth;
  Constellation constellation;
  int imu_per_gps = 10;  ///< IMU samples per GPS epoch
  double profile_max_drift = 0.0;  ///< profile import: |r_reintegrated - r_file| max (m), else 0
};

/// Validate the scenario, build its trajectory and constellation, check outages against the
/// trajectory length. @throws ConfigError / std::invalid_argument with a message naming the key
PreparedScenario prepare_scenario(const Scenario& scenario,
                                  const EarthModel& earth = EarthModel::wgs84());

/// Run one seeded trajectory end to end. Every random draw is a function of
/// (scenario.seed, run_index, noise source, sample index). Never throws for numerical trouble:
/// a diverged filter ends the run with status kDiverged and a reason; configuration errors that
/// only show at run time give kFailed.
RunResult run_single(const PreparedScenario& prepared, std::uint32_t run_index,
                     const EarthModel& earth = EarthModel::wgs84());

}  // namespace navmc
