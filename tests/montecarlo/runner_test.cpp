// Campaign runner + results file: determinism (1 vs 2 threads, interrupted + resumed vs
// uninterrupted), schema round trip against run_single, NEES = e^T P^-1 e from the stored error
// and covariance, Welford statistics, diverged runs, output path rules.
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/session_lock.hpp"
#include "navmc/run/single_run.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <cstdio>
#include <thread>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
const std::string kCi = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";

struct TempDir : test::TestDir {
  TempDir() : TestDir("navmc_mc") {}
};

CampaignOutcome run(const Campaign& c, const std::string& out, int threads, long long stop_after = -1,
                    bool resume = false) {
  RunOptions o;
  o.output_path = out;
  o.threads = threads;
  o.stop_after_runs = stop_after;
  o.resume = resume;
  return run_campaign(c, o);
}

// Compare two digests object by object so a failure names the dataset that differs.
void expect_same_content(const std::string& a, const std::string& b) {
  const auto da = digest_results_file(a);
  const auto db = digest_results_file(b);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].first, db[i].first);
    EXPECT_EQ(da[i].second, db[i].second) << "differs: " << da[i].first;
  }
}

std::vector<double> read_doubles(const h5::Id& file, const std::string& path) {
  return h5::read_all_double(h5::open_dataset(file, path));
}

TEST(Runner, OneAndTwoThreadsGiveIdenticalFiles) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  const CampaignOutcome o1 = run(c, tmp.file("t1.h5"), 1);
  const CampaignOutcome o2 = run(c, tmp.file("t2.h5"), 2);
  EXPECT_TRUE(o1.complete);
  EXPECT_TRUE(o2.complete);
  EXPECT_EQ(o1.runs_done_now, 16u);
  expect_same_content(tmp.file("t1.h5"), tmp.file("t2.h5"));
  // The timing metadata is the only difference the digest leaves out, and it does differ.
  const auto with_timing_1 = digest_results_file(tmp.file("t1.h5"), true);
  const auto with_timing_2 = digest_results_file(tmp.file("t2.h5"), true);
  EXPECT_NE(with_timing_1, with_timing_2);
}

TEST(Runner, HeaderStatesTheSizeAndThenTheWallTimeEstimate) {
  TempDir d;
  const Campaign c = parse_campaign_file(kCi);
  RunOptions o;
  o.output_path = d.file("est.h5");
  o.threads = 1;
  o.estimate_after_s = 0.0;  // after the first committed run
  std::FILE* header = std::tmpfile();
  ASSERT_NE(header, nullptr);
  o.header = header;
  const CampaignOutcome out = run_campaign(c, o);
  ASSERT_TRUE(out.complete);
  std::rewind(header);
  std::string text;
  for (int ch; (ch = std::fgetc(header)) != EOF;) text.push_back(static_cast<char>(ch));
  std::fclose(header);
  EXPECT_NE(text.find("(about "), std::string::npos) << text;  // size estimate, before any run
  const std::string remaining = "for the remaining " + std::to_string(out.runs_total - 1) + " runs";
  EXPECT_NE(text.find("navmc run: 1 runs in"), std::string::npos) << text;
  EXPECT_NE(text.find(remaining), std::string::npos) << text;
  // Once only.
  EXPECT_EQ(text.find("runs/s"), text.rfind("runs/s")) << text;
}

TEST(Runner, InterruptedAndResumedEqualsUninterrupted) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  run(c, tmp.file("ref.h5"), 2);
  // Stop points: before anything, mid-cell, exactly at a cell boundary (4 runs per cell), late.
  for (long long stop : {0LL, 3LL, 8LL, 15LL}) {
    SCOPED_TRACE(stop);
    const std::string out = tmp.file("part" + std::to_string(stop) + ".h5");
    const CampaignOutcome part = run(c, out, 2, stop);
    EXPECT_FALSE(part.complete);
    EXPECT_TRUE(part.interrupted);
    EXPECT_EQ(part.runs_done_now, static_cast<std::uint64_t>(stop));
    {
      h5::Id f = h5::open_file(out, false);
      EXPECT_EQ(h5::read_attr_string(f, "state"), "interrupted");
      EXPECT_EQ(h5::read_attr_int(f, "runs_completed"), stop);
    }
    const CampaignOutcome rest = run(c, out, 1, -1, /*resume=*/true);
    EXPECT_TRUE(rest.complete);
    EXPECT_EQ(rest.runs_done_before, static_cast<std::uint64_t>(stop));
    EXPECT_EQ(rest.runs_done_now, 16u - static_cast<std::uint64_t>(stop));
    expect_same_content(tmp.file("ref.h5"), out);
    // Resuming a complete file runs nothing and changes nothing.
    const CampaignOutcome again = run(c, out, 2, -1, true);
    EXPECT_EQ(again.runs_done_now, 0u);
    expect_same_content(tmp.file("ref.h5"), out);
  }
}

