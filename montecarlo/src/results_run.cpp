// Results writer, part 2: committing one run (its per-run values, histories, innovations,
// whiteness sums, showcase states, then the accumulator and the commit flag); the cell's named
// statistics datasets are in results_stats.cpp.
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string_view>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;
using schema::DatasetDef;
using schema::Shape;

// write_innovations hands InnovationRecord rows to HDF5 in the stored form (schema's offsets).
static_assert(offsetof(schema::InnovationRecord, prn) == 0 && offsetof(schema::InnovationRecord, kind) == 2 &&
              offsetof(schema::InnovationRecord, accepted) == 3 && offsetof(schema::InnovationRecord, normalized) == 4);

// The per-run, per-epoch histories ([R, E, ...] and the showcase [K, E, W]).
bool is_history(Shape s) {
  return s == Shape::kRunEpoch || s == Shape::kRunEpochW || s == Shape::kRunEpochCov || s == Shape::kShowcase;
}

// Values per epoch of a history (product of its axes after the epoch axis).
hsize_t row_elements(const h5::Id& set) {
  const std::vector<hsize_t> dims = h5::dims(set);
  hsize_t w = 1;
  for (std::size_t a = 2; a < dims.size(); ++a) w *= dims[a];
  return w;
}

}  // namespace

void ResultsWriter::Impl::build_chunk_plans() {
  plans.assign(campaign->cells.size(), {});
  for (const Cell& c : campaign->cells) {
    open_cell(c.index);
    CellChunkPlans& cp = plans[static_cast<std::size_t>(c.index)];
    for (const DatasetDef& def : schema::cell_datasets()) {
      if (!is_history(def.shape) || !has(def.name)) continue;
      const h5::ChunkLayout l = h5::chunk_layout(d(def.name));
      if (ChunkPlan::supported(l)) cp.plans.push_back(ChunkPlan::from(def.name, def.element, l));
    }
    for (const DatasetDef& def : schema::cell_datasets()) {
      if ((def.shape != Shape::kEpoch && def.shape != Shape::kEpochW) || !has(def.name)) continue;
      if (auto p = epoch_chunk_plan(def.name, def.element, h5::chunk_layout(d(def.name)))) cp.stats.push_back(*p);
    }
    cp.innovation_table = has(ds::kInnovations);
    if (cp.innovation_table) cp.innovations = innovation_chunk_plan(h5::chunk_layout(d(ds::kInnovations)));
  }
  close_cell();
}

void ResultsWriter::Impl::write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc,
                                    const EncodedRun* encoded) {
  open_cell(cell_index);
  extend_epoch_axis(cell_index, run, acc);
  // ---- step 1: the run's data and the accumulator ----
  const std::uint32_t r = run.run_index;
  write_run_scalars(r, run);
  if (!run.records.empty()) {
    EncodedRun here;
    if (!encoded || encoded->cell != cell_index) {  // not from the parallel stage (merge, tests)
      here = encode_run(cell_index, run);
      encoded = &here;
    }
    write_histories(r, run, *encoded);
    if (has(ds::kInnovations)) write_innovations(r, run, *encoded);
  }
  write_whiteness(r, run);
  commit(r, run, acc);
}

EncodedRun ResultsWriter::Impl::encode_run(int cell_index, const RunResult& run) const {
  const CellChunkPlans& cp = plans.at(static_cast<std::size_t>(cell_index));
  EncodedRun e = encode_run_histories(cp, run, run.run_index < showcase_runs());
  e.cell = cell_index;
  if (cp.innovation_table) {
    e.innovations = innovation_rows(run);
    e.has_innovations = true;
  }
  return e;
}

bool ResultsWriter::Impl::copy_stored_chunks(int cell_index, const RunResult& run, const h5::Id& source,
                                             EncodedRun& out) const {
  out = {};
  out.cell = cell_index;
  if (run.records.empty()) return true;
  const hsize_t n = run.records.size();
  const bool covariance = run.covariances.size() == run.records.size();
  for (const ChunkPlan& p : plans.at(static_cast<std::size_t>(cell_index)).plans) {
    const std::string_view s(p.name);
    if (s == ds::kInnovationOffset || (s == ds::kCovariance && !covariance) ||
        ((s == ds::kTruthStates || s == ds::kEstimateStates) && run.run_index >= showcase_runs()))
      continue;
    if (!h5::exists(source, p.name)) return false;
    const h5::Id set = h5::open_dataset(source, p.name);
    if (!p.matches(h5::chunk_layout(set))) return false;
    EncodedDataset e{p.name, {}};
    std::vector<hsize_t> at(p.rank, 0);
    at[0] = run.run_index;
    for (hsize_t e0 = 0; e0 < n; e0 += p.epochs_per_chunk) {
      at[1] = e0;
      h5::StoredChunk c;
      if (!h5::read_chunk_at(set, at, c)) return false;
      e.chunks.push_back({e0, c.filter_mask, std::move(c.bytes)});
    }
    out.datasets.push_back(std::move(e));
  }
  return true;
}

