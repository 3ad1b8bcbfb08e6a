#include "navmc/random/philox_stream.hpp"

#include <Random123/philox.h>

#include <cmath>
#include <numbers>

namespace navmc {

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

double to_open_unit(std::uint64_t w) {
  // 52 bits, centred in their cell: the largest value 1 - 2^-53 is still representable below 1
  // (with 53 bits the top cell's centre would round up to exactly 1.0).
  constexpr double kTwoPowMinus52 = 1.0 / 4503599627370496.0;
  return (static_cast<double>(w >> 12) + 0.5) * kTwoPowMinus52;
}

void box_muller(double u1, double u2, double& z0, double& z1) {
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  z0 = r * std::cos(a);
  z1 = r * std::sin(a);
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
  std::size_t j = 0;
  std::uint64_t k = first;
  if ((k & 1u) && j < out.size()) {
    out[j++] = normal(k++);
  }
  for (; j + 1 < out.size(); j += 2, k += 2) {
    std::uint64_t w0, w1;
    raw_block(k >> 1, w0, w1);
    box_muller(to_open_unit(w0), to_open_unit(w1), out[j], out[j + 1]);
  }
  if (j < out.size()) out[j] = normal(k);
}

double NormalCursor::next() {
  const std::uint64_t block = k_ >> 1;
  if (block != cached_block_) {
    std::uint64_t w0, w1;
    s_.raw_block(block, w0, w1);
    box_muller(to_open_unit(w0), to_open_unit(w1), cached_[0], cached_[1]);
    cached_block_ = block;
  }
  return cached_[(k_++) & 1u];
}

}  // namespace navmc
