#pragma once
/// @file
/// Error budget by LinCov: one pass per source group (source_groups.hpp) with only that group's
/// initial second moment, process noise and measurement noise on. The gains come from the
/// filter's own P_f, which does not depend on the truth, so every pass uses the same linear maps
/// and the groups' second moments add up exactly (to rounding) to the all-sources pass: the
/// budget is exact in the linear model. A pass carries only eps and its own group's states.
/// The two deterministic groups (fixed IMU errors, fixed initial errors: source_groups.hpp) add
/// mean vectors, m = m_imu + m_init, whose square has a cross term; each gets the share
/// m_g^T m of the mean square (its mean^2 when the other is absent; a share can be negative
/// when the two offsets cancel), so the contributions still sum to the total.

#include "navmc/lincov/lincov.hpp"

#include <array>
#include <string>
#include <vector>

namespace navmc::lincov {

/// The quantities of the budget, as variances (sum of NED component second moments).
enum BudgetQuantity : int {
  kHorizontalPosition = 0,  ///< north^2 + east^2 (m^2)
  kVerticalPosition,        ///< down^2 (m^2)
  kHorizontalVelocity,      ///< (m/s)^2
  kVerticalVelocity,        ///< (m/s)^2
  kRoll,                    ///< deg^2
  kPitch,                   ///< deg^2
  kYaw,                     ///< deg^2
  kBudgetQuantities
};
inline constexpr std::array<const char*, kBudgetQuantities> kBudgetQuantityNames = {
    "horizontal_position", "vertical_position", "horizontal_velocity", "vertical_velocity", "roll", "pitch", "yaw"};
inline constexpr std::array<const char*, kBudgetQuantities> kBudgetQuantityUnits = {"m", "m", "m/s", "m/s",
                                                                                    "deg", "deg", "deg"};
using BudgetValues = std::array<double, kBudgetQuantities>;  ///< variances (unit^2)

/// A budget evaluation time.
struct BudgetTime {
  double t = 0.0;         ///< (s since run start), a GPS epoch
  std::string reason;     ///< "end of outage 1", "end of run", "requested"
};

struct Budget {
  std::vector<SourceGroup> groups;          ///< groups with a non-zero contribution, table order
  std::vector<int> axis;                    ///< per entry: body axis 0..2 (split), -1 whole group
  std::vector<std::string> keys, labels;    ///< per entry: source_info() key / label (+ "_x" / " x")
  std::vector<double> t;                    ///< record epochs (s)
  std::vector<BudgetValues> total;          ///< all-sources pass, per record
  /// contribution[g][k]: group groups[g] at record k
  std::vector<std::vector<BudgetValues>> contribution;
  std::vector<BudgetTime> times;            ///< the evaluation times (each also a record)
  std::vector<std::size_t> time_record;     ///< index into t of each evaluation time
  /// max over records and quantities of |sum of contributions - total| / total
  double max_sum_error = 0.0;
};

/// Quantities of a record (NED second moments from ned_moments()).
BudgetValues budget_values(const LinCovRecord& r, const NavState& truth);

/// Evaluation times of a scenario: the last GPS epoch of every scheduled outage, the end of the
/// run, and `at_s` (each rounded to the nearest GPS epoch), sorted, duplicates merged.
std::vector<BudgetTime> budget_times(const Scenario& s, const NominalPass& nominal, const std::vector<double>& at_s);

/// Mark the epochs of `times` as record epochs of `nominal` (so the budget has them exactly).
void add_record_epochs(NominalPass& nominal, const std::vector<BudgetTime>& times);

/// Run the all-sources pass and one pass per group (per group and body axis of the
/// splits_by_axis() groups when `split_axes`). `nominal` must contain the record epochs of
/// `times` (add_record_epochs()).
Budget compute_budget(const Scenario& s, const NominalPass& nominal, const std::vector<BudgetTime>& times,
                      bool split_axes = false);

}  // namespace navmc::lincov
