// The only code that reads scenario-level TOML keys; module tables are delegated to their own
// loaders (trajectory, gnss, imu grade).
#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/gnss_config_toml.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/trajectory/segment_trajectory_toml.hpp"
#include "navmc/units.hpp"
#include "scenario_toml_detail.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace navmc {
namespace {

// The trajectory generators' range (SegmentTrajectoryConfig, StationaryConfig), checked where
// the key is read so the message has its line.
constexpr double kMinImuRateHz = 1.0;
constexpr double kMaxImuRateHz = 2000.0;

std::string resolve(const std::string& path, const std::string& base_dir) {
  return detail::resolve_path(path, base_dir);
}

void parse_trajectory(const TomlTable& t, double imu_rate, const std::string& base_dir,
                      TrajectorySpec& spec) {
  constexpr std::pair<const char*, TrajectorySource> kSources[] = {
      {"segments", TrajectorySource::kSegments},
      {"profile", TrajectorySource::kProfile},
      {"stationary", TrajectorySource::kStationary}};
  spec.source = get_choice(t, "source", TrajectorySource::kSegments, kSources);
  if (t.has("imu_rate_hz")) t.fail("imu_rate_hz", "set the IMU rate once, as imu.rate_hz (Hz)");
  switch (spec.source) {
    case TrajectorySource::kSegments:
      spec.segments = parse_segment_trajectory(t, imu_rate);  // calls t.finish()
      break;
    case TrajectorySource::kProfile: {
      spec.profile_file = resolve(t.get_string("profile_file"), base_dir);
      if (!std::filesystem::exists(spec.profile_file))
        t.fail("profile_file", "file not found: " + spec.profile_file);
      t.finish();
      break;
    }
    case TrajectorySource::kStationary: {
      StationaryConfig& c = spec.stationary;
      c.lat = t.get_double("lat_deg", 0.0) * units::kDeg;
      c.lon = t.get_double("lon_deg", 0.0) * units::kDeg;
      c.height = t.get_double("height_m", 0.0);
      c.roll = t.get_double("roll_deg", 0.0) * units::kDeg;
      c.pitch = t.get_double("pitch_deg", 0.0) * units::kDeg;
      c.yaw = t.get_double("yaw_deg", 0.0) * units::kDeg;
      c.duration = t.get_double("duration_s", c.duration);
      c.imu_rate = imu_rate;
      if (auto m = trajectory_size_error(c.duration, imu_rate)) t.fail("duration_s", *m);
      if (auto m = c.validate()) t.fail("source", *m);
      t.finish();
      break;
    }
  }
}

}  // namespace

