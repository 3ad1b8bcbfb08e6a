#include "navmc/run/run_summary.hpp"

#include "navmc/run/recorded_states.hpp"
#include "navmc/units.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace navmc {
namespace {

struct Acc {
  double sum2 = 0.0, max_abs = 0.0;
  long n = 0;
  void add(double v) {
    if (!std::isfinite(v)) return;
    sum2 += v * v;
    max_abs = std::max(max_abs, std::abs(v));
    ++n;
  }
  ErrorStat stat() const { return {n ? std::sqrt(sum2 / n) : 0.0, max_abs}; }
};

}  // namespace

RunSummary summarize_run(const RunResult& run) {
  RunSummary s;
  std::array<Acc, 3> pos, vel, att, ba, bg;
  Acc hor, cb, cd;
  double nees_sum = 0.0, nis_sum = 0.0;
  long nees_n = 0, nis_dof = 0;
  const std::size_t n_blocks = run.records.empty() ? 0 : static_cast<std::size_t>(run.records[0].block_nees.size());
  std::vector<double> block_sum(n_blocks, 0.0);
  std::vector<long> block_n(n_blocks, 0);
  for (const EpochRecord& r : run.records) {
    for (int i = 0; i < 3; ++i) {
      pos[i].add(r.pos_error_ned(i));
      vel[i].add(r.vel_error_ned(i));
      att[i].add(r.att_error_rpy_deg(i));
      ba[i].add(r.error(state::kBa + i) / units::kMicroG);
      bg[i].add(r.error(state::kBg + i) / units::kDegPerHour);
    }
    hor.add(std::hypot(r.pos_error_ned(0), r.pos_error_ned(1)));
    cb.add(r.error(state::kClkBias));
    cd.add(r.error(state::kClkDrift));
    if (std::isfinite(r.nees)) {
      nees_sum += r.nees;
      ++nees_n;
    }
    for (std::size_t b = 0; b < n_blocks && b < static_cast<std::size_t>(r.block_nees.size()); ++b) {
      const double x = r.block_nees(static_cast<Eigen::Index>(b));
      if (std::isfinite(x)) {
        block_sum[b] += x;
        ++block_n[b];
      }
    }
    nis_sum += r.nis;
    nis_dof += r.nis_dof;
  }
  s.mean_block_nees.assign(n_blocks, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t b = 0; b < n_blocks; ++b)
    if (block_n[b]) s.mean_block_nees[b] = block_sum[b] / static_cast<double>(block_n[b]);
  for (int i = 0; i < 3; ++i) {
    s.pos_ned_m[i] = pos[i].stat();
    s.vel_ned_mps[i] = vel[i].stat();
    s.att_rpy_deg[i] = att[i].stat();
    s.accel_bias_ug[i] = ba[i].stat();
    s.gyro_bias_dph[i] = bg[i].stat();
  }
  s.horizontal_m = hor.stat();
  s.clock_bias_m = cb.stat();
  s.clock_drift_mps = cd.stat();
  s.mean_nees = nees_n ? nees_sum / nees_n : 0.0;
  s.nees_dof = run.n_states;
  s.mean_nis_per_dof = nis_dof ? nis_sum / nis_dof : 0.0;
  s.records = static_cast<int>(run.records.size());
  return s;
}

std::string format_run_summary(const PreparedScenario& p, const RunResult& run) {
  const Scenario& sc = p.scenario;
  const RunSummary s = summarize_run(run);
  std::string o;
  auto line = [&](const std::string& text) { o += text + "\n"; };
  line(fmt::format("scenario      {}{}", sc.name, sc.description.empty() ? "" : " — " + sc.description));
  line(fmt::format("trajectory    {} ({:.1f} s, {:.0f} Hz IMU, {:.0f} Hz GPS)", to_string(sc.trajectory.source),
                   p.truth.duration(), sc.imu_rate_hz, sc.gnss.rate_hz));
  line(fmt::format("IMU grade     {}", sc.imu_grade));
  line(fmt::format("constellation {} ({} satellites), mask {:.1f} deg", p.constellation.name,
                   p.constellation.satellites.size(), sc.gnss.elevation_mask / units::kDeg));
  line(fmt::format("filter        {} coupling, {} states, init {}", to_string(sc.coupling), run.n_states,
                   to_string(sc.init)));
  line(fmt::format("run           seed {} run {}: {}{} ({:.2f} s wall)", run.seed, run.run_index,
                   to_string(run.status), run.reason.empty() ? "" : " — " + run.reason, run.wall_time_s));
  line("");
  line(fmt::format("errors over {} recorded epochs (estimate - truth)      RMS        max", s.records));
  auto row3 = [&](const char* name, const char* unit, const std::array<ErrorStat, 3>& a,
                  const std::array<const char*, 3>& axes) {
    for (int i = 0; i < 3; ++i)
      line(fmt::format("  {:<25} ({:<9}) {:>12.4g} {:>10.4g}", fmt::format("{} {}", name, axes[i]), unit,
                       a[i].rms, a[i].max_abs));
  };
  row3("position", "m", s.pos_ned_m, {"north", "east", "down"});
  line(fmt::format("  {:<25} ({:<9}) {:>12.4g} {:>10.4g}", "horizontal position", "m", s.horizontal_m.rms,
                   s.horizontal_m.max_abs));
  row3("velocity", "m/s", s.vel_ned_mps, {"north", "east", "down"});
  row3("attitude", "deg", s.att_rpy_deg, {"roll", "pitch", "yaw"});
  row3("accel bias", "ug", s.accel_bias_ug, {"x", "y", "z"});
  row3("gyro bias", "deg/h", s.gyro_bias_dph, {"x", "y", "z"});
  if (run.n_states != state::kNxInertial) {
    line(fmt::format("  {:<25} ({:<9}) {:>12.4g} {:>10.4g}", "clock bias", "m", s.clock_bias_m.rms,
                     s.clock_bias_m.max_abs));
    line(fmt::format("  {:<25} ({:<9}) {:>12.4g} {:>10.4g}", "clock drift", "m/s", s.clock_drift_mps.rms,
                     s.clock_drift_mps.max_abs));
  }
  line("");
  line(fmt::format("NEES          time-average {:.2f} for {} states (expected {} if consistent; one run "
                   "is only indicative, use a campaign for a verdict)",
                   s.mean_nees, s.nees_dof, s.nees_dof));
  std::string blocks;
  const std::vector<std::string> names = recorded_layout(p.scenario).block_names();
  for (std::size_t b = 0; b < s.mean_block_nees.size() && b < names.size(); ++b) {
    if (std::isfinite(s.mean_block_nees[b]))
      blocks += fmt::format("{}{} {:.2f}", blocks.empty() ? "" : ", ", names[b], s.mean_block_nees[b]);
  }
  line(fmt::format("              by block (expected 3; clock 2): {}", blocks));
  line(fmt::format("NIS           {:.3f} per degree of freedom (expected 1)", s.mean_nis_per_dof));
  line(fmt::format("satellites    min {} / mean {:.1f} / max {} over {} GPS epochs; {} updates", run.min_satellites,
                   run.mean_satellites, run.max_satellites, run.gps_epochs, run.updates));
  line(fmt::format("measurements  {} scalar, {} rejected by the innovation gate", run.measurements, run.rejected));
  return o;
}

}  // namespace navmc
