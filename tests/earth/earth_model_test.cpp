// Earth model against GeographicLib (independent reference): Geocentric for geodetic <-> ECEF,
// NormalGravity for the gravity vector. Tolerances:
// - position round trip < 1 mm (issue requirement; we achieve ~1e-9 m);
// - forward conversion vs Geocentric::Forward < 1e-6 m (both exact closed forms);
// - gravity vs NormalGravity::U < 1e-6 m/s^2 (requirement) on a grid incl. poles, +-180 deg,
//   -500 m ... 30 km heights.
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <vector>

#include "navmc/earth/earth_model.hpp"
#include "navmc/units.hpp"

namespace navmc {
namespace {

using units::kDeg;

struct Point {
  double lat_deg, lon_deg, h;
};

std::vector<Point> grid() {
  std::vector<Point> pts;
  const double lats[] = {-90.0, -89.9999, -60.0, -45.0, -1e-9, 0.0, 12.5, 45.0, 50.425, 89.99, 90.0};
  const double lons[] = {-180.0, -179.9999, -90.0, -3.5958, 0.0, 45.0, 139.6, 179.9999, 180.0};
  const double hs[] = {-500.0, -100.0, 0.0, 10.0, 10000.0, 20000.0, 30000.0};
  for (double la : lats)
    for (double lo : lons)
      for (double h : hs) pts.push_back({la, lo, h});
  return pts;
}

TEST(EarthModel, ForwardMatchesGeographicLib) {
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::Geocentric& ref = GeographicLib::Geocentric::WGS84();
  double worst = 0.0;
  for (const Point& p : grid()) {
    double X, Y, Z;
    ref.Forward(p.lat_deg, p.lon_deg, p.h, X, Y, Z);
    const Eigen::Vector3d r = earth.geodetic_to_ecef({p.lat_deg * kDeg, p.lon_deg * kDeg, p.h});
    worst = std::max(worst, (r - Eigen::Vector3d(X, Y, Z)).norm());
  }
  EXPECT_LT(worst, 1e-6) << "max |r - r_GeographicLib| (m)";
}

TEST(EarthModel, InverseMatchesGeographicLibAndRoundTrips) {
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::Geocentric& ref = GeographicLib::Geocentric::WGS84();
  double worst_rt = 0.0, worst_h = 0.0, worst_lat = 0.0;
  for (const Point& p : grid()) {
    const Eigen::Vector3d r = earth.geodetic_to_ecef({p.lat_deg * kDeg, p.lon_deg * kDeg, p.h});
    const Geodetic g = earth.ecef_to_geodetic(r);
    worst_rt = std::max(worst_rt, (earth.geodetic_to_ecef(g) - r).norm());
    double lat, lon, h;
    ref.Reverse(r.x(), r.y(), r.z(), lat, lon, h);
    worst_h = std::max(worst_h, std::abs(g.h - h));
    // Latitude difference expressed as a distance on the ellipsoid (m).
    worst_lat = std::max(worst_lat, std::abs(g.lat - lat * kDeg) * 6.4e6);
  }
  EXPECT_LT(worst_rt, 1e-3) << "round-trip requirement 1 mm";
  EXPECT_LT(worst_rt, 1e-8) << "what the iteration actually achieves";
  EXPECT_LT(worst_h, 1e-6);
  EXPECT_LT(worst_lat, 1e-6);
}

// The trig-free iteration over the documented range (-1e4 m ... 1e6 m) and next to the poles,
// where p = sqrt(x^2 + y^2) is tiny (it never divides by p).
TEST(EarthModel, InverseHighAltitudeAndNearPole) {
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::Geocentric& ref = GeographicLib::Geocentric::WGS84();
  double worst_rt = 0.0, worst_h = 0.0, worst_lat = 0.0;
  for (double lat : {-89.9999999, -70.0, -0.3, 33.0, 64.0, 89.99999999}) {
    for (double h : {-1e4, 1e5, 4e5, 1e6}) {
      const Eigen::Vector3d r = earth.geodetic_to_ecef({lat * kDeg, 0.7, h});
      const Geodetic g = earth.ecef_to_geodetic(r);
      worst_rt = std::max(worst_rt, (earth.geodetic_to_ecef(g) - r).norm());
      double la, lo, hh;
      ref.Reverse(r.x(), r.y(), r.z(), la, lo, hh);
      worst_h = std::max(worst_h, std::abs(g.h - hh));
      worst_lat = std::max(worst_lat, std::abs(g.lat - la * kDeg) * 6.4e6);
    }
  }
  EXPECT_LT(worst_rt, 1e-8);
  EXPECT_LT(worst_h, 1e-6);
  EXPECT_LT(worst_lat, 1e-6);
  // 1 micrometre off the axis.
  const Geodetic g = earth.ecef_to_geodetic({1e-6, 0.0, earth.b() + 50.0});
  EXPECT_NEAR(g.lat, 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(g.h, 50.0, 1e-9);
}

TEST(EarthModel, PolesHaveZeroLongitudeAndExactHeight) {
  const auto& earth = EarthModel::wgs84();
  const Geodetic g = earth.ecef_to_geodetic({0.0, 0.0, earth.b() + 123.0});
  EXPECT_NEAR(g.lat, 90.0 * kDeg, 1e-15);
  EXPECT_EQ(g.lon, 0.0);
  EXPECT_NEAR(g.h, 123.0, 1e-9);
  const Geodetic s = earth.ecef_to_geodetic({0.0, 0.0, -earth.b() - 20000.0});
  EXPECT_NEAR(s.lat, -90.0 * kDeg, 1e-15);
  EXPECT_NEAR(s.h, 20000.0, 1e-9);
}

TEST(EarthModel, GravityMatchesGeographicLibNormalGravity) {
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::NormalGravity& ref = GeographicLib::NormalGravity::WGS84();
  double worst = 0.0;
  for (const Point& p : grid()) {
    const Eigen::Vector3d r = earth.geodetic_to_ecef({p.lat_deg * kDeg, p.lon_deg * kDeg, p.h});
    double gx, gy, gz;
    ref.U(r.x(), r.y(), r.z(), gx, gy, gz);  // gravity incl. centrifugal, ECEF (m/s^2)
    worst = std::max(worst, (earth.gravity_ecef(r) - Eigen::Vector3d(gx, gy, gz)).norm());
  }
  EXPECT_LT(worst, 1e-6) << "issue tolerance";
  EXPECT_LT(worst, 1e-9) << "closed form is exact; only rounding remains";
}

TEST(EarthModel, GravityMatchesGeographicLibFarFromTheFlightRange) {
  // Both evaluations of q(u) (series above u ~ 0.95 b, closed form below, i.e. around -300 km
  // height) and high altitudes up to GPS orbit, at every latitude band. Relative bound: rounding
  // (~1e-15) times the conditioning of the closed form (~1e4 at -1000 km).
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::NormalGravity& ref = GeographicLib::NormalGravity::WGS84();
  double worst = 0.0;
  for (double lat : {-90.0, -67.0, -20.0, 0.0, 33.0, 75.0, 90.0}) {
    for (double h : {-1000e3, -400e3, -320e3, -280e3, -200e3, 500e3, 2e6, 2.02e7}) {
      const Eigen::Vector3d r = earth.geodetic_to_ecef({lat * kDeg, 25.0 * kDeg, h});
      double gx, gy, gz;
      ref.U(r.x(), r.y(), r.z(), gx, gy, gz);
      const Eigen::Vector3d g(gx, gy, gz);
      worst = std::max(worst, (earth.gravity_ecef(r) - g).norm() / g.norm());
    }
  }
  std::printf("gravity vs GeographicLib, -1000 km ... 20200 km: worst relative %.2e\n", worst);
  EXPECT_LT(worst, 1e-11);
}

TEST(EarthModel, SurfaceGravityIsSomigliana) {
  const auto& earth = EarthModel::wgs84();
  const GeographicLib::NormalGravity& ref = GeographicLib::NormalGravity::WGS84();
  for (double lat : {-90.0, -30.0, 0.0, 45.0, 90.0}) {
    EXPECT_NEAR(earth.gravity_on_surface(lat * kDeg), ref.SurfaceGravity(lat), 1e-9) << lat;
  }
  // WGS-84 published equatorial and polar normal gravity (NIMA TR8350.2 table 3.4).
  EXPECT_NEAR(earth.gravity_on_surface(0.0), 9.7803253359, 1e-9);
  EXPECT_NEAR(earth.gravity_on_surface(90.0 * kDeg), 9.8321849378, 1e-9);
}

TEST(EarthModel, NedFrameConventions) {
  // At lat 0, lon 0: north = +z_e, east = +y_e, down = -x_e (STYLE.md convention test).
  const Eigen::Matrix3d C = EarthModel::C_n_e(0.0, 0.0);
  EXPECT_TRUE(C.isApprox((Eigen::Matrix3d() << 0, 0, -1, 0, 1, 0, 1, 0, 0).finished(), 1e-15));
  EXPECT_TRUE((C * Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(-1, 0, 0)));
  // At the north pole, lon 0: down = -z_e, north = -x_e.
  const Eigen::Matrix3d P = EarthModel::C_n_e(90.0 * kDeg, 0.0);
  EXPECT_LT((P * Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((P * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  // Orthonormal everywhere; down is anti-parallel to the ellipsoid normal = gravity direction to
  // within the deflection of normal gravity from the normal (< 1e-3 rad near the surface).
  const auto& earth = EarthModel::wgs84();
  for (double lat : {-70.0, 10.0, 50.0}) {
    const Eigen::Matrix3d Cn = EarthModel::C_n_e(lat * kDeg, 2.0);
    EXPECT_LT((Cn * Cn.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    const Eigen::Vector3d g = earth.gravity_ecef(earth.geodetic_to_ecef({lat * kDeg, 2.0, 0.0}));
    EXPECT_GT(g.normalized().dot(Cn.col(2)), std::cos(1e-6));
  }
}

TEST(EarthModel, RadiiOfCurvature) {
  const auto& earth = EarthModel::wgs84();
  // Closed-form values at the equator and pole: R_N(0) = a(1-e^2), R_E(0) = a, R_N = R_E = a^2/b at
  // the pole.
  EXPECT_NEAR(earth.meridian_radius(0.0), earth.a() * (1 - earth.e2()), 1e-6);
  EXPECT_NEAR(earth.transverse_radius(0.0), earth.a(), 1e-9);
  const double polar = earth.a() * earth.a() / earth.b();
  EXPECT_NEAR(earth.meridian_radius(90.0 * kDeg), polar, 1e-6);
  EXPECT_NEAR(earth.transverse_radius(90.0 * kDeg), polar, 1e-6);
  // Meridian radius equals the arc-length derivative: |d r / d lat| at h = 0.
  const double lat = 37.0 * kDeg, d = 1e-6;
  const Eigen::Vector3d rp = earth.geodetic_to_ecef({lat + d, 0.3, 0.0});
  const Eigen::Vector3d rm = earth.geodetic_to_ecef({lat - d, 0.3, 0.0});
  EXPECT_NEAR((rp - rm).norm() / (2 * d), earth.meridian_radius(lat), 1e-3);
}

}  // namespace
}  // namespace navmc
