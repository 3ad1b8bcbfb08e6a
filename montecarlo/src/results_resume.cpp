// Results writer, part 3: reopening a file for --resume: refuse a file of another campaign or
// format (read-only, so a refused resume leaves it untouched), then restore every cell's state
// from its commit flags and accumulator slots.
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/file_extent.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;
namespace root = schema::root;

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw ConfigError(path + ": cannot --resume: " + what + " differs from this campaign (use --force to start over)");
}

// Read-only checks that the file continues exactly this campaign in this format.
void check_resumable(const std::string& path, const Campaign& c) {
  if (const auto problem = truncation_problem(path)) throw ConfigError("cannot --resume: " + *problem);
  if (!h5::is_hdf5(path)) throw ConfigError(path + ": cannot --resume: not an HDF5 file");
  const h5::Id f = h5::open_file_for_reading(path);
  if (!h5::has_attr(f, root::kFormat.name) || h5::attr_info(f, root::kFormat.name).type_class != h5::TypeClass::kString ||
      h5::read_attr_string(f, root::kFormat.name) != schema::kFormatName)
    throw ConfigError(path + ": cannot --resume: not a navmc campaign results file");
  const std::vector<std::int64_t> v =
      h5::has_attr(f, root::kFormatVersion.name) ? h5::read_attr_ints(f, root::kFormatVersion.name)
                                                 : std::vector<std::int64_t>{};
  if (v.size() != 2 || v[0] != schema::kFormatMajor)
    throw ConfigError(path + ": cannot --resume: file format version differs");
  // A file of another minor version lacks (or has extra) datasets this writer fills for every run.
  if (v[1] != schema::kFormatMinor)
    throw ConfigError(fmt::format("{}: cannot --resume: written in format {}.{}, this navmc writes {}.{} "
                                  "(use --force to start over)",
                                  path, v[0], v[1], schema::kFormatMajor, schema::kFormatMinor));
  const schema::AttrReader a(f, path, static_cast<int>(v[1]));
  if (a.get<std::string>(root::kCampaignText) != c.text) refuse(path, "the campaign file text");
  if (a.get<std::string>(root::kScenarioText) != c.scenario_text) refuse(path, "the scenario file text");
  check_inputs_unchanged(a, path, c.input_files);
  if (a.get<std::uint64_t>(root::kCampaignSeed) != c.seed) refuse(path, "campaign_seed");
  const std::int64_t runs = a.get<std::int64_t>(root::kRunsPerCell);
  if (runs != static_cast<std::int64_t>(c.runs)) refuse(path, fmt::format("runs per cell ({} in the file)", runs));
  if (a.get<std::string>(root::kStore) != to_string(c.store)) refuse(path, "store");
  if (a.get<std::int64_t>(root::kNCells) != static_cast<std::int64_t>(c.cells.size()))
    refuse(path, "the number of cells");
}

// The runs the file owns in `cell`, in run order (every run for a file that is no shard).
std::vector<std::uint32_t> owned_runs(const ResultsWriter::Impl& w, int cell) {
  std::vector<std::uint32_t> owned;
  for (std::uint32_t r = 0; r < w.campaign->runs; ++r)
    if (w.options.selection.owns(static_cast<std::uint64_t>(cell), r, w.campaign->runs)) owned.push_back(r);
  return owned;
}

// The first k owned runs of the open cell are complete; any other flag set would mean a corrupt
// file (or a file of another shard).
std::uint32_t completed_prefix(const ResultsWriter::Impl& w, int cell, const std::vector<std::uint32_t>& owned) {
  const std::uint32_t runs = w.campaign->runs;
  std::vector<std::uint8_t> done(runs);
  h5::read(w.d(ds::kRunDone), {0}, {runs}, done.data());
  std::uint32_t k = 0;
  while (k < owned.size() && done[owned[k]]) ++k;
  for (std::uint32_t i = k; i < owned.size(); ++i)
    if (done[owned[i]])
      throw std::runtime_error(fmt::format("{}: cell {}: completed runs are not a prefix (run {} done, run {} not)",
                                           w.path, cell, owned[i], owned[k]));
  for (std::uint32_t r = 0; r < runs; ++r)
    if (done[r] && !w.options.selection.owns(static_cast<std::uint64_t>(cell), r, runs))
      throw std::runtime_error(fmt::format("{}: cell {}: run {} is complete but not one of shard {}'s runs",
                                           w.path, cell, r, w.options.selection.to_string()));
  return k;
}

