#include "navmc/imu/imu_grade.hpp"

#include "imu_grade_catalogue.hpp"
#include "navmc/units.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

namespace navmc {

namespace {

// Units used by grade files that units.hpp does not name.
constexpr double kMilliRad = 1e-3;                                    // mrad -> rad
constexpr double kMicroRad = 1e-6;                                    // urad -> rad
constexpr double kMicroGPerSqrtHour = units::kMicroG / 60.0;          // ug/sqrt(h) -> m/s^2/sqrt(s)
constexpr double kDegPerHourPerSqrtHour = units::kDegPerHour / 60.0;  // (deg/h)/sqrt(h) -> rad/s/sqrt(s)
constexpr double kDegPerHourPerG = units::kDegPerHour / units::kStandardGravity;  // (deg/h)/g

/// One accepted spelling of a key: base + "_" + suffix, value * to_si gives SI.
struct Spelling {
  const char* suffix;
  double to_si;
  const char* unit;  // for messages
};

enum class Shape {
  kVector,          // number or [x, y, z]
  kScalar,          // one number
  kMatrix,          // 9 numbers, row-major
  kMatrixZeroDiag,  // 9 numbers, row-major, zero diagonal
};
enum class Range { kAny, kNonNegative, kPositive };

struct KeySpec {
  const char* base;
  std::vector<Spelling> spellings;  // first one is written by format_imu_grade
  Shape shape;
  Range range;
};

// Unit families.
const std::vector<Spelling> kAccelUnits = {
    {"ug", units::kMicroG, "ug"}, {"mg", units::kMilliG, "mg"}, {"mps2", 1.0, "m/s^2"}};
const std::vector<Spelling> kGyroUnits = {{"dph", units::kDegPerHour, "deg/h"},
                                          {"deg_per_s", units::kDeg, "deg/s"},
                                          {"rad_per_s", 1.0, "rad/s"}};
const std::vector<Spelling> kTauUnits = {{"s", 1.0, "s"}, {"h", units::kHour, "h"}};
const std::vector<Spelling> kPpm = {{"ppm", units::kPpm, "ppm"}};
const std::vector<Spelling> kAngleUnits = {{"mrad", kMilliRad, "mrad"},
                                           {"arcsec", units::kArcsec, "arcsec"}};

// Field identifiers, so parse and format share one table.
enum class Field {
  kFixedBias,
  kTurnOn,
  kWhite,
  kGmSigma,
  kGmTau,
  kBiasRw,
  kScale,
  kScaleSigma,
  kMisalign,
  kMisalignSigma,
  kQuant,
  kGSens,
  kGSensSigma,
};

struct FieldSpec {
  Field field;
  KeySpec key;
};

const std::vector<FieldSpec>& accel_specs() {
  static const std::vector<FieldSpec> specs = {
      {Field::kFixedBias, {"fixed_bias", kAccelUnits, Shape::kVector, Range::kAny}},
      {Field::kTurnOn, {"turn_on_bias_sigma", kAccelUnits, Shape::kVector, Range::kNonNegative}},
      {Field::kWhite,
       {"velocity_random_walk",
        {{"ug_per_sqrt_hz", units::kMicroGPerSqrtHz, "ug/sqrt(Hz)"},
         {"mps_per_sqrt_h", units::kMPerSPerSqrtHour, "m/s/sqrt(h)"},
         {"mps2_per_sqrt_hz", 1.0, "m/s^2/sqrt(Hz)"}},
        Shape::kVector,
        Range::kNonNegative}},
      {Field::kGmSigma,
       {"bias_instability_sigma", kAccelUnits, Shape::kVector, Range::kNonNegative}},
      {Field::kGmTau, {"bias_instability_tau", kTauUnits, Shape::kVector, Range::kPositive}},
      {Field::kBiasRw,
       {"bias_random_walk",
        {{"ug_per_sqrt_s", units::kMicroG, "ug/sqrt(s)"},
         {"ug_per_sqrt_h", kMicroGPerSqrtHour, "ug/sqrt(h)"},
         {"mps2_per_sqrt_s", 1.0, "m/s^2/sqrt(s)"}},
        Shape::kVector,
        Range::kNonNegative}},
      {Field::kScale, {"scale_factor", kPpm, Shape::kVector, Range::kAny}},
      {Field::kScaleSigma, {"scale_factor_sigma", kPpm, Shape::kVector, Range::kNonNegative}},
      {Field::kMisalign, {"misalignment", kAngleUnits, Shape::kMatrixZeroDiag, Range::kAny}},
      {Field::kMisalignSigma,
       {"misalignment_sigma", kAngleUnits, Shape::kScalar, Range::kNonNegative}},
      {Field::kQuant,
       {"quantization", {{"mps", 1.0, "m/s per LSB"}}, Shape::kScalar, Range::kNonNegative}},
  };
  return specs;
}

const std::vector<FieldSpec>& gyro_specs() {
  static const std::vector<FieldSpec> specs = {
      {Field::kFixedBias, {"fixed_bias", kGyroUnits, Shape::kVector, Range::kAny}},
      {Field::kTurnOn, {"turn_on_bias_sigma", kGyroUnits, Shape::kVector, Range::kNonNegative}},
      {Field::kWhite,
       {"angle_random_walk",
        {{"deg_per_sqrt_h", units::kDegPerSqrtHour, "deg/sqrt(h)"},
         {"dph_per_sqrt_hz", units::kDegPerHourPerSqrtHz, "(deg/h)/sqrt(Hz)"},
         {"rad_per_sqrt_s", 1.0, "rad/sqrt(s)"}},
        Shape::kVector,
        Range::kNonNegative}},
      {Field::kGmSigma,
       {"bias_instability_sigma", kGyroUnits, Shape::kVector, Range::kNonNegative}},
      {Field::kGmTau, {"bias_instability_tau", kTauUnits, Shape::kVector, Range::kPositive}},
      {Field::kBiasRw,
       {"bias_random_walk",
        {{"dph_per_sqrt_h", kDegPerHourPerSqrtHour, "(deg/h)/sqrt(h)"},
         {"rad_per_s_per_sqrt_s", 1.0, "rad/s/sqrt(s)"}},
        Shape::kVector,
        Range::kNonNegative}},
      {Field::kScale, {"scale_factor", kPpm, Shape::kVector, Range::kAny}},
      {Field::kScaleSigma, {"scale_factor_sigma", kPpm, Shape::kVector, Range::kNonNegative}},
      {Field::kMisalign, {"misalignment", kAngleUnits, Shape::kMatrixZeroDiag, Range::kAny}},
      {Field::kMisalignSigma,
       {"misalignment_sigma", kAngleUnits, Shape::kScalar, Range::kNonNegative}},
      {Field::kGSens,
       {"g_sensitivity",
        {{"dph_per_g", kDegPerHourPerG, "(deg/h)/g"},
         {"rad_per_s_per_mps2", 1.0, "(rad/s)/(m/s^2)"}},
        Shape::kMatrix,
        Range::kAny}},
      {Field::kGSensSigma,
       {"g_sensitivity_sigma",
        {{"dph_per_g", kDegPerHourPerG, "(deg/h)/g"},
         {"rad_per_s_per_mps2", 1.0, "(rad/s)/(m/s^2)"}},
        Shape::kScalar,
        Range::kNonNegative}},
      {Field::kQuant,
       {"quantization",
        {{"rad", 1.0, "rad per LSB"}, {"urad", kMicroRad, "urad per LSB"}},
        Shape::kScalar,
        Range::kNonNegative}},
  };
  return specs;
}

std::string key_name(const KeySpec& k, const Spelling& s) {
  return std::string(k.base) + "_" + s.suffix;
}

std::string spellings_text(const KeySpec& k) {
  std::string out;
  for (const Spelling& s : k.spellings) {
    if (!out.empty()) out += ", ";
    out += fmt::format("{} ({})", key_name(k, s), s.unit);
  }
  return out;
}

/// A value read from the table, in SI, with the key it came from (for messages).
struct Read {
  std::string key;
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  // kMatrix*: the matrix
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();  // kVector / kScalar (all three = scalar)
};

void check_range(const TomlTable& t, const std::string& key, double v, Range range,
                 const char* unit) {
  if (!std::isfinite(v)) t.fail(key, fmt::format("value must be finite ({})", unit));
  if (range == Range::kNonNegative && v < 0.0) {
    t.fail(key, fmt::format("value {} must be >= 0 ({})", v, unit));
  }
  if (range == Range::kPositive && v <= 0.0) {
    t.fail(key, fmt::format("value {} must be > 0 ({})", v, unit));
  }
}

std::optional<Read> read_key(const TomlTable& t, const KeySpec& k) {
  const Spelling* found = nullptr;
  std::string key;
  for (const Spelling& s : k.spellings) {
    const std::string name = key_name(k, s);
    if (!t.has(name)) continue;
    if (found) {
      t.fail(name, fmt::format("'{}' is also given; give this quantity in only one unit", key));
    }
    found = &s;
    key = name;
  }
  if (!found) return std::nullopt;

  Read r;
  r.key = key;
  const std::string want_vector =
      fmt::format("expected a number or an array of 3 numbers (x, y, z) in {}", found->unit);
  if (k.shape == Shape::kVector || k.shape == Shape::kScalar) {
    std::optional<double> scalar;
    try {
      scalar = t.find_double(key);
    } catch (const ConfigError&) {
      if (k.shape == Shape::kScalar) t.fail(key, fmt::format("expected a number in {}", found->unit));
    }
    if (scalar) {
      check_range(t, key, *scalar, k.range, found->unit);
      r.vector = Eigen::Vector3d::Constant(*scalar * found->to_si);
      return r;
    }
    std::vector<double> a;
    try {
      a = t.get_double_array(key);
    } catch (const ConfigError&) {
      t.fail(key, want_vector);
    }
    if (a.size() != 3) t.fail(key, fmt::format("{}; got {} numbers", want_vector, a.size()));
    for (int i = 0; i < 3; ++i) {
      check_range(t, key, a[i], k.range, found->unit);
      r.vector[i] = a[i] * found->to_si;
    }
    return r;
  }

  const std::string want_matrix =
      fmt::format("expected an array of 9 numbers (row-major 3x3) in {}", found->unit);
  std::vector<double> a;
  try {
    a = t.get_double_array(key);
  } catch (const ConfigError&) {
    t.fail(key, want_matrix);
  }
  if (a.size() != 9) t.fail(key, fmt::format("{}; got {} numbers", want_matrix, a.size()));
  for (int i = 0; i < 9; ++i) {
    check_range(t, key, a[i], k.range, found->unit);
    r.matrix(i / 3, i % 3) = a[i] * found->to_si;
  }
  if (k.shape == Shape::kMatrixZeroDiag && (a[0] != 0.0 || a[4] != 0.0 || a[8] != 0.0)) {
    t.fail(key, fmt::format("diagonal elements (positions 1, 5, 9) must be 0 ({}); scale-factor "
                            "errors belong in scale_factor_ppm",
                            found->unit));
  }
  return r;
}

/// Reject keys that no spec accepts, with a hint when only the unit suffix is wrong.
void reject_unknown_keys(const TomlTable& t, const std::vector<FieldSpec>& specs) {
  std::set<std::string> known;
  for (const FieldSpec& f : specs) {
    for (const Spelling& s : f.key.spellings) known.insert(key_name(f.key, s));
  }
  for (const std::string& key : t.keys()) {
    if (known.count(key)) continue;
    // Longest matching base, so "bias_instability_sigma_x" is not reported as "bias_...".
    const KeySpec* best = nullptr;
    std::size_t best_len = 0;
    for (const FieldSpec& f : specs) {
      const std::string base = std::string(f.key.base) + "_";
      if (key.rfind(base, 0) == 0 && base.size() > best_len) {
        best = &f.key;
        best_len = base.size();
      }
    }
    if (best) {
      t.fail(key, fmt::format("unknown key (unit suffix not recognised); use one of: {}",
                              spellings_text(*best)));
    }
    std::string all;
    for (const FieldSpec& f : specs) {
      if (!all.empty()) all += "; ";
      all += spellings_text(f.key);
    }
    t.fail(key, fmt::format("unknown key; known keys (unit): {}", all));
  }
}

void parse_sensor(const TomlTable& t, const std::vector<FieldSpec>& specs,
                  InertialSensorErrors& e, ImuErrorModel* model_for_gyro) {
  reject_unknown_keys(t, specs);
  std::optional<Read> gm_sigma_read;
  bool tau_given = false;
  for (const FieldSpec& f : specs) {
    const std::optional<Read> r = read_key(t, f.key);
    if (!r) continue;
    switch (f.field) {
      case Field::kFixedBias: e.fixed_bias = r->vector; break;
      case Field::kTurnOn: e.turn_on_bias_sigma = r->vector; break;
      case Field::kWhite: e.white_noise_density = r->vector; break;
      case Field::kGmSigma:
        e.gauss_markov_sigma = r->vector;
        gm_sigma_read = r;
        break;
      case Field::kGmTau:
        e.gauss_markov_tau = r->vector;
        tau_given = true;
        break;
      case Field::kBiasRw: e.bias_random_walk = r->vector; break;
      case Field::kScale: e.scale_factor = r->vector; break;
      case Field::kScaleSigma: e.scale_factor_sigma = r->vector; break;
      case Field::kMisalign: e.misalignment = r->matrix; break;
      case Field::kMisalignSigma: e.misalignment_sigma = r->vector[0]; break;
      case Field::kQuant: e.quantization = r->vector[0]; break;
      case Field::kGSens: model_for_gyro->gyro_g_sensitivity = r->matrix; break;
      case Field::kGSensSigma: model_for_gyro->gyro_g_sensitivity_sigma = r->vector[0]; break;
    }
  }
  // A Gauss-Markov sigma without its correlation time would silently use the default.
  if (gm_sigma_read && (gm_sigma_read->vector.array() > 0.0).any() && !tau_given) {
    t.fail(gm_sigma_read->key,
           "a Gauss-Markov sigma > 0 needs bias_instability_tau_s (s) or bias_instability_tau_h "
           "(h)");
  }
  t.finish();
}

std::string toml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default: out += c;
    }
  }
  return out;
}