TEST(Runner, SummaryStoreResumesToTheSameStatistics) {
  TempDir tmp;
  Campaign c = parse_campaign_file(kCi);
  std::string text = c.text;
  text.replace(text.find("store = \"full\""), 14, "store = \"summary\"");
  c = parse_campaign_string(text, kCi, fs::path(kCi).parent_path().string());
  run(c, tmp.file("ref.h5"), 2);
  run(c, tmp.file("part.h5"), 1, 6);
  run(c, tmp.file("part.h5"), 2, 5, true);
  run(c, tmp.file("part.h5"), 2, -1, true);
  expect_same_content(tmp.file("ref.h5"), tmp.file("part.h5"));
  h5::Id f = h5::open_file(tmp.file("ref.h5"), false);
  EXPECT_FALSE(h5::exists(f, "cells/cell_0000/error"));  // no per-run histories
  EXPECT_TRUE(h5::exists(f, "cells/cell_0000/stats/error_rms"));
}

TEST(Runner, StoredRunsEqualRunSingleAndNeesIsETransposePInverseE) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  const std::string out = tmp.file("ci.h5");
  run(c, out, 2);
  h5::Id f = h5::open_file(out, false);
  EXPECT_EQ(h5::read_attr_string(f, "format"), kFormatName);
  EXPECT_EQ(h5::read_attr_string(f, "state"), "complete");
  EXPECT_EQ(h5::read_attr_u64(f, "campaign_seed"), c.seed);
  EXPECT_EQ(h5::read_attr_string(f, "campaign_text"), c.text);
  EXPECT_EQ(h5::read_attr_int(f, "n_cells"), static_cast<std::int64_t>(c.cells.size()));

  int nees_checked = 0;
  for (const Cell& cell : c.cells) {
    SCOPED_TRACE(cell.name);
    const std::string g = "cells/cell_" + std::string(cell.index < 10 ? "000" : "00") + std::to_string(cell.index);
    h5::Id grp = h5::open_group(f, g);
    EXPECT_EQ(h5::read_attr_string(grp, "name"), cell.name);
    const int n_states = static_cast<int>(h5::read_attr_int(grp, "n_states"));
    const std::vector<double> err = read_doubles(f, g + "/error");
    const std::vector<double> cov = read_doubles(f, g + "/covariance");
    const std::vector<double> nees = read_doubles(f, g + "/nees");
    const std::vector<double> time = read_doubles(f, g + "/time");
    const std::vector<std::int64_t> done = h5::read_all_int(h5::open_dataset(f, g + "/run_done"));
    const std::size_t E = time.size();
    ASSERT_EQ(err.size(), c.runs * E * 17);
    ASSERT_EQ(cov.size(), c.runs * E * 17 * 17);
    const PreparedScenario prep = prepare_scenario(cell.scenario);
    EnsembleAccumulator acc;
    for (std::uint32_t r = 0; r < c.runs; ++r) {
      EXPECT_EQ(done[r], 1);
      const RunResult ref = run_single(prep, r);
      acc.add(ref);
      ASSERT_EQ(ref.records.size(), E);
      for (std::size_t k = 0; k < E; ++k) {
        EXPECT_EQ(time[k], ref.records[k].t);
        for (int j = 0; j < 17; ++j) {
          const double stored = err[(r * E + k) * 17 + static_cast<std::size_t>(j)];
          const double direct = ref.records[k].error(j);
          if (std::isnan(direct)) EXPECT_TRUE(std::isnan(stored));
          else EXPECT_EQ(stored, direct);  // bitwise: same streams, same code
        }
        // NEES recomputed from the stored error and covariance.
        Eigen::VectorXd e(n_states);
        Eigen::MatrixXd P(n_states, n_states);
        for (int i = 0; i < n_states; ++i) {
          e(i) = err[(r * E + k) * 17 + static_cast<std::size_t>(i)];
          for (int j = 0; j < n_states; ++j)
            P(i, j) = cov[((r * E + k) * 17 + static_cast<std::size_t>(i)) * 17 + static_cast<std::size_t>(j)];
        }
        const double recomputed = e.dot(P.ldlt().solve(e));
        const double stored_nees = nees[r * E + k];
        EXPECT_NEAR(stored_nees, recomputed, 1e-7 * std::max(1.0, recomputed)) << "run " << r << " epoch " << k;
        ++nees_checked;
      }
    }
    // Stored statistics = Welford over the directly computed runs, in run order (bitwise).
    const std::vector<double> mean = read_doubles(f, g + "/stats/error_mean");
    const std::vector<double> rms = read_doubles(f, g + "/stats/error_rms");
    const std::vector<double> anees = read_doubles(f, g + "/stats/nees_mean");
    const std::vector<std::int64_t> count = h5::read_all_int(h5::open_dataset(f, g + "/stats/count"));
    ASSERT_EQ(acc.epochs(), static_cast<int>(E));
    for (std::size_t k = 0; k < E; ++k) {
      const int ek = static_cast<int>(k);
      EXPECT_EQ(count[k], static_cast<std::int64_t>(c.runs));
      EXPECT_EQ(anees[k], acc.at(ek, kAccNeesMean));
      for (int j = 0; j < n_states; ++j) {
        EXPECT_EQ(mean[k * 17 + static_cast<std::size_t>(j)], acc.at(ek, kAccErrMean + j));
        EXPECT_EQ(rms[k * 17 + static_cast<std::size_t>(j)], acc.rms(ek, kAccErrMean, kAccErrM2, j));
      }
    }
    // The mean of a component over the stored runs matches too (independent of the accumulator
    // code): two-pass mean vs Welford agree to rounding.
    for (std::size_t k = 0; k < E; k += 10) {
      double s = 0.0;
      for (std::uint32_t r = 0; r < c.runs; ++r) s += err[(r * E + k) * 17];
      EXPECT_NEAR(mean[k * 17], s / c.runs, 1e-12 * (1.0 + std::abs(s)));
    }
  }
  EXPECT_GT(nees_checked, 100);
}

