#pragma once
/// @file
/// Reference ellipsoid, geodetic/ECEF conversion, curvature radii, local-level (NED) frame and
/// exact normal gravity. All quantities SI: metres, radians, seconds.
///
/// Frames (Groves): e = ECEF (WGS-84), n = local navigation frame north-east-down, i = inertial.
/// `C_n_e` maps n-frame coordinates to e-frame coordinates: v_e = C_n_e * v_n.

#include <Eigen/Core>

namespace navmc {

/// Geodetic coordinates on the ellipsoid.
struct Geodetic {
  double lat = 0.0;  ///< geodetic latitude (rad), [-pi/2, pi/2]
  double lon = 0.0;  ///< longitude (rad), (-pi, pi]
  double h = 0.0;    ///< height above the ellipsoid (m)
};

/// The four defining constants of a geocentric reference ellipsoid with its rotation.
struct EllipsoidParams {
  double a = 6378137.0;               ///< semi-major axis (m)
  double f = 1.0 / 298.257223563;     ///< flattening (-)
  double GM = 3.986004418e14;         ///< geocentric gravitational constant incl. atmosphere (m^3/s^2)
  double omega_ie = 7.292115e-5;      ///< Earth rotation rate (rad/s), WGS-84 / GeographicLib value

  /// WGS-84 defining constants (NIMA TR8350.2).
  static constexpr EllipsoidParams wgs84() { return {}; }
};

/// Immutable Earth model; pass it by const reference wherever geodesy or gravity is needed.
/// Thread-safe (no mutable state).
class EarthModel {
 public:
  explicit EarthModel(const EllipsoidParams& p = EllipsoidParams::wgs84());

  static const EarthModel& wgs84();

  const EllipsoidParams& params() const { return p_; }
  double a() const { return p_.a; }
  double b() const { return b_; }
  double e2() const { return e2_; }           ///< first eccentricity squared
  double omega_ie() const { return p_.omega_ie; }
  /// Earth rotation vector resolved in e (rad/s).
  Eigen::Vector3d omega_ie_e() const { return {0.0, 0.0, p_.omega_ie}; }

  /// Geodetic -> ECEF position r_eb_e (m). Exact.
  Eigen::Vector3d geodetic_to_ecef(const Geodetic& g) const;
  /// ECEF -> geodetic. Fixed-point iteration on latitude; round-trip error < 1e-9 m for
  /// heights from -1e4 m to 1e6 m, including the poles (lat = +-pi/2, lon = 0 there).
  Geodetic ecef_to_geodetic(const Eigen::Vector3d& r_eb_e) const;

  /// Meridian radius of curvature R_N (m), Groves (2.105).
  double meridian_radius(double lat) const;
  /// Transverse (prime-vertical) radius of curvature R_E (m), Groves (2.106).
  double transverse_radius(double lat) const;

  /// Rotation from NED to ECEF at (lat, lon): v_e = C_n_e * v_n. Groves (2.150) transposed.
  static Eigen::Matrix3d C_n_e(double lat, double lon);

  /// Normal gravity vector (gravitation + centrifugal) g_b_e at r_eb_e, resolved in e (m/s^2).
  /// Exact closed form of the level-ellipsoid field in ellipsoidal-harmonic coordinates
  /// (Heiskanen & Moritz 1967, sec. 2-7); agrees with GeographicLib::NormalGravity to < 1e-9 m/s^2
  /// anywhere outside the focal disc, so it is valid far beyond the -500 m ... 30 km flight range.
  Eigen::Vector3d gravity_ecef(const Eigen::Vector3d& r_eb_e) const;

  /// Magnitude of normal gravity on the ellipsoid surface at geodetic latitude (Somigliana).
  double gravity_on_surface(double lat) const;

 private:
  EllipsoidParams p_;
  double b_;     // semi-minor axis (m)
  double e2_;    // first eccentricity squared
  double E_;     // linear eccentricity sqrt(a^2 - b^2) (m)
  double q0_;    // q(u = b), H&M (2-58)
  double gamma_a_;  // normal gravity at the equator (m/s^2)
  double gamma_b_;  // normal gravity at the pole (m/s^2)
};

}  // namespace navmc