// 15 significant digits: hides the last-bit noise of SI -> human conversion (3.5 deg/h, not
// 3.4999999999999996) and still round-trips to ~1e-15 relative.
std::string number(double v) { return fmt::format("{:.15g}", v); }

void format_sensor(std::string& out, const std::vector<FieldSpec>& specs,
                   const InertialSensorErrors& e, const ImuErrorModel& model) {
  for (const FieldSpec& f : specs) {
    const Spelling& s = f.key.spellings.front();
    const std::string key = key_name(f.key, s);
    auto vec = [&](const Eigen::Vector3d& v) {
      const Eigen::Vector3d h = v / s.to_si;
      if (h[0] == h[1] && h[1] == h[2]) {
        out += fmt::format("{} = {}\n", key, number(h[0]));
      } else {
        out += fmt::format("{} = [{}, {}, {}]\n", key, number(h[0]), number(h[1]), number(h[2]));
      }
    };
    auto mat = [&](const Eigen::Matrix3d& m) {
      if (m.isZero(0.0)) return;  // absent = zero; keeps files short
      std::string items;
      for (int i = 0; i < 9; ++i) {
        if (i) items += ", ";
        items += number(m(i / 3, i % 3) / s.to_si);
      }
      out += fmt::format("{} = [{}]\n", key, items);
    };
    auto scalar = [&](double v) { out += fmt::format("{} = {}\n", key, number(v / s.to_si)); };
    switch (f.field) {
      case Field::kFixedBias: vec(e.fixed_bias); break;
      case Field::kTurnOn: vec(e.turn_on_bias_sigma); break;
      case Field::kWhite: vec(e.white_noise_density); break;
      case Field::kGmSigma: vec(e.gauss_markov_sigma); break;
      case Field::kGmTau: vec(e.gauss_markov_tau); break;
      case Field::kBiasRw: vec(e.bias_random_walk); break;
      case Field::kScale: vec(e.scale_factor); break;
      case Field::kScaleSigma: vec(e.scale_factor_sigma); break;
      case Field::kMisalign: mat(e.misalignment); break;
      case Field::kMisalignSigma: scalar(e.misalignment_sigma); break;
      case Field::kQuant: scalar(e.quantization); break;
      case Field::kGSens: mat(model.gyro_g_sensitivity); break;
      case Field::kGSensSigma: scalar(model.gyro_g_sensitivity_sigma); break;
    }
  }
}