TEST(Runner, InnovationsRaggedLayoutIsConsistent) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  const std::string out = tmp.file("ci.h5");
  run(c, out, 2);
  h5::Id f = h5::open_file(out, false);
  const std::string g = "cells/cell_0000";  // tightly coupled
  const auto offset = h5::read_all_int(h5::open_dataset(f, g + "/innovation_offset"));
  const auto count = h5::read_all_int(h5::open_dataset(f, g + "/innovation_count"));
  const auto rstart = h5::read_all_int(h5::open_dataset(f, g + "/run_innovation_start"));
  const auto rcount = h5::read_all_int(h5::open_dataset(f, g + "/run_innovation_count"));
  const auto nis_dof = h5::read_all_int(h5::open_dataset(f, g + "/nis_dof"));
  const std::size_t total = h5::dims(h5::open_dataset(f, g + "/innovations"))[0];
  const std::size_t E = h5::dims(h5::open_dataset(f, g + "/time"))[0];
  std::int64_t expect_next = 0;
  for (std::uint32_t r = 0; r < c.runs; ++r) {
    EXPECT_EQ(rstart[r], expect_next);
    std::int64_t sum = 0;
    for (std::size_t k = 0; k < E; ++k) {
      EXPECT_EQ(offset[r * E + k], rstart[r] + sum);
      sum += count[r * E + k];
      EXPECT_GE(count[r * E + k], nis_dof[r * E + k]);  // accepted scalars are a subset
    }
    EXPECT_EQ(rcount[r], sum);
    expect_next += sum;
  }
  EXPECT_EQ(static_cast<std::int64_t>(total), expect_next);
  EXPECT_GT(total, 0u);
}

const char* kLargeErrorCampaign = R"(
name = "large-errors"
runs = 12
seed = 3
[scenario]
[scenario.trajectory]
source = "stationary"
lat_deg = 45
duration_s = 10
[scenario.filter]
position_sigma_m = 5
[scenario.record]
large_error_position_m = 8
)";

