#include "navmc/gnss/almanac.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/units.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace navmc {

namespace {

constexpr double kSemicircle = units::kPi;  // semicircles -> rad
constexpr double kSemInclinationRef = 0.30;  // semicircles, IS-GPS-200 Table 30-III

[[noreturn]] void fail_at(const std::string& file, int line, const std::string& what) {
  throw ConfigError(file + ":" + std::to_string(line) + ": " + what);
}

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(out);
}

bool parse_int(const std::string& text, int& out) {
  double v = 0.0;
  if (!parse_double(text, v) || v != std::floor(v) || std::abs(v) > 1e9) return false;
  out = static_cast<int>(v);
  return true;
}

std::vector<std::pair<int, std::string>> split_lines(std::string_view text) {
  std::vector<std::pair<int, std::string>> lines;
  int number = 1;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.emplace_back(number, std::move(line));
    ++number;
    if (end == text.size()) break;
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream is(line);
  std::vector<std::string> out;
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

void check_elements(const OrbitElements& el, const std::string& file, int line) {
  if (el.prn < 1 || el.prn > 63) fail_at(file, line, "PRN " + std::to_string(el.prn) + " outside 1..63");
  if (!(el.e >= 0.0 && el.e < 0.1)) fail_at(file, line, "eccentricity outside [0, 0.1)");
  if (!(el.sqrt_a > 4000.0 && el.sqrt_a < 7000.0)) {
    fail_at(file, line, "SQRT(A) outside 4000..7000 m^0.5 (not a GPS orbit)");
  }
  if (!(el.i0 > 0.5 && el.i0 < 1.5)) fail_at(file, line, "inclination outside 0.5..1.5 rad");
  if (!(el.t_ref.tow >= 0.0 && el.t_ref.tow < kSecondsPerWeek)) {
    fail_at(file, line, "time of applicability outside [0, 604800) s");
  }
}

void finish_constellation(Constellation& c, const std::string& file) {
  std::sort(c.satellites.begin(), c.satellites.end(),
            [](const OrbitElements& a, const OrbitElements& b) { return a.prn < b.prn; });
  if (c.satellites.empty()) throw ConfigError(file + ": no satellites in almanac");
}

}  // namespace

int resolve_week_rollover(int week_mod_1024, int reference_week) {
  const int base = week_mod_1024 % 1024;
  const double cycles = std::round(static_cast<double>(reference_week - base) / 1024.0);
  return base + 1024 * static_cast<int>(cycles);
}

Constellation parse_yuma(std::string_view text, const std::string& file, int reference_week) {
  enum Field { kId, kHealth, kEcc, kToa, kIncl, kOmegaDot, kSqrtA, kOmega0, kOmega, kM0, kAf0,
               kAf1, kWeek, kNumFields };
  // Label prefixes, lower case with single spaces ("Right Ascen at TOA" variant accepted).
  static const char* const kLabels[kNumFields] = {
      "id", "health", "eccentricity", "time of applicability", "orbital inclination",
      "rate of right ascen", "sqrt(a)", "right ascen at", "argument of perigee", "mean anom",
      "af0", "af1", "week"};

  Constellation c;
  c.name = file;
  double values[kNumFields] = {};
  int seen_line[kNumFields] = {};
  int block_line = 0;
  std::set<int> prns;

  auto finish_block = [&]() {
    if (block_line == 0) return;
    for (int f = 0; f < kNumFields; ++f) {
      if (seen_line[f] == 0) {
        fail_at(file, block_line, std::string("satellite block lacks field '") + kLabels[f] + "'");
      }
    }
    OrbitElements el;
    el.prn = static_cast<int>(values[kId]);
    el.healthy = values[kHealth] == 0.0;
    el.e = values[kEcc];
    el.t_ref = GpsTime{resolve_week_rollover(static_cast<int>(values[kWeek]), reference_week),
                       values[kToa]};
    el.i0 = values[kIncl];
    el.Omega_dot = values[kOmegaDot];
    el.sqrt_a = values[kSqrtA];
    el.Omega0 = values[kOmega0];
    el.omega = values[kOmega];
    el.M0 = values[kM0];
    el.af0 = values[kAf0];
    el.af1 = values[kAf1];
    check_elements(el, file, seen_line[kId]);
    if (!prns.insert(el.prn).second) {
      fail_at(file, seen_line[kId], "duplicate PRN " + std::to_string(el.prn));
    }
    c.satellites.push_back(el);
    std::fill(std::begin(seen_line), std::end(seen_line), 0);
    block_line = 0;
  };

  for (const auto& [number, raw] : split_lines(text)) {
    const std::string line = trim(raw);
    if (line.empty()) continue;
    if (line.front() == '*') {
      finish_block();
      block_line = number;
      continue;
    }
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) fail_at(file, number, "expected 'label: value', got '" + line + "'");
    if (block_line == 0) fail_at(file, number, "field before the first '****' satellite header");
    std::string label;
    for (char ch : trim(std::string_view(line).substr(0, colon))) {
      const char lc = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (std::isspace(static_cast<unsigned char>(lc))) {
        if (!label.empty() && label.back() != ' ') label.push_back(' ');
      } else {
        label.push_back(lc);
      }
    }
    const std::string value_text = trim(std::string_view(line).substr(colon + 1));
    int field = -1;
    for (int f = 0; f < kNumFields; ++f) {
      const std::string prefix = kLabels[f];
      const bool exact_needed = (f == kId || f == kWeek || f == kAf0 || f == kAf1);
      const bool match = exact_needed ? (label == prefix || label.rfind(prefix + " ", 0) == 0 ||
                                         label.rfind(prefix + "(", 0) == 0)
                                      : label.rfind(prefix, 0) == 0;
      if (match) {
        field = f;
        break;
      }
    }
    if (field < 0) fail_at(file, number, "unknown YUMA label '" + label + "'");
    if (seen_line[field] != 0) fail_at(file, number, "repeated field '" + label + "'");
    double v = 0.0;
    if (!parse_double(value_text, v)) {
      fail_at(file, number, "cannot parse value '" + value_text + "' of '" + label + "'");
    }
    if ((field == kId || field == kHealth || field == kWeek) && v != std::floor(v)) {
      fail_at(file, number, "'" + label + "' must be an integer, got '" + value_text + "'");
    }
    values[field] = v;
    seen_line[field] = number;
  }
  finish_block();
  finish_constellation(c, file);
  return c;
}

