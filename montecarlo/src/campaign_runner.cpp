#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/results_schema.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/session_lock.hpp"
#include "navmc/run/recorded_states.hpp"
#include "navmc/run/single_run.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>

namespace navmc::mc {
namespace {

using Clock = std::chrono::steady_clock;

double cpu_seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0.0) return "--";
  const long long t = std::llround(s);
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

// One run travelling through the pipeline.
struct Work {
  int cell = 0;
  std::uint32_t run = 0;
  std::shared_ptr<const PreparedScenario> prepared;
  std::string prepare_error;
  RunResult result;
  std::shared_ptr<const EncodedRun> encoded;  // its histories as stored, built beside the run
};
using WorkPtr = std::shared_ptr<Work>;

CellSummary summarize(const Cell& cell, std::uint32_t runs, const EnsembleAccumulator& acc,
                      const CellTally& tally) {
  CellSummary s;
  s.name = cell.name;
  s.n_states = recorded_layout(cell.scenario).size();
  s.runs = runs;
  s.tally = tally;
  s.final_time = tally.ok ? tally.final_time : std::numeric_limits<double>::quiet_NaN();
  s.final_anees = std::numeric_limits<double>::quiet_NaN();
  if (acc.epochs() > 0) {
    const int k = acc.epochs() - 1;
    s.final_count = static_cast<std::int64_t>(acc.at(k, kAccCount));
    s.final_anees = acc.at(k, acc.layout().nees_mean()) / s.n_states;
  }
  return s;
}

}  // namespace

std::uint64_t CampaignOutcome::diverged() const {
  std::uint64_t n = 0;
  for (const CellSummary& c : cells) n += c.tally.diverged;
  return n;
}
std::uint64_t CampaignOutcome::failed() const {
  std::uint64_t n = 0;
  for (const CellSummary& c : cells) n += c.tally.failed;
  return n;
}

std::vector<double> preflight_campaign(const Campaign& campaign) {
  int traj_factor = -1;
  for (std::size_t i = 0; i < campaign.factors.size(); ++i)
    if (campaign.factors[i].id == FactorId::kTrajectory) traj_factor = static_cast<int>(i);
  std::map<int, double> duration;  // trajectory level -> duration (s)
  std::vector<double> out;
  for (const Cell& cell : campaign.cells) {
    const int level = traj_factor < 0 ? 0 : cell.level[static_cast<std::size_t>(traj_factor)];
    if (!duration.count(level)) {
      Scenario probe = cell.scenario;  // only the trajectory matters here
      probe.gnss.outages.clear();
      probe.gnss.jamming.profile.clear();
      try {
        duration[level] = prepare_scenario(probe).truth.duration();
      } catch (const std::exception& e) {
        throw ConfigError(fmt::format("{}: cell '{}': {}", campaign.file_path, cell.name, e.what()));
      }
    }
    if (auto m = cell.scenario.gnss.validate_for_duration(duration[level]))
      throw ConfigError(fmt::format("{}: cell '{}': gnss: {} (trajectory lasts {:.1f} s)",
                                    campaign.file_path, cell.name, *m, duration[level]));
    out.push_back(duration[level]);
  }
  return out;
}

