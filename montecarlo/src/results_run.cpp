// Results writer, part 2: committing one run (its per-run values, histories, innovations,
// whiteness sums, showcase states, then the accumulator and the commit flag), and the cell's
// named statistics datasets.
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr hsize_t kNx = state::kNx;
constexpr hsize_t kBlocks = kNeesBlocks;
constexpr hsize_t kNed = kNedComponents;

}  // namespace

void ResultsWriter::Impl::write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc) {
  open_cell(cell_index);
  extend_epoch_axis(cell_index, run, acc);
  // ---- step 1: the run's data and the accumulator ----
  const std::uint32_t r = run.run_index;
  write_run_scalars(r, run);
  if (has(ds::kError) && !run.records.empty()) {
    write_histories(r, run);
    if (has(ds::kCovariance) && run.covariances.size() == run.records.size()) write_covariance(r, run);
    if (has(ds::kInnovations)) write_innovations(r, run);
  }
  write_whiteness(r, run);
  if (has(ds::kTruthStates) && r < showcase_runs() && !run.records.empty()) write_showcase(r, run);
  commit(r, run, acc);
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
    const h5::Id t = h5::fixed_string_type(schema::kReasonBytes);
    char buf[schema::kReasonBytes] = {};
    std::memcpy(buf, run.reason.data(), std::min(run.reason.size(), schema::kReasonBytes));
    h5::write(d(ds::kRunReason), t, {r}, {1}, buf);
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

void ResultsWriter::Impl::write_histories(std::uint32_t r, const RunResult& run) {
  const hsize_t n = run.records.size();
  std::vector<double> err(n * kNx), sig(n * kNx), nees(n), blk(n * kBlocks), nis(n);
  std::vector<double> pos(n * 3), vel(n * 3), att(n * 3), att_ned(n * 3);
  std::vector<std::int16_t> dof(n), nsat(n), nrej(n);
  std::vector<std::uint32_t> ev(n);
  for (hsize_t k = 0; k < n; ++k) {
    const EpochRecord& e = run.records[k];
    for (hsize_t j = 0; j < kNx; ++j) {
      err[k * kNx + j] = e.error(static_cast<int>(j));
      sig[k * kNx + j] = e.sigma(static_cast<int>(j));
    }
    nees[k] = e.nees;
    for (hsize_t j = 0; j < kBlocks; ++j) blk[k * kBlocks + j] = e.block_nees[j];
    nis[k] = e.nis;
    dof[k] = static_cast<std::int16_t>(e.nis_dof);
    nsat[k] = static_cast<std::int16_t>(e.n_satellites);
    nrej[k] = static_cast<std::int16_t>(e.n_rejected);
    ev[k] = e.events;
    for (hsize_t j = 0; j < 3; ++j) {
      pos[k * 3 + j] = e.pos_error_ned(static_cast<int>(j));
      vel[k * 3 + j] = e.vel_error_ned(static_cast<int>(j));
      att[k * 3 + j] = e.att_error_rpy_deg(static_cast<int>(j));
      att_ned[k * 3 + j] = e.att_error_ned_deg(static_cast<int>(j));
    }
  }
  h5::write(d(ds::kError), {r, 0, 0}, {1, n, kNx}, err.data());
  h5::write(d(ds::kSigma), {r, 0, 0}, {1, n, kNx}, sig.data());
  h5::write(d(ds::kNees), {r, 0}, {1, n}, nees.data());
  h5::write(d(ds::kNeesBlock), {r, 0, 0}, {1, n, kBlocks}, blk.data());
  h5::write(d(ds::kNis), {r, 0}, {1, n}, nis.data());
  h5::write(d(ds::kNisDof), {r, 0}, {1, n}, dof.data());
  h5::write(d(ds::kNSatellites), {r, 0}, {1, n}, nsat.data());
  h5::write(d(ds::kNRejected), {r, 0}, {1, n}, nrej.data());
  h5::write(d(ds::kEvents), {r, 0}, {1, n}, ev.data());
  h5::write(d(ds::kPosErrorNed), {r, 0, 0}, {1, n, 3}, pos.data());
  h5::write(d(ds::kVelErrorNed), {r, 0, 0}, {1, n, 3}, vel.data());
  h5::write(d(ds::kAttErrorRpyDeg), {r, 0, 0}, {1, n, 3}, att.data());
  h5::write(d(ds::kAttErrorNedDeg), {r, 0, 0}, {1, n, 3}, att_ned.data());
}

void ResultsWriter::Impl::write_covariance(std::uint32_t r, const RunResult& run) {
  const hsize_t n = run.records.size();
  std::vector<double> P(n * kNx * kNx);
  for (hsize_t k = 0; k < n; ++k)
    for (hsize_t i = 0; i < kNx; ++i)
      for (hsize_t j = 0; j < kNx; ++j)
        P[(k * kNx + i) * kNx + j] = run.covariances[k](static_cast<int>(i), static_cast<int>(j));
  h5::write(d(ds::kCovariance), {r, 0, 0, 0}, {1, n, kNx, kNx}, P.data());
}

void ResultsWriter::Impl::write_innovations(std::uint32_t r, const RunResult& run) {
  const hsize_t n = run.records.size();
  std::vector<std::int64_t> offset(n);
  std::vector<std::int16_t> count(n);
  std::vector<schema::InnovationRecord> rows;
  const std::int64_t start = innovation_end;
  for (hsize_t k = 0; k < n; ++k) {
    const EpochRecord& e = run.records[k];
    offset[k] = start + static_cast<std::int64_t>(rows.size());
    count[k] = static_cast<std::int16_t>(e.innovations.size());
    for (const SatelliteInnovation& s : e.innovations)
      rows.push_back({static_cast<std::int16_t>(s.prn), static_cast<std::uint8_t>(s.kind),
                      static_cast<std::uint8_t>(s.accepted ? 1 : 0), s.normalized});
  }
  h5::write(d(ds::kInnovationOffset), {r, 0}, {1, n}, offset.data());
  h5::write(d(ds::kInnovationCount), {r, 0}, {1, n}, count.data());
  const hsize_t m = rows.size();
  h5::grow(d(ds::kInnovations), 0, static_cast<hsize_t>(start) + m);
  const h5::Id mem = schema::innovation_type(/*stored_form=*/false);
  h5::write(d(ds::kInnovations), mem, {static_cast<hsize_t>(start)}, {m}, rows.data());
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
  h5::write(d(ds::kRunWhitenessLagSum), {r, 0, 0}, {1, K, L}, lsum.data());
  h5::write(d(ds::kRunWhitenessLagCount), {r, 0, 0}, {1, K, L}, lcount.data());
  h5::write(d(ds::kRunWhitenessSqSum), {r, 0}, {1, K}, qsum.data());
  h5::write(d(ds::kRunWhitenessSqCount), {r, 0}, {1, K}, qcount.data());
}

void ResultsWriter::Impl::write_showcase(std::uint32_t r, const RunResult& run) {
  const hsize_t n = run.records.size();
  constexpr hsize_t w = kNavComponents;
  std::vector<double> tr(n * w), es(n * w);
  for (hsize_t k = 0; k < n; ++k)
    for (hsize_t j = 0; j < w; ++j) {
      tr[k * w + j] = run.records[k].truth_states[j];
      es[k * w + j] = run.records[k].estimate_states[j];
    }
  h5::write(d(ds::kTruthStates), {r, 0, 0}, {1, n, w}, tr.data());
  h5::write(d(ds::kEstimateStates), {r, 0, 0}, {1, n, w}, es.data());
}

void ResultsWriter::Impl::commit(std::uint32_t r, const RunResult& run, const EnsembleAccumulator& acc) {
  if (has(ds::kRunInnovationStart)) {
    std::int64_t count = 0;
    for (const EpochRecord& e : run.records) count += static_cast<std::int64_t>(e.innovations.size());
    put_run(ds::kRunInnovationStart, r, innovation_end - count);
    put_run(ds::kRunInnovationCount, r, count);
  }
  // Accumulator slot i % 2 holds the state after the cell's i-th owned run (run r; i = r for a
  // file owning every run); the other slot keeps the state after the previous one intact, so a
  // crash while this one is written never loses a consistent state.
  const hsize_t slot = options.selection.ordinal(static_cast<std::uint64_t>(cell), r, campaign->runs) % 2;
  const hsize_t rows = static_cast<hsize_t>(acc.epochs());
  h5::write(d(ds::kAccumulator), {slot, 0, 0}, {1, rows, kAccWidth}, acc.raw().data());
  put_run(ds::kAccumulatorLastRun, static_cast<std::uint32_t>(slot), static_cast<std::int64_t>(r));
  h5::flush(file);
  // ---- step 2: the commit flag ----
  put_run(ds::kRunDone, r, static_cast<std::uint8_t>(1));
  h5::flush(file);
}

void ResultsWriter::Impl::write_stats(const EnsembleAccumulator& acc) {
  const hsize_t E = epochs;
  const NamedStatistics st = named_statistics(acc, static_cast<std::size_t>(E));
  h5::write(d(ds::kCount), {0}, {E}, st.count.data());
  h5::write(d(ds::kErrorMean), {0, 0}, {E, kNx}, st.error_mean.data());
  h5::write(d(ds::kErrorRms), {0, 0}, {E, kNx}, st.error_rms.data());
  h5::write(d(ds::kErrorStd), {0, 0}, {E, kNx}, st.error_std.data());
  h5::write(d(ds::kVarianceMean), {0, 0}, {E, kNx}, st.variance_mean.data());
  h5::write(d(ds::kNeesMean), {0}, {E}, st.nees_mean.data());
  h5::write(d(ds::kNeesBlockMean), {0, 0}, {E, kBlocks}, st.nees_block_mean.data());
  h5::write(d(ds::kNisMean), {0}, {E}, st.nis_mean.data());
  h5::write(d(ds::kNisSum), {0}, {E}, st.nis_sum.data());
  h5::write(d(ds::kNisDofSum), {0}, {E}, st.nis_dof_sum.data());
  h5::write(d(ds::kNedErrorMean), {0, 0}, {E, kNed}, st.ned_mean.data());
  h5::write(d(ds::kNedErrorRms), {0, 0}, {E, kNed}, st.ned_rms.data());
  h5::write(d(ds::kNedErrorStd), {0, 0}, {E, kNed}, st.ned_std.data());
  h5::write(d(ds::kHorizontalErrorRms), {0}, {E}, st.horizontal_rms.data());
  h5::flush(file);
}

}  // namespace navmc::mc
