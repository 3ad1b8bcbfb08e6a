#include "navmc/random/philox_stream.hpp"

#include <Random123/philox.h>

#include <bit>
#include <cmath>
#include <numbers>

namespace navmc {

namespace {

constexpr int kLanes = PhiloxStream::kBlocksPerKernel;

// ---- Box-Muller kernel --------------------------------------------------------------------------
// Every normal of every path (normal(), normals(), NormalCursor, box_muller()) goes through
// box_muller_lanes(), one out-of-line function, so all paths execute the same instructions and
// agree bitwise. Its loop has no branches and no libm calls, so the compiler vectorises it (8
// lanes = one AVX-512 register, two AVX2 or four SSE2 registers: IEEE operations are lane-wise, so
// the vector width never changes a value). log and sin/cos are the fdlibm/musl kernels
// (error < 1 ulp); no -ffast-math anywhere.

// log(x) for finite x > 0 in the normal range (x >= 2^-53 here): x = 2^k m, m in [sqrt(2)/2,
// sqrt(2)), f = m - 1, s = f / (2 + f), log(1 + f) = f - s (f - R(s^2)) (fdlibm e_log.c).
inline double log_kernel(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
                   Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
                   Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
                   Lg7 = 1.479819860511658591e-01;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  std::int64_t k = static_cast<std::int64_t>(bits >> 52) - 1023;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL);
  const bool big = m > std::numbers::sqrt2;
  m = big ? 0.5 * m : m;
  k += big ? 1 : 0;
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  const double w = z * z;
  const double t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const double t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const double R = t2 + t1;
  const double hfsq = 0.5 * f * f;
  const double dk = static_cast<double>(k);
  return dk * kLn2Hi - ((hfsq - (s * (hfsq + R) + dk * kLn2Lo)) - f);
}

// sin and cos on [-pi/4, pi/4] (musl __sin / __cos kernels, y = 0).
inline void sincos_kernel(double x, double& s_out, double& c_out) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x;
  const double w = z * z;
  const double rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  s_out = x + z * x * (S1 + z * rs);
  const double rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  const double one_m_hz = 1.0 - hz;
  c_out = one_m_hz + (((1.0 - one_m_hz) - hz) + z * rc);
}

// z0 = r cos(2 pi u2), z1 = r sin(2 pi u2), r = sqrt(-2 ln u1), for kLanes pairs.
// Range reduction of the angle is exact: 4 u2 = q + f with q = nearest integer (by the 1.5 * 2^52
// rounding trick, exact for |t| < 2^51), f in [-1/2, 1/2] exact, angle = q pi/2 + f pi/2.
[[gnu::noinline]] void box_muller_lanes(const double* __restrict u1, const double* __restrict u2,
                                        double* __restrict z0, double* __restrict z1) {
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  for (int l = 0; l < kLanes; ++l) {
    // This file is compiled with -fno-math-errno (src/random/CMakeLists.txt): sqrt's errno store
    // would block vectorisation; -2 ln u1 > 0 always, and no value changes.
    const double r = std::sqrt(-2.0 * log_kernel(u1[l]));
    const double t = 4.0 * u2[l];
    const double qd = (t + kRound) - kRound;
    const double x = (t - qd) * kHalfPi;
    double s, c;
    sincos_kernel(x, s, c);
    const int q = static_cast<int>(qd) & 3;
    // (cos, sin) of q pi/2 + x: q = 0 (c, s), 1 (-s, c), 2 (-c, -s), 3 (s, -c).
    const double cq = (q & 1) ? s : c;
    const double sq = (q & 1) ? c : s;
    z0[l] = r * (((q + 1) & 2) ? -cq : cq);
    z1[l] = r * ((q & 2) ? -sq : sq);
  }
}

// ---- Philox4x32-10 on kLanes consecutive blocks (bitwise equal to r123::Philox4x32) ------------
inline void philox_lanes(const std::uint32_t key[2], const std::uint32_t hi[2],
                         std::uint64_t first_block, std::uint64_t* __restrict w0,
                         std::uint64_t* __restrict w1) {
  constexpr std::uint64_t kM0 = PHILOX_M4x32_0, kM1 = PHILOX_M4x32_1;
  std::uint32_t c0[kLanes], c1[kLanes], c2[kLanes], c3[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const std::uint64_t b = first_block + static_cast<std::uint64_t>(l);
    c0[l] = hi[0];
    c1[l] = hi[1];
    c2[l] = static_cast<std::uint32_t>(b & 0xffffffffu);
    c3[l] = static_cast<std::uint32_t>(b >> 32);
  }
  std::uint32_t k0 = key[0], k1 = key[1];
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += PHILOX_W32_0;
      k1 += PHILOX_W32_1;
    }
    for (int l = 0; l < kLanes; ++l) {
      const std::uint64_t p0 = kM0 * c0[l];
      const std::uint64_t p1 = kM1 * c2[l];
      const std::uint32_t n0 = static_cast<std::uint32_t>(p1 >> 32) ^ c1[l] ^ k0;
      const std::uint32_t n2 = static_cast<std::uint32_t>(p0 >> 32) ^ c3[l] ^ k1;
      c1[l] = static_cast<std::uint32_t>(p1);
      c3[l] = static_cast<std::uint32_t>(p0);
      c0[l] = n0;
      c2[l] = n2;
    }
  }
  for (int l = 0; l < kLanes; ++l) {
    w0[l] = (static_cast<std::uint64_t>(c1[l]) << 32) | c0[l];
    w1[l] = (static_cast<std::uint64_t>(c3[l]) << 32) | c2[l];
  }
}

