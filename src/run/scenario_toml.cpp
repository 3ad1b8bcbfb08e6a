// The only code that reads scenario-level TOML keys; module tables are delegated to their own
// loaders (trajectory, gnss, imu grade).
#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/gnss_config_toml.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/trajectory/segment_trajectory_toml.hpp"
#include "navmc/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace navmc {
namespace {

// The trajectory generators' range (SegmentTrajectoryConfig, StationaryConfig), checked where
// the key is read so the message has its line.
constexpr double kMinImuRateHz = 1.0;
constexpr double kMaxImuRateHz = 2000.0;

std::string resolve(const std::string& path, const std::string& base_dir) {
  if (path.empty()) return path;
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / p).lexically_normal().string();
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

// Filter-only bias random walk (tuning that absorbs unmodelled sensor errors); applied after the
// matched derivation, replacing its bias model.
struct BiasTuning {
  std::optional<double> accel_rw;  // m/s^2/sqrt(s)
  std::optional<double> gyro_rw;   // rad/s/sqrt(s)
};

void parse_filter(const TomlTable& t, Scenario& s, filter::FilterConfig& base, BiasTuning& tuning) {
  constexpr std::pair<const char*, Coupling> kCouplings[] = {
      {"tight", Coupling::kTight}, {"loose", Coupling::kLoose}, {"ins-only", Coupling::kInsOnly}};
  constexpr std::pair<const char*, InitMode> kInits[] = {{"truth", InitMode::kTruthPlusP0},
                                                         {"lsq", InitMode::kLeastSquares}};
  s.coupling = get_choice(t, "coupling", s.coupling, kCouplings);
  s.init = get_choice(t, "init", s.init, kInits);
  s.filter_imu_grade = t.get_string("imu_grade", s.filter_imu_grade);
  // Each value is checked where it is read, so the message names its own key and line.
  auto positive = [&](const char* key, double fallback, const char* unit) {
    const double v = t.get_double(key, fallback);
    if (!(v > 0.0 && std::isfinite(v))) t.fail(key, std::string("must be finite and > 0 (") + unit + ")");
    return v;
  };
  filter::InitialSigmas& p0 = base.initial_sigma;
  p0.position = positive("position_sigma_m", p0.position, "m");
  p0.velocity = positive("velocity_sigma_mps", p0.velocity, "m/s");
  p0.attitude = positive("attitude_sigma_deg", p0.attitude / units::kDeg, "deg") * units::kDeg;
  base.pseudorange_variance_scale =
      positive("pseudorange_variance_scale", base.pseudorange_variance_scale, "-");
  base.pseudorange_rate_variance_scale =
      positive("pseudorange_rate_variance_scale", base.pseudorange_rate_variance_scale, "-");
  base.process_noise_scale = positive("process_noise_scale", base.process_noise_scale, "-");
  base.gate_probability = t.get_double("gate_probability", base.gate_probability);
  if (!(base.gate_probability >= 0.0 && base.gate_probability < 1.0))
    t.fail("gate_probability", "must be in [0, 1) (probability; 0 disables the gate)");
  base.use_pseudorange_rate = t.get_bool("use_pseudorange_rate", base.use_pseudorange_rate);
  base.covariance_interval_steps =
      static_cast<int>(t.get_int("covariance_interval_steps", base.covariance_interval_steps));
  if (base.covariance_interval_steps < 1) t.fail("covariance_interval_steps", "must be >= 1 (IMU steps)");
  if (t.has("divergence_position_sigma_m"))
    t.fail("divergence_position_sigma_m",
           "removed: a large filter uncertainty is a result, not a divergence (only a numerical failure, "
           "non-finite or not positive semi-definite, ends a run; see record.large_error_position_m)");
  if (auto v = t.find_double("accel_bias_random_walk_ug_per_sqrt_s")) {
    if (!(*v >= 0.0)) t.fail("accel_bias_random_walk_ug_per_sqrt_s", "must be >= 0 (ug/sqrt(s))");
    tuning.accel_rw = *v * units::kMicroG;
  }
  if (auto v = t.find_double("gyro_bias_random_walk_dph_per_sqrt_s")) {
    if (!(*v >= 0.0)) t.fail("gyro_bias_random_walk_dph_per_sqrt_s", "must be >= 0 ((deg/h)/sqrt(s))");
    tuning.gyro_rw = *v * units::kDegPerHour;
  }
}

void apply_bias_tuning(const BiasTuning& tuning, filter::FilterConfig& f) {
  if (tuning.accel_rw) f.accel_bias = {filter::BiasModel::kRandomWalk, 0.0, 1.0, *tuning.accel_rw * *tuning.accel_rw};
  if (tuning.gyro_rw) f.gyro_bias = {filter::BiasModel::kRandomWalk, 0.0, 1.0, *tuning.gyro_rw * *tuning.gyro_rw};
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

  filter::FilterConfig base;
  if (auto f = root.find_table("filter")) {
    BiasTuning tuning;
    parse_filter(*f, s, base, tuning);
    ImuErrorModel filter_imu = s.imu;
    if (!s.filter_imu_grade.empty()) {
      try {
        filter_imu = imu_grade(s.filter_imu_grade);
      } catch (const std::exception& e) {
        f->fail("imu_grade", e.what());
      }
    }
    s.filter = derive_filter_config(filter_imu, s.gnss, base);
    apply_bias_tuning(tuning, s.filter);
    // Fallback for derived values that no single key controls.
    if (auto m = s.filter.validate())
      throw ConfigError(f->source_name() + ": [filter]: invalid derived filter settings: " + *m);
    f->finish();
  } else {
    s.filter = derive_filter_config(s.imu, s.gnss, base);
  }

  if (auto r = root.find_table("record")) {
    s.record.every_n_gps_epochs =
        static_cast<int>(r->get_int("every_n_gps_epochs", s.record.every_n_gps_epochs));
    if (s.record.every_n_gps_epochs < 1) r->fail("every_n_gps_epochs", "must be >= 1");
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
