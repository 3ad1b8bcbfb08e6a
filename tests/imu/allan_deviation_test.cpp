#include "navmc/imu/allan_deviation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace navmc {
namespace {

TEST(AllanDeviation, ConstantRateIsZero) {
  const std::vector<double> x(1000, 0.0123);
  // A constant rate integrates to a straight line, whose second differences vanish up to
  // rounding of the running sum (~1000 * 0.0123 * 1e-16).
  EXPECT_LT(overlapping_allan_deviation(x, 0.01, 10), 1e-10);
}

TEST(AllanDeviation, RateRampMatchesIeee952) {
  // Rate ramp r(t) = R t: IEEE Std 952 Table C.1 gives sigma(tau) = R tau / sqrt(2). With exact
  // interval integrals x_i = R dt^2 (i + 1/2) the estimator reproduces it to rounding.
  const double R = 2e-4;
  const double dt = 0.1;
  std::vector<double> x(5000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = R * dt * dt * (static_cast<double>(i) + 0.5);
  for (std::size_t m : {1u, 7u, 100u, 2500u}) {
    const double tau = static_cast<double>(m) * dt;
    EXPECT_NEAR(overlapping_allan_deviation(x, dt, m), R * tau / std::sqrt(2.0),
                1e-9 * R * tau) << "m = " << m;
  }
}

TEST(AllanDeviation, VectorOverloadMatchesScalar) {
  std::vector<double> x(300);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.37 * static_cast<double>(i));
  const std::vector<std::size_t> ms = {1, 5, 150};
  const std::vector<double> a = overlapping_allan_deviation(x, 0.5, ms);
  ASSERT_EQ(a.size(), ms.size());
  for (std::size_t j = 0; j < ms.size(); ++j) {
    EXPECT_EQ(a[j], overlapping_allan_deviation(x, 0.5, ms[j]));
  }
}

TEST(AllanDeviation, RejectsBadArguments) {
  const std::vector<double> x(10, 1.0);
  EXPECT_THROW(overlapping_allan_deviation(x, 0.01, 0), std::invalid_argument);
  EXPECT_THROW(overlapping_allan_deviation(x, 0.01, 6), std::invalid_argument);
  EXPECT_THROW(overlapping_allan_deviation(x, 0.0, 1), std::invalid_argument);
  EXPECT_NO_THROW(overlapping_allan_deviation(x, 0.01, 5));
}

}  // namespace
}  // namespace navmc
