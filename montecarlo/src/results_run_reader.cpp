// RunReader (results_run_reader.hpp): the inverse of results_run.cpp for one completed run.
#include "results_run_reader.hpp"

#include "navmc/montecarlo/results_schema.hpp"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;

template <typename T>
T read_one(const h5::Id& d, std::uint32_t r) {
  T v{};
  h5::read(d, {r}, {1}, &v);
  return v;
}

}  // namespace

RunReader::RunReader(const std::string& path) : path_(path), file_(h5::open_file_for_reading(path)) {}

const h5::Id& RunReader::d(const char* name) const {
  const auto it = ds_.find(name);
  if (it == ds_.end())
    throw std::runtime_error(fmt::format("{}: cell {}: dataset {} missing", path_, cell_, name));
  return it->second;
}

void RunReader::open_cell(int index, std::uint32_t runs) {
  ds_.clear();
  group_ = h5::open_group(file_, std::string(schema::kCellsGroup) + "/" + schema::cell_group_name(index));
  cell_ = index;
  for (const schema::DatasetDef& def : schema::cell_datasets())
    if (h5::exists(group_, def.name)) ds_.emplace(def.name, h5::open_dataset(group_, def.name));
  const h5::Id& t = d(ds::kTime);
  times_.assign(h5::dims(t)[0], 0.0);
  if (!times_.empty()) h5::read(t, {0}, {times_.size()}, times_.data());
  done_.assign(runs, 0);
  const h5::Id& flags = d(ds::kRunDone);
  if (h5::dims(flags)[0] != runs)
    throw std::runtime_error(fmt::format("{}: cell {}: run_done has {} rows, expected {}", path_, index,
                                         h5::dims(flags)[0], runs));
  if (runs > 0) h5::read(flags, {0}, {runs}, done_.data());
  showcase_runs_ = has(ds::kTruthStates) ? h5::dims(d(ds::kTruthStates))[0] : 0;
}

RunResult RunReader::read(std::uint32_t r, std::uint64_t seed) const {
  RunResult run;
  run.seed = seed;
  run.run_index = r;
  run.status = static_cast<RunStatus>(read_one<std::int8_t>(d(ds::kRunStatus), r));
  {
    const h5::Id t = h5::fixed_string_type(schema::kReasonBytes);
    char buf[schema::kReasonBytes] = {};
    h5::read(d(ds::kRunReason), t, {r}, {1}, buf);
    std::size_t len = 0;
    while (len < schema::kReasonBytes && buf[len]) ++len;
    run.reason.assign(buf, len);
  }
  run.n_states = read_one<std::int8_t>(d(ds::kRunNStates), r);
  run.wall_time_s = read_one<double>(d(ds::kRunWallTimeS), r);
  run.gps_epochs = read_one<std::int64_t>(d(ds::kRunGpsEpochs), r);
  run.updates = read_one<std::int64_t>(d(ds::kRunUpdates), r);
  run.measurements = read_one<std::int64_t>(d(ds::kRunMeasurements), r);
  run.rejected = read_one<std::int64_t>(d(ds::kRunRejected), r);
  run.min_satellites = read_one<std::int16_t>(d(ds::kRunMinSatellites), r);
  run.max_satellites = read_one<std::int16_t>(d(ds::kRunMaxSatellites), r);
  run.mean_satellites = read_one<double>(d(ds::kRunMeanSatellites), r);
  run.denial_start = read_one<double>(d(ds::kRunDenialStartS), r);
  run.denial_end = read_one<double>(d(ds::kRunDenialEndS), r);
  run.large_error = read_one<std::uint8_t>(d(ds::kRunLargeError), r) != 0;
  run.large_error_time = read_one<double>(d(ds::kRunLargeErrorTimeS), r);
  {
    constexpr std::size_t K = kWhitenessKinds, L = kWhitenessLags;
    std::array<double, K * L> lsum{};
    std::array<std::int64_t, K * L> lcount{};
    std::array<double, K> qsum{};
    std::array<std::int64_t, K> qcount{};
    h5::read(d(ds::kRunWhitenessLagSum), {r, 0, 0}, {1, K, L}, lsum.data());
    h5::read(d(ds::kRunWhitenessLagCount), {r, 0, 0}, {1, K, L}, lcount.data());
    h5::read(d(ds::kRunWhitenessSqSum), {r, 0}, {1, K}, qsum.data());
    h5::read(d(ds::kRunWhitenessSqCount), {r, 0}, {1, K}, qcount.data());
    for (std::size_t m = 0; m < K; ++m) {
      WhitenessSums& w = run.whiteness[m];
      for (std::size_t l = 0; l < L; ++l) {
        w.lag_sum[l] = lsum[m * L + l];
        w.lag_count[l] = lcount[m * L + l];
      }
      w.sq_sum = qsum[m];
      w.sq_count = qcount[m];
    }
  }
  read_records(r, run);
  return run;
}

