#include "navmc/imu/characterize_allan.hpp"

#include "navmc/imu/allan_deviation.hpp"
#include "navmc/random/philox_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace navmc {
namespace {

std::vector<double> white(std::size_t n, double sigma, std::uint32_t run) {
  std::vector<double> x(n);
  PhiloxStream(2024, run, NoiseSource::kImuGyroWhite).normals(0, x);
  for (double& v : x) v *= sigma;
  return x;
}

// Reference: overlapping AVAR with start indices at multiples of `stride`, from the full theta.
double strided_adev(const std::vector<double>& y, std::size_t m, std::size_t stride) {
  std::vector<double> theta(y.size() + 1, 0.0);
  for (std::size_t i = 0; i < y.size(); ++i) theta[i + 1] = theta[i] + y[i];
  double s = 0.0;
  std::size_t terms = 0;
  for (std::size_t k = 0; k + 2 * m < theta.size(); k += stride) {
    const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
    s += d * d;
    ++terms;
  }
  return std::sqrt(s / (2.0 * static_cast<double>(m * m) * static_cast<double>(terms)));
}

TEST(StreamingOctaveAllan, MatchesFullOverlapForSmallClusters) {
  const std::vector<double> y = white(20000, 0.3, 1);
  StreamingOctaveAllan a(8);
  for (double v : y) a.add(v);
  const double dt = 0.01;
  const std::vector<AllanPoint> pts = a.result(dt);
  ASSERT_GE(pts.size(), 10u);
  // The library function takes increments (rate * dt).
  std::vector<double> inc(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) inc[i] = y[i] * dt;
  for (const AllanPoint& p : pts) {
    if (p.m > 8) break;
    // Same sums, different accumulation of theta: equal to rounding.
    EXPECT_NEAR(p.adev, overlapping_allan_deviation(inc, dt, p.m), 1e-10 * p.adev) << "m = " << p.m;
  }
}

TEST(StreamingOctaveAllan, MatchesStridedReferenceForLongClusters) {
  const std::vector<double> y = white(1 << 15, 1.0, 2);
  for (std::size_t sub : {1u, 4u, 8u}) {
    StreamingOctaveAllan a(sub);
    for (double v : y) a.add(v);
    const std::vector<AllanPoint> pts = a.result(1.0);
    // Octaves run while 2 m <= N: m = 1 ... 2^14.
    ASSERT_EQ(pts.size(), 15u);
    for (const AllanPoint& p : pts) {
      const std::size_t stride = p.m > sub ? p.m / sub : 1;
      EXPECT_NEAR(p.adev, strided_adev(y, p.m, stride), 1e-10 * p.adev) << "m = " << p.m << " sub " << sub;
      EXPECT_EQ(p.clusters, y.size() / p.m);
    }
  }
}

TEST(StreamingOctaveAllan, WhiteNoiseFollowsMinusHalfSlope) {
  // White rate noise of std s at period dt has density q = s sqrt(dt) and ADEV q / sqrt(tau).
  // Bound: 4 x the stated 1-sigma 1 / sqrt(2 (K - 1)) (K clusters), per point.
  const double dt = 0.01, s = 0.02;
  const std::vector<double> y = white(400000, s, 3);
  StreamingOctaveAllan a;
  for (double v : y) a.add(v);
  for (const AllanPoint& p : a.result(dt)) {
    if (p.clusters < 8) continue;
    const double expect = s * std::sqrt(dt) / std::sqrt(p.tau);
    EXPECT_NEAR(p.adev / expect, 1.0, 4.0 * p.rel_sigma) << "tau = " << p.tau;
  }
}

TEST(StreamingOctaveAllan, RejectsBadArguments) {
  EXPECT_THROW(StreamingOctaveAllan(0), std::invalid_argument);
  EXPECT_THROW(StreamingOctaveAllan(6), std::invalid_argument);
  StreamingOctaveAllan a;
  a.add(1.0);
  a.add(2.0);
  EXPECT_THROW((void)a.result(0.0), std::invalid_argument);
}

TEST(GaussMarkovAvar, LimitsAndContinuity) {
  // tau << Tc: 2 sigma^2 tau / (3 Tc) - x^2/2 (random-walk like, K^2 = 2 sigma^2 / Tc);
  // tau >> Tc: 2 sigma^2 Tc / tau (white-like). Series/closed form switch at x = 1e-2.
  EXPECT_NEAR(gauss_markov_avar_unit(1e-4, 1.0), 2e-4 / 3.0 - 0.5e-8, 1e-12);  // + 7x^3/30
  EXPECT_NEAR(gauss_markov_avar_unit(1e4, 1.0) * 1e4 / 2.0, 1.0, 1e-3);
  const double below = gauss_markov_avar_unit(0.0099999, 1.0), above = gauss_markov_avar_unit(0.0100001, 1.0);
  // Continuity across the switch: the curve's own change over dx = 2e-7 is
  // (2/3 - x + 7 x^2 / 10) dx at x = 0.01; a jump would show as a difference. Tolerance: the
  // closed form cancels to ~1e-16 / x^2 relative there (~1e-12 of 0.0066, times a few).
  EXPECT_NEAR(above - below, 2e-7 * (2.0 / 3.0 - 0.01 + 7e-5), 2e-11);
  // The peak of the ADEV is 0.6166 sigma near tau = 1.89 Tc (IEEE 952 Fig. C.8 reading).
  EXPECT_NEAR(std::sqrt(gauss_markov_avar_unit(1.89, 1.0)), 0.6166, 2e-3);
}

TEST(AllanTermFit, RecoversExactTermsFromNoiseFreeCurve) {
  const double Q = 2e-6, N = 3e-5, K = 4e-7, s = 5e-6, tc = 200.0;
  std::vector<AllanPoint> pts;
  for (std::size_t m = 1; m <= (1u << 20); m *= 2) {
    AllanPoint p;
    p.m = m;
    p.tau = 0.01 * static_cast<double>(m);
    p.adev = std::sqrt(3 * Q * Q / (p.tau * p.tau) + N * N / p.tau + K * K * p.tau / 3 +
                       s * s * gauss_markov_avar_unit(p.tau, tc));
    p.clusters = (1u << 22) / m;
    p.rel_sigma = 1.0 / std::sqrt(2.0 * (static_cast<double>(p.clusters) - 1.0));
    pts.push_back(p);
  }
  const AllanTermFit f = fit_allan_terms(pts, tc);
  EXPECT_NEAR(f.quantization / Q, 1.0, 1e-6);
  EXPECT_NEAR(f.white / N, 1.0, 1e-6);
  EXPECT_NEAR(f.rate_random_walk / K, 1.0, 1e-6);
  EXPECT_NEAR(f.gm_sigma / s, 1.0, 1e-6);
  // Without the GM basis the fit cannot reproduce the curve: it is worse.
  const AllanTermFit g = fit_allan_terms(pts, std::nullopt);
  EXPECT_GT(g.chi2, 100.0 * f.chi2 + 1.0);
  // Slope reading: white line through the -1/2 region at 1 s.
  const AllanSlopeReading r = read_allan_slopes(pts);
  EXPECT_NEAR(r.white / N, 1.0, 0.1);
}

}  // namespace
}  // namespace navmc