const detail::BuiltinImuGrade& find_builtin(const std::string& name) {
  std::string known;
  for (const detail::BuiltinImuGrade& g : detail::builtin_imu_grades()) {
    if (name == g.name) return g;
    known += known.empty() ? "" : ", ";
    known += g.name;
  }
  throw std::invalid_argument(
      fmt::format("unknown IMU grade '{}'; known grades: {}", name, known));
}

}  // namespace

ImuGrade parse_imu_grade_info(const TomlTable& table) {
  ImuGrade g;
  g.name = table.get_string("name");
  g.provenance = table.get_string("provenance", "");
  if (const std::optional<TomlTable> a = table.find_table("accel")) {
    parse_sensor(*a, accel_specs(), g.model.accel, nullptr);
  }
  if (const std::optional<TomlTable> gy = table.find_table("gyro")) {
    parse_sensor(*gy, gyro_specs(), g.model.gyro, &g.model);
  }
  table.finish();
  // Key-level checks above cover every range; this is the backstop for the struct invariants.
  if (const std::optional<std::string> m = g.model.validate()) {
    table.fail("name", "invalid IMU grade: " + *m);
  }
  return g;
}

ImuErrorModel parse_imu_grade(const TomlTable& table) { return parse_imu_grade_info(table).model; }

