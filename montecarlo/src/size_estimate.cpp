// Output size of a campaign from the schema's dataset shapes (size_estimate.hpp).
#include "navmc/montecarlo/size_estimate.hpp"

#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/results_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace navmc::mc {
namespace {

// Innovation rows per record epoch for the expected size: about 10 satellites in view, a
// pseudorange and a rate each (tight), or the 6 fix components (loose).
constexpr double kInnovationRowsPerEpochTight = 20.0;
constexpr double kInnovationRowsPerEpochLoose = 6.0;
// Deflate (with shuffle) gains little on navmc's histories, which are mostly noise-like doubles:
// measured on ci-tiny (full store with covariance, 40 s runs), the bytes each added run takes are
// 1/1.12 of its uncompressed data at 1 s records and 1/1.25 at 0.2 s records; a cell's metadata
// (object headers, attributes, chunk indexes) adds about 130 kB. kTypicalDeflateRatio and
// kCellOverheadBytes give the expected size (within 10 % of those files). The refusal bound
// assumes a ratio of 12, ten times the ratios measured, and no metadata: a campaign that fits is
// refused only if its data compress ten times better than navmc's do (possible only for runs
// that end almost at once, whose histories are fill values).
constexpr double kTypicalDeflateRatio = 1.2;
constexpr double kMaxDeflateRatio = 12.0;
constexpr double kCellOverheadBytes = 150e3;

std::uint64_t element_bytes(schema::Element e) {
  using schema::Element;
  switch (e) {
    case Element::kF64:
    case Element::kI64: return 8;
    case Element::kI32:
    case Element::kU32: return 4;
    case Element::kI16: return 2;
    case Element::kI8:
    case Element::kU8: return 1;
    case Element::kReason: return schema::kReasonBytes;
    case Element::kInnovation: return sizeof(schema::InnovationRecord);
  }
  return 8;
}

// Records per run, and how many of them fall on GPS epochs (only those carry innovations): every
// N-th GPS epoch or every N-th IMU step from t = 0 (the extra record at an unaligned end is
// neglected).
struct RecordCount {
  double all = 0.0;
  double at_gps = 0.0;
};
RecordCount record_epochs_per_run(const Scenario& s, double duration) {
  if (s.record.every_n_imu_steps <= 0) {
    const double e = std::floor(duration * s.gnss.rate_hz / s.record.every_n_gps_epochs + 1e-9) + 1.0;
    return {e, e};
  }
  const long long n = s.record.every_n_imu_steps;
  const long long per_gps = std::max(1LL, std::llround(s.imu_rate_hz / s.gnss.rate_hz));
  const double steps = std::floor(duration * s.imu_rate_hz + 1e-9);
  return {std::floor(steps / static_cast<double>(n) + 1e-9) + 1.0,
          std::floor(steps / static_cast<double>(std::lcm(n, per_gps)) + 1e-9) + 1.0};
}

bool stored(const schema::DatasetDef& d, const Campaign& c, const Cell& cell, std::uint64_t showcase_runs) {
  using schema::Presence;
  const bool full = c.store == StoreMode::kFull;
  switch (d.presence) {
    case Presence::kAlways: return true;
    case Presence::kFullStore: return full;
    case Presence::kFullCovariance: return full && cell.scenario.record.full_covariance;
    case Presence::kInnovations: return full && c.output.innovations;
    case Presence::kShowcase: return showcase_runs > 0;
  }
  return false;
}

}  // namespace

SizeEstimate estimate_output_size(const Campaign& campaign, const std::vector<double>& cell_duration_s) {
  SizeEstimate e;
  const bool compressed = campaign.output.compression_level > 0;
  const std::uint64_t runs = campaign.runs;
  const std::uint64_t showcase = std::min<std::uint64_t>(
      static_cast<std::uint64_t>(std::max(0, campaign.output.trajectory_runs)), runs);
  double uncompressed = 0.0, innovation_bytes = 0.0;
  for (std::size_t i = 0; i < campaign.cells.size(); ++i) {
    const Cell& cell = campaign.cells[i];
    const Scenario& s = cell.scenario;
    const double duration = i < cell_duration_s.size() ? std::max(0.0, cell_duration_s[i]) : 0.0;
    // A record every every_n GPS epochs (or IMU steps) from t = 0, and at the end.
    const RecordCount rc = record_epochs_per_run(s, duration);
    const double epochs = rc.all;
    e.record_epochs += static_cast<std::uint64_t>(epochs) * runs;
    schema::CellExtent x;
    x.runs = runs;
    x.epochs = static_cast<hsize_t>(epochs);
    x.showcase_runs = showcase;
    for (const schema::DatasetDef& d : schema::cell_datasets()) {
      if (!stored(d, campaign, cell, showcase)) continue;
      if (d.shape == schema::Shape::kInnovations) {
        const double rows = s.coupling == Coupling::kTight ? kInnovationRowsPerEpochTight : kInnovationRowsPerEpochLoose;
        innovation_bytes += rows * rc.at_gps * static_cast<double>(runs) * static_cast<double>(element_bytes(d.element));
        continue;
      }
      double n = 1.0;
      for (hsize_t v : schema::shape_of(d, x)) n *= static_cast<double>(v);
      uncompressed += n * static_cast<double>(element_bytes(d.element));
    }
  }
  const double total = uncompressed + innovation_bytes;
  const double overhead = kCellOverheadBytes * static_cast<double>(campaign.cells.size());
  e.uncompressed_bytes = static_cast<std::uint64_t>(total);
  e.expected_bytes = static_cast<std::uint64_t>((compressed ? total / kTypicalDeflateRatio : total) + overhead);
  e.minimum_bytes = static_cast<std::uint64_t>(compressed ? uncompressed / kMaxDeflateRatio : uncompressed);
  return e;
}

std::string format_bytes(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  if (b >= 1e12) return fmt::format("{:.2f} TB", b / 1e12);
  if (b >= 1e9) return fmt::format("{:.2f} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.1f} MB", b / 1e6);
  if (b >= 1e3) return fmt::format("{:.0f} kB", b / 1e3);
  return fmt::format("{} B", bytes);
}

}  // namespace navmc::mc