// The accumulator after the k-th owned run (run `last_run`), from slot (k-1) % 2, without the
// rows no ok run reached.
EnsembleAccumulator restore_accumulator(const ResultsWriter::Impl& w, int cell, std::uint32_t k,
                                        std::uint32_t last_run, std::int64_t ok_runs) {
  const hsize_t slot = (k - 1) % 2;
  std::int64_t last[2] = {-1, -1};
  h5::read(w.d(ds::kAccumulatorLastRun), {0}, {2}, last);
  if (last[slot] != static_cast<std::int64_t>(last_run))
    throw std::runtime_error(fmt::format("{}: cell {}: statistics accumulator does not match the "
                                         "completed runs (slot {} holds run {}, expected {})",
                                         w.path, cell, slot, last[slot], last_run));
  const h5::Id& acc_ds = w.d(ds::kAccumulator);
  // The column layout follows the cell's recorded states (the widths of its statistics).
  const AccLayout layout{static_cast<int>(h5::dims(w.d(ds::kErrorMean))[1]),
                         static_cast<int>(h5::dims(w.d(ds::kNeesBlockMean))[1])};
  const hsize_t rows = h5::dims(acc_ds)[1], width = static_cast<hsize_t>(layout.width());
  if (h5::dims(acc_ds)[2] != width)
    throw std::runtime_error(fmt::format("{}: cell {}: statistics accumulator has {} columns; the cell's {} states "
                                         "and {} NEES blocks need {}",
                                         w.path, cell, h5::dims(acc_ds)[2], layout.nx, layout.nb, width));
  std::vector<double> raw(rows * width);
  h5::read(acc_ds, {slot, 0, 0}, {1, rows, width}, raw.data());
  std::size_t used = rows;
  while (used > 0 && raw[(used - 1) * width + kAccCount] == 0.0) --used;
  raw.resize(used * width);
  EnsembleAccumulator acc;
  acc.restore(std::move(raw), ok_runs, layout);
  return acc;
}

// The final-summary tally of the owned runs owned[0..k-1]; returns the number of runs in the
// statistics.
std::int64_t restore_tally(const ResultsWriter::Impl& w, const std::vector<std::uint32_t>& owned, std::uint32_t k,
                           CellTally& tally) {
  const std::uint32_t n = owned[k - 1] + 1;  // rows 0..n-1 hold every run read
  std::vector<std::int64_t> status(n), large(n);
  h5::read(w.d(ds::kRunStatus), {0}, {n}, status.data());
  h5::read(w.d(ds::kRunLargeError), {0}, {n}, large.data());
  std::vector<double> final_h(n), final_t(n);
  h5::read(w.d(ds::kRunFinalHorizontalErrorM), {0}, {n}, final_h.data());
  h5::read(w.d(ds::kRunFinalTimeS), {0}, {n}, final_t.data());
  std::vector<char> reasons(static_cast<std::size_t>(n) * schema::kReasonBytes);
  h5::read(w.d(ds::kRunReason), h5::fixed_string_type(schema::kReasonBytes), {0}, {n}, reasons.data());
  std::int64_t ok_runs = 0;
  for (std::uint32_t i = 0; i < k; ++i) {
    const std::uint32_t r = owned[i];
    const char* p = reasons.data() + static_cast<std::size_t>(r) * schema::kReasonBytes;
    std::size_t len = 0;
    while (len < schema::kReasonBytes && p[len]) ++len;
    const auto s = static_cast<RunStatus>(status[r]);
    if (schema::enters_statistics(static_cast<int>(status[r]), large[r] != 0, w.campaign->output.exclude_large_error_runs))
      ++ok_runs;
    tally.add(s, large[r] != 0, std::string(p, len), final_h[r], final_t[r]);
  }
  return ok_runs;
}

