#include "navmc/gnss/rinex_nav.hpp"

#include "navmc/gnss/rinex_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace navmc {

using rinex_detail::integer_field;
using rinex_detail::Line;
using rinex_detail::number_field;

namespace {

constexpr int kGpsRecordLines = 8;
// Fields of the seven BROADCAST ORBIT lines (RINEX 3.04 Table A8), columns 5, 24, 43, 62.
constexpr const char* kOrbitFields[7][4] = {
    {"IODE", "Crs", "Delta n", "M0"},
    {"Cuc", "e", "Cus", "sqrt(A)"},
    {"Toe", "Cic", "OMEGA0", "Cis"},
    {"i0", "Crc", "omega", "OMEGA DOT"},
    {"IDOT", "Codes on L2", "GPS week", "L2 P data flag"},
    {"SV accuracy", "SV health", "TGD", "IODC"},
    {"Transmission time", "Fit interval", "spare", "spare"},
};
// Blank allowed (value 0): flags and spares that real files sometimes leave empty.
constexpr bool kOptional[7][4] = {
    {false, false, false, false}, {false, false, false, false}, {false, false, false, false},
    {false, false, false, false}, {false, true, false, true},    {false, false, false, false},
    {false, true, true, true},
};

std::string orbit_field_name(int k, int f) {
  return "BROADCAST ORBIT-" + std::to_string(k) + " " + kOrbitFields[k - 1][f];
}

BroadcastEphemeris parse_gps_record(const std::vector<Line>& lines, std::size_t i, const std::string& file) {
  const Line& l0 = lines[i];
  if (i + kGpsRecordLines > lines.size()) {
    throw RinexError(file, lines.back().number, "GPS navigation record of G" + std::string(rinex_detail::columns(l0.text, 2, 2)),
                     "truncated: the record started at line " + std::to_string(l0.number) +
                         " needs 8 lines (SV/EPOCH/SV CLK + 7 BROADCAST ORBIT lines)");
  }
  BroadcastEphemeris e;
  e.prn = integer_field(l0, 2, 2, file, "SV/EPOCH/SV CLK satellite number");
  if (e.prn < 1 || e.prn > 63) {
    throw RinexError(file, l0.number, "SV/EPOCH/SV CLK satellite number (columns 2-3)",
                     "PRN " + std::to_string(e.prn) + " outside 1..63");
  }
  CivilTime c;
  c.year = integer_field(l0, 5, 4, file, "SV/EPOCH/SV CLK Toc year");
  c.month = integer_field(l0, 10, 2, file, "SV/EPOCH/SV CLK Toc month");
  c.day = integer_field(l0, 13, 2, file, "SV/EPOCH/SV CLK Toc day");
  c.hour = integer_field(l0, 16, 2, file, "SV/EPOCH/SV CLK Toc hour");
  c.minute = integer_field(l0, 19, 2, file, "SV/EPOCH/SV CLK Toc minute");
  c.second = integer_field(l0, 22, 2, file, "SV/EPOCH/SV CLK Toc second");
  if (c.year < 1980 || c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour > 23 ||
      c.minute > 59 || c.second > 60) {
    throw RinexError(file, l0.number, "SV/EPOCH/SV CLK Toc (columns 5-23)",
                     "invalid date " + std::string(rinex_detail::columns(l0.text, 5, 19)));
  }
  e.toc = from_civil(c);
  e.af0 = number_field(l0, 24, 19, file, "SV/EPOCH/SV CLK af0");
  e.af1 = number_field(l0, 43, 19, file, "SV/EPOCH/SV CLK af1");
  e.af2 = number_field(l0, 62, 19, file, "SV/EPOCH/SV CLK af2");
  double v[7][4];
  for (int k = 1; k <= 7; ++k) {
    const Line& l = lines[i + static_cast<std::size_t>(k)];
    if (!l.text.empty() && l.text.front() != ' ') {
      throw RinexError(file, l.number, "BROADCAST ORBIT-" + std::to_string(k),
                       "expected a continuation line (4 leading blanks) of the G" +
                           std::string(rinex_detail::columns(l0.text, 2, 2)) + " record started at line " +
                           std::to_string(l0.number) + ", found '" + std::string(l.text.substr(0, 3)) + "'");
    }
    for (int f = 0; f < 4; ++f) {
      v[k - 1][f] = number_field(l, 5 + 19 * f, 19, file, orbit_field_name(k, f), !kOptional[k - 1][f]);
    }
  }
  e.iode = static_cast<int>(std::lround(v[0][0]));
  e.crs = v[0][1];
  e.delta_n = v[0][2];
  e.m0 = v[0][3];
  e.cuc = v[1][0];
  e.e = v[1][1];
  e.cus = v[1][2];
  e.sqrt_a = v[1][3];
  e.cic = v[2][1];
  e.omega0 = v[2][2];
  e.cis = v[2][3];
  e.i0 = v[3][0];
  e.crc = v[3][1];
  e.omega = v[3][2];
  e.omega_dot = v[3][3];
  e.idot = v[4][0];
  e.codes_l2 = v[4][1];
  e.l2p_flag = v[4][3];
  e.sv_accuracy = v[5][0];
  e.health = static_cast<int>(std::lround(v[5][1]));
  e.tgd = v[5][2];
  e.iodc = static_cast<int>(std::lround(v[5][3]));
  e.transmission_time = v[6][0];
  e.fit_interval = v[6][1];

  const int line2 = lines[i + 2].number, line3 = lines[i + 3].number, line5 = lines[i + 5].number;
  if (!(e.e >= 0.0 && e.e < 1.0)) {
    throw RinexError(file, line2, orbit_field_name(2, 1) + " (columns 24-42)", "eccentricity must be in [0, 1)");
  }
  if (!(e.sqrt_a > 0.0)) {
    throw RinexError(file, line2, orbit_field_name(2, 3) + " (columns 62-80)", "sqrt(A) must be > 0 (m^0.5)");
  }
  if (!(v[2][0] >= 0.0 && v[2][0] < kSecondsPerWeek)) {
    throw RinexError(file, line3, orbit_field_name(3, 0) + " (columns 5-23)", "Toe must be in [0, 604800) (s of week)");
  }
  const double week = v[4][2];
  if (!(week >= 0.0 && week < 100000.0 && week == std::floor(week))) {
    throw RinexError(file, line5, orbit_field_name(5, 2) + " (columns 43-61)",
                     "GPS week must be a whole number >= 0 (continuous, no 1024 rollover)");
  }
  e.toe = GpsTime{static_cast<int>(week), v[2][0]};
  // The week field goes with Toe; a Toc in the neighbouring week is fine (RTKLIB adjweek()).
  return e;
}

std::string pad(std::string_view s, std::size_t n) {
  std::string r(s.substr(0, n));
  r.resize(n, ' ');
  return r;
}

}  // namespace