Scenario parse_scenario_table(const TomlTable& root, const std::string& base_dir) {
  Scenario s;
  s.name = root.get_string("name", s.name);
  s.description = root.get_string("description", s.description);
  const long long seed = root.get_int("seed", static_cast<long long>(s.seed));
  if (seed < 0) root.fail("seed", "must be >= 0");
  s.seed = static_cast<std::uint64_t>(seed);

  if (auto imu = root.find_table("imu")) {
    s.imu_rate_hz = imu->get_double("rate_hz", s.imu_rate_hz);
    if (!(s.imu_rate_hz >= kMinImuRateHz && s.imu_rate_hz <= kMaxImuRateHz))
      imu->fail("rate_hz", fmt::format("must be within [{:g}, {:g}] (Hz), got {:g}", kMinImuRateHz,
                                       kMaxImuRateHz, s.imu_rate_hz));
    if (imu->has("grade") && imu->has("grade_file"))
      imu->fail("grade_file", "give either grade or grade_file, not both");
    if (imu->has("grade_file")) {
      const std::string path = resolve(imu->get_string("grade_file"), base_dir);
      s.imu = load_imu_grade_file(path);
      s.imu_grade = path;
    } else {
      s.imu_grade = imu->get_string("grade", s.imu_grade);
      try {
        s.imu = imu_grade(s.imu_grade);
      } catch (const std::exception& e) {
        imu->fail("grade", e.what());
      }
    }
    imu->finish();
  } else {
    s.imu = imu_grade(s.imu_grade);
  }

  if (auto traj = root.find_table("trajectory")) {
    parse_trajectory(*traj, s.imu_rate_hz, base_dir, s.trajectory);
  } else {
    s.trajectory.segments = default_flight();
    s.trajectory.segments.imu_rate = s.imu_rate_hz;
  }

  if (auto g = root.find_table("gnss")) {
    s.gnss = gnss_config_from_toml(*g);
    s.gnss.constellation.almanac_file = resolve(s.gnss.constellation.almanac_file, base_dir);
    s.gnss.constellation.rinex_nav_file = resolve(s.gnss.constellation.rinex_nav_file, base_dir);
  }

  if (auto f = root.find_table("filter")) {
    detail::parse_filter_table(*f, base_dir, s);
    s.filter_keys = std::make_shared<const FilterKeys>(FilterKeys{*f, base_dir});
  } else {
    s.filter = derive_filter_config(s.imu, s.gnss, filter::FilterConfig{});
  }

  if (auto r = root.find_table("record")) {
    s.record.every_n_gps_epochs =
        static_cast<int>(r->get_int("every_n_gps_epochs", s.record.every_n_gps_epochs));
    if (s.record.every_n_gps_epochs < 1) r->fail("every_n_gps_epochs", "must be >= 1");
    if (r->has("every_n_imu_steps")) {
      if (r->has("every_n_gps_epochs"))
        r->fail("every_n_imu_steps", "give either every_n_imu_steps or every_n_gps_epochs, not both");
      const long long n = r->get_int("every_n_imu_steps");
      if (n < 1 || n > std::numeric_limits<int>::max())
        r->fail("every_n_imu_steps", "must be an integer >= 1 (IMU steps; 1 = every IMU sample)");
      s.record.every_n_imu_steps = static_cast<int>(n);
    }
    s.record.full_covariance = r->get_bool("full_covariance", s.record.full_covariance);
    if (r->has("divergence_position_error_m"))
      r->fail("divergence_position_error_m",
              "renamed large_error_position_m: a run whose position error exceeds it is now flagged "
              "as a large error and continues (a result, not a divergence); only a numerical failure "
              "ends a run");
    s.record.large_error_position = r->get_double("large_error_position_m", s.record.large_error_position);
    if (!(s.record.large_error_position > 0.0) || !std::isfinite(s.record.large_error_position))
      r->fail("large_error_position_m", "must be finite and > 0 (m)");
    r->finish();
  }
  root.finish();
  s.source = root.source();
  // Checks that involve two tables, reported at the key a user would change.
  if (auto i = s.gnss.check_for_imu_rate(s.imu_rate_hz)) {
    const bool in_file = s.source.lines && s.source.lines->count("gnss.gps_rate_hz");
    s.source.fail({in_file ? "gnss.gps_rate_hz" : "imu.rate_hz", i->message});
  }
  const double duration = s.trajectory.source == TrajectorySource::kSegments ? s.trajectory.segments.total_duration()
                          : s.trajectory.source == TrajectorySource::kStationary ? s.trajectory.stationary.duration
                                                                                 : -1.0;  // profile: known once read
  if (duration >= 0.0) {
    if (auto i = s.gnss.check_for_duration(duration)) s.source.fail({"gnss." + i->key, i->message});
  }
  if (auto m = s.validate()) throw ConfigError(root.source_name() + ": " + *m);
  s.warnings = scenario_warnings(s);
  return s;
}

Scenario parse_scenario_string(const std::string& text, const std::string& name,
                               const std::string& base_dir) {
  return parse_scenario_table(TomlTable::parse_string(text, name), base_dir);
}

Scenario parse_scenario_file(const std::string& path) {
  const TomlTable root = TomlTable::parse_file(path);
  return parse_scenario_table(root, std::filesystem::path(path).parent_path().string());
}

}  // namespace navmc