void check_free_space(const RunOptions& o, const SizeEstimate& est) {
  namespace fs = std::filesystem;
  const fs::path p(o.output_path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::uint64_t free = 0;
  if (o.free_space) {
    free = o.free_space(dir.string());
  } else {
    std::error_code ec;
    const fs::space_info si = fs::space(dir, ec);
    if (ec) return;  // unknown: nothing to compare against (the writer reports a full disk itself)
    free = si.available;
  }
  // A resumed file holds part of the campaign already, and a --force rewrite frees the old file.
  std::error_code ec;
  const std::uint64_t existing = fs::exists(p, ec) ? fs::file_size(p, ec) : 0;
  const std::uint64_t needed =
      o.resume ? (est.minimum_bytes > existing ? est.minimum_bytes - existing : 0) : est.minimum_bytes;
  const std::uint64_t available = o.force ? free + existing : free;
  if (needed <= available) return;
  throw ConfigError(fmt::format(
      "{}: not enough free space: the results file needs at least {} (about {} expected, {} uncompressed), "
      "and the file system of {} has {} free. Nothing was written. Free space, write the file elsewhere, or make "
      "it smaller (fewer runs, store = \"summary\", a longer [output] record_interval_s, full_covariance = false)",
      o.output_path, format_bytes(needed), format_bytes(est.expected_bytes), format_bytes(est.uncompressed_bytes),
      dir.string(), format_bytes(available)));
}

void check_output_path(const RunOptions& o) {
  namespace fs = std::filesystem;
  if (o.output_path.empty()) throw ConfigError("-o: no output file given");
  const fs::path p(o.output_path);
  std::error_code ec;
  if (fs::exists(p, ec)) {
    if (fs::is_directory(p, ec)) throw ConfigError(o.output_path + ": output path is a directory");
    if (!o.resume && !o.force)
      throw ConfigError(o.output_path +
                        ": output file exists; use --resume to continue it or --force to overwrite it");
    if (::access(o.output_path.c_str(), R_OK | W_OK) != 0)
      throw ConfigError(o.output_path + ": output file is not readable and writable");
    return;
  }
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw ConfigError(o.output_path + ": output directory " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw ConfigError(o.output_path + ": output directory " + dir.string() + " is not writable");
}

namespace {

// Resume or create the results file; a file that could not be created completely is removed
// (no partial output).
std::unique_ptr<ResultsWriter> open_writer(const Campaign& campaign, const RunOptions& opt,
                                           const SessionInfo& session) {
  const WriteOptions wo{opt.selection, opt.allow_mixed_builds};
  if (opt.resume && std::filesystem::exists(opt.output_path))
    return ResultsWriter::resume(opt.output_path, campaign, session, wo);
  try {
    return ResultsWriter::create(opt.output_path, campaign, session, wo);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(opt.output_path, ec);
    throw;
  }
}

// Pipeline stage 1 (serial, in order): the next owned (cell, run) not yet complete, cell-major. Each
// cell's PreparedScenario is built once and shared by its runs; runs in flight keep the previous
// cell's alive.
class RunSource {
 public:
  RunSource(const Campaign& campaign, const RunOptions& opt, const std::vector<CellResumeState>& initial)
      : campaign_(campaign), opt_(opt), initial_(initial),
        run_(campaign.cells.empty() ? 0 : initial[0].next_run) {}

  /// nullptr when every owned run is issued or a stop was requested.
  WorkPtr next() {
    const std::size_t n_cells = campaign_.cells.size();
    for (;;) {
      while (run_ < campaign_.runs && !opt_.selection.owns(cell_, run_, campaign_.runs)) ++run_;
      if (cell_ >= n_cells || run_ < campaign_.runs) break;
      if (++cell_ < n_cells) run_ = initial_[cell_].next_run;
    }
    const bool stop_requested = (opt_.stop && opt_.stop->load(std::memory_order_relaxed)) ||
                                (opt_.stop_after_runs >= 0 && issued_ >= opt_.stop_after_runs);
    if (cell_ >= n_cells || stop_requested) {
      stopped_ = stopped_ || (cell_ < n_cells);
      prepared_.reset();
      return nullptr;
    }
    if (prepared_cell_ != static_cast<int>(cell_)) prepare(cell_);
    auto w = std::make_shared<Work>();
    w->cell = static_cast<int>(cell_);
    w->run = run_++;
    w->prepared = prepared_;
    w->prepare_error = prepare_error_;
    ++issued_;
    return w;
  }
  /// Whether runs were left unissued (stop flag or stop_after_runs).
  bool stopped() const { return stopped_; }

 private:
  void prepare(std::size_t cell) {
    prepared_.reset();
    prepare_error_.clear();
    try {
      prepared_ = std::make_shared<const PreparedScenario>(prepare_scenario(campaign_.cells[cell].scenario));
    } catch (const std::exception& e) {
      prepare_error_ = std::string("preparing the scenario failed: ") + e.what();
    }
    prepared_cell_ = static_cast<int>(cell);
  }

  const Campaign& campaign_;
  const RunOptions& opt_;
  const std::vector<CellResumeState>& initial_;
  std::size_t cell_ = 0;
  std::uint32_t run_;
  std::shared_ptr<const PreparedScenario> prepared_;
  std::string prepare_error_;
  int prepared_cell_ = -1;
  long long issued_ = 0;
  bool stopped_ = false;
};

// Pipeline stage 2 (parallel): one run; the run index is its only per-run input.
WorkPtr execute(const Campaign& campaign, WorkPtr w) {
  w->result = compute_run(campaign, RunTicket{w->cell, w->run, std::move(w->prepared), w->prepare_error});
  return w;
}

// Pipeline stage 3 (serial, in order): Welford accumulators, HDF5 commit, progress line.
class RunSink {
 public:
  RunSink(const Campaign& campaign, const RunOptions& opt, ResultsWriter& writer,
          const std::vector<CellResumeState>& initial, CampaignOutcome& out, Clock::time_point wall0)
      : campaign_(campaign), opt_(opt), writer_(writer), initial_(initial), out_(out), wall0_(wall0) {}

  void commit(const Work& w) {
    const double cpu0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID), par0 = writer_.stats_encode_cpu_seconds();
    commit_run(w);
    // The statistics' chunk encoding is a loop parallel over chunks: counted apart.
    const double par = writer_.stats_encode_cpu_seconds() - par0;
    out_.serial_cpu_time_s += cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - cpu0 - par;
    out_.stats_encode_cpu_time_s += par;
  }
  void commit_run(const Work& w) {
    if (w.cell != cell_) {
      if (cell_ >= 0) finish_cell(cell_);
      cell_ = w.cell;
      acc_ = initial_[static_cast<std::size_t>(cell_)].accumulator;
      tally_ = initial_[static_cast<std::size_t>(cell_)].tally;
    }
    const RunResult& r = w.result;
    writer_.check_space(cell_, r);  // before the run enters anything
    if (schema::enters_statistics(static_cast<int>(r.status), r.large_error, campaign_.output.exclude_large_error_runs))
      acc_.add(r);
    const RunScalars sc = run_scalars(r);
    tally_.add(r.status, r.large_error, r.reason, sc.final_horizontal_error, sc.final_time);
    if (r.status == RunStatus::kDiverged) ++diverged_;
    if (r.status == RunStatus::kFailed) ++failed_;
    writer_.write_run(cell_, r, acc_, w.encoded.get());
    ++out_.runs_done_now;
    if (opt_.selection.ordinal(static_cast<std::uint64_t>(cell_), w.run, campaign_.runs) + 1 ==
        opt_.selection.owned_in_cell(static_cast<std::uint64_t>(cell_), campaign_.runs)) {
      finish_cell(cell_);
      cell_ = -1;
    }
    show_progress(false);
    show_estimate();
  }
  /// Statistics of a cell the pipeline stopped inside.
  void finish() {
    if (cell_ >= 0) finish_cell(cell_);
    cell_ = -1;
  }
  void show_progress(bool force) {
    if (!opt_.progress) return;
    const auto now = Clock::now();
    if (!force && now - last_progress_ < std::chrono::milliseconds(250)) return;
    last_progress_ = now;
    const double el = std::chrono::duration<double>(now - wall0_).count();
    const double rate = el > 0.0 ? static_cast<double>(out_.runs_done_now) / el : 0.0;
    const std::uint64_t done = out_.runs_done_before + out_.runs_done_now;
    const double eta = rate > 0.0 ? static_cast<double>(out_.runs_total - done) / rate : -1.0;
    std::fprintf(opt_.progress, "\r%llu/%llu runs  %.2f runs/s  ETA %s  diverged %llu  failed %llu   ",
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(out_.runs_total),
                 rate, format_duration(eta).c_str(), static_cast<unsigned long long>(diverged_),
                 static_cast<unsigned long long>(failed_));
    std::fflush(opt_.progress);
    progress_shown_ = true;
  }
  /// Once, on the header stream (so it also reaches a batch job's log, unlike the progress line),
  /// after RunOptions::estimate_after_s of running: the measured rate and the wall time it implies
  /// for the rest. Campaigns that finish sooner need no estimate.
  void show_estimate() {
    if (estimate_shown_ || !opt_.header) return;
    const double el = std::chrono::duration<double>(Clock::now() - wall0_).count();
    const std::uint64_t done = out_.runs_done_before + out_.runs_done_now;
    if (el < opt_.estimate_after_s || out_.runs_done_now == 0 || done >= out_.runs_total) return;
    estimate_shown_ = true;
    const double rate = static_cast<double>(out_.runs_done_now) / el;
    if (progress_shown_ && opt_.progress == opt_.header) std::fputc('\n', opt_.header);
    std::fprintf(opt_.header, "navmc run: %llu runs in %s (%.3g runs/s): about %s for the remaining %llu runs\n",
                 static_cast<unsigned long long>(out_.runs_done_now), format_duration(el).c_str(), rate,
                 format_duration(static_cast<double>(out_.runs_total - done) / rate).c_str(),
                 static_cast<unsigned long long>(out_.runs_total - done));
    std::fflush(opt_.header);
  }
  /// End the progress line, if one was shown.
  void end_progress() const {
    if (progress_shown_) std::fputc('\n', opt_.progress);
  }

 private:
  void finish_cell(int c) {
    writer_.write_cell_stats(c, acc_);
    out_.cells[static_cast<std::size_t>(c)] =
        summarize(campaign_.cells[static_cast<std::size_t>(c)],
                  opt_.selection.owned_in_cell(static_cast<std::uint64_t>(c), campaign_.runs), acc_, tally_);
  }

  const Campaign& campaign_;
  const RunOptions& opt_;
  ResultsWriter& writer_;
  const std::vector<CellResumeState>& initial_;
  CampaignOutcome& out_;
  const Clock::time_point wall0_;
  int cell_ = -1;
  EnsembleAccumulator acc_;
  CellTally tally_;
  std::uint64_t diverged_ = 0, failed_ = 0;
  Clock::time_point last_progress_ = Clock::now() - std::chrono::seconds(1);
  bool progress_shown_ = false;
  bool estimate_shown_ = false;
};

// Stage 2 elsewhere (a RunDistributor): tickets out of stage 1, results into stage 3.
bool distribute(RunDistributor& d, int threads, RunSource& source, RunSink& sink, const ResultsWriter& writer) {
  return d.distribute(
      threads,
      [&]() -> std::optional<RunTicket> {
        WorkPtr w = source.next();
        if (!w) return std::nullopt;
        return RunTicket{w->cell, w->run, std::move(w->prepared), std::move(w->prepare_error)};
      },
      [&writer](int cell, const RunResult& r) { return writer.encode_run(cell, r); },
      [&](RunTicket& t, FinishedRun&& f) {
        Work w;
        w.cell = t.cell;
        w.run = t.run;
        w.result = std::move(f.result);
        w.encoded = std::move(f.encoded);
        sink.commit(w);
      });
}

}  // namespace

RunResult compute_run(const Campaign& campaign, const RunTicket& t) {
  if (t.prepared) return run_single(*t.prepared, t.run);
  RunResult r;
  r.seed = campaign.seed;
  r.run_index = t.run;
  r.status = RunStatus::kFailed;
  r.reason = t.prepare_error;
  return r;
}

CampaignOutcome run_campaign(const Campaign& campaign, const RunOptions& opt) {
  check_output_path(opt);
  SizeEstimate estimate = estimate_output_size(campaign, preflight_campaign(campaign));
  if (!opt.selection.all()) {
    // A shard stores its own runs: scale by the share it owns (blocks are dealt in turn, so
    // every cell's share is close to 1/N).
    std::uint64_t owned = 0;
    for (std::size_t c = 0; c < campaign.cells.size(); ++c) owned += opt.selection.owned_in_cell(c, campaign.runs);
    const double share = static_cast<double>(owned) / (static_cast<double>(campaign.cells.size()) * campaign.runs);
    estimate.expected_bytes = static_cast<std::uint64_t>(share * static_cast<double>(estimate.expected_bytes));
    estimate.minimum_bytes = static_cast<std::uint64_t>(share * static_cast<double>(estimate.minimum_bytes));
  }
  if (opt.header)
    std::fprintf(opt.header, "navmc run: campaign '%s': %zu cells x %u runs%s -> %s (about %s, at least %s)\n",
                 campaign.name.c_str(), campaign.cells.size(), campaign.runs,
                 opt.selection.all() ? "" : (", shard " + opt.selection.to_string()).c_str(),
                 opt.output_path.c_str(), format_bytes(estimate.expected_bytes).c_str(),
                 format_bytes(estimate.minimum_bytes).c_str());
  check_free_space(opt, estimate);
  const auto wall0 = Clock::now();
  // Before the file is read, truncated or removed: a second session on a live file must stop
  // here and leave the first one's work alone. Held until the writer has closed the file.
  const SessionLock lock(opt.output_path);

  const int threads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
  const std::unique_ptr<ResultsWriter> writer =
      open_writer(campaign, opt, this_session(threads));
  const std::vector<CellResumeState>& initial = writer->initial_state();
  const std::size_t n_cells = campaign.cells.size();

  CampaignOutcome out;
  out.output_path = opt.output_path;
  out.threads = threads;
  for (std::size_t c = 0; c < n_cells; ++c) out.runs_total += opt.selection.owned_in_cell(c, campaign.runs);
  out.cells.resize(n_cells);
  for (std::size_t c = 0; c < n_cells; ++c) {
    out.runs_done_before += initial[c].runs_done;
    out.cells[c] = summarize(campaign.cells[c], opt.selection.owned_in_cell(c, campaign.runs), initial[c].accumulator,
                             initial[c].tally);
  }

  RunSource source(campaign, opt, initial);
  RunSink sink(campaign, opt, *writer, initial, out, wall0);
  tbb::task_arena arena(threads);
  const double cpu0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
  bool distributor_stopped = false;
  try {
    if (opt.distributor) distributor_stopped = distribute(*opt.distributor, threads, source, sink, *writer);
    else arena.execute([&] {
      tbb::parallel_pipeline(
          static_cast<std::size_t>(2 * threads),
          tbb::make_filter<void, WorkPtr>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) {
                                            WorkPtr w = source.next();
                                            if (!w) fc.stop();
                                            return w;
                                          }) &
              tbb::make_filter<WorkPtr, WorkPtr>(tbb::filter_mode::parallel,
                                                 [&](WorkPtr w) {
                                                   w = execute(campaign, std::move(w));
                                                   // Encoding and compression here, not in the serial sink.
                                                   w->encoded = writer->encode_run(w->cell, w->result);
                                                   return w;
                                                 }) &
              tbb::make_filter<WorkPtr, void>(tbb::filter_mode::serial_in_order,
                                              [&](WorkPtr w) { sink.commit(*w); }));
    });
    sink.finish();  // interrupted inside a cell
  } catch (const NoSpaceError& e) {
    // Nothing of the run that did not fit was written or accumulated: the file closes as
    // interrupted, with the statistics of the cell it stopped in, and --resume continues it.
    sink.end_progress();
    const std::uint64_t done = out.runs_done_before + out.runs_done_now;
    sink.finish();
    writer->close("interrupted", utc_now_iso8601(), done);
    throw std::runtime_error(fmt::format("{}; {} runs are complete; free space and run `navmc run` again with "
                                         "--resume to continue",
                                         e.what(), done));
  } catch (...) {
    try {
      writer->close("failed", utc_now_iso8601(), out.runs_done_before + out.runs_done_now);
    } catch (...) {
    }
    sink.end_progress();
    throw;
  }
  out.cpu_time_s = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
  sink.show_progress(true);
  sink.end_progress();

  const std::uint64_t done = out.runs_done_before + out.runs_done_now;
  out.complete = done == out.runs_total;
  out.interrupted = !out.complete && (source.stopped() || distributor_stopped);
  writer->close(out.complete ? "complete" : "interrupted", utc_now_iso8601(), done);
  out.wall_time_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return out;
}

