#include "navmc/imu/static_log_reader.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <string_view>
#include <system_error>

namespace navmc {

namespace {

constexpr std::size_t kMaxBadLinesKept = 10;
constexpr std::size_t kReadBufferBytes = 1 << 20;  // fewer syscalls on multi-GB logs
constexpr double kGapTolerance = 0.5;              // relative deviation of a time step

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Split on commas into at most `max_fields` + 1 views (one extra to detect too many fields).
std::size_t split(std::string_view line, std::array<std::string_view, 16>& fields) {
  std::size_t n = 0;
  std::size_t start = 0;
  while (n < fields.size()) {
    const std::size_t comma = line.find(',', start);
    fields[n++] = trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                          : comma - start));
    if (comma == std::string_view::npos) return n;
    start = comma + 1;
  }
  return n + 1;  // more fields than we can hold
}

bool parse_number(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  const std::from_chars_result r = std::from_chars(s.data(), end, v);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(v);
}

double gyro_to_rate(GyroColumnUnit u, double v, double dt) {
  switch (u) {
    case GyroColumnUnit::kDegPerS: return v * units::kDeg;
    case GyroColumnUnit::kRadPerS: return v;
    case GyroColumnUnit::kAngleIncrementRad: return v / dt;
    case GyroColumnUnit::kAngleIncrementDeg: return v * units::kDeg / dt;
  }
  return v;
}

double accel_to_rate(AccelColumnUnit u, double v, double dt) {
  switch (u) {
    case AccelColumnUnit::kMps2: return v;
    case AccelColumnUnit::kG: return v * units::kStandardGravity;
    case AccelColumnUnit::kVelocityIncrementMps: return v / dt;
  }
  return v;
}

const char* gyro_unit_text(GyroColumnUnit u) {
  switch (u) {
    case GyroColumnUnit::kDegPerS: return "deg/s";
    case GyroColumnUnit::kRadPerS: return "rad/s";
    case GyroColumnUnit::kAngleIncrementRad: return "rad (angle increment)";
    case GyroColumnUnit::kAngleIncrementDeg: return "deg (angle increment)";
  }
  return "?";
}

const char* accel_unit_text(AccelColumnUnit u) {
  switch (u) {
    case AccelColumnUnit::kMps2: return "m/s^2";
    case AccelColumnUnit::kG: return "g0";
    case AccelColumnUnit::kVelocityIncrementMps: return "m/s (velocity increment)";
  }
  return "?";
}

constexpr const char* kAcceptedColumns =
    "time_s, gyro_{x,y,z}_{dps,deg_per_s,radps,rad_per_s}, dtheta_{x,y,z}_{rad,deg}, "
    "accel_{x,y,z}_{mps2,g}, dv_{x,y,z}_mps";

}  // namespace

std::optional<GyroColumnUnit> parse_gyro_column_unit(const std::string& s) {
  if (s == "dps" || s == "deg_per_s") return GyroColumnUnit::kDegPerS;
  if (s == "radps" || s == "rad_per_s") return GyroColumnUnit::kRadPerS;
  if (s == "rad") return GyroColumnUnit::kAngleIncrementRad;
  if (s == "deg") return GyroColumnUnit::kAngleIncrementDeg;
  return std::nullopt;
}

std::optional<AccelColumnUnit> parse_accel_column_unit(const std::string& s) {
  if (s == "mps2") return AccelColumnUnit::kMps2;
  if (s == "g") return AccelColumnUnit::kG;
  if (s == "mps") return AccelColumnUnit::kVelocityIncrementMps;
  return std::nullopt;
}

std::optional<std::string> StaticLogOptions::validate() const {
  if (rate_hz && !(std::isfinite(*rate_hz) && *rate_hz > 0.0)) {
    return fmt::format("rate_hz must be a finite number > 0 (Hz), got {}", *rate_hz);
  }
  return std::nullopt;
}