void ResultsWriter::Impl::extend_epoch_axis(int cell_index, const RunResult& run, const EnsembleAccumulator& acc) {
  const hsize_t n = run.records.size();
  // The record times are those of the cell; a diverged run stops early (a prefix).
  for (hsize_t k = 0; k < std::min<hsize_t>(n, times.size()); ++k)
    if (run.records[k].t != times[k])
      throw std::runtime_error(fmt::format("cell {} run {}: record time {} differs from the cell's {}",
                                           cell_index, run.run_index, run.records[k].t, times[k]));
  grow_epochs(std::max<hsize_t>(n, static_cast<hsize_t>(acc.epochs())));
  if (n > times.size()) {
    for (hsize_t k = times.size(); k < n; ++k) times.push_back(run.records[k].t);
    h5::write(d(ds::kTime), {0}, {times.size()}, times.data());
  }
}

void ResultsWriter::Impl::write_run_scalars(std::uint32_t r, const RunResult& run) {
  const RunScalars sc = run_scalars(run);
  put_run(ds::kRunStatus, r, static_cast<std::int8_t>(run.status));
  {
    char buf[schema::kReasonBytes] = {};
    std::memcpy(buf, run.reason.data(), std::min(run.reason.size(), schema::kReasonBytes));
    stage(ds::kRunReason, h5::Type::kU8, true, r, buf, sizeof buf);
  }
  put_run(ds::kRunIndex, r, r);
  put_run(ds::kRunNStates, r, static_cast<std::int8_t>(run.n_states));
  put_run(ds::kRunWallTimeS, r, run.wall_time_s);
  put_run(ds::kRunNEpochs, r, static_cast<std::int32_t>(run.records.size()));
  put_run(ds::kRunGpsEpochs, r, static_cast<std::int64_t>(run.gps_epochs));
  put_run(ds::kRunUpdates, r, static_cast<std::int64_t>(run.updates));
  put_run(ds::kRunMeasurements, r, static_cast<std::int64_t>(run.measurements));
  put_run(ds::kRunRejected, r, static_cast<std::int64_t>(run.rejected));
  put_run(ds::kRunMinSatellites, r, static_cast<std::int16_t>(run.min_satellites));
  put_run(ds::kRunMaxSatellites, r, static_cast<std::int16_t>(run.max_satellites));
  put_run(ds::kRunMeanSatellites, r, run.mean_satellites);
  put_run(ds::kRunFinalTimeS, r, sc.final_time);
  put_run(ds::kRunFinalHorizontalErrorM, r, sc.final_horizontal_error);
  put_run(ds::kRunMaxHorizontalErrorM, r, sc.max_horizontal_error);
  put_run(ds::kRunRmsHorizontalErrorM, r, sc.rms_horizontal_error);
  put_run(ds::kRunFinalNees, r, sc.final_nees);
  put_run(ds::kRunDenialStartS, r, run.denial_start);
  put_run(ds::kRunDenialEndS, r, run.denial_end);
  put_run(ds::kRunLargeError, r, static_cast<std::uint8_t>(run.large_error ? 1 : 0));
  put_run(ds::kRunLargeErrorTimeS, r, run.large_error_time);
}

void ResultsWriter::Impl::write_histories(std::uint32_t r, const RunResult& run, const EncodedRun& encoded) {
  for (const EncodedDataset& e : encoded.datasets) {
    const ChunkPlan* p = plans[static_cast<std::size_t>(cell)].find(e.name);
    std::vector<hsize_t> offset(p->rank, 0);
    offset[0] = r;
    for (const EncodedChunk& c : e.chunks) {
      offset[1] = c.epoch;
      h5::write_chunk(d(e.name), offset, c.filter_mask, c.bytes.data(), c.bytes.size());
    }
  }
  // What the encoder could not build (a layout it does not reproduce) goes through HDF5.
  const bool covariance = run.covariances.size() == run.records.size();
  for (const DatasetDef& def : schema::cell_datasets()) {
    if (!is_history(def.shape) || !has(def.name) || plans[static_cast<std::size_t>(cell)].find(def.name)) continue;
    const std::string_view name(def.name);
    if (name == ds::kInnovationOffset || (name == ds::kCovariance && !covariance) ||
        (def.shape == Shape::kShowcase && r >= showcase_runs()))
      continue;
    write_history_rows(r, def.name, history_rows(def.name, run, row_elements(d(def.name))), run.records.size());
  }
}