// What the columns are, in the output itself: tight and loose cells often show nearly the same
// h_end beside very different ANEES, which reads like a bug but is the paired design.
constexpr const char* kSummaryFootnote =
    "h_end: horizontal position error sqrt(N^2 + E^2) at each ok run's last record (the file's\n"
    "  run_final_horizontal_error_m), mean and max over the cell's ok runs, large-error runs included.\n"
    "t_end: latest last-record time of an ok run. ANEES/n end: mean NEES at the last record epoch over\n"
    "  the runs in the statistics (stats/), divided by the cell's n_states (recorded states).\n"
    "Run i of every cell draws the same errors: cells that differ only in the filter see the same GPS\n"
    "  errors, so their h_end can agree closely (tight and loose while >= 4 satellites are tracked)\n"
    "  while their ANEES differs.\n";

std::string format_summary(const CampaignOutcome& o) {
  std::string s;
  std::size_t w = 4;
  for (const CellSummary& c : o.cells) w = std::max(w, c.name.size());
  w = std::min<std::size_t>(w, 60);
  // "large": ok runs whose position error exceeded record.large_error_position_m (a result: they
  // are in ok and in the statistics unless [output] exclude_large_error_runs). ANEES/n is taken at
  // the last record epoch (t_end), not averaged over time.
  s += fmt::format("{:<{}}  {:>6} {:>6} {:>5} {:>5} {:>5}  {:>9}  {:>12}  {:>12}  {:>11}\n", "cell", w, "runs",
                   "ok", "large", "div", "fail", "t_end (s)", "h_end mean m", "h_end max m", "ANEES/n end");
  for (const CellSummary& c : o.cells) {
    const std::uint32_t done = c.tally.ok + c.tally.diverged + c.tally.failed;
    s += fmt::format("{:<{}}  {:>6} {:>6} {:>5} {:>5} {:>5}  {:>9}  {:>12.4g}  {:>12.4g}  {:>11.3f}\n",
                     c.name.substr(0, 60), w, done == c.runs ? fmt::format("{}", c.runs)
                                                             : fmt::format("{}/{}", done, c.runs),
                     c.tally.ok, c.tally.large_error, c.tally.diverged, c.tally.failed,
                     std::isfinite(c.final_time) ? fmt::format("{:.1f}", c.final_time) : "-",
                     c.tally.ok ? c.tally.mean_final_horizontal_error : std::nan(""),
                     c.tally.ok ? c.tally.max_final_horizontal_error : std::nan(""), c.final_anees);
  }
  s += kSummaryFootnote;
  bool header = false;
  for (const CellSummary& c : o.cells) {
    for (const auto& [reason, n] : c.tally.reasons) {
      if (!header) s += "diverged / failed runs by reason:\n";
      header = true;
      s += fmt::format("  {:>6} x  {}: {}\n", n, c.name, reason.empty() ? "(no reason)" : reason);
    }
    if (c.tally.other_reasons)
      s += fmt::format("  {:>6} x  {}: (other reasons)\n", c.tally.other_reasons, c.name);
  }
  const std::uint64_t done = o.runs_done_before + o.runs_done_now;
  const double rate = o.wall_time_s > 0.0 ? static_cast<double>(o.runs_done_now) / o.wall_time_s : 0.0;
  s += fmt::format("{} runs of {} complete ({} this session in {:.2f} s, {:.2f} runs/s, {} threads){}; "
                   "{} diverged, {} failed -> {}\n",
                   done, o.runs_total, o.runs_done_now, o.wall_time_s, rate, o.threads,
                   o.complete ? "" : (o.interrupted ? ", INTERRUPTED (continue with --resume)" : ", INCOMPLETE"),
                   o.diverged(), o.failed(), o.output_path);
  return s;
}

}  // namespace navmc::mc
