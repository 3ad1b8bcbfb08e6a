#include "navmc/run/innovation_whiteness.hpp"

#include <cmath>
#include <limits>

namespace navmc {

void WhitenessSums::add(const WhitenessSums& o) {
  for (int l = 0; l < kWhitenessLags; ++l) {
    lag_sum[static_cast<std::size_t>(l)] += o.lag_sum[static_cast<std::size_t>(l)];
    lag_count[static_cast<std::size_t>(l)] += o.lag_count[static_cast<std::size_t>(l)];
  }
  sq_sum += o.sq_sum;
  sq_count += o.sq_count;
}

double WhitenessSums::rho(int lag) const {
  if (lag < 1 || lag > kWhitenessLags) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t i = static_cast<std::size_t>(lag - 1);
  if (lag_count[i] == 0 || sq_count == 0 || !(sq_sum > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double mean_sq = sq_sum / static_cast<double>(sq_count);
  return lag_sum[i] / static_cast<double>(lag_count[i]) / mean_sq;
}

WhitenessTracker::WhitenessTracker()
    : channels_(std::make_unique<std::array<Channel, kWhitenessKinds * kWhitenessChannels>>()) {}

void WhitenessTracker::add(std::int64_t gps_epoch, int kind, int channel, double z) {
  if (!std::isfinite(z)) return;
  if (kind < 0 || kind >= kWhitenessKinds || channel < 0 || channel >= kWhitenessChannels) {
    ++untracked_;
    return;
  }
  Channel& c = (*channels_)[static_cast<std::size_t>(kind * kWhitenessChannels + channel)];
  WhitenessSums& s = sums_[static_cast<std::size_t>(kind)];
  if (c.last_epoch == gps_epoch) return;  // one value per channel and epoch
  if (c.last_epoch != gps_epoch - 1) c.length = 0;  // a gap breaks the sequence
  const double* prev = c.ring.data() + c.head + kWhitenessLags;  // prev[-l] = value at lag l
  for (int l = 1; l <= c.length; ++l) {
    s.lag_sum[static_cast<std::size_t>(l - 1)] += z * prev[-l];
    ++s.lag_count[static_cast<std::size_t>(l - 1)];
  }
  s.sq_sum += z * z;
  ++s.sq_count;
  c.ring[static_cast<std::size_t>(c.head)] = z;
  c.ring[static_cast<std::size_t>(c.head + kWhitenessLags)] = z;
  c.head = c.head + 1 == kWhitenessLags ? 0 : c.head + 1;
  if (c.length < kWhitenessLags) ++c.length;
  c.last_epoch = gps_epoch;
}

}  // namespace navmc