// Drop innovation rows appended by a run that was in flight when the writer stopped
// (`last_run`: the last complete run, or -1).
void trim_innovations(const ResultsWriter::Impl& w, std::int64_t last_run) {
  if (!w.has(ds::kInnovations)) return;
  std::int64_t end = 0;
  if (last_run >= 0) {
    std::int64_t start = 0, count = 0;
    const hsize_t r = static_cast<hsize_t>(last_run);
    h5::read(w.d(ds::kRunInnovationStart), {r}, {1}, &start);
    h5::read(w.d(ds::kRunInnovationCount), {r}, {1}, &count);
    end = std::max<std::int64_t>(0, start) + count;
  }
  h5::set_extent(w.d(ds::kInnovations), {static_cast<hsize_t>(end)});
}

CellResumeState restore_cell(ResultsWriter::Impl& w, const Cell& cell) {
  const Campaign& c = *w.campaign;
  CellResumeState st;
  w.open_cell(cell.index);
  const std::vector<std::uint32_t> owned = owned_runs(w, cell.index);
  const std::uint32_t k = completed_prefix(w, cell.index, owned);
  st.runs_done = k;
  st.next_run = k < owned.size() ? owned[k] : c.runs;
  trim_innovations(w, k > 0 ? static_cast<std::int64_t>(owned[k - 1]) : -1);
  if (k == 0) return st;
  const std::int64_t ok_runs = restore_tally(w, owned, k, st.tally);
  st.accumulator = restore_accumulator(w, cell.index, k, owned[k - 1], ok_runs);
  if (k == owned.size()) {
    // A complete cell: make its statistics datasets match the accumulator (a crash may have come
    // between the last run's commit and the statistics write) ...
    w.write_stats(st.accumulator);
    // ... and keep only its last epoch row (all the final summary needs), so resuming a
    // campaign of many long cells does not hold every accumulator in memory.
    if (st.accumulator.epochs() > 1) {
      std::vector<double> row(st.accumulator.raw().end() - st.accumulator.width(), st.accumulator.raw().end());
      st.accumulator.restore(std::move(row), st.accumulator.runs(), st.accumulator.layout());
    }
  }
  return st;
}

}  // namespace

std::unique_ptr<ResultsWriter> ResultsWriter::resume(const std::string& path, const Campaign& c,
                                                     const SessionInfo& session, const WriteOptions& options) {
  check_resumable(path, c);
  const std::vector<std::string> mixed = check_resumable_shard_and_build(path, options);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->campaign = &c;
  impl->options = options;
  impl->deflate = c.output.compression_level;
  // A killed writer leaves the superblock marked "open for SWMR writing"; clear it.
  impl->file = open_for_writing(path, /*clear_status_flags=*/true, kDefaultLockWait);
  // A killed SWMR writer can leave chunk-index entries that point past the end-of-allocation
  // recorded in the superblock (the metadata cache flushes them independently of the
  // superblock): rewriting such a chunk then fails with "addr overflow", and new allocations
  // could overlap the killed session's space. Moving the EOA to the end of the file (h5clear
  // --increment) makes every existing chunk addressable and new space disjoint from it.
  h5::increment_filesize(impl->file, path);

  std::vector<CellResumeState> states(c.cells.size());
  for (const Cell& cell : c.cells) states.at(static_cast<std::size_t>(cell.index)) = restore_cell(*impl, cell);
  impl->close_cell();
  impl->build_chunk_plans();
  write_session_attrs(impl->file, session);
  if (!mixed.empty()) schema::put(impl->file, root::kMixedBuilds, mixed);
  const std::int64_t sessions = h5::read_attr_int(impl->file, root::kSessions.name);
  schema::put(impl->file, root::kSessions, sessions + 1);
  h5::start_swmr_write(impl->file);
  std::unique_ptr<ResultsWriter> w(new ResultsWriter(std::move(impl)));
  w->initial_ = std::move(states);
  return w;
}

}  // namespace navmc::mc
