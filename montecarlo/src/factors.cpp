// How each grid factor modifies a scenario: one small function per factor (campaign.hpp).
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <filesystem>
#include <string>

namespace navmc::mc {
namespace {

std::string resolve(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

void apply_trajectory(Scenario& s, const std::string& value, const std::string& base_dir) {
  if (value == "base") return;
  if (value == "default") {
    s.trajectory = TrajectorySpec{};
    s.trajectory.source = TrajectorySource::kSegments;
    s.trajectory.segments = default_flight();
    s.trajectory.segments.imu_rate = s.imu_rate_hz;
    return;
  }
  const std::string path = resolve(value, base_dir);
  if (!std::filesystem::is_regular_file(path))
    throw ConfigError("trajectory profile file not found: " + path);
  s.trajectory = TrajectorySpec{};
  s.trajectory.source = TrajectorySource::kProfile;
  s.trajectory.profile_file = path;
}

void apply_imu_grade(Scenario& s, const std::string& grade, const std::string& base_dir) {
  if (ends_with(grade, ".toml")) {
    const std::string path = resolve(grade, base_dir);
    if (!std::filesystem::is_regular_file(path)) throw ConfigError("IMU grade file not found: " + path);
    s.imu = load_imu_grade_file(path);
    s.imu_grade = path;
  } else {
    try {
      s.imu = imu_grade(grade);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    s.imu_grade = grade;
  }
  // The filter stays matched to the truth unless the base scenario deliberately mismatches it.
  const ImuErrorModel filter_imu = filter_imu_model(s);
  s.filter = derive_filter_config(filter_imu, s.gnss, s.filter);
}

void apply_gps_rate(Scenario& s, double rate_hz) { s.gnss.rate_hz = rate_hz; }

void apply_outage(Scenario& s, const OutageSpec& spec) {
  s.gnss.outages.clear();
  s.gnss.jamming.profile.clear();
  OutageConfig o;
  o.start = spec.start;
  o.duration = spec.length;
  if (spec.kind == "full") {
    o.kind = OutageKind::kFull;
  } else if (spec.kind.rfind("partial-", 0) == 0) {
    const std::string k = spec.kind.substr(8);
    int keep = 0;
    try {
      std::size_t used = 0;
      keep = std::stoi(k, &used);
      if (used != k.size()) keep = 0;
    } catch (const std::exception&) {
      keep = 0;
    }
    if (keep < 1)
      throw ConfigError("outage kind \"" + spec.kind + "\": K in \"partial-K\" must be an integer >= 1");
    o.kind = OutageKind::kPartial;
    o.keep = keep;
    o.rule = SelectionRule::kHighest;
  } else if (spec.kind == "jamming") {
    // A jammer is a J/S profile, not a scheduled outage: which epochs it denies (loss of lock,
    // fewer than 4 satellites) only the run finds out, and stores as its GPS-denial window.
    if (spec.length <= 0.0) return;
    JammingConfig& j = s.gnss.jamming;
    j.q_factor = 2.0;
    j.profile = {{spec.start - spec.jamming_ramp, 0.0},
                 {spec.start, spec.jamming_peak_db},
                 {spec.start + spec.length, spec.jamming_peak_db},
                 {spec.start + spec.length + spec.jamming_ramp, 0.0}};
    if (spec.jamming_ramp <= 0.0) {  // a step: keep the profile strictly increasing in time
      j.profile = {{spec.start, spec.jamming_peak_db}, {spec.start + spec.length, spec.jamming_peak_db}};
    }
    return;
  } else {
    throw ConfigError("unknown outage kind \"" + spec.kind +
                      "\"; expected \"full\", \"partial-K\" (K satellites kept) or \"jamming\"");
  }
  if (spec.length > 0.0) s.gnss.outages.push_back(o);
}

void apply_coupling(Scenario& s, const std::string& coupling) {
  if (coupling == "tight") s.coupling = Coupling::kTight;
  else if (coupling == "loose") s.coupling = Coupling::kLoose;
  else if (coupling == "ins-only") s.coupling = Coupling::kInsOnly;
  else
    throw ConfigError("unknown coupling \"" + coupling +
                      "\"; expected \"tight\", \"loose\" or \"ins-only\"");
}

void apply_r_scale(Scenario& s, double scale) {
  s.filter.pseudorange_variance_scale *= scale;
  s.filter.pseudorange_rate_variance_scale *= scale;
}

void apply_q_scale(Scenario& s, double scale) { s.filter.process_noise_scale *= scale; }

}  // namespace navmc::mc
