#include "navmc/gnss/rinex_common.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace navmc {

namespace {

std::string compose(const std::string& file, int line, const std::string& field, const std::string& msg) {
  std::string s = file;
  if (line > 0) {
    s += ':';
    s += std::to_string(line);
  }
  s += ": ";
  if (!field.empty()) {
    s += field;
    s += ": ";
  }
  s += msg;
  return s;
}

// Howard Hinnant's days_from_civil / civil_from_days (proleptic Gregorian, days since 1970-01-01).
long long days_from_civil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

void civil_from_days(long long z, int& y, int& m, int& d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(static_cast<long long>(yoe) + era * 400 + (m <= 2));
}

const long long kGpsEpochDays = days_from_civil(1980, 1, 6);

// Every header label of RINEX 3.04 observation and navigation files (Tables A2, A5).
constexpr std::array<const char*, 39> kKnownLabels = {
    "RINEX VERSION / TYPE", "PGM / RUN BY / DATE",  "COMMENT",              "MARKER NAME",
    "MARKER NUMBER",        "MARKER TYPE",          "OBSERVER / AGENCY",    "REC # / TYPE / VERS",
    "ANT # / TYPE",         "APPROX POSITION XYZ",  "ANTENNA: DELTA H/E/N", "ANTENNA: DELTA X/Y/Z",
    "ANTENNA: PHASECENTER", "ANTENNA: B.SIGHT XYZ", "ANTENNA: ZERODIR AZI", "ANTENNA: ZERODIR XYZ",
    "CENTER OF MASS: XYZ",  "SYS / # / OBS TYPES",  "SIGNAL STRENGTH UNIT", "INTERVAL",
    "TIME OF FIRST OBS",    "TIME OF LAST OBS",     "RCV CLOCK OFFS APPL",  "SYS / DCBS APPLIED",
    "SYS / PCVS APPLIED",   "SYS / SCALE FACTOR",   "SYS / PHASE SHIFT",    "GLONASS SLOT / FRQ #",
    "GLONASS COD/PHS/BIS",  "LEAP SECONDS",         "# OF SATELLITES",      "PRN / # OF OBS",
    "IONOSPHERIC CORR",     "TIME SYSTEM CORR",     "DOI",                  "LICENSE OF USE",
    "STATION INFORMATION",  "MERGED FILE",          "END OF HEADER"};

}  // namespace

RinexError::RinexError(const std::string& file, int line, const std::string& field,
                       const std::string& message)
    : ConfigError(compose(file, line, field, message)), file_(file), line_(line), field_(field) {}

GpsTime add_seconds(const GpsTime& t, double dt) {
  GpsTime r = t;
  r.tow += dt;
  const double w = std::floor(r.tow / kSecondsPerWeek);
  r.week += static_cast<int>(w);
  r.tow -= w * kSecondsPerWeek;
  if (r.tow >= kSecondsPerWeek) {  // rounding right below a week boundary
    r.tow -= kSecondsPerWeek;
    ++r.week;
  }
  return r;
}

CivilTime to_civil(const GpsTime& t) {
  // Integer 1e-7 s ticks since the start of the week: exact field arithmetic afterwards.
  auto ticks = static_cast<std::int64_t>(std::llround(t.tow * 1e7));
  long long week = t.week;
  constexpr std::int64_t kTicksPerDay = 86400LL * 10000000LL;
  constexpr std::int64_t kTicksPerWeek = 7 * kTicksPerDay;
  if (ticks >= kTicksPerWeek) {
    ticks -= kTicksPerWeek;
    ++week;
  }
  if (ticks < 0) {
    ticks += kTicksPerWeek;
    --week;
  }
  const long long days = week * 7 + ticks / kTicksPerDay;
  std::int64_t rem = ticks % kTicksPerDay;
  CivilTime c;
  civil_from_days(kGpsEpochDays + days, c.year, c.month, c.day);
  c.hour = static_cast<int>(rem / (3600LL * 10000000LL));
  rem -= static_cast<std::int64_t>(c.hour) * 3600LL * 10000000LL;
  c.minute = static_cast<int>(rem / (60LL * 10000000LL));
  rem -= static_cast<std::int64_t>(c.minute) * 60LL * 10000000LL;
  c.second = static_cast<double>(rem) * 1e-7;
  return c;
}

