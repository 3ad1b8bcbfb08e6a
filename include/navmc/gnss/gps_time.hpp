#pragma once
/// @file
/// GPS time as (week, time of week). Differences are formed week-first so that the result keeps
/// full double precision (no 1.3e9 s intermediate values).

namespace navmc {

inline constexpr double kSecondsPerWeek = 604800.0;

/// GPS system time (GPST, continuous, no leap seconds).
struct GpsTime {
  int week = 0;      ///< full GPS week number (no 1024 rollover), weeks since 1980-01-06
  double tow = 0.0;  ///< time of week (s), [0, 604800)

  bool operator==(const GpsTime&) const = default;  ///< field-wise (scenario equality tests)
};

/// a - b in seconds.
inline double seconds_between(const GpsTime& a, const GpsTime& b) {
  return static_cast<double>(a.week - b.week) * kSecondsPerWeek + (a.tow - b.tow);
}

}  // namespace navmc
