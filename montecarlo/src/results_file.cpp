// Writer of the campaign results file: creating and closing a file, the open cell, and the
// per-run summaries. The layout is results_schema.hpp / montecarlo/SCHEMA.md and changes only
// together with them (and kFormatMajor/kFormatMinor); the other parts of the writer are listed
// in results_file.hpp.
#include "navmc/montecarlo/results_file.hpp"

#include "navmc/config/toml_table.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <thread>

namespace navmc::mc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// HDF5 takes the file's lock while any process opens it (and keeps it while a file not in SWMR
// mode stays open): a reader opening the file at that moment must delay the writer's reopen,
// not fail the campaign at its last step.
constexpr auto kLockPoll = std::chrono::milliseconds(20);

}  // namespace

void CellTally::add(RunStatus status, bool large, const std::string& reason, double final_h, double t_end) {
  switch (status) {
    case RunStatus::kOk: {
      ++ok;
      large_error += large ? 1 : 0;
      final_time = std::max(final_time, t_end);
      mean_final_horizontal_error += (final_h - mean_final_horizontal_error) / ok;
      max_final_horizontal_error = std::max(max_final_horizontal_error, final_h);
      return;
    }
    case RunStatus::kDiverged: ++diverged; break;
    case RunStatus::kFailed: ++failed; break;
  }
  for (auto& [r, n] : reasons)
    if (r == reason) {
      ++n;
      return;
    }
  if (reasons.size() < 16) reasons.emplace_back(reason, 1);
  else ++other_reasons;
}

RunScalars run_scalars(const RunResult& run) {
  RunScalars s;
  if (run.records.empty()) {
    s.final_time = s.final_horizontal_error = s.max_horizontal_error = s.rms_horizontal_error =
        s.final_nees = kNaN;
    return s;
  }
  double sum2 = 0.0;
  for (const EpochRecord& r : run.records) {
    const double h2 = r.pos_error_ned(0) * r.pos_error_ned(0) + r.pos_error_ned(1) * r.pos_error_ned(1);
    sum2 += h2;
    s.max_horizontal_error = std::max(s.max_horizontal_error, std::sqrt(h2));
  }
  const EpochRecord& last = run.records.back();
  s.final_time = last.t;
  s.final_horizontal_error = std::hypot(last.pos_error_ned(0), last.pos_error_ned(1));
  s.rms_horizontal_error = std::sqrt(sum2 / static_cast<double>(run.records.size()));
  s.final_nees = last.nees;
  return s;
}

void ResultsWriter::Impl::open_cell(int index) {
  if (cell == index) return;
  if (!pending.empty())
    throw std::logic_error(fmt::format("results writer: cell {} left with {} runs not committed (statistics not "
                                       "written)",
                                       cell, pending.size()));
  close_cell();
  cell = index;
  group = h5::open_group(file, std::string(schema::kCellsGroup) + "/" + schema::cell_group_name(index));
  const Cell& spec = campaign->cells[static_cast<std::size_t>(index)];
  for (const schema::DatasetDef& def : schema::cell_datasets())
    if (stored_in(def, spec)) ds.emplace(def.name, h5::open_dataset(group, def.name));
  const h5::Id& t = d(schema::ds::kTime);
  epochs = h5::dims(t)[0];
  times.assign(epochs, 0.0);
  h5::read(t, {0}, {epochs}, times.data());
  innovation_end = 0;
  if (has(schema::ds::kInnovations))
    innovation_end = static_cast<std::int64_t>(h5::dims(d(schema::ds::kInnovations))[0]);
}

void ResultsWriter::Impl::close_cell() {
  // Chunks left unstored belong to runs never committed (open_cell refuses to leave pending runs).
  {
    const std::lock_guard lock(jobs_mutex);
    jobs_queued.clear();
  }
  jobs.clear();
  innovation_tail.clear();
  innovation_tail_loaded = false;
  innovation_tail_stored = true;
  ds.clear();
  group.reset();
  cell = -1;
}

void ResultsWriter::Impl::grow_epochs(hsize_t n) {
  if (n <= epochs) return;
  for (const schema::DatasetDef& def : schema::cell_datasets()) {
    auto it = ds.find(def.name);
    if (it == ds.end() || !schema::has_epoch_axis(def.shape)) continue;
    h5::grow(it->second, schema::epoch_axis(def.shape), n);
  }
  epochs = n;
}

