// Accuracy table: ensemble RMS and 95th percentile of |error| per quantity and outage phase,
// pooled over the ok runs and the phase's epochs (log-binned, so memory does not grow with runs).
#include "cell_parts.hpp"

#include "navmc/units.hpp"

#include <cmath>

namespace navmc::analysis::detail {
namespace {

enum class Source { kPosNed, kVelNed, kAttRpy, kAttNed, kErrorState, kHorizontal };

struct Quantity {
  const char* group;
  const char* name;
  const char* unit;
  Source source;
  int index;
  double scale;  // SI value / scale = display value
};

const std::vector<Quantity>& quantities() {
  static const std::vector<Quantity> q = {
      {"position", "north", "m", Source::kPosNed, 0, 1.0},
      {"position", "east", "m", Source::kPosNed, 1, 1.0},
      {"position", "down", "m", Source::kPosNed, 2, 1.0},
      {"position", "horizontal", "m", Source::kHorizontal, 0, 1.0},
      {"velocity", "north", "m/s", Source::kVelNed, 0, 1.0},
      {"velocity", "east", "m/s", Source::kVelNed, 1, 1.0},
      {"velocity", "down", "m/s", Source::kVelNed, 2, 1.0},
      {"attitude", "roll", "deg", Source::kAttRpy, 0, 1.0},
      {"attitude", "pitch", "deg", Source::kAttRpy, 1, 1.0},
      {"attitude", "yaw", "deg", Source::kAttRpy, 2, 1.0},
      {"attitude (NED small angles)", "north", "deg", Source::kAttNed, 0, 1.0},
      {"attitude (NED small angles)", "east", "deg", Source::kAttNed, 1, 1.0},
      {"attitude (NED small angles)", "down", "deg", Source::kAttNed, 2, 1.0},
      {"accel bias", "x", "ug", Source::kErrorState, state::kBa, units::kMicroG},
      {"accel bias", "y", "ug", Source::kErrorState, state::kBa + 1, units::kMicroG},
      {"accel bias", "z", "ug", Source::kErrorState, state::kBa + 2, units::kMicroG},
      {"gyro bias", "x", "deg/h", Source::kErrorState, state::kBg, units::kDegPerHour},
      {"gyro bias", "y", "deg/h", Source::kErrorState, state::kBg + 1, units::kDegPerHour},
      {"gyro bias", "z", "deg/h", Source::kErrorState, state::kBg + 2, units::kDegPerHour},
      {"clock", "bias", "m", Source::kErrorState, state::kClkBias, 1.0},
      {"clock", "drift", "m/s", Source::kErrorState, state::kClkDrift, 1.0},
  };
  return q;
}

double value(const RunHistory& h, const Quantity& q, std::size_t k) {
  const std::size_t i = static_cast<std::size_t>(q.index);
  switch (q.source) {
    case Source::kPosNed: return h.pos_ned[k * 3 + i];
    case Source::kVelNed: return h.vel_ned[k * 3 + i];
    case Source::kAttRpy: return h.att_rpy_deg[k * 3 + i];
    case Source::kAttNed: return h.att_ned_deg[k * 3 + i];
    case Source::kErrorState: return h.error[k * static_cast<std::size_t>(h.width) + i];
    case Source::kHorizontal: return std::hypot(h.pos_ned[k * 3], h.pos_ned[k * 3 + 1]);
  }
  return kNaN;
}

bool applies(const Quantity& q, const CellInfo& c) {
  if (q.source == Source::kAttNed) return c.has_att_error_ned;
  return q.source != Source::kErrorState || q.index < c.n_states;
}

}  // namespace

AccuracyPass::AccuracyPass(const CellInfo& cell, const std::vector<double>& time, int n_phases)
    : cell_(cell),
      time_(time),
      hist_(quantities().size(), std::vector<LogHistogram>(static_cast<std::size_t>(n_phases))) {}

void AccuracyPass::add(const RunHistory& h, int epochs) {
  for (int k = 0; k < epochs; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const std::size_t ph = static_cast<std::size_t>(phase_of(cell_, time_[kk]));
    for (std::size_t q = 0; q < quantities().size(); ++q) {
      const Quantity& Q = quantities()[q];
      if (applies(Q, cell_)) hist_[q][ph].add(value(h, Q, kk) / Q.scale);
    }
  }
}

std::vector<AccuracyRow> AccuracyPass::rows() const {
  std::vector<AccuracyRow> out;
  for (std::size_t q = 0; q < quantities().size(); ++q) {
    const Quantity& Q = quantities()[q];
    if (!applies(Q, cell_)) continue;
    AccuracyRow row{Q.group, Q.name, Q.unit, {}};
    // A phase without samples (e.g. before the outage when the --from-s window starts later)
    // has no RMS: NaN ("n/a"), not 0.
    for (const LogHistogram& h : hist_[q])
      row.phases.push_back({h.count() > 0 ? h.rms() : kNaN, h.percentile(0.95), h.count()});
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace navmc::analysis::detail
