// Which files a campaign reads, and their digests (input_files.hpp).
#include "navmc/montecarlo/input_files.hpp"

#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <algorithm>

namespace navmc::mc {
namespace {

void add_unique(std::vector<std::string>& out, const std::string& path) {
  if (!path.empty() && std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
}

// The scenario's imu_grade holds either a built-in grade name or the grade file's path.
bool is_builtin_grade(const std::string& grade) {
  const std::vector<std::string> names = imu_grade_names();
  return std::find(names.begin(), names.end(), grade) != names.end();
}

void add_scenario_inputs(std::vector<std::string>& out, const Scenario& s) {
  if (!is_builtin_grade(s.imu_grade)) add_unique(out, s.imu_grade);
  // The filter's grade (filter.imu_grade) can only name a built-in grade; otherwise the filter
  // is derived from the truth grade above, file included.
  if (s.trajectory.source == TrajectorySource::kProfile) add_unique(out, s.trajectory.profile_file);
  const ConstellationConfig& k = s.gnss.constellation;
  if (k.kind == ConstellationKind::kYuma || k.kind == ConstellationKind::kSem) add_unique(out, k.almanac_file);
  if (k.kind == ConstellationKind::kRinexNav) add_unique(out, k.rinex_nav_file);
}

}  // namespace

std::vector<std::string> campaign_input_paths(const Campaign& campaign) {
  std::vector<std::string> out;
  add_unique(out, campaign.scenario_file);
  add_scenario_inputs(out, campaign.base);
  for (const Cell& cell : campaign.cells) add_scenario_inputs(out, cell.scenario);
  return out;
}

std::vector<InputFile> digest_input_files(const Campaign& campaign) {
  std::vector<InputFile> out;
  for (const std::string& p : campaign_input_paths(campaign)) out.push_back({p, sha256_of_file(p)});
  return out;
}

}  // namespace navmc::mc
