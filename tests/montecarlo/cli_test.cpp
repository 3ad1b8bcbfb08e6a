// `navmc run` as a black box: bad inputs (exit 2, one message naming the key or path, no output),
// Ctrl-C / SIGTERM (clean stop, valid file, --resume completes it to the uninterrupted result),
// SIGKILL (file still readable, --resume completes it identically).
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

extern char** environ;

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
const std::string kExe = NAVMC_EXE;
const std::string kCampaignDir = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

fs::path temp_root() {
  static const fs::path p = [] {
    fs::path d = fs::temp_directory_path() / ("navmc_cli_test_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return p;
}

// Each run of this binary writes ~250 MB under temp_root(): removed when every test passed,
// kept for inspection otherwise.
class RemoveTempRootIfPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(temp_root());
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new RemoveTempRootIfPassed);

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int exit_code = -1;
  std::string out, err;
};

// Run navmc with `args` through the shell, capturing stdout and stderr.
Result navmc(const std::string& args) {
  static int n = 0;
  const std::string base = (temp_root() / ("cmd" + std::to_string(n++))).string();
  const std::string cmd = kExe + " " + args + " > " + base + ".out 2> " + base + ".err";
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(base + ".out");
  r.err = read_file(base + ".err");
  return r;
}

// A campaign of a few seconds: 2 cells x 200 runs of the 40 s CI flight.
std::string long_campaign() {
  const std::string path = (temp_root() / "signal.toml").string();
  if (!fs::exists(path)) {
    std::string text = read_file(kCampaignDir + "/ci-tiny.toml");
    // 2 x 600 runs: ~5 s on 2 threads here, so a signal sent after the first 5-30 runs lands
    // well before the end even on a loaded machine (200 runs finished in < 1 s after the
    // issue-7 speed-ups, too close to the 50 ms polling of wait_for_runs).
    text.replace(text.find("runs = 4"), 8, "runs = 600");
    text.replace(text.find("outage_s = [0, 5]"), 17, "outage_s = 5");
    std::ofstream(path) << text;
  }
  return path;
}

// Uninterrupted reference file of long_campaign(), made once.
std::string reference() {
  static const std::string ref = [] {
    const std::string out = (temp_root() / "reference.h5").string();
    const Result r = navmc("run " + long_campaign() + " -o " + out + " --threads 2 -q");
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
    return out;
  }();
  return ref;
}

pid_t spawn_run(const std::string& campaign, const std::string& out, const std::string& extra = "") {
  std::vector<std::string> args = {kExe, "run", campaign, "-o", out, "--threads", "2", "-q"};
  if (!extra.empty()) args.push_back(extra);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  // stderr kept next to the output, so a failure can say why the run stopped.
  const std::string err = out + ".err";
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, kExe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0);
  return pid;
}

// Runs marked done and total runs, read through SWMR (works for a file a killed writer left).
std::pair<long long, long long> done_runs(const std::string& path) {
  h5::Id f = h5::open_file(path, false, false, /*swmr_read=*/true);
  const long long cells = h5::read_attr_int(f, "n_cells");
  const long long runs = h5::read_attr_int(f, "runs_per_cell");
  long long done = 0;
  for (long long c = 0; c < cells; ++c) {
    char g[32];
    std::snprintf(g, sizeof g, "cells/cell_%04lld", c);
    const std::string grp = g;
    const auto flags = h5::read_all_int(h5::open_dataset(f, grp + "/run_done"));
    const auto status = h5::read_all_int(h5::open_dataset(f, grp + "/run_status"));
    const auto n_epochs = h5::read_all_int(h5::open_dataset(f, grp + "/run_n_epochs"));
    for (std::size_t r = 0; r < flags.size(); ++r) {
      if (!flags[r]) continue;
      ++done;
      // A committed run is complete: status and epoch count were written before the flag.
      EXPECT_GE(status[r], 0);
      EXPECT_GT(n_epochs[r], 0);
    }
  }
  return {done, cells * runs};
}

// Wait until the running campaign has committed at least `n` runs (read through SWMR while the
// writer works), so a signal arrives mid-campaign whatever the machine's speed.
void wait_for_runs(const std::string& path, long long n) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!fs::exists(path)) continue;
    try {
      if (done_runs(path).first >= n) return;
    } catch (const std::exception&) {
      // not yet in SWMR mode (layout being created): retry
    }
  }
  ADD_FAILURE() << "campaign did not reach " << n << " runs; its stderr: " << read_file(path + ".err");
}

void expect_same_content(const std::string& a, const std::string& b) {
  const auto da = digest_results_file(a);
  const auto db = digest_results_file(b);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].first, db[i].first);
    EXPECT_EQ(da[i].second, db[i].second) << "differs: " << da[i].first;
  }
}