Constellation parse_sem(std::string_view text, const std::string& file, int reference_week) {
  std::vector<std::pair<int, std::string>> lines;
  for (auto& l : split_lines(text)) {
    if (!trim(l.second).empty()) lines.push_back(std::move(l));
  }
  std::size_t pos = 0;
  const int last_line = static_cast<int>(split_lines(text).size());
  auto next = [&](std::size_t n_tokens, const char* what) -> std::pair<int, std::vector<std::string>> {
    if (pos >= lines.size()) fail_at(file, last_line, std::string("unexpected end of file, expected ") + what);
    const auto& [number, line] = lines[pos++];
    std::vector<std::string> t = tokens(line);
    if (t.size() < n_tokens) {
      fail_at(file, number, std::string("expected ") + what + " (" + std::to_string(n_tokens) +
                                " values), got '" + trim(line) + "'");
    }
    return {number, t};
  };
  auto num = [&](const std::pair<int, std::vector<std::string>>& l, std::size_t i, const char* what) {
    double v = 0.0;
    if (!parse_double(l.second[i], v)) {
      fail_at(file, l.first, std::string("cannot parse ") + what + " '" + l.second[i] + "'");
    }
    return v;
  };
  auto integer = [&](const std::pair<int, std::vector<std::string>>& l, std::size_t i, const char* what) {
    int v = 0;
    if (!parse_int(l.second[i], v)) {
      fail_at(file, l.first, std::string("cannot parse integer ") + what + " '" + l.second[i] + "'");
    }
    return v;
  };

  const auto header = next(1, "record count and title");
  const int n_records = integer(header, 0, "record count");
  if (n_records < 1 || n_records > 63) fail_at(file, header.first, "record count outside 1..63");
  const auto wk = next(2, "week and time of applicability");
  const int week = resolve_week_rollover(integer(wk, 0, "week"), reference_week);
  const double toa = num(wk, 1, "time of applicability");

  Constellation c;
  c.name = file;
  std::set<int> prns;
  for (int r = 0; r < n_records; ++r) {
    const auto l_prn = next(1, "PRN");
    next(1, "SVN");
    next(1, "URA index");
    const auto l1 = next(3, "eccentricity, inclination offset, rate of right ascension");
    const auto l2 = next(3, "SQRT(A), right ascension at week, argument of perigee");
    const auto l3 = next(3, "mean anomaly, af0, af1");
    const auto l_health = next(1, "health");
    next(1, "satellite configuration");
    OrbitElements el;
    el.prn = integer(l_prn, 0, "PRN");
    el.healthy = integer(l_health, 0, "health") == 0;
    el.t_ref = GpsTime{week, toa};
    el.e = num(l1, 0, "eccentricity");
    el.i0 = (kSemInclinationRef + num(l1, 1, "inclination offset")) * kSemicircle;
    el.Omega_dot = num(l1, 2, "rate of right ascension") * kSemicircle;
    el.sqrt_a = num(l2, 0, "SQRT(A)");
    el.Omega0 = num(l2, 1, "right ascension at week") * kSemicircle;
    el.omega = num(l2, 2, "argument of perigee") * kSemicircle;
    el.M0 = num(l3, 0, "mean anomaly") * kSemicircle;
    el.af0 = num(l3, 1, "af0");
    el.af1 = num(l3, 2, "af1");
    check_elements(el, file, l_prn.first);
    if (!prns.insert(el.prn).second) fail_at(file, l_prn.first, "duplicate PRN " + std::to_string(el.prn));
    c.satellites.push_back(el);
  }
  if (pos < lines.size()) {
    fail_at(file, lines[pos].first, "content after the " + std::to_string(n_records) +
                                        " records announced on line " + std::to_string(header.first));
  }
  finish_constellation(c, file);
  return c;
}

Constellation read_almanac_file(const std::string& path, const std::string& format,
                                int reference_week) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open almanac file");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::string fmt = format;
  if (fmt == "auto") {
    auto ends_with = [&](const char* suffix) {
      const std::string s(suffix);
      return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
    };
    fmt = (ends_with(".al3") || ends_with(".sem")) ? "sem" : "yuma";
  }
  if (fmt == "yuma") return parse_yuma(text, path, reference_week);
  if (fmt == "sem") return parse_sem(text, path, reference_week);
  throw std::invalid_argument("almanac format must be 'yuma', 'sem' or 'auto', got '" + format + "'");
}

}  // namespace navmc