RinexNavData parse_rinex_nav(std::string_view text, const std::string& file) {
  const std::vector<Line> lines = rinex_detail::split_lines(text);
  if (lines.empty()) throw RinexError(file, 0, "", "empty file (no RINEX VERSION / TYPE line)");
  RinexNavData nav;
  const rinex_detail::VersionType vt = rinex_detail::parse_version_line(lines[0], file);
  nav.header.version = vt.version;
  if (vt.file_type != 'N') {
    throw RinexError(file, 1, "RINEX VERSION / TYPE: file type (column 21)",
                     std::string("is '") + vt.file_type + "', expected 'N' (navigation data)");
  }
  if (vt.system != 'G' && vt.system != 'M') {
    throw RinexError(file, 1, "RINEX VERSION / TYPE: satellite system (column 41)",
                     std::string("is '") + vt.system + "': navmc reads GPS ('G') or mixed ('M') navigation files");
  }
  std::size_t i = 1;
  bool end_of_header = false;
  for (; i < lines.size(); ++i) {
    const Line& l = lines[i];
    const std::string label = rinex_detail::header_label(l, file);
    if (label == "END OF HEADER") {
      end_of_header = true;
      ++i;
      break;
    }
    if (label == "PGM / RUN BY / DATE") {
      nav.header.program = std::string(rinex_detail::trim(rinex_detail::columns(l.text, 1, 20)));
      nav.header.run_by = std::string(rinex_detail::trim(rinex_detail::columns(l.text, 21, 20)));
      nav.header.date = std::string(rinex_detail::trim(rinex_detail::columns(l.text, 41, 20)));
    } else if (label == "COMMENT") {
      nav.header.comments.emplace_back(rinex_detail::trim(rinex_detail::columns(l.text, 1, 60)));
    } else if (label == "IONOSPHERIC CORR") {
      const std::string type(rinex_detail::trim(rinex_detail::columns(l.text, 1, 4)));
      if (type == "GPSA" || type == "GPSB") {
        std::array<double, 4> a{};
        for (int k = 0; k < 4; ++k) {
          a[static_cast<std::size_t>(k)] =
              number_field(l, 6 + 12 * k, 12, file, "IONOSPHERIC CORR " + type + " parameter " + std::to_string(k));
        }
        (type == "GPSA" ? nav.header.iono_alpha : nav.header.iono_beta) = a;
      }
    } else if (label == "LEAP SECONDS") {
      nav.header.leap_seconds = integer_field(l, 1, 6, file, "LEAP SECONDS");
    }
  }
  if (!end_of_header) {
    throw RinexError(file, lines.back().number, "END OF HEADER",
                     "missing: reached the end of the file without an END OF HEADER line");
  }
  while (i < lines.size()) {
    const Line& l = lines[i];
    if (rinex_detail::trim(l.text).empty()) {
      ++i;
      continue;
    }
    const char sys = l.text.front();
    if (sys == ' ') {
      throw RinexError(file, l.number, "SV/EPOCH/SV CLK satellite system (column 1)",
                       "a navigation record must start with its system letter in column 1, found a blank");
    }
    if (sys == 'G') {
      nav.ephemerides.push_back(parse_gps_record(lines, i, file));
      i += kGpsRecordLines;
      continue;
    }
    // Another system: skip its record (first line + continuation lines, which start with blanks).
    ++i;
    while (i < lines.size() && !lines[i].text.empty() && lines[i].text.front() == ' ') ++i;
  }
  return nav;
}