h5::Id open_for_writing(const std::string& path, bool clear_status_flags, std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  for (;;) {
    try {
      return h5::open_file(path, true, false, false, clear_status_flags);
    } catch (const h5::FileLockedError&) {
      if (std::chrono::steady_clock::now() >= deadline) throw;
    }
    std::this_thread::sleep_for(kLockPoll);
  }
}

ResultsWriter::ResultsWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsWriter::~ResultsWriter() {
  if (impl_ && !impl_->closed) {
    impl_->close_cell();
    impl_->file.reset();  // best effort; a failed campaign leaves a file --resume can continue
  }
}

std::unique_ptr<ResultsWriter> ResultsWriter::create(const std::string& path, const Campaign& c,
                                                     const SessionInfo& session, const WriteOptions& options) {
  if (auto m = c.output.validate()) throw ConfigError(c.file_path + ": " + *m);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->campaign = &c;
  impl->options = options;
  impl->deflate = c.output.compression_level;
  impl->file = h5::create_file(path);
  impl->create_layout(session);
  impl->build_chunk_plans();
  // On the same handle: a close and reopen would let a reader polling for the new file take
  // its lock in between and fail the campaign before its first run.
  h5::start_swmr_write(impl->file);
  std::unique_ptr<ResultsWriter> w(new ResultsWriter(std::move(impl)));
  w->initial_.resize(c.cells.size());
  for (const Cell& cell : c.cells) {
    CellResumeState& st = w->initial_[static_cast<std::size_t>(cell.index)];
    st.next_run = 0;
    while (st.next_run < c.runs && !options.selection.owns(static_cast<std::uint64_t>(cell.index), st.next_run, c.runs))
      ++st.next_run;
  }
  return w;
}

std::shared_ptr<const EncodedRun> ResultsWriter::encode_run(int cell, const RunResult& run) const {
  auto e = std::make_shared<const EncodedRun>(impl_->encode_run(cell, run));
  impl_->deflate_queued_chunks();  // the innovation chunks the serial stage filled meanwhile
  return e;
}

std::shared_ptr<const EncodedRun> ResultsWriter::copy_stored_chunks(int cell, const RunResult& run,
                                                                     const h5::Id& source) const {
  auto e = std::make_shared<EncodedRun>();
  if (!impl_->copy_stored_chunks(cell, run, source, *e)) return nullptr;
  return e;
}

void ResultsWriter::write_run(int cell, const RunResult& run, const EnsembleAccumulator& after,
                              const EncodedRun* encoded) {
  impl_->write_run(cell, run, after, encoded);
}

void ResultsWriter::write_cell_stats(int cell, const EnsembleAccumulator& acc) {
  impl_->open_cell(cell);
  impl_->grow_epochs(static_cast<hsize_t>(acc.epochs()));
  impl_->write_stats(acc);
}

double ResultsWriter::stats_encode_cpu_seconds() const { return impl_->stats_encode_cpu_s; }

void ResultsWriter::close(const std::string& state, const std::string& end_time_utc,
                          std::uint64_t runs_completed) {
  if (impl_->closed) return;
  impl_->closed = true;
  impl_->close_cell();
  impl_->file.reset();
  // SWMR writing forbids attribute changes: record the end of the session in normal mode.
  h5::Id f;
  try {
    f = open_for_writing(impl_->path, false, lock_wait_);
  } catch (const h5::FileLockedError& e) {
    throw std::runtime_error(fmt::format(
        "{}: the end of the session could not be recorded: {} (another process holds the file's "
        "lock). The {} completed runs are in the file; once that process lets go, run again with "
        "--resume to record the end",
        impl_->path, e.what(), runs_completed));
  }
  schema::put(f, schema::root::kEndTime, end_time_utc);
  schema::put(f, schema::root::kState, state);
  schema::put(f, schema::root::kRunsCompleted, static_cast<std::int64_t>(runs_completed));
  f.reset();
}

std::string utc_now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

SessionInfo this_session(int threads) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  return SessionInfo{utc_now_iso8601(), host, threads};
}

}  // namespace navmc::mc