void RunReader::read_records(std::uint32_t r, RunResult& run) const {
  const hsize_t n = static_cast<hsize_t>(read_one<std::int32_t>(d(ds::kRunNEpochs), r));
  if (n == 0) return;
  if (!has(ds::kError))
    throw std::runtime_error(fmt::format("{}: cell {}: run {} has {} records but the file keeps no per-run "
                                         "histories (store = \"summary\" and not a shard)",
                                         path_, cell_, r, n));
  if (n > times_.size())
    throw std::runtime_error(fmt::format("{}: cell {}: run {} has {} records, the cell {} epochs", path_, cell_, r,
                                         n, times_.size()));
  // Widths from the file: the cell's recorded layout (at least 17 states and 6 blocks).
  const hsize_t W = h5::dims(d(ds::kError))[2], B = h5::dims(d(ds::kNeesBlock))[2];
  if (W > static_cast<hsize_t>(kMaxRecordedStates) || B > static_cast<hsize_t>(kMaxRecordedBlocks))
    throw std::runtime_error(fmt::format("{}: cell {}: {} recorded states in {} blocks; this build records at "
                                         "most {} in {}",
                                         path_, cell_, W, B, kMaxRecordedStates, kMaxRecordedBlocks));
  std::vector<double> err(n * W), sig(n * W), nees(n), blk(n * B), nis(n);
  std::vector<double> pos(n * 3), vel(n * 3), att(n * 3);
  // att_error_ned_deg: format 1.3 (absent from shards of older builds: NaN)
  std::vector<double> att_ned(n * 3, std::numeric_limits<double>::quiet_NaN());
  std::vector<std::int16_t> dof(n), nsat(n), nrej(n);
  std::vector<std::uint32_t> ev(n);
  h5::read(d(ds::kError), {r, 0, 0}, {1, n, W}, err.data());
  h5::read(d(ds::kSigma), {r, 0, 0}, {1, n, W}, sig.data());
  h5::read(d(ds::kNees), {r, 0}, {1, n}, nees.data());
  h5::read(d(ds::kNeesBlock), {r, 0, 0}, {1, n, B}, blk.data());
  h5::read(d(ds::kNis), {r, 0}, {1, n}, nis.data());
  h5::read(d(ds::kNisDof), {r, 0}, {1, n}, dof.data());
  h5::read(d(ds::kNSatellites), {r, 0}, {1, n}, nsat.data());
  h5::read(d(ds::kNRejected), {r, 0}, {1, n}, nrej.data());
  h5::read(d(ds::kEvents), {r, 0}, {1, n}, ev.data());
  h5::read(d(ds::kPosErrorNed), {r, 0, 0}, {1, n, 3}, pos.data());
  h5::read(d(ds::kVelErrorNed), {r, 0, 0}, {1, n, 3}, vel.data());
  h5::read(d(ds::kAttErrorRpyDeg), {r, 0, 0}, {1, n, 3}, att.data());
  if (has(ds::kAttErrorNedDeg)) h5::read(d(ds::kAttErrorNedDeg), {r, 0, 0}, {1, n, 3}, att_ned.data());
  run.records.resize(n);
  for (hsize_t k = 0; k < n; ++k) {
    EpochRecord& e = run.records[k];
    e.t = times_[k];
    e.error.resize(static_cast<Eigen::Index>(W));
    e.sigma.resize(static_cast<Eigen::Index>(W));
    for (hsize_t j = 0; j < W; ++j) {
      e.error(static_cast<int>(j)) = err[k * W + j];
      e.sigma(static_cast<int>(j)) = sig[k * W + j];
    }
    e.nees = nees[k];
    e.block_nees.resize(static_cast<Eigen::Index>(B));
    for (hsize_t j = 0; j < B; ++j) e.block_nees(static_cast<Eigen::Index>(j)) = blk[k * B + j];
    e.nis = nis[k];
    e.nis_dof = dof[k];
    e.n_satellites = nsat[k];
    e.n_rejected = nrej[k];
    e.events = ev[k];
    for (int j = 0; j < 3; ++j) {
      e.pos_error_ned(j) = pos[k * 3 + static_cast<hsize_t>(j)];
      e.vel_error_ned(j) = vel[k * 3 + static_cast<hsize_t>(j)];
      e.att_error_rpy_deg(j) = att[k * 3 + static_cast<hsize_t>(j)];
      e.att_error_ned_deg(j) = att_ned[k * 3 + static_cast<hsize_t>(j)];
    }
  }
  if (has(ds::kCovariance)) {
    std::vector<double> P(n * W * W);
    h5::read(d(ds::kCovariance), {r, 0, 0, 0}, {1, n, W, W}, P.data());
    run.covariances.assign(n, RecordCov(static_cast<Eigen::Index>(W), static_cast<Eigen::Index>(W)));
    for (hsize_t k = 0; k < n; ++k)
      for (hsize_t i = 0; i < W; ++i)
        for (hsize_t j = 0; j < W; ++j)
          run.covariances[k](static_cast<int>(i), static_cast<int>(j)) = P[(k * W + i) * W + j];
  }
  if (has(ds::kInnovations)) read_innovations(r, run);
  if (r < showcase_runs_) {
    constexpr hsize_t w = kNavComponents;
    std::vector<double> tr(n * w), es(n * w);
    h5::read(d(ds::kTruthStates), {r, 0, 0}, {1, n, w}, tr.data());
    h5::read(d(ds::kEstimateStates), {r, 0, 0}, {1, n, w}, es.data());
    for (hsize_t k = 0; k < n; ++k)
      for (hsize_t j = 0; j < w; ++j) {
        run.records[k].truth_states[j] = tr[k * w + j];
        run.records[k].estimate_states[j] = es[k * w + j];
      }
  }
}

