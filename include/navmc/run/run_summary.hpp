#pragma once
/// @file
/// Human-readable summary of one run (what `navmc simulate` prints).

#include "navmc/run/run_record.hpp"
#include "navmc/run/single_run.hpp"

#include <array>
#include <string>
#include <vector>

namespace navmc {

/// RMS and maximum absolute value of one error component over the recorded epochs.
struct ErrorStat {
  double rms = 0.0;
  double max_abs = 0.0;
};

/// Error statistics of a run, in report units.
struct RunSummary {
  std::array<ErrorStat, 3> pos_ned_m{};      ///< north, east, down (m)
  ErrorStat horizontal_m;                    ///< sqrt(north^2 + east^2) (m)
  std::array<ErrorStat, 3> vel_ned_mps{};    ///< (m/s)
  std::array<ErrorStat, 3> att_rpy_deg{};    ///< roll, pitch, yaw (deg)
  std::array<ErrorStat, 3> accel_bias_ug{};  ///< body x, y, z (ug)
  std::array<ErrorStat, 3> gyro_bias_dph{};  ///< body x, y, z (deg/h)
  ErrorStat clock_bias_m, clock_drift_mps;   ///< (m), (m/s); zero for 15-state filters
  double mean_nees = 0.0;                    ///< time average of NEES (descriptive only)
  /// Time average per recorded block (the record's block_nees order: the layout's blocks; NaN
  /// clock for 15 states).
  std::vector<double> mean_block_nees;
  int nees_dof = 0;
  double mean_nis_per_dof = 0.0;             ///< sum NIS / sum dof over recorded epochs
  int records = 0;
};

RunSummary summarize_run(const RunResult& run);

/// Multi-line text: scenario, run status, error table, NEES/NIS, satellites, rejections.
std::string format_run_summary(const PreparedScenario& prepared, const RunResult& run);

}  // namespace navmc