TEST(Cli, CiCampaignRunsAndPrintsASummary) {
  const std::string out = (temp_root() / "ci.h5").string();
  const Result r = navmc("run " + kCampaignDir + "/ci-tiny.toml -o " + out);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  EXPECT_NE(r.out.find("16 runs of 16 complete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("coupling=loose"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no progress line when stderr is not a terminal
  h5::Id f = h5::open_file(out, false);
  EXPECT_EQ(h5::read_attr_string(f, "state"), "complete");
}

TEST(Cli, BadInputsExitWithCode2AndLeaveNoOutput) {
  const fs::path dir = temp_root() / "bad";
  fs::create_directories(dir);
  const std::string out = (dir / "out.h5").string();
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  };
  struct Case {
    std::string args;
    std::string must_mention;
  };
  const std::vector<Case> cases = {
      {write("unknown.toml", "name = \"x\"\nruns = 1\nrunz = 2\n"), "runz"},
      {write("empty.toml", "name = \"x\"\nruns = 1\n[grid]\ncoupling = []\n"), "grid.coupling"},
      {write("zero.toml", "name = \"x\"\nruns = 0\n"), "runs"},
      {write("profile.toml", "name = \"x\"\nruns = 1\n[grid]\ntrajectory = \"gone.csv\"\n"), "gone.csv"},
      {(dir / "missing.toml").string(), "missing.toml"},
  };
  for (const Case& c : cases) {
    const Result r = navmc("run " + c.args + " -o " + out + " -q");
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  const std::string ci = kCampaignDir + "/ci-tiny.toml";
  Result r = navmc("run " + ci + " -o " + out + " --runs 0 -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--runs"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = navmc("run " + ci + " -o " + (dir / "nodir" / "out.h5").string() + " -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nodir"), std::string::npos) << r.err;
  // Existing output without --resume / --force.
  std::ofstream(out) << "keep me";
  r = navmc("run " + ci + " -o " + out + " -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(out), std::string::npos) << r.err;
  EXPECT_EQ(read_file(out), "keep me");
  r = navmc("run " + ci + " -o " + out + " --force -q");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
}

TEST(Cli, SigintStopsCleanlyAndResumeCompletesIdentically) {
  const std::string ref = reference();
  const std::string out = (temp_root() / "sigint.h5").string();
  const pid_t pid = spawn_run(long_campaign(), out);
  wait_for_runs(out, 20);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << read_file(out + ".err");
  // Closed cleanly: opens without SWMR, marked interrupted, some but not all runs done.
  {
    h5::Id f = h5::open_file(out, false);
    EXPECT_EQ(h5::read_attr_string(f, "state"), "interrupted");
  }
  const auto [done, total] = done_runs(out);
  EXPECT_GT(done, 0);
  EXPECT_LT(done, total);
  const Result r = navmc("run " + long_campaign() + " -o " + out + " --resume --threads 1 -q");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  EXPECT_EQ(done_runs(out).first, total);
  expect_same_content(ref, out);
}

TEST(Cli, SigtermStopsCleanly) {
  const std::string out = (temp_root() / "sigterm.h5").string();
  const pid_t pid = spawn_run(long_campaign(), out);
  wait_for_runs(out, 5);
  // A second session on the live file is refused before it touches the file (the SWMR writer
  // holds no HDF5 lock, and --resume clears the marks of an open writer).
  for (const char* flag : {"--resume", "--force"}) {
    const Result r = navmc("run " + long_campaign() + " -o " + out + " " + flag + " -q");
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find("another navmc session is writing"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(out + ".lock"), std::string::npos) << r.err;
  }
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << read_file(out + ".err");
  {
    h5::Id f = h5::open_file(out, false);
    EXPECT_EQ(h5::read_attr_string(f, "state"), "interrupted");
  }
  const auto [done, total] = done_runs(out);  // every committed run is complete
  EXPECT_GE(done, 5);
  EXPECT_LT(done, total);
  EXPECT_FALSE(fs::exists(out + ".lock"));  // a session that ends removes its lock file
}

TEST(Cli, SigkillLeavesAReadableFileThatResumeCompletesIdentically) {
  const std::string ref = reference();
  const std::string out = (temp_root() / "sigkill.h5").string();
  // Kill twice (the second time a resumed session) before letting it finish.
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE(round);
    const long long before = round == 0 ? 0 : done_runs(out).first;
    const pid_t pid = spawn_run(long_campaign(), out, round == 0 ? "" : "--resume");
    wait_for_runs(out, before + 30);
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status));
    // Readable (SWMR read, as h5py swmr=True), every committed run complete.
    const auto [done, total] = done_runs(out);
    EXPECT_LT(done, total);
    EXPECT_NO_THROW(digest_results_file(out));
  }
  const Result r = navmc("run " + long_campaign() + " -o " + out + " --resume -q");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  {
    h5::Id f = h5::open_file(out, false);  // a normal open works again after the resume
    EXPECT_EQ(h5::read_attr_string(f, "state"), "complete");
    EXPECT_EQ(h5::read_attr_int(f, "sessions"), 3);
  }
  expect_same_content(ref, out);
}

}  // namespace
}  // namespace navmc::mc