ImuErrorModel load_imu_grade_file(const std::string& path) {
  return parse_imu_grade(TomlTable::parse_file(path));
}

std::string format_imu_grade(const ImuErrorModel& model, const std::string& name,
                             const std::string& provenance) {
  if (const std::optional<std::string> m = model.validate()) {
    throw std::invalid_argument("format_imu_grade: " + *m);
  }
  std::string out;
  out += fmt::format("name = \"{}\"\n", toml_escape(name));
  out += fmt::format("provenance = \"{}\"\n", toml_escape(provenance));
  out += "\n[accel]\n";
  format_sensor(out, accel_specs(), model.accel, model);
  out += "\n[gyro]\n";
  format_sensor(out, gyro_specs(), model.gyro, model);
  return out;
}

std::vector<std::string> imu_grade_names() {
  std::vector<std::string> out;
  for (const detail::BuiltinImuGrade& g : detail::builtin_imu_grades()) out.emplace_back(g.name);
  return out;
}

std::string imu_grade_text(const std::string& name) { return find_builtin(name).text; }

ImuGrade imu_grade_info(const std::string& name) {
  const detail::BuiltinImuGrade& b = find_builtin(name);
  ImuGrade g = parse_imu_grade_info(
      TomlTable::parse_string(b.text, fmt::format("<built-in IMU grade {}>", b.name)));
  if (g.name != b.name) {
    throw std::logic_error(fmt::format("built-in IMU grade '{}' has name '{}'", b.name, g.name));
  }
  return g;
}

ImuErrorModel imu_grade(const std::string& name) { return imu_grade_info(name).model; }

}  // namespace navmc