void RunReader::read_innovations(std::uint32_t r, RunResult& run) const {
  const hsize_t n = run.records.size();
  const auto start = read_one<std::int64_t>(d(ds::kRunInnovationStart), r);
  const auto total = read_one<std::int64_t>(d(ds::kRunInnovationCount), r);
  std::vector<std::int16_t> count(n);
  h5::read(d(ds::kInnovationCount), {r, 0}, {1, n}, count.data());
  std::int64_t sum = 0;
  for (std::int16_t c : count) sum += c;
  const hsize_t rows_stored = h5::dims(d(ds::kInnovations))[0];
  if (sum != total || start < 0 || static_cast<hsize_t>(start + total) > rows_stored)
    throw std::runtime_error(fmt::format("{}: cell {}: run {}: innovation rows {}+{} do not match the file "
                                         "({} rows, {} counted)",
                                         path_, cell_, r, start, total, rows_stored, sum));
  std::vector<schema::InnovationRecord> rows(static_cast<std::size_t>(total));
  if (total > 0) {
    const h5::Id mem = schema::innovation_type(/*stored_form=*/false);
    h5::read(d(ds::kInnovations), mem, {static_cast<hsize_t>(start)}, {static_cast<hsize_t>(total)}, rows.data());
  }
  std::size_t i = 0;
  for (hsize_t k = 0; k < n; ++k) {
    auto& v = run.records[k].innovations;
    v.resize(static_cast<std::size_t>(count[k]));
    for (SatelliteInnovation& s : v) {
      const schema::InnovationRecord& row = rows[i++];
      s.prn = row.prn;
      s.kind = static_cast<filter::MeasurementKind>(row.kind);
      s.accepted = row.accepted != 0;
      s.normalized = row.normalized;
    }
  }
}

}  // namespace navmc::mc