GpsTime from_civil(const CivilTime& c) {
  const long long days = days_from_civil(c.year, static_cast<unsigned>(c.month), static_cast<unsigned>(c.day)) -
                         kGpsEpochDays;
  if (days < 0) throw std::invalid_argument("date before the GPS epoch 1980-01-06");
  GpsTime t;
  t.week = static_cast<int>(days / 7);
  t.tow = static_cast<double>(days % 7) * 86400.0 + c.hour * 3600.0 + c.minute * 60.0 + c.second;
  return add_seconds(t, 0.0);
}

namespace rinex_detail {

std::string_view columns(std::string_view text, int col, int width) {
  const auto start = static_cast<std::size_t>(col - 1);
  if (start >= text.size()) return {};
  return text.substr(start, static_cast<std::size_t>(width));
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

namespace {
std::string where_cols(const std::string& field, int col, int width) {
  return field + " (columns " + std::to_string(col) + "-" + std::to_string(col + width - 1) + ")";
}
}  // namespace

double number_field(const Line& line, int col, int width, const std::string& file,
                    const std::string& field, bool required, double fallback) {
  const std::string_view raw = trim(columns(line.text, col, width));
  if (raw.empty()) {
    if (!required) return fallback;
    throw RinexError(file, line.number, where_cols(field, col, width), "missing value (blank field)");
  }
  std::string s(raw);
  for (char& ch : s) {
    if (ch == 'D' || ch == 'd') ch = 'E';
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) {
    throw RinexError(file, line.number, where_cols(field, col, width),
                     "'" + std::string(raw) + "' is not a number");
  }
  return v;
}

int integer_field(const Line& line, int col, int width, const std::string& file,
                  const std::string& field, bool required, int fallback) {
  const std::string_view raw = trim(columns(line.text, col, width));
  if (raw.empty()) {
    if (!required) return fallback;
    throw RinexError(file, line.number, where_cols(field, col, width), "missing value (blank field)");
  }
  const std::string s(raw);
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || v < -2147483647L || v > 2147483647L) {
    throw RinexError(file, line.number, where_cols(field, col, width),
                     "'" + s + "' is not an integer");
  }
  return static_cast<int>(v);
}

std::string d19(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%19.12E", v);
  return buf;
}

std::string header_line(std::string_view content, std::string_view label) {
  std::string s(content.substr(0, 60));
  s.resize(60, ' ');
  s += label;
  return s;
}

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  int n = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view l = text.substr(pos, eol - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back({l, ++n});
    pos = eol + 1;
  }
  return lines;
}

VersionType parse_version_line(const Line& line, const std::string& file) {
  const std::string label(trim(columns(line.text, 61, 20)));
  if (columns(line.text, 61, 20).substr(0, 20) != "RINEX VERSION / TYPE") {
    (void)header_label(line, file);  // reports a misaligned label with its column
    throw RinexError(file, line.number, "RINEX VERSION / TYPE",
                     "the first header line must be RINEX VERSION / TYPE (label at column 61), found '" +
                         label + "'");
  }
  VersionType v;
  v.version = number_field(line, 1, 9, file, "RINEX VERSION / TYPE: version");
  if (!(v.version >= 3.0 && v.version < 4.0)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v.version);
    throw RinexError(file, line.number, "RINEX VERSION / TYPE: version (columns 1-9)",
                     std::string("unsupported RINEX version ") + buf +
                         " (navmc reads RINEX 3.00-3.05 only)");
  }
  const std::string_view ft = columns(line.text, 21, 1);
  const std::string_view sys = columns(line.text, 41, 1);
  v.file_type = ft.empty() ? ' ' : ft.front();
  v.system = sys.empty() ? ' ' : sys.front();
  return v;
}

std::string header_label(const Line& line, const std::string& file) {
  // Only trailing blanks are dropped: a label must start exactly at column 61 (RINEX A20 field).
  std::string label(columns(line.text, 61, 20));
  while (!label.empty() && (label.back() == ' ' || label.back() == '\r')) label.pop_back();
  for (const char* known : kKnownLabels) {
    if (label == known) return label;
  }
  for (const char* known : kKnownLabels) {
    const std::size_t p = line.text.find(known);
    if (p != std::string_view::npos && p != 60) {
      throw RinexError(file, line.number, std::string("header label '") + known + "'",
                       "starts at column " + std::to_string(p + 1) + ", must start at column 61");
    }
  }
  if (label.empty()) {
    throw RinexError(file, line.number, "header label (columns 61-80)",
                     "missing: every header line needs a label at column 61");
  }
  return label;  // unknown but well-placed label: ignored by the readers (forward compatible)
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RinexError(path, 0, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rinex_detail

}  // namespace navmc