StaticLogReader::StaticLogReader(const std::string& path, const StaticLogOptions& options)
    : path_(path), options_(options), buffer_(kReadBufferBytes) {
  if (const std::optional<std::string> m = options.validate()) {
    throw ConfigError(fmt::format("{}: {}", path, *m));
  }
  in_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  in_.open(path, std::ios::binary);
  if (!in_) throw ConfigError(fmt::format("{}: cannot open static IMU log", path));
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  file_size_ = ec ? 0 : static_cast<std::uint64_t>(size);

  // Header: the first non-comment line whose first field is not a number.
  bool have_layout = false;
  while (std::getline(in_, line_)) {
    ++stats_.lines;
    stats_.bytes += line_.size() + 1;
    const std::string_view t = trim(line_);
    if (t.empty() || t.front() == '#') continue;
    std::array<std::string_view, 16> f;
    split(t, f);
    double v = 0.0;
    if (!parse_number(f[0], v)) {
      parse_header(std::string(t));
      have_layout = true;
      line_.clear();
    }
    break;  // a data line stays in line_ and is parsed by the first read_raw()
  }
  if (!have_layout) {
    if (!options.gyro_unit || !options.accel_unit) {
      throw ConfigError(fmt::format(
          "{}: no header line: give the column units (--gyro-unit, --accel-unit) or start the "
          "file with a header naming the columns ({})",
          path, kAcceptedColumns));
    }
    layout_.time = 0;
    layout_.gyro = {1, 2, 3};
    layout_.accel = {4, 5, 6};
    layout_.columns = 7;
    layout_.gyro_unit = *options.gyro_unit;
    layout_.accel_unit = *options.accel_unit;
  }
  stats_.columns = fmt::format("{} columns; time {}; gyro {}; accel {}", layout_.columns,
                               layout_.time >= 0 ? "s" : "absent", gyro_unit_text(layout_.gyro_unit),
                               accel_unit_text(layout_.accel_unit));

  if (options.rate_hz) {
    stats_.rate_hz = *options.rate_hz;
  } else {
    if (layout_.time < 0) {
      throw ConfigError(fmt::format("{}: no time column: give the sampling rate (--rate HZ)", path));
    }
    Raw raw;
    while (pending_.size() < kRateProbeSamples && read_raw(raw)) pending_.push_back(raw);
    std::vector<double> steps;
    for (std::size_t i = 1; i < pending_.size(); ++i) steps.push_back(pending_[i].t - pending_[i - 1].t);
    if (steps.empty()) {
      throw ConfigError(fmt::format("{}: fewer than two samples: cannot estimate the rate", path));
    }
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                     steps.end());
    const double median = steps[steps.size() / 2];
    if (!(median > 0.0)) throw ConfigError(fmt::format("{}: median time step is not > 0", path));
    stats_.rate_hz = 1.0 / median;
    stats_.rate_from_time = true;
  }
  nominal_dt_ = 1.0 / stats_.rate_hz;
}

void StaticLogReader::parse_header(const std::string& line) {
  std::array<std::string_view, 16> f;
  const std::size_t n = split(line, f);
  if (n > f.size()) throw ConfigError(fmt::format("{}:{}: header has too many columns", path_, stats_.lines));
  std::optional<GyroColumnUnit> gu;
  std::optional<AccelColumnUnit> au;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name(f[i]);
    const auto fail = [&](const std::string& why) {
      throw ConfigError(fmt::format("{}:{}: header column {} '{}': {}", path_, stats_.lines, i + 1,
                                    name, why));
    };
    if (name == "time_s") {
      if (layout_.time >= 0) fail("duplicate time column");
      layout_.time = static_cast<int>(i);
      continue;
    }
    // <quantity>_<axis>_<unit>
    std::string quantity;
    for (const char* q : {"gyro_", "dtheta_", "accel_", "dv_"}) {
      if (name.rfind(q, 0) == 0) quantity = q;
    }
    if (quantity.empty() || name.size() < quantity.size() + 3 || name[quantity.size() + 1] != '_') {
      fail(fmt::format("unknown column; accepted: {}", kAcceptedColumns));
    }
    const char axis_c = name[quantity.size()];
    if (axis_c < 'x' || axis_c > 'z') fail("axis must be x, y or z");
    const int axis = axis_c - 'x';
    const std::string unit = name.substr(quantity.size() + 2);
    const bool is_gyro = quantity == "gyro_" || quantity == "dtheta_";
    if (is_gyro) {
      std::optional<GyroColumnUnit> u = parse_gyro_column_unit(unit);
      const bool incr = u == GyroColumnUnit::kAngleIncrementRad || u == GyroColumnUnit::kAngleIncrementDeg;
      if (!u || incr != (quantity == "dtheta_")) {
        fail(fmt::format("unknown unit '{}'; accepted: {}", unit, kAcceptedColumns));
      }
      if (gu && *gu != *u) fail("all gyro columns must use the same unit");
      gu = u;
      if (layout_.gyro[static_cast<std::size_t>(axis)] >= 0) fail("duplicate gyro axis");
      layout_.gyro[static_cast<std::size_t>(axis)] = static_cast<int>(i);
    } else {
      std::optional<AccelColumnUnit> u = parse_accel_column_unit(unit);
      const bool incr = u == AccelColumnUnit::kVelocityIncrementMps;
      if (!u || incr != (quantity == "dv_")) {
        fail(fmt::format("unknown unit '{}'; accepted: {}", unit, kAcceptedColumns));
      }
      if (au && *au != *u) fail("all accelerometer columns must use the same unit");
      au = u;
      if (layout_.accel[static_cast<std::size_t>(axis)] >= 0) fail("duplicate accel axis");
      layout_.accel[static_cast<std::size_t>(axis)] = static_cast<int>(i);
    }
  }
  for (int c : layout_.gyro) {
    if (c < 0) throw ConfigError(fmt::format("{}:{}: header lacks a gyro axis ({})", path_, stats_.lines, kAcceptedColumns));
  }
  for (int c : layout_.accel) {
    if (c < 0) throw ConfigError(fmt::format("{}:{}: header lacks an accel axis ({})", path_, stats_.lines, kAcceptedColumns));
  }
  if (options_.gyro_unit && *options_.gyro_unit != *gu) {
    throw ConfigError(fmt::format("{}:{}: header gyro unit {} contradicts the option ({})", path_,
                                  stats_.lines, gyro_unit_text(*gu), gyro_unit_text(*options_.gyro_unit)));
  }
  if (options_.accel_unit && *options_.accel_unit != *au) {
    throw ConfigError(fmt::format("{}:{}: header accel unit {} contradicts the option ({})", path_,
                                  stats_.lines, accel_unit_text(*au), accel_unit_text(*options_.accel_unit)));
  }
  layout_.gyro_unit = *gu;
  layout_.accel_unit = *au;
  layout_.columns = static_cast<int>(n);
}

