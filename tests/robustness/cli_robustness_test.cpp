// Issue 14 through the command line, one test per case a user meets there: the exit code, the
// key phrase of the message, and, where a result file exists, that it is not lost or changed
// (SHA-256 before and after). Spawns the built `navmc` (ctest labels robustness and cli).
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/input_files.hpp"

#include "spawn.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace navmc::robustness {
namespace {

namespace fs = std::filesystem;
using mc::sha256_of_file;
const std::string kExe = NAVMC_EXE;
const std::string kSource = NAVMC_SOURCE_DIR;

fs::path temp_root() {
  static const fs::path p = [] {
    fs::path d = fs::temp_directory_path() / ("navmc_cli_robustness_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return p;
}
std::string tmp(const std::string& name) { return (temp_root() / name).string(); }

class RemoveTempRootIfPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(temp_root());
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveTempRootIfPassed);

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

Exit navmc(const std::vector<std::string>& args) {
  static int n = 0;
  return spawn(kExe, args, tmp("cmd" + std::to_string(n++)));
}

std::string ci_tiny() { return slurp(kSource + "/montecarlo/campaigns/ci-tiny.toml"); }

// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  return at == std::string::npos ? -1 : 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// A complete ci-tiny results file, made once: the "completed result" the refused commands
// below must leave alone.
const std::string& results_file() {
  static const std::string path = [] {
    const std::string out = tmp("done.h5");
    const Exit e = navmc({"run", kSource + "/montecarlo/campaigns/ci-tiny.toml", "-o", out, "-q", "--threads", "2"});
    EXPECT_TRUE(e.exited_with(0)) << e.err;
    return out;
  }();
  return path;
}

#define EXPECT_REFUSED(exit, phrase)                                                   \
  do {                                                                                 \
    EXPECT_TRUE((exit).exited_with(2)) << "exit " << (exit).code << " signal " << (exit).signal << "\n" << (exit).err; \
    EXPECT_NE((exit).err.find(phrase), std::string::npos) << (exit).err;               \
  } while (0)

TEST(CliRobustness, MisspeltRequiredKeyNamesTheUnknownKeyItsLineAndTheNearestKnownKey) {
  std::string text = ci_tiny();
  const int line = line_of(text, "duration_s = 15.0");
  text.replace(text.find("duration_s = 15.0"), 10, "duraton_s");
  write_text(tmp("typo.toml"), text);
  const Exit e = navmc({"run", tmp("typo.toml"), "-o", tmp("typo.h5"), "-q"});
  EXPECT_REFUSED(e, "duraton_s");
  EXPECT_NE(e.err.find("line " + std::to_string(line)), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("duration_s"), std::string::npos) << e.err;  // the suggestion
  EXPECT_FALSE(fs::exists(tmp("typo.h5")));
}

TEST(CliRobustness, AbsurdDurationsAreRefusedFastWithASizeEstimate) {
  std::string segments = ci_tiny();
  segments.replace(segments.find("duration_s = 15.0"), 17, "duration_s = 1e9");
  write_text(tmp("long_segments.toml"), segments);
  const std::string stationary =
      "name = \"s\"\nruns = 1\n[scenario.trajectory]\nsource = \"stationary\"\nduration_s = 1e9\n";
  write_text(tmp("long_stationary.toml"), stationary);
  for (const char* name : {"long_segments", "long_stationary"}) {
    SCOPED_TRACE(name);
    const auto t0 = std::chrono::steady_clock::now();
    const Exit e = navmc({"run", tmp(std::string(name) + ".toml"), "-o", tmp(std::string(name) + ".h5"), "-q"});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_REFUSED(e, "duration_s");
    EXPECT_NE(e.err.find("samples"), std::string::npos) << e.err;  // the size it would take
    EXPECT_LT(seconds, 5.0);  // O(1) in the duration (1e9 s used to hang)
    EXPECT_FALSE(fs::exists(tmp(std::string(name) + ".h5")));
  }
}

TEST(CliRobustness, ProfileWithAnInconsistentLineIsRefusedNamingTheLineBySimulateAndRun) {
  std::vector<std::string> lines;
  {
    std::ifstream in(kSource + "/data/profiles/groves_profile_1.csv");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_GT(lines.size(), 3000u);
  for (const auto& [what, column] : {std::pair<const char*, int>{"height", 3}, {"latitude", 1}}) {
    SCOPED_TRACE(what);
    std::vector<std::string> bad = lines;
    // Replace column `column` (0-based) of line 3000 by an absurd value.
    std::string& l = bad[2999];
    std::size_t start = 0;
    for (int c = 0; c < column; ++c) start = l.find(',', start) + 1;
    const std::size_t end = l.find(',', start);
    l.replace(start, end - start, column == 3 ? "1e300" : "89");
    std::string csv;
    for (const auto& x : bad) csv += x + "\n";
    const std::string dir = tmp(std::string("profile_") + what);
    fs::create_directories(dir);
    write_text(dir + "/p.csv", csv);
    write_text(dir + "/s.toml",
               "name = \"p\"\n[imu]\nrate_hz = 100\n[trajectory]\nsource = \"profile\"\nprofile_file = \"p.csv\"\n");
    write_text(dir + "/c.toml", "name = \"p\"\nruns = 1\nscenario_file = \"s.toml\"\n");
    const Exit sim = navmc({"simulate", dir + "/s.toml"});
    EXPECT_REFUSED(sim, "3000");
    const Exit run = navmc({"run", dir + "/c.toml", "-o", dir + "/out.h5", "-q"});
    EXPECT_REFUSED(run, "3000");
    EXPECT_FALSE(fs::exists(dir + "/out.h5"));
  }
}

TEST(CliRobustness, BadCommandLinesExit2WithReadableMessagesAndLeaveTheResultAlone) {
  const std::string out = results_file();
  const std::string before = sha256_of_file(out);
  const std::string campaign = kSource + "/montecarlo/campaigns/ci-tiny.toml";
  struct Case {
    std::vector<std::string> args;
    std::string phrase;
  };
  const std::vector<Case> cases = {
      {{"run", campaign, "-o", out, "--threads", "0"}, "--threads"},
      {{"run", campaign}, "-o"},
      {{"run", campaign, "-o", out, "--resume", "--force"}, "--force"},
      {{"run", campaign, "-o", out, "--resume", "--runs", "-1"}, "--runs"},
      {{"run", campaign, "-o", out, "--resume", "--runs", "4294967295"}, "--runs"},
      {{"run", campaign, "-o", out, "--force", "--runs", "4294967296"}, "--runs"},
      {{"check", out, "--alpha", "2"}, "--alpha"},
  };
  for (const Case& c : cases) {
    std::string cmd;
    for (const auto& a : c.args) cmd += a + " ";
    SCOPED_TRACE(cmd);
    const Exit e = navmc(c.args);
    EXPECT_REFUSED(e, c.phrase);
    EXPECT_EQ(e.err.find("digits"), std::string::npos) << e.err;  // no "(309 digits)" range dumps
    EXPECT_LT(e.err.size(), 600u) << e.err;
  }
  EXPECT_EQ(sha256_of_file(out), before);
}

TEST(CliRobustness, ExistingResultsAreNotOverwrittenWithoutForce) {
  // characterize -o existing grade file.
  const std::string grade = tmp("existing.grade.toml");
  write_text(grade, "# an earlier result\n");
  std::string log = "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
  for (int i = 0; i < 2000; ++i) log += std::to_string(i * 0.01) + ",0.001,0.002,0.003,0.01,0.02,9.8\n";
  write_text(tmp("static.csv"), log);
  const std::string grade_before = sha256_of_file(grade);
  const Exit c = navmc({"characterize", tmp("static.csv"), "-o", grade, "--no-plots"});
  EXPECT_REFUSED(c, "--force");
  EXPECT_EQ(sha256_of_file(grade), grade_before);

  // export-rinex into a directory that holds the files already.
  const std::string scenario = kSource + "/montecarlo/scenarios/car-partial-outage.toml";
  const std::string dir = tmp("rinex");
  const Exit first = navmc({"export-rinex", scenario, "-o", dir, "--name", "x"});
  ASSERT_TRUE(first.exited_with(0)) << first.err;
  const std::string obs_before = sha256_of_file(dir + "/x.obs");
  const Exit again = navmc({"export-rinex", scenario, "-o", dir, "--name", "x"});
  EXPECT_REFUSED(again, "--force");
  EXPECT_EQ(sha256_of_file(dir + "/x.obs"), obs_before);

  // analyze -o a file (not a directory).
  const std::string not_dir = tmp("report_file.md");
  write_text(not_dir, "an earlier report\n");
  const Exit a = navmc({"analyze", results_file(), "-o", not_dir, "--no-plots"});
  EXPECT_REFUSED(a, "not a directory");
  EXPECT_EQ(slurp(not_dir), "an earlier report\n");
}

TEST(CliRobustness, ResumeRefusesAChangedGradeFileNamingItAndLeavesTheFileAlone) {
  const std::string dir = tmp("grade_resume");
  fs::create_directories(dir);
  std::string text = ci_tiny();
  text.replace(text.find("grade = \"tactical\""), 18, "grade_file = \"g.toml\"");
  write_text(dir + "/c.toml", text);
  const std::string grade = imu_grade_text("tactical");
  write_text(dir + "/g.toml", grade);
  const Exit run = navmc({"run", dir + "/c.toml", "-o", dir + "/out.h5", "-q"});
  ASSERT_TRUE(run.exited_with(0)) << run.err;
  const std::string before = sha256_of_file(dir + "/out.h5");
  std::string changed = grade;
  changed.insert(changed.find("= ", changed.find("[accel]")) + 2, "9");
  write_text(dir + "/g.toml", changed);
  const Exit resume = navmc({"run", dir + "/c.toml", "-o", dir + "/out.h5", "-q", "--resume"});
  EXPECT_REFUSED(resume, dir + "/g.toml");
  EXPECT_NE(resume.err.find("changed"), std::string::npos) << resume.err;
  EXPECT_EQ(sha256_of_file(dir + "/out.h5"), before);
  // The analysis report lists the inputs and their digests.
  const Exit a = navmc({"analyze", dir + "/out.h5", "-o", dir + "/report", "--no-plots"});
  ASSERT_TRUE(a.exited_with(0)) << a.err;
  const std::string report = slurp(dir + "/report/report.md");
  EXPECT_NE(report.find(dir + "/g.toml"), std::string::npos);
  EXPECT_NE(report.find(mc::sha256_hex(grade)), std::string::npos);
}

}  // namespace
}  // namespace navmc::robustness
