// The propagation hot path must not touch the heap (fixed-size Eigen only). Counts malloc calls
// by interposing glibc's malloc in this test binary only.

#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"

#include "filter_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

extern "C" void* __libc_malloc(std::size_t n);  // glibc
namespace {
std::atomic<long> g_malloc_calls{0};
}  // namespace
extern "C" void* malloc(std::size_t n) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

namespace navmc::filter {
namespace {

TEST(FilterHotPath, PropagateDoesNotAllocate) {
  const FilterConfig cfg;
  for (int interval : {1, 10}) {
    FilterConfig c = cfg;
    c.covariance_interval_steps = interval;
    TightlyCoupledEkf ekf(c, EarthModel::wgs84(), test::nominal_nav(), test::nominal_biases(),
                          ClockState{}, c.initial_covariance());
    ImuIncrement imu;
    imu.dt = 0.01;
    imu.dv_ib_b = Eigen::Vector3d(0.01, 0.0, -0.0981);
    imu.dtheta_ib_b = Eigen::Vector3d(1e-4, -2e-4, 5e-4);
    ekf.propagate(imu);  // warm-up
    const long before = g_malloc_calls.load();
    for (int k = 0; k < 500; ++k) {
      imu.t += imu.dt;
      ekf.propagate(imu);
    }
    ekf.flush_covariance();
    EXPECT_EQ(g_malloc_calls.load() - before, 0) << "interval " << interval;
    EXPECT_TRUE(ekf.health().ok());
  }
}

TEST(FilterHotPath, AugmentedPropagateDoesNotAllocate) {
  // Bounded dynamic Eigen storage (kMaxAugmentedStates): F, Q_d and Phi P Phi^T on the stack.
  FilterConfig cfg;
  cfg.accel_scale_factor.estimated = cfg.gyro_scale_factor.estimated = true;
  cfg.accel_scale_factor.initial_sigma = cfg.gyro_scale_factor.initial_sigma = 1e-3;
  // Misalignment blocks: the largest core (kMaxAugmentedStates), full-matrix increment correction.
  cfg.accel_misalignment.estimated = cfg.gyro_misalignment.estimated = true;
  cfg.accel_misalignment.initial_sigma = cfg.gyro_misalignment.initial_sigma = 1e-3;
  // Range-error states too, occupied by one update before the count starts.
  cfg.range_errors.estimated = true;
  cfg.range_errors.sources = default_gps_errors();
  for (int interval : {1, 10}) {
    FilterConfig c = cfg;
    c.covariance_interval_steps = interval;
    AugmentedTcEkf ekf(c, EarthModel::wgs84(), test::nominal_nav(), test::nominal_biases(),
                       ClockState{}, {}, AugmentedTcEkf::initial_covariance(c));
    ImuIncrement imu;
    imu.dt = 0.01;
    imu.dv_ib_b = Eigen::Vector3d(0.01, 0.0, -0.0981);
    imu.dtheta_ib_b = Eigen::Vector3d(1e-4, -2e-4, 5e-4);
    ekf.propagate(imu);
    ekf.update(test::make_epoch(ekf.nav(), ekf.clock(), 10));
    ASSERT_EQ(ekf.range_satellites(), 10);
    const long before = g_malloc_calls.load();
    for (int k = 0; k < 500; ++k) {
      imu.t += imu.dt;
      ekf.propagate(imu);
    }
    ekf.flush_covariance();
    EXPECT_EQ(g_malloc_calls.load() - before, 0) << "interval " << interval;
    EXPECT_TRUE(ekf.health().ok());
  }
}

}  // namespace
}  // namespace navmc::filter
