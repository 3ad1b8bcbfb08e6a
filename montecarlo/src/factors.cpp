// How each grid factor modifies a scenario: one small function per factor (campaign.hpp).
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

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
  // Keys the base scenario's [filter] sets win; every other filter model follows this truth.
  rederive_filter(s);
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

FilterStateBlocks parse_filter_states(const std::string& states) {
  static const char* const kKnown = "none, accel_scale_factor, gyro_scale_factor, scale_factors, accel_misalignment, "
                                    "gyro_misalignment, misalignments, range_errors";
  FilterStateBlocks b;
  if (states == "none") return b;
  std::size_t from = 0;
  std::vector<std::string> seen;
  while (true) {
    const std::size_t plus = states.find('+', from);
    const std::string name = states.substr(from, plus == std::string::npos ? std::string::npos : plus - from);
    if (std::find(seen.begin(), seen.end(), name) != seen.end())
      throw ConfigError("filter_states \"" + states + "\": block \"" + name + "\" is named twice");
    seen.push_back(name);
    if (name == "accel_scale_factor" || name == "scale_factors") b.accel_scale_factor = true;
    if (name == "gyro_scale_factor" || name == "scale_factors") b.gyro_scale_factor = true;
    if (name == "accel_misalignment" || name == "misalignments") b.accel_misalignment = true;
    if (name == "gyro_misalignment" || name == "misalignments") b.gyro_misalignment = true;
    if (name == "range_errors") b.range_errors = true;
    if (name != "accel_scale_factor" && name != "gyro_scale_factor" && name != "scale_factors" &&
        name != "accel_misalignment" && name != "gyro_misalignment" && name != "misalignments" &&
        name != "range_errors")
      throw ConfigError("filter_states \"" + states + "\": unknown state block \"" + name +
                        "\" (known: " + kKnown + "; join several with '+')");
    if (plus == std::string::npos) return b;
    from = plus + 1;
  }
}

namespace {

// Random constant, P0 the filter IMU's per-run distribution (the filter starts from s_hat = 0):
// what `[filter] states` gives a scale-factor block without *_scale_factor_* keys.
filter::ScaleFactorStates matched_scale_factor(const InertialSensorErrors& imu, const char* triad) {
  const Eigen::Vector3d sigma =
      (imu.scale_factor.array().square() + imu.scale_factor_sigma.array().square()).sqrt().matrix();
  if (!(sigma.maxCoeff() > 0.0))
    throw ConfigError(std::string("filter_states: the filter's IMU has no ") + triad +
                      " scale-factor error to estimate");
  filter::ScaleFactorStates sf;
  sf.estimated = true;
  sf.initial_sigma = sigma.maxCoeff();
  return sf;
}

// Likewise for a misalignment block: P0 the largest per-run distribution of M's off-diagonals.
filter::MisalignmentStates matched_misalignment(const InertialSensorErrors& imu, const char* triad) {
  double sigma = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c) sigma = std::max(sigma, std::hypot(imu.misalignment(r, c), imu.misalignment_sigma));
  if (!(sigma > 0.0))
    throw ConfigError(std::string("filter_states: the filter's IMU has no ") + triad + " misalignment to estimate");
  filter::MisalignmentStates m;
  m.estimated = true;
  m.initial_sigma = sigma;
  return m;
}

}  // namespace

void apply_filter_states(Scenario& s, const std::string& states) {
  const FilterStateBlocks b = parse_filter_states(states);
  // Only the tightly coupled augmented filter has these blocks; say so before any run starts.
  if (states != "none" && s.coupling != Coupling::kTight)
    throw ConfigError("filter_states \"" + states + "\": optional states need coupling = \"tight\"");
  filter::FilterConfig& f = s.filter;
  const ImuErrorModel filter_imu = filter_imu_model(s);
  f.accel_scale_factor = b.accel_scale_factor ? matched_scale_factor(filter_imu.accel, "accel")
                                              : filter::ScaleFactorStates{};
  f.gyro_scale_factor = b.gyro_scale_factor ? matched_scale_factor(filter_imu.gyro, "gyro")
                                            : filter::ScaleFactorStates{};
  f.accel_misalignment = b.accel_misalignment ? matched_misalignment(filter_imu.accel, "accel")
                                              : filter::MisalignmentStates{};
  f.gyro_misalignment = b.gyro_misalignment ? matched_misalignment(filter_imu.gyro, "gyro")
                                            : filter::MisalignmentStates{};
  f.range_errors = filter::RangeErrorStates{};
  if (!b.range_errors) return;
  f.range_errors.estimated = true;
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e)
    f.range_errors.sources[e] = s.gnss.error(kGpsErrorSources[e].id);
  if (f.range_errors.source_count() == 0)
    throw ConfigError("filter_states \"" + states +
                      "\": range_errors, but [gnss] has no correlated error source on (iono, tropo, sat_clock, multipath)");
  // The range-error states carry the correlated errors, so R is the tracking noise alone.
  f.measurement_sigma = filter::MeasurementSigma::kTracking;
}

}  // namespace navmc::mc