TEST(Runner, LargeErrorRunsAreResultsInTheStatisticsUnlessExcluded) {
  TempDir tmp;
  // A threshold below the initial position error flags part of the runs at once; they go on.
  const CampaignOutcome o = run(parse_campaign_string(kLargeErrorCampaign, "large.toml", ""), tmp.file("l.h5"), 2);
  EXPECT_TRUE(o.complete);
  const CellSummary& s = o.cells.at(0);
  EXPECT_EQ(s.tally.ok, 12u);
  EXPECT_EQ(s.tally.diverged, 0u);
  EXPECT_GT(s.tally.large_error, 0u);
  EXPECT_LT(s.tally.large_error, 12u);
  EXPECT_NE(format_summary(o).find("large"), std::string::npos);
  h5::Id f = h5::open_file(tmp.file("l.h5"), false);
  const auto large = h5::read_all_int(h5::open_dataset(f, "cells/cell_0000/run_large_error"));
  const auto count = h5::read_all_int(h5::open_dataset(f, "cells/cell_0000/stats/count"));
  std::int64_t flagged = 0;
  for (auto x : large) flagged += x;
  EXPECT_EQ(flagged, static_cast<std::int64_t>(s.tally.large_error));
  EXPECT_EQ(count.at(0), 12);  // every ok run, large errors included
  EXPECT_EQ(h5::read_attr_double(h5::open_group(f, "cells/cell_0000"), "eff_large_error_position_m"), 8.0);

  // Excluded on request: the statistics follow, the run table does not change.
  const CampaignOutcome x = run(parse_campaign_string(std::string(kLargeErrorCampaign) + "[output]\nexclude_large_error_runs = true\n",
                                                      "large.toml", ""), tmp.file("x.h5"), 2);
  h5::Id g = h5::open_file(tmp.file("x.h5"), false);
  EXPECT_EQ(h5::read_all_int(h5::open_dataset(g, "cells/cell_0000/stats/count")).at(0), 12 - flagged);
  EXPECT_EQ(h5::read_all_int(h5::open_dataset(g, "cells/cell_0000/run_large_error")), large);
  EXPECT_EQ(x.cells.at(0).tally.large_error, s.tally.large_error);
}

TEST(Runner, DivergedRunsAreRecordedAndTheCampaignGoesOn) {
  TempDir tmp;
  // P0 far beyond any physical error: the drawn initial error overflows the filter, a numerical
  // failure; every run diverges and the campaign still completes.
  std::string text = kLargeErrorCampaign;
  text.replace(text.find("position_sigma_m = 5"), 20, "position_sigma_m = 1e150");
  const CampaignOutcome o = run(parse_campaign_string(text, "diverging.toml", ""), tmp.file("d.h5"), 2);
  EXPECT_TRUE(o.complete);
  const CellSummary& s = o.cells.at(0);
  EXPECT_EQ(s.tally.diverged, 12u);
  EXPECT_FALSE(s.tally.reasons.empty());
  const std::string summary = format_summary(o);
  EXPECT_NE(summary.find("by reason"), std::string::npos) << summary;
  h5::Id f = h5::open_file(tmp.file("d.h5"), false);
  const auto status = h5::read_all_int(h5::open_dataset(f, "cells/cell_0000/run_status"));
  const auto done = h5::read_all_int(h5::open_dataset(f, "cells/cell_0000/run_done"));
  const auto count = h5::read_all_int(h5::open_dataset(f, "cells/cell_0000/stats/count"));
  for (std::size_t r = 0; r < 12; ++r) {
    EXPECT_EQ(done[r], 1);
    EXPECT_EQ(status[r], 1);
  }
  for (auto c : count) EXPECT_EQ(c, 0);  // diverged runs never enter the statistics
}

TEST(Runner, OutputPathRules) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  const std::string out = tmp.file("o.h5");
  { std::ofstream(out) << "not hdf5"; }
  // Existing output without --resume/--force: error naming the path, file untouched.
  try {
    run(c, out, 1);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(out), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos);
  }
  EXPECT_EQ(fs::file_size(out), 8u);
  // --resume on something that is not a results file: clear error, file untouched.
  EXPECT_ANY_THROW(run(c, out, 1, -1, true));
  EXPECT_EQ(fs::file_size(out), 8u);
  // Missing directory: error naming it, nothing created.
  const std::string nodir = tmp.file("no/such/dir/o.h5");
  try {
    run(c, nodir, 1);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(nodir));
  // A bad campaign (outage beyond the trajectory) leaves no file behind.
  const Campaign late = parse_campaign_string(
      "name = \"x\"\nruns = 1\n[grid]\noutage_s = 30\noutage_start_s = 1000\n", "late.toml", "");
  EXPECT_THROW(run(late, tmp.file("late.h5"), 1), ConfigError);
  EXPECT_FALSE(fs::exists(tmp.file("late.h5")));
  // --force overwrites.
  RunOptions o;
  o.output_path = out;
  o.force = true;
  o.threads = 2;
  EXPECT_TRUE(run_campaign(c, o).complete);
  // Resuming with a different campaign text is refused and leaves the file as it was.
  const auto before = digest_results_file(out);
  Campaign other = c;
  other.text += "\n# edited\n";
  try {
    run(other, out, 1, -1, true);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("campaign file text"), std::string::npos) << e.what();
  }
  EXPECT_EQ(before, digest_results_file(out));
}