RinexNavData read_rinex_nav_file(const std::string& path) {
  return parse_rinex_nav(rinex_detail::read_text_file(path), path);
}

std::string write_rinex_nav(const RinexNavData& nav) {
  using rinex_detail::d19;
  using rinex_detail::header_line;
  std::string out;
  char buf[128];
  std::snprintf(buf, sizeof buf, "%9.2f%11s%-20s%-20s", nav.header.version, "", "N: GNSS NAV DATA", "G: GPS");
  out += header_line(buf, "RINEX VERSION / TYPE") + "\n";
  out += header_line(pad(nav.header.program, 20) + pad(nav.header.run_by, 20) + pad(nav.header.date, 20),
                     "PGM / RUN BY / DATE") + "\n";
  for (const std::string& c : nav.header.comments) out += header_line(c, "COMMENT") + "\n";
  const auto iono = [&](const char* type, const std::array<double, 4>& a) {
    std::string s = std::string(type) + " ";
    for (double x : a) {
      std::snprintf(buf, sizeof buf, "%12.4E", x);
      s += buf;
    }
    out += header_line(s, "IONOSPHERIC CORR") + "\n";
  };
  if (nav.header.iono_alpha) iono("GPSA", *nav.header.iono_alpha);
  if (nav.header.iono_beta) iono("GPSB", *nav.header.iono_beta);
  if (nav.header.leap_seconds) {
    std::snprintf(buf, sizeof buf, "%6d", *nav.header.leap_seconds);
    out += header_line(buf, "LEAP SECONDS") + "\n";
  }
  out += header_line("", "END OF HEADER") + "\n";
  for (const BroadcastEphemeris& e : nav.ephemerides) {
    const CivilTime c = to_civil(e.toc);
    std::snprintf(buf, sizeof buf, "G%02d %04d %02d %02d %02d %02d %02d", e.prn, c.year, c.month, c.day, c.hour,
                  c.minute, static_cast<int>(std::lround(c.second)));
    out += buf + d19(e.af0) + d19(e.af1) + d19(e.af2) + "\n";
    const double rows[7][4] = {
        {static_cast<double>(e.iode), e.crs, e.delta_n, e.m0},
        {e.cuc, e.e, e.cus, e.sqrt_a},
        {e.toe.tow, e.cic, e.omega0, e.cis},
        {e.i0, e.crc, e.omega, e.omega_dot},
        {e.idot, e.codes_l2, static_cast<double>(e.toe.week), e.l2p_flag},
        {e.sv_accuracy, static_cast<double>(e.health), e.tgd, static_cast<double>(e.iodc)},
        {e.transmission_time, e.fit_interval, 0.0, 0.0},
    };
    for (const auto& row : rows) out += "    " + d19(row[0]) + d19(row[1]) + d19(row[2]) + d19(row[3]) + "\n";
  }
  return out;
}

Constellation constellation_from_rinex_nav(const RinexNavData& nav, const GpsTime& orbit_time,
                                           const std::string& source_name, double max_age) {
  std::map<int, const BroadcastEphemeris*> best;
  for (const BroadcastEphemeris& e : nav.ephemerides) {
    const double age = std::abs(seconds_between(e.toe, orbit_time));
    auto it = best.find(e.prn);
    if (it == best.end() || age < std::abs(seconds_between(it->second->toe, orbit_time))) best[e.prn] = &e;
  }
  Constellation c;
  c.name = "rinex " + source_name;
  for (const auto& [prn, e] : best) {
    if (std::abs(seconds_between(e->toe, orbit_time)) <= max_age) c.satellites.push_back(elements_from_ephemeris(*e));
  }
  if (c.satellites.empty()) {
    std::string span = "no GPS records";
    if (!nav.ephemerides.empty()) {
      auto [lo, hi] = std::minmax_element(nav.ephemerides.begin(), nav.ephemerides.end(),
                                          [](const BroadcastEphemeris& a, const BroadcastEphemeris& b) {
                                            return seconds_between(a.toe, b.toe) < 0.0;
                                          });
      span = "Toe from week " + std::to_string(lo->toe.week) + " tow " + std::to_string(lo->toe.tow) +
             " to week " + std::to_string(hi->toe.week) + " tow " + std::to_string(hi->toe.tow);
    }
    throw ConfigError(source_name + ": no GPS ephemeris within " + std::to_string(max_age / 3600.0) +
                      " h of the orbit start time (week " + std::to_string(orbit_time.week) + " tow " +
                      std::to_string(orbit_time.tow) + " s = start_week/start_tow_s + epoch_offset_s); the file has " +
                      span);
  }
  return c;
}

}  // namespace navmc