bool StaticLogReader::parse_line(const std::string& line, Raw& raw, std::string& why) const {
  std::array<std::string_view, 16> f;
  const std::size_t n = split(trim(line), f);
  if (n != static_cast<std::size_t>(layout_.columns)) {
    why = fmt::format("expected {} comma-separated fields, found {}", layout_.columns, n);
    return false;
  }
  const auto get = [&](int col, double& v) {
    if (parse_number(f[static_cast<std::size_t>(col)], v)) return true;
    why = fmt::format("field {} '{}' is not a finite number", col + 1, f[static_cast<std::size_t>(col)]);
    return false;
  };
  if (layout_.time >= 0 && !get(layout_.time, raw.t)) return false;
  for (std::size_t a = 0; a < 3; ++a) {
    if (!get(layout_.gyro[a], raw.gyro[a]) || !get(layout_.accel[a], raw.accel[a])) return false;
  }
  if (layout_.time >= 0 && last_t_ && !(raw.t > *last_t_)) {
    why = fmt::format("time {} s does not increase (previous {} s)", raw.t, *last_t_);
    return false;
  }
  return true;
}

void StaticLogReader::bad_line(const std::string& why) {
  const std::string msg = fmt::format("{}:{}: {}", path_, stats_.lines, why);
  if (!options_.skip_bad_lines) {
    throw ConfigError(msg + " (use --skip-bad-lines to skip and count such lines)");
  }
  if (stats_.bad_lines == 0) stats_.first_bad_message = msg;
  ++stats_.bad_lines;
  if (stats_.first_bad_lines.size() < kMaxBadLinesKept) stats_.first_bad_lines.push_back(stats_.lines);
}

bool StaticLogReader::read_raw(Raw& raw) {
  // line_ may hold the first data line left by the constructor.
  bool have = !line_.empty();
  for (;;) {
    if (!have) {
      if (!std::getline(in_, line_)) return false;
      ++stats_.lines;
      stats_.bytes += line_.size() + 1;
    }
    have = false;
    const std::string_view t = trim(line_);
    if (t.empty() || t.front() == '#') {
      line_.clear();
      continue;
    }
    std::string why;
    const bool ok = parse_line(line_, raw, why);
    line_.clear();
    if (ok) {
      if (layout_.time >= 0) last_t_ = raw.t;
      return true;
    }
    bad_line(why);
  }
}

StaticSample StaticLogReader::to_sample(const Raw& raw) {
  StaticSample s;
  const double index_time = static_cast<double>(stats_.samples) * nominal_dt_;
  if (layout_.time >= 0) {
    s.t = raw.t;
    if (stats_.samples > 0 && last_sample_t_) {
      const double step = raw.t - *last_sample_t_;
      if (std::abs(step - nominal_dt_) > kGapTolerance * nominal_dt_) ++stats_.time_gaps;
    }
    last_sample_t_ = raw.t;
  } else {
    s.t = index_time;
  }
  for (int a = 0; a < 3; ++a) {
    s.omega_ib_b[a] = gyro_to_rate(layout_.gyro_unit, raw.gyro[static_cast<std::size_t>(a)], nominal_dt_);
    s.f_ib_b[a] = accel_to_rate(layout_.accel_unit, raw.accel[static_cast<std::size_t>(a)], nominal_dt_);
  }
  ++stats_.samples;
  return s;
}

bool StaticLogReader::next(StaticSample& out) {
  if (!pending_.empty()) {
    out = to_sample(pending_.front());
    pending_.pop_front();
    return true;
  }
  Raw raw;
  if (!read_raw(raw)) return false;
  out = to_sample(raw);
  return true;
}

}  // namespace navmc
