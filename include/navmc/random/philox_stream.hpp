#pragma once
/// @file
/// Counter-based random streams. Every draw is a pure function of
/// (campaign seed, run index, noise source, substream, sample index), so results never depend on
/// thread count, scheduling or the standard library (no std::*_distribution is used).
///
/// Layout of one Philox4x32-10 call (Random123):
///   key     = {seed & 0xffffffff, seed >> 32}
///   counter = {run_index, (source << 16) | substream, block & 0xffffffff, block >> 32}
/// Each call yields two 64-bit words; sample index k uses block k/2, word k%2.
/// normal(k) uses the project's own Box-Muller transform on the two uniforms of block k/2
/// (cos branch for even k, sin branch for odd k), so normal(2j) and normal(2j+1) are independent.
/// A stream should be used either for normals or for uniforms, never both.
///
/// The transform (box_muller()) uses its own branch-free log and sin/cos kernels (fdlibm/musl
/// polynomials, < 1 ulp each; the normals agree with a libm Box-Muller to ~1e-15) instead of
/// libm, so that 8 blocks are transformed at once in vector registers: ~3 ns per normal in
/// batches instead of ~20-40 ns. Every path (normal, normals, NormalCursor, box_muller) runs
/// the same compiled kernel, so they agree bitwise, and a given binary gives the same values
/// on every machine. Builds with different instruction sets (NAVMC_NATIVE on/off: FMA
/// contraction) may differ in the last bits.

#include <cstdint>
#include <span>

namespace navmc {

/// Named noise sources. Values are part of the reproducibility contract: never renumber.
enum class NoiseSource : std::uint16_t {
  kInitialError = 1,     ///< initial INS/clock errors drawn from P0
  kImuAccelWhite = 2,    ///< accelerometer velocity random walk
  kImuGyroWhite = 3,     ///< gyro angle random walk
  kImuAccelTurnOn = 4,   ///< accelerometer turn-on bias
  kImuGyroTurnOn = 5,    ///< gyro turn-on bias
  kImuAccelMarkov = 6,   ///< accelerometer Gauss-Markov bias driving noise
  kImuGyroMarkov = 7,    ///< gyro Gauss-Markov bias driving noise
  kImuAccelRandomWalk = 8,  ///< accelerometer bias random walk
  kImuGyroRandomWalk = 9,   ///< gyro bias random walk
  kImuScaleMisalign = 10,   ///< scale-factor and misalignment draws
  kImuGSensitivity = 11,    ///< gyro g-sensitivity draws
  kClock = 20,              ///< receiver clock bias/drift
  kGnssCode = 21,           ///< pseudorange tracking noise (substream = PRN)
  kGnssRate = 22,           ///< pseudorange-rate tracking noise (substream = PRN)
  kGnssIono = 23,           ///< residual ionosphere Gauss-Markov (substream = PRN)
  kGnssTropo = 24,          ///< residual troposphere Gauss-Markov (substream = PRN)
  kGnssSatellite = 25,      ///< residual satellite clock/ephemeris Gauss-Markov (substream = PRN)
  kGnssMultipath = 26,      ///< multipath Gauss-Markov (substream = PRN)
  kGnssDropout = 27,        ///< random per-satellite dropouts (uniforms; substream = PRN)
  kGnssSelection = 28,      ///< random choice of satellites in partial outages (uniforms)
  kTrajectory = 30,         ///< randomised trajectory parameters (uniforms)
};

/// One independent random stream. Cheap to copy; all methods are const and thread-safe.
class PhiloxStream {
 public:
  /// Philox blocks generated and transformed per kernel call (16 normals).
  static constexpr int kBlocksPerKernel = 8;

  PhiloxStream(std::uint64_t campaign_seed, std::uint32_t run_index, NoiseSource source,
               std::uint16_t substream = 0);

  /// Standard normal variate number `k` of this stream.
  double normal(std::uint64_t k) const;
  /// Uniform variate number `k` of this stream, in the open interval (0, 1).
  double uniform(std::uint64_t k) const;
  /// Fills out[j] = normal(first + j). Faster than repeated normal() (one Philox call per pair).
  void normals(std::uint64_t first, std::span<double> out) const;

  /// The two raw 64-bit words of block `block`.
  void raw_block(std::uint64_t block, std::uint64_t& w0, std::uint64_t& w1) const;
  /// raw_block() of blocks first_block .. first_block + kBlocksPerKernel - 1 (vectorised).
  void raw_blocks(std::uint64_t first_block, std::uint64_t* w0, std::uint64_t* w1) const;
  /// normal(2 first_block + j) for j = 0 .. 2 kBlocksPerKernel - 1 into out[j].
  void normal_blocks(std::uint64_t first_block, double* out) const;

 private:
  std::uint32_t key_[2];
  std::uint32_t ctr_hi_[2];  // run index, (source << 16) | substream
};

/// Map a 64-bit word to the open interval (0, 1) with 52 random bits: (top52 + 0.5) * 2^-52.
double to_open_unit(std::uint64_t w);

/// Box-Muller pair from two (0,1) uniforms: z0 = r cos(2 pi u2), z1 = r sin(2 pi u2),
/// r = sqrt(-2 ln u1).
void box_muller(double u1, double u2, double& z0, double& z1);

/// Sequential reader over a stream with a running sample index; convenient in hot loops where
/// sample k is always followed by k+1. The index is the sole state (values are cached 16 at a
/// time), so a cursor can be recreated at any index to reproduce the same values.
class NormalCursor {
 public:
  explicit NormalCursor(const PhiloxStream& s, std::uint64_t start = 0) : s_(s), k_(start) {}
  double next();
  std::uint64_t index() const { return k_; }

 private:
  static constexpr std::uint64_t kChunk = 2 * PhiloxStream::kBlocksPerKernel;
  PhiloxStream s_;
  std::uint64_t k_;
  std::uint64_t cached_chunk_ = ~std::uint64_t{0};
  double cached_[kChunk] = {};
};

}  // namespace navmc
