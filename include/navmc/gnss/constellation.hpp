#pragma once
/// @file
/// Constellations: the nominal GPS 24-slot constellation (SPS PS 2001 Table 3-1), a Walker
/// constellation, or a real almanac (gnss/almanac.hpp), all as lists of OrbitElements.

#include "navmc/gnss/gps_time.hpp"
#include "navmc/gnss/orbit.hpp"

#include "navmc/units.hpp"

#include <array>
#include <string>
#include <vector>

namespace navmc {

struct Constellation {
  std::string name;                    ///< "gps24", "walker N/P/F", or the almanac file name
  std::vector<OrbitElements> satellites;  ///< sorted by PRN, PRNs unique
};

/// One slot of the nominal constellation at the table epoch (0000Z 1 July 1993).
struct NominalSlot {
  const char* name;      ///< "A1" ... "F4"
  double raan_deg;       ///< right ascension of the ascending node (deg, J2000)
  double arg_lat_deg;    ///< argument of latitude (deg)
};

/// SPS Performance Standard 2001, Table 3-1 (D3 = 35.156 deg, the SPS PS value, not the 35.136 deg
/// of Kaplan & Hegarty's copy; docs/gnss-models.md#constellations).
/// PRN of slot k (0-based, table order A1..A4, B1..F4) is k + 1.
const std::array<NominalSlot, 24>& gps24_slot_table();

inline constexpr double kGps24SemiMajorAxis = 26559.7e3;  ///< nominal a (m), SPS PS 2001
inline constexpr double kGps24Inclination_deg = 55.0;      ///< nominal inclination (deg)
inline constexpr double kGps24TableGha_deg = 279.06;       ///< GHA at the table epoch (deg)
inline constexpr double kEarthJ2 = 1.08262668e-3;          ///< WGS-84 J2 (-), for nodal regression
inline constexpr double kWgs84A = 6378137.0;               ///< WGS-84 semi-major axis (m)

/// J2 nodal regression rate -3/2 n J2 (Re/a)^2 cos i (rad/s); -7.83e-9 rad/s for GPS
/// (docs/gnss-models.md#constellations).
double nodal_regression_rate(double semi_major_axis_m, double inclination_rad);

/// Nominal circular 24-slot constellation. The table epoch is placed at GPS time `table_epoch`:
/// at that instant the Earth-fixed node longitude of each slot is RAAN - GHA(table epoch) and the
/// mean anomaly equals the argument of latitude (e = 0, omega = 0). The real 1993 date is not used:
/// the table fixes relative geometry only, and the simulator shifts it by epoch_offset_s.
Constellation make_gps24(const GpsTime& table_epoch);

/// Walker delta constellation i:T/P/F with circular orbits (Walker 1984).
struct WalkerParams {
  int n_satellites = 24;            ///< T, total satellites (>= 1)
  int n_planes = 6;                 ///< P, planes (divides T)
  int phasing = 1;                  ///< F, inter-plane phasing, 0 <= F < P
  double inclination = 55.0 * units::kDeg;        ///< (rad)
  double semi_major_axis = kGps24SemiMajorAxis;      ///< (m)
  double raan0 = 0.0;               ///< Earth-fixed node longitude of plane 0 at the epoch (rad)

  bool operator==(const WalkerParams&) const = default;  ///< field-wise (scenario equality tests)
};

/// Plane p (0..P-1), satellite s (0..T/P-1): node = raan0 + 2 pi p / P,
/// argument of latitude = 2 pi s P / T + 2 pi F p / T. PRN = p*T/P + s + 1.
/// Throws std::invalid_argument for an inconsistent T/P/F.
Constellation make_walker(const WalkerParams& params, const GpsTime& epoch);

}  // namespace navmc