inline double open_unit(std::uint64_t w) {
  constexpr double kTwoPowMinus52 = 1.0 / 4503599627370496.0;
  return (static_cast<double>(static_cast<std::int64_t>(w >> 12)) + 0.5) * kTwoPowMinus52;
}

}  // namespace

PhiloxStream::PhiloxStream(std::uint64_t campaign_seed, std::uint32_t run_index,
                           NoiseSource source, std::uint16_t substream)
    : key_{static_cast<std::uint32_t>(campaign_seed & 0xffffffffu),
           static_cast<std::uint32_t>(campaign_seed >> 32)},
      ctr_hi_{run_index, (static_cast<std::uint32_t>(source) << 16) | substream} {}

void PhiloxStream::raw_block(std::uint64_t block, std::uint64_t& w0, std::uint64_t& w1) const {
  r123::Philox4x32 rng;
  r123::Philox4x32::ctr_type c = {{ctr_hi_[0], ctr_hi_[1],
                                   static_cast<std::uint32_t>(block & 0xffffffffu),
                                   static_cast<std::uint32_t>(block >> 32)}};
  r123::Philox4x32::key_type k = {{key_[0], key_[1]}};
  const r123::Philox4x32::ctr_type r = rng(c, k);
  w0 = (static_cast<std::uint64_t>(r[1]) << 32) | r[0];
  w1 = (static_cast<std::uint64_t>(r[3]) << 32) | r[2];
}

void PhiloxStream::raw_blocks(std::uint64_t first_block, std::uint64_t* w0,
                              std::uint64_t* w1) const {
  philox_lanes(key_, ctr_hi_, first_block, w0, w1);
}

double to_open_unit(std::uint64_t w) {
  // 52 bits, centred in their cell: the largest value 1 - 2^-53 is still representable below 1
  // (with 53 bits the top cell's centre would round up to exactly 1.0).
  return open_unit(w);
}

void box_muller(double u1, double u2, double& z0, double& z1) {
  double a[kLanes], b[kLanes], c[kLanes], d[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    a[l] = u1;
    b[l] = u2;
  }
  box_muller_lanes(a, b, c, d);
  z0 = c[0];
  z1 = d[0];
}

void PhiloxStream::normal_blocks(std::uint64_t first_block, double* out) const {
  std::uint64_t w0[kLanes], w1[kLanes];
  philox_lanes(key_, ctr_hi_, first_block, w0, w1);
  double u1[kLanes], u2[kLanes], z0[kLanes], z1[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    u1[l] = open_unit(w0[l]);
    u2[l] = open_unit(w1[l]);
  }
  box_muller_lanes(u1, u2, z0, z1);
  for (int l = 0; l < kLanes; ++l) {
    out[2 * l] = z0[l];
    out[2 * l + 1] = z1[l];
  }
}

double PhiloxStream::uniform(std::uint64_t k) const {
  std::uint64_t w0, w1;
  raw_block(k >> 1, w0, w1);
  return to_open_unit((k & 1u) ? w1 : w0);
}

double PhiloxStream::normal(std::uint64_t k) const {
  std::uint64_t w0, w1;
  raw_block(k >> 1, w0, w1);
  double z0, z1;
  box_muller(to_open_unit(w0), to_open_unit(w1), z0, z1);
  return (k & 1u) ? z1 : z0;
}

void PhiloxStream::normals(std::uint64_t first, std::span<double> out) const {
  constexpr std::size_t kChunk = 2 * kLanes;
  std::size_t j = 0;
  std::uint64_t k = first;
  // Leading partial chunk: start on a block boundary (even index).
  if ((k & 1u) && j < out.size()) out[j++] = normal(k++);
  double buf[kChunk];
  while (out.size() - j >= kChunk) {
    normal_blocks(k >> 1, out.data() + j);
    j += kChunk;
    k += kChunk;
  }
  if (j < out.size()) {
    normal_blocks(k >> 1, buf);
    for (std::size_t i = 0; j < out.size(); ++i) out[j++] = buf[i];
  }
}

double NormalCursor::next() {
  const std::uint64_t chunk = k_ / kChunk;
  if (chunk != cached_chunk_) {
    s_.normal_blocks(chunk * (kChunk / 2), cached_);
    cached_chunk_ = chunk;
  }
  return cached_[(k_++) % kChunk];
}

}  // namespace navmc
