// Reproducibility contract and distribution of the counter-based streams.
// Statistical bounds are derived from the sample size N (stated per test), fixed seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "navmc/random/philox_stream.hpp"

namespace navmc {
namespace {

// normal(0), normal(1), normal(12345) of stream (2026, 1, kInitialError, 0).
constexpr double kPinnedNormal0 = -1.0650229938667541;
constexpr double kPinnedNormal1 = -0.9510594580609355;
constexpr double kPinnedNormal12345 = -1.1485573208438344;

TEST(PhiloxStream, DrawIsPureFunctionOfItsCoordinates) {
  const PhiloxStream a(123456789012345ULL, 7, NoiseSource::kGnssCode, 12);
  const PhiloxStream b(123456789012345ULL, 7, NoiseSource::kGnssCode, 12);
  for (std::uint64_t k : {0ULL, 1ULL, 2ULL, 999ULL, (1ULL << 40) + 3}) {
    EXPECT_EQ(a.normal(k), b.normal(k));
    EXPECT_EQ(a.uniform(k), b.uniform(k));
  }
  // Order of evaluation does not matter.
  const double late = a.normal(1000);
  for (int i = 0; i < 10; ++i) (void)a.normal(i);
  EXPECT_EQ(a.normal(1000), late);
}

TEST(PhiloxStream, EveryCoordinateChangesTheDraw) {
  const PhiloxStream base(1, 0, NoiseSource::kImuAccelWhite, 0);
  const double x = base.normal(5);
  EXPECT_NE(PhiloxStream(2, 0, NoiseSource::kImuAccelWhite, 0).normal(5), x);
  EXPECT_NE(PhiloxStream(1, 1, NoiseSource::kImuAccelWhite, 0).normal(5), x);
  EXPECT_NE(PhiloxStream(1, 0, NoiseSource::kImuGyroWhite, 0).normal(5), x);
  EXPECT_NE(PhiloxStream(1, 0, NoiseSource::kImuAccelWhite, 1).normal(5), x);
  EXPECT_NE(base.normal(4), x);
  // The high word of the seed matters too.
  EXPECT_NE(PhiloxStream(1ULL | (1ULL << 40), 0, NoiseSource::kImuAccelWhite, 0).normal(5), x);
}

TEST(PhiloxStream, BatchCursorAndSingleAgreeBitwise) {
  const PhiloxStream s(99, 3, NoiseSource::kImuGyroWhite, 2);
  for (std::uint64_t first : {0ULL, 1ULL, 10ULL, 11ULL}) {
    std::vector<double> batch(9);
    s.normals(first, batch);
    NormalCursor cur(s, first);
    for (std::size_t j = 0; j < batch.size(); ++j) {
      EXPECT_EQ(batch[j], s.normal(first + j));
      EXPECT_EQ(cur.next(), batch[j]);
    }
  }
}

TEST(PhiloxStream, PinnedValuesGuardTheContract) {
  // Changing the counter layout or the transform would silently change every campaign; these
  // values were produced by this implementation and pin it.
  const PhiloxStream s(2026, 1, NoiseSource::kInitialError, 0);
  const double u0 = s.uniform(0);
  EXPECT_GT(u0, 0.0);
  EXPECT_LT(u0, 1.0);
  std::uint64_t w0, w1;
  s.raw_block(0, w0, w1);
  EXPECT_EQ(u0, to_open_unit(w0));
  double z0, z1;
  box_muller(to_open_unit(w0), to_open_unit(w1), z0, z1);
  EXPECT_EQ(s.normal(0), z0);
  EXPECT_EQ(s.normal(1), z1);
  // Values of this transform (own log/sincos kernels), pinned to 1e-15: a change of the
  // transform or of the counter layout changes every campaign and must be deliberate.
  EXPECT_NEAR(s.normal(0), kPinnedNormal0, 1e-15);
  EXPECT_NEAR(s.normal(1), kPinnedNormal1, 1e-15);
  EXPECT_NEAR(s.normal(12345), kPinnedNormal12345, 1e-15);
}

TEST(PhiloxStream, VectorisedPhiloxEqualsRandom123) {
  // raw_blocks() is a separate (vectorised) Philox4x32-10; it must equal Random123 bitwise,
  // including across the 2^32 carry of the block counter.
  const PhiloxStream s(0x0123456789abcdefULL, 42, NoiseSource::kImuGyroWhite, 5);
  for (std::uint64_t first : {0ULL, 1ULL, 1000ULL, (1ULL << 32) - 3, (1ULL << 40) + 7}) {
    std::uint64_t w0[PhiloxStream::kBlocksPerKernel], w1[PhiloxStream::kBlocksPerKernel];
    s.raw_blocks(first, w0, w1);
    for (int l = 0; l < PhiloxStream::kBlocksPerKernel; ++l) {
      std::uint64_t r0, r1;
      s.raw_block(first + static_cast<std::uint64_t>(l), r0, r1);
      EXPECT_EQ(w0[l], r0) << first << " + " << l;
      EXPECT_EQ(w1[l], r1) << first << " + " << l;
    }
  }
}

TEST(PhiloxStream, FastBoxMullerMatchesLibmTransform) {
  // The transform uses its own log / sin / cos kernels (< 1 ulp each). Against the libm
  // formula r cos(2 pi u2), r sin(2 pi u2): |dz| <= 4e-15 (|z| <= 8.6, a few ulp of r plus the
  // 2 pi u2 rounding of the libm form), over 10^6 stream draws plus the extreme uniforms
  // (smallest u1 = 2^-53, quadrant edges of u2).
  auto check = [](double u1, double u2) {
    double z0, z1;
    box_muller(u1, u2, z0, z1);
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * 3.14159265358979323846 * u2;
    EXPECT_NEAR(z0, r * std::cos(a), 4e-15 * std::max(1.0, r)) << u1 << " " << u2;
    EXPECT_NEAR(z1, r * std::sin(a), 4e-15 * std::max(1.0, r)) << u1 << " " << u2;
  };
  const PhiloxStream s(31337, 0, NoiseSource::kGnssCode, 1);
  for (std::uint64_t b = 0; b < 500000; ++b) {
    std::uint64_t w0, w1;
    s.raw_block(b, w0, w1);
    check(to_open_unit(w0), to_open_unit(w1));
  }
  const double tiny = to_open_unit(0);
  const double top = to_open_unit(~0ULL);
  for (double u2 : {tiny, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, top}) {
    for (double u1 : {tiny, 1e-12, 0.5, top}) check(u1, u2);
  }
}

TEST(PhiloxStream, Philox4x32KnownAnswer) {
  // Random123 known-answer vector (kat_vectors: philox4x32 10 rounds, counter and key all ones
  // pattern): ctr = {0,0,0,0}, key = {0,0} -> 6627e8d5 e169c58d bc57ac4c 9b00dbd8.
  const PhiloxStream s(0, 0, static_cast<NoiseSource>(0), 0);
  std::uint64_t w0, w1;
  s.raw_block(0, w0, w1);
  EXPECT_EQ(w0, (0xe169c58dULL << 32) | 0x6627e8d5ULL);
  EXPECT_EQ(w1, (0x9b00dbd8ULL << 32) | 0xbc57ac4cULL);
}

TEST(PhiloxStream, NormalMomentsWithinSampleBounds) {
  // N = 400 000 draws. Under H0: mean ~ N(0, 1/N) -> |mean| < 4.4/sqrt(N) (two-sided 1e-5);
  // variance: (N-1)s^2 ~ chi2_{N-1} ~ N(N, 2N) -> |s^2 - 1| < 4.4 sqrt(2/N);
  // skewness ~ N(0, 6/N), excess kurtosis ~ N(0, 24/N), same 4.4-sigma bound.
  const PhiloxStream s(20261212, 0, NoiseSource::kImuAccelWhite, 0);
  const int N = 400000;
  std::vector<double> x(N);
  s.normals(0, x);
  double m = 0;
  for (double v : x) m += v;
  m /= N;
  double m2 = 0, m3 = 0, m4 = 0;
  for (double v : x) {
    const double d = v - m;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= N;
  m3 /= N;
  m4 /= N;
  const double z = 4.4;
  EXPECT_LT(std::abs(m), z / std::sqrt(N));
  EXPECT_LT(std::abs(m2 - 1.0), z * std::sqrt(2.0 / N));
  EXPECT_LT(std::abs(m3 / std::pow(m2, 1.5)), z * std::sqrt(6.0 / N));
  EXPECT_LT(std::abs(m4 / (m2 * m2) - 3.0), z * std::sqrt(24.0 / N));
  // Tail: P(|z| > 3) = 0.0026998; count ~ Binomial(N, p), 4.4-sigma band.
  int tail = 0;
  for (double v : x) tail += std::abs(v) > 3.0;
  const double p = 0.0026998, mu = N * p;
  EXPECT_LT(std::abs(tail - mu), z * std::sqrt(mu * (1 - p)));
}

TEST(PhiloxStream, AdjacentNormalsAreUncorrelated) {
  // Lag-1 correlation of N draws ~ N(0, 1/N): within 4.4/sqrt(N). Checks the Box-Muller pair
  // (cos and sin branches of one block) and consecutive blocks.
  const PhiloxStream s(7, 7, NoiseSource::kClock, 0);
  const int N = 200000;
  std::vector<double> x(N);
  s.normals(0, x);
  double even_odd = 0, lag1 = 0;
  for (int i = 0; i + 1 < N; i += 2) even_odd += x[i] * x[i + 1];
  for (int i = 1; i + 1 < N; i += 2) lag1 += x[i] * x[i + 1];
  EXPECT_LT(std::abs(even_odd / (N / 2)), 4.4 / std::sqrt(N / 2.0));
  EXPECT_LT(std::abs(lag1 / (N / 2)), 4.4 / std::sqrt(N / 2.0));
}

TEST(PhiloxStream, UniformIsOpenIntervalAndUniform) {
  EXPECT_GT(to_open_unit(0), 0.0);
  EXPECT_LT(to_open_unit(~0ULL), 1.0);
  // Chi-square over 20 bins, N = 200 000: 19 dof, P(chi2 > 43.8) = 1e-3.
  const PhiloxStream s(5, 0, NoiseSource::kGnssDropout, 3);
  const int N = 200000, B = 20;
  std::vector<int> bins(B, 0);
  for (int i = 0; i < N; ++i) bins[static_cast<int>(s.uniform(i) * B)]++;
  double chi2 = 0;
  for (int c : bins) chi2 += (c - N / double(B)) * (c - N / double(B)) / (N / double(B));
  EXPECT_LT(chi2, 43.8);
}

}  // namespace
}  // namespace navmc
