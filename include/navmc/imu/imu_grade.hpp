#pragma once
/// @file
/// IMU grade files and the built-in grade catalogue.
///
/// A grade is TOML text; the built-in grades are stored in that same format and go through the
/// same parser as users' files. Every key carries its unit in the name; for a quantity with
/// several accepted unit spellings exactly one may be given. Sensor-triad quantities accept a
/// number (all three axes) or an array of three numbers (x, y, z body axes); matrices are arrays
/// of nine numbers in row-major order. Every key is optional (absent = 0) except `name`.
///
///   name = "tactical"                          # required
///   provenance = "where the numbers come from"
///   [accel]
///   fixed_bias_ug | _mg | _mps2                             constant bias
///   turn_on_bias_sigma_ug | _mg | _mps2                     run-to-run bias 1-sigma (>= 0)
///   velocity_random_walk_ug_per_sqrt_hz | _mps_per_sqrt_h | _mps2_per_sqrt_hz   (>= 0)
///   bias_instability_sigma_ug | _mg | _mps2                 Gauss-Markov sigma (>= 0)
///   bias_instability_tau_s | _h                             GM correlation time (> 0; required
///                                                           when the GM sigma is > 0)
///   bias_random_walk_ug_per_sqrt_s | _ug_per_sqrt_h | _mps2_per_sqrt_s          (>= 0)
///   scale_factor_ppm                                        constant scale-factor error
///   scale_factor_sigma_ppm                                  per-run 1-sigma (>= 0)
///   misalignment_mrad | _arcsec                             9 numbers, zero diagonal
///   misalignment_sigma_mrad | _arcsec                       one number, per-run 1-sigma of each
///                                                           off-diagonal element (>= 0)
///   quantization_mps                                        velocity increment LSB (>= 0)
///   [gyro]
///   fixed_bias_dph | _deg_per_s | _rad_per_s
///   turn_on_bias_sigma_dph | _deg_per_s | _rad_per_s
///   angle_random_walk_deg_per_sqrt_h | _dph_per_sqrt_hz | _rad_per_sqrt_s
///   bias_instability_sigma_dph | _deg_per_s | _rad_per_s
///   bias_instability_tau_s | _h
///   bias_random_walk_dph_per_sqrt_h | _rad_per_s_per_sqrt_s
///   scale_factor_ppm, scale_factor_sigma_ppm
///   misalignment_mrad | _arcsec, misalignment_sigma_mrad | _arcsec
///   g_sensitivity_dph_per_g | _rad_per_s_per_mps2           9 numbers, G_g row-major
///   g_sensitivity_sigma_dph_per_g | _rad_per_s_per_mps2     one number, per element (>= 0)
///   quantization_rad | _urad                                angle increment LSB (>= 0)
/// Units: ug = 1e-6 g0, g0 = 9.80665 m/s^2; dph = deg/h; 1 (deg/h)/sqrt(Hz) = 1/60 deg/sqrt(h).

#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_error_model.hpp"

#include <string>
#include <vector>

namespace navmc {

/// A parsed grade: the model plus its name and provenance text.
struct ImuGrade {
  std::string name;        ///< grade name (TOML `name`)
  std::string provenance;  ///< where the numbers come from (TOML `provenance`)
  ImuErrorModel model;     ///< SI error model
};

/// Names of the built-in grades, in catalogue order.
std::vector<std::string> imu_grade_names();

/// Built-in grade `name` (model only).
/// @throws std::invalid_argument listing the known names if `name` is unknown.
ImuErrorModel imu_grade(const std::string& name);

/// Built-in grade `name` with its provenance. @throws std::invalid_argument as imu_grade().
ImuGrade imu_grade_info(const std::string& name);

/// TOML text of built-in grade `name` (as stored). @throws std::invalid_argument as imu_grade().
std::string imu_grade_text(const std::string& name);

/// Parse a grade table (the root of a grade file, or e.g. an [imu] table of a larger config).
/// Reads every key of `table` and rejects unknown ones.
/// @throws ConfigError naming the file, line, key and expected unit.
ImuGrade parse_imu_grade_info(const TomlTable& table);

/// parse_imu_grade_info(table).model.
ImuErrorModel parse_imu_grade(const TomlTable& table);

/// Load a grade file. @throws ConfigError (missing file, syntax, bad key or value).
ImuErrorModel load_imu_grade_file(const std::string& path);

/// Write `model` as grade-file TOML in human units, using the first unit spelling of each key
/// listed above, numbers to 15 significant digits; parse(format(m)) reproduces m to ~1e-15
/// relative.
std::string format_imu_grade(const ImuErrorModel& model, const std::string& name,
                             const std::string& provenance);

}  // namespace navmc