void ResultsWriter::Impl::write_history_rows(std::uint32_t r, const char* name, const std::vector<unsigned char>& rows,
                                             hsize_t n) {
  const h5::Id& set = d(name);
  std::vector<hsize_t> start(h5::dims(set).size(), 0), count = h5::dims(set);
  start[0] = r;
  count[0] = 1;
  count[1] = n;
  h5::write(set, numeric_type(schema::dataset(name).element), start, count, rows.data());
}

void ResultsWriter::Impl::write_innovations(std::uint32_t r, const RunResult& run, const EncodedRun& encoded) {
  const hsize_t n = run.records.size();
  const std::int64_t start = innovation_end;
  std::vector<unsigned char> offsets = history_rows(ds::kInnovationOffset, run, 1, start);
  if (const ChunkPlan* p = plans[static_cast<std::size_t>(cell)].find(ds::kInnovationOffset)) {
    auto job = std::make_shared<ChunkJob>();
    job->plan = p;
    job->dataset = ds::kInnovationOffset;
    job->offset.assign(p->rank, 0);
    job->offset[0] = r;
    job->axis = 1;
    job->rows = std::move(offsets);
    job->n_rows = n;
    queue_chunks(std::move(job));
  } else {
    write_history_rows(r, ds::kInnovationOffset, offsets, n);
  }
  std::vector<schema::InnovationRecord> here;
  if (!encoded.has_innovations) here = innovation_rows(run);
  const std::vector<schema::InnovationRecord>& rows = encoded.has_innovations ? encoded.innovations : here;
  const hsize_t m = rows.size();
  h5::grow(d(ds::kInnovations), 0, static_cast<hsize_t>(start) + m);
  if (plans[static_cast<std::size_t>(cell)].innovations) {
    append_innovation_rows(rows.data(), rows.size());
  } else {
    // InnovationRecord is laid out as stored: on a little-endian host the stored type describes
    // it exactly and HDF5 copies the rows without its (slow) compound conversion.
    const h5::Id mem = schema::innovation_type(/*stored_form=*/std::endian::native == std::endian::little);
    h5::write(d(ds::kInnovations), mem, {static_cast<hsize_t>(start)}, {m}, rows.data());
  }
  innovation_end = start + static_cast<std::int64_t>(m);
}

void ResultsWriter::Impl::write_whiteness(std::uint32_t r, const RunResult& run) {
  constexpr std::size_t K = kWhitenessKinds, L = kWhitenessLags;
  std::array<double, K * L> lsum{};
  std::array<std::int64_t, K * L> lcount{};
  std::array<double, K> qsum{};
  std::array<std::int64_t, K> qcount{};
  for (std::size_t m = 0; m < K; ++m) {
    const WhitenessSums& w = run.whiteness[m];
    for (std::size_t l = 0; l < L; ++l) {
      lsum[m * L + l] = w.lag_sum[l];
      lcount[m * L + l] = w.lag_count[l];
    }
    qsum[m] = w.sq_sum;
    qcount[m] = w.sq_count;
  }
  stage(ds::kRunWhitenessLagSum, h5::Type::kF64, false, r, lsum.data(), sizeof lsum);
  stage(ds::kRunWhitenessLagCount, h5::Type::kI64, false, r, lcount.data(), sizeof lcount);
  stage(ds::kRunWhitenessSqSum, h5::Type::kF64, false, r, qsum.data(), sizeof qsum);
  stage(ds::kRunWhitenessSqCount, h5::Type::kI64, false, r, qcount.data(), sizeof qcount);
}

void ResultsWriter::Impl::commit(std::uint32_t r, const RunResult& run, const EnsembleAccumulator& acc) {
  if (has(ds::kRunInnovationStart)) {
    std::int64_t count = 0;
    for (const EpochRecord& e : run.records) count += static_cast<std::int64_t>(e.innovations.size());
    put_run(ds::kRunInnovationStart, r, innovation_end - count);
    put_run(ds::kRunInnovationCount, r, count);
  }
  const auto c = static_cast<std::uint64_t>(cell);
  const std::uint64_t ordinal = options.selection.ordinal(c, r, campaign->runs);
  const auto now = std::chrono::steady_clock::now();
  if (pending.empty()) batch_start = now;
  pending.push_back(r);
  pending_ordinal.push_back(ordinal);
  if (pending.size() >= kCommitRuns || now - batch_start >= kCommitInterval ||
      ordinal + 1 == options.selection.owned_in_cell(c, campaign->runs))
    commit_pending(acc);
  before_last = acc;  // the state before the next run, for its commit point
}

}  // namespace navmc::mc
