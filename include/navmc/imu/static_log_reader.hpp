#pragma once
/// @file
/// Streaming reader of a static IMU log (CSV) for `navmc characterize`.
///
/// Format (one sample per line, comma separated, optional spaces around fields):
///   - Lines that are empty or start with '#' are ignored anywhere in the file.
///   - The first non-comment line may be a header naming the columns; it is recognised as a
///     header when its first field does not parse as a number. Column names carry the unit:
///       time            time_s                                  (optional if a rate is given)
///       gyro rate       gyro_{x,y,z}_dps | _deg_per_s | _radps | _rad_per_s
///       angle incr.     dtheta_{x,y,z}_rad | _deg
///       specific force  accel_{x,y,z}_mps2 | _g
///       velocity incr.  dv_{x,y,z}_mps
///     Columns may come in any order; all three axes of a sensor must use the same unit; any
///     other column name is an error (the message lists the accepted names).
///   - Without a header the columns are: time, gyro x y z, accel x y z, in the units given by
///     StaticLogOptions::gyro_unit and accel_unit (required then).
///   - g means the standard gravity g0 = 9.80665 m/s^2.
/// Example:
///   time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2
///   0.00,0.0012,-0.0031,0.0040,0.013,-0.021,9.806
///
/// Samples are returned in SI rate units (omega_ib_b in rad/s, f_ib_b in m/s^2, body axes of the
/// sensor); increments are divided by the nominal period 1/rate, which is the average rate over
/// the interval and what the Allan deviation needs. The nominal rate is StaticLogOptions::rate_hz
/// or, if absent, 1 / median of the first (up to) kRateProbeSamples time differences.
///
/// Malformed lines (wrong number of fields, a field that is not a finite number, time not
/// increasing) throw ConfigError "file:line: message" and stop the read, unless skip_bad_lines
/// is set, in which case they are counted (StaticLogStats::bad_lines) and the first few line
/// numbers kept. Time steps that differ from the nominal period by more than 50 % are counted as
/// gaps (the samples are still used: the analysis assumes a uniform rate).
///
/// Memory: the reader holds one line and, until the rate is known, at most kRateProbeSamples
/// parsed samples; the file is never loaded whole.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace navmc {

/// Unit of the gyro columns.
enum class GyroColumnUnit { kDegPerS, kRadPerS, kAngleIncrementRad, kAngleIncrementDeg };
/// Unit of the accelerometer columns.
enum class AccelColumnUnit { kMps2, kG, kVelocityIncrementMps };

/// Parse a unit spelling as used in column suffixes and on the command line
/// ("dps", "deg_per_s", "radps", "rad_per_s", "rad" (increment), "deg" (increment)).
/// @return nullopt if unknown.
std::optional<GyroColumnUnit> parse_gyro_column_unit(const std::string& spelling);
/// "mps2", "g", "mps" (velocity increment). @return nullopt if unknown.
std::optional<AccelColumnUnit> parse_accel_column_unit(const std::string& spelling);

/// How to read a static log.
struct StaticLogOptions {
  /// Nominal sampling rate (Hz), > 0; if absent it is estimated from the time column.
  std::optional<double> rate_hz;
  /// Units of headerless files; with a header, if set they must agree with the header.
  std::optional<GyroColumnUnit> gyro_unit;
  std::optional<AccelColumnUnit> accel_unit;
  /// Skip and count malformed lines instead of stopping at the first one.
  bool skip_bad_lines = false;

  /// nullopt if valid, else a message naming the field and unit.
  std::optional<std::string> validate() const;
};

/// One sample in SI rate units.
struct StaticSample {
  double t = 0.0;                                        ///< time (s); k / rate without time column
  Eigen::Vector3d omega_ib_b = Eigen::Vector3d::Zero();  ///< angular rate (rad/s)
  Eigen::Vector3d f_ib_b = Eigen::Vector3d::Zero();      ///< specific force (m/s^2)
};

/// What the reader saw.
struct StaticLogStats {
  std::uint64_t lines = 0;        ///< physical lines read so far
  std::uint64_t bytes = 0;        ///< bytes consumed so far (for progress)
  std::uint64_t samples = 0;      ///< samples returned
  std::uint64_t bad_lines = 0;    ///< malformed lines skipped (skip_bad_lines only)
  std::vector<std::uint64_t> first_bad_lines;  ///< line numbers of the first (up to 10) skipped
  std::string first_bad_message;  ///< message of the first skipped line
  std::uint64_t time_gaps = 0;    ///< steps differing from 1/rate by > 50 %
  double rate_hz = 0.0;           ///< nominal rate in use (Hz)
  bool rate_from_time = false;    ///< true if rate_hz was estimated from the time column
  std::string columns;            ///< human description of the column layout
};

/// Streaming reader; see the file comment for the format.
class StaticLogReader {
 public:
  /// Maximum number of samples parsed ahead to estimate the rate.
  static constexpr std::size_t kRateProbeSamples = 1000;

  /// Opens `path`, reads the header and (if needed) probes the rate.
  /// @throws ConfigError (cannot open, bad header, bad options, malformed line, no rate).
  StaticLogReader(const std::string& path, const StaticLogOptions& options);

  /// Next sample; false at end of file. @throws ConfigError "path:line: ..." on a malformed
  /// line unless skipping.
  bool next(StaticSample& out);

  /// Nominal sampling rate (Hz).
  double rate_hz() const { return stats_.rate_hz; }
  /// Size of the file (bytes), 0 if unknown.
  std::uint64_t file_size() const { return file_size_; }
  const StaticLogStats& stats() const { return stats_; }

 private:
  struct Layout {
    int time = -1;                 // column index or -1
    std::array<int, 3> gyro{-1, -1, -1};
    std::array<int, 3> accel{-1, -1, -1};
    int columns = 0;
    GyroColumnUnit gyro_unit = GyroColumnUnit::kDegPerS;
    AccelColumnUnit accel_unit = AccelColumnUnit::kMps2;
  };
  struct Raw {
    double t = 0.0;
    std::array<double, 3> gyro{};
    std::array<double, 3> accel{};
  };
  bool read_raw(Raw& raw);  // false at EOF; handles bad lines
  bool parse_line(const std::string& line, Raw& raw, std::string& why) const;
  void parse_header(const std::string& line);
  void bad_line(const std::string& why);
  StaticSample to_sample(const Raw& raw);

  std::string path_;
  StaticLogOptions options_;
  std::ifstream in_;
  std::vector<char> buffer_;
  std::string line_;
  std::uint64_t file_size_ = 0;
  Layout layout_;
  StaticLogStats stats_;
  std::deque<Raw> pending_;  // samples parsed while probing the rate
  std::optional<double> last_t_;         // time of the last parsed line (monotonicity)
  std::optional<double> last_sample_t_;  // time of the last returned sample (gaps)
  double nominal_dt_ = 0.0;
};

}  // namespace navmc