// Holds the lock HDF5 takes on a file (flock, shared, as a reader does while it opens the file,
// and for as long as it keeps a file open outside SWMR mode). flock locks belong to an open
// file description, so this conflicts with the writer's own open in the same process.
class LockHolder {
 public:
  explicit LockHolder(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_SH | LOCK_NB) != 0) throw std::runtime_error("cannot lock " + path);
  }
  /// Let go after `ms` on another thread.
  void release_after(int ms) {
    thread_ = std::thread([this, ms] {
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      released_ = true;
      ::close(fd_);
    });
  }
  bool released() const { return released_; }
  ~LockHolder() {
    if (thread_.joinable()) thread_.join();
    else ::close(fd_);
  }

 private:
  int fd_;
  std::thread thread_;
  std::atomic<bool> released_{false};
};

TEST(Runner, CloseWaitsForAReaderHoldingTheFileAndOtherwiseKeepsEveryRun) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  {
    // The lock is let go after 0.5 s: close waits for it and records the end.
    const std::string out = tmp.file("waits.h5");
    auto w = ResultsWriter::create(out, c, SessionInfo{});
    LockHolder holder(out);
    holder.release_after(500);
    w->close("interrupted", "2026-01-01T00:00:00Z", 0);
    EXPECT_TRUE(holder.released());  // close returned only after the lock was let go
    h5::Id f = h5::open_file(out, false);
    EXPECT_EQ(h5::read_attr_string(f, "state"), "interrupted");
  }
  {
    // The lock outlasts the wait: close fails naming the file and the way out; the committed
    // runs stay, and a resumed session records the end once the lock is gone.
    const std::string out = tmp.file("outlasts.h5");
    const std::string ref = tmp.file("ref.h5");
    run(c, ref, 2, 6);
    fs::copy_file(ref, out);
    auto w = ResultsWriter::resume(out, c, SessionInfo{});
    {
      LockHolder holder(out);
      w->set_lock_wait(std::chrono::milliseconds(100));
      try {
        w->close("complete", "2026-01-01T00:00:00Z", 6);
        ADD_FAILURE() << "close succeeded while another process held the file's lock";
      } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(out), std::string::npos) << msg;
        EXPECT_NE(msg.find("--resume"), std::string::npos) << msg;
        EXPECT_NE(msg.find("6 completed runs"), std::string::npos) << msg;
      }
    }
    w.reset();
    {
      h5::Id f = h5::open_file(out, false);
      EXPECT_NE(h5::read_attr_string(f, "state"), "complete");  // the failed close wrote nothing
    }
    const CampaignOutcome rest = run(c, out, 2, -1, /*resume=*/true);
    EXPECT_TRUE(rest.complete);
    EXPECT_EQ(rest.runs_done_before, 6u);
    run(c, ref, 2, -1, true);
    expect_same_content(ref, out);
  }
}

TEST(Runner, ASessionOnAFileAnotherSessionWritesIsRefusedAndTouchesNothing) {
  TempDir tmp;
  const Campaign c = parse_campaign_file(kCi);
  const std::string out = tmp.file("live.h5");
  run(c, out, 2, 5);
  const auto before = digest_results_file(out, /*include_timing=*/true);
  {
    const SessionLock live(out);  // what a running session holds
    RunOptions o;
    o.output_path = out;
    o.threads = 2;
    for (bool resume : {true, false}) {
      o.resume = resume;
      o.force = !resume;
      try {
        run_campaign(c, o);
        ADD_FAILURE() << "a second session ran on a live file (resume " << resume << ")";
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(out + ".lock"), std::string::npos) << e.what();
      }
      EXPECT_EQ(before, digest_results_file(out, true));
    }
  }
  // Let go (and the lock file gone): the next session resumes.
  EXPECT_FALSE(fs::exists(out + ".lock"));
  EXPECT_TRUE(run(c, out, 2, -1, /*resume=*/true).complete);
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

}  // namespace
}  // namespace navmc::mc
