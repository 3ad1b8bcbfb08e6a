// `navmc analyze` and `navmc check` verdicts on files where the old tools gave answers that looked
// valid and were not (issues 14.1, 14.2, 14.8 and 18's defects 2-4): a killed campaign, diverged
// runs, a NaN statistic, the critical epoch of a passing test, the outage keys of summary.json,
// the matched-model rule of format-1.0 files, and the check's exit codes and help text.
//
// The campaign files are made with the campaign driver (small versions of ci-consistency.toml)
// and altered through HDF5 where a killed writer is imitated. The tools run as child processes:
// NAVMC_TEST_EXE overrides the program under test (so the same tests can be pointed at an older
// navmc to show what it did).
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include "navmc/config/python_script.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/matched_model.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace navmc {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
namespace h5 = mc::h5;

const std::string kCampaigns = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

std::string exe() {
  const char* e = std::getenv("NAVMC_TEST_EXE");
  return e && *e ? e : NAVMC_EXE;
}

fs::path temp_dir() { return test::scratch_dir("navmc_verdict"); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Cli {
  int code = -1;
  std::string out;
};

// Run navmc with `args` (each single-quoted), stdout and stderr captured.
Cli navmc(const std::string& args) {
  Cli r;
  std::string cmd;  // append only: operator+ on short literals trips GCC 12's false -Wrestrict
  cmd.append("'").append(exe()).append("' ").append(args).append(" 2>&1");
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// ci-consistency.toml with `runs` runs per cell, `replace` applied, `extra` appended; run (or
// stopped after `stop_after` runs, closed cleanly) into temp_dir()/name.h5.
std::string run_ci(const std::string& name, int runs, const std::string& extra, long long stop_after = -1,
                   const std::vector<std::pair<std::string, std::string>>& replace = {}) {
  std::string text = read_text(kCampaigns + "/ci-consistency.toml");
  text.replace(text.find("runs = 100"), 10, "runs = " + std::to_string(runs));
  for (const auto& [from, to] : replace) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  text += extra;
  const mc::Campaign c = mc::parse_campaign_string(text, kCampaigns + "/ci-consistency.toml", kCampaigns);
  mc::RunOptions o;
  o.output_path = (temp_dir() / (name + ".h5")).string();
  o.force = true;
  o.threads = 2;
  o.stop_after_runs = stop_after;
  mc::run_campaign(c, o);
  return o.output_path;
}

// What a SIGKILL leaves: root state "running" and, for the cell that was being written, named
// statistics never written (count 0, NaN means); only the accumulator is current (SCHEMA.md).
void imitate_kill(const std::string& path, const std::string& cell_group) {
  const h5::Id f = h5::open_file(path, true);
  h5::write_attr(f, "state", "running");
  const h5::Id g = h5::open_group(f, cell_group);
  const h5::Id count = h5::open_dataset(g, "stats/count");
  const hsize_t E = h5::dims(count)[0];
  const std::vector<std::int64_t> zeros(E, 0);
  h5::write(count, {0}, {E}, zeros.data());
  const std::vector<double> nan(E, std::nan(""));
  h5::write(h5::open_dataset(g, "stats/nees_mean"), {0}, {E}, nan.data());
  const std::vector<std::int64_t> dof(E, 0);
  h5::write(h5::open_dataset(g, "stats/nis_dof_sum"), {0}, {E}, dof.data());
}

Json summary(const std::string& dir) { return Json::parse(read_text(dir + "/summary.json")); }

const Json& cell_json(const Json& s, const std::string& name) {
  for (const Json& c : s["cells"])
    if (c["name"] == name) return c;
  ADD_FAILURE() << "no cell " << name;
  return s;
}

int failed_tests(const std::string& out, const std::string& cell) {
  std::smatch m;
  const std::regex re("FAIL  " + cell + ": ([0-9]+) of ([0-9]+) hard tests failed");
  return std::regex_search(out, m, re) ? std::stoi(m[1]) : -1;
}

// ---- 14.1: a killed campaign ----

TEST(Verdict, KilledCampaignIsReportedIncompleteAndItsOverconfidentCellStillFails) {
  // Cell r_scale=1 complete (100 runs), r_scale=0.5 killed after 35 of its 100 runs.
  const std::string h5 = run_ci("killed", 100, "", 135);
  imitate_kill(h5, "cells/cell_0001");

  const Cli check = navmc("check '" + h5 + "'");
  std::printf("%s", check.out.c_str());
  EXPECT_EQ(check.code, 5) << check.out;
  EXPECT_NE(check.out.find("state \"running\""), std::string::npos);
  EXPECT_NE(check.out.find("r_scale=0.5: 35 of 100 runs done"), std::string::npos);
  EXPECT_NE(check.out.find("--resume"), std::string::npos);
  EXPECT_EQ(check.out.find("PASS"), std::string::npos) << "nothing may pass before the user asks for it";

  const Cli done = navmc("check '" + h5 + "' --completed-runs-only");
  EXPECT_EQ(done.code, 0) << done.out;
  EXPECT_NE(done.out.find("PASS  r_scale=1: 13 hard tests consistent (100 ok runs"), std::string::npos) << done.out;

  // The overconfident control, 35 runs: its statistics come from the accumulator, so the tests
  // that the complete cell fails fail here too (with the old reader only 1-2 of 13 did).
  const Cli control = navmc("check '" + h5 + "' --completed-runs-only --all --cell r_scale=0.5");
  std::printf("%s", control.out.c_str());
  EXPECT_EQ(control.code, 3) << control.out;
  EXPECT_GE(failed_tests(control.out, "r_scale=0.5"), 8) << control.out;
  for (const char* test : {"ANEES (17 states): optimistic", "NEES position: optimistic",
                           "NIS (pooled per epoch, variable dof): optimistic"})
    EXPECT_NE(control.out.find(test), std::string::npos) << test;

  const std::string dir = (temp_dir() / "killed-report").string();
  const Cli analyze = navmc("analyze '" + h5 + "' -o '" + dir + "' --no-plots");
  EXPECT_EQ(analyze.code, 0) << analyze.out;
  EXPECT_EQ(analyze.out.rfind("INCOMPLETE FILE", 0), 0u) << analyze.out;
  const std::string md = read_text(dir + "/report.md");
  EXPECT_NE(md.find("> INCOMPLETE FILE"), std::string::npos);
  EXPECT_LT(md.find("INCOMPLETE FILE"), md.find("## Overview"));
  const Json s = summary(dir);
  EXPECT_FALSE(s["file_state"]["complete"].get<bool>());
  EXPECT_EQ(s["file_state"]["state"], "running");
  EXPECT_EQ(s["file_state"]["cells"][1]["done"], 35);
  EXPECT_EQ(cell_json(s, "r_scale=0.5")["anees"]["epochs"], cell_json(s, "r_scale=1")["anees"]["epochs"]);
}

TEST(Verdict, KilledInTheFirstCellChecksItsCompletedRunsWithFiniteStatistics) {
  const std::string h5 = run_ci("killed35", 100, "", 35);
  imitate_kill(h5, "cells/cell_0000");
  EXPECT_EQ(navmc("check '" + h5 + "'").code, 5);
  const Cli done = navmc("check '" + h5 + "' --completed-runs-only --cell r_scale=1");
  std::printf("%s", done.out.c_str());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(done.out, m, std::regex("r_scale=1: .*\\(35 ok runs; ANEES mean ([^ ]+) for n = 17\\)")))
      << done.out;
  const double anees = std::stod(m[1]);
  EXPECT_TRUE(std::isfinite(anees));
  EXPECT_NEAR(anees, 17.0, 3.0);
  EXPECT_EQ(done.code, 0) << done.out;
}

// ---- 14.2: diverged runs ----

// P0 far beyond any physical error: the initial error drawn from it overflows the filter, which
// fails numerically (non-finite covariance) at its first step; every run of the cell diverges.
const std::pair<std::string, std::string> kDivergeAll{"position_sigma_m = 3.0", "position_sigma_m = 1e150"};

TEST(Verdict, EveryRunDivergedIsNoVerdictInAnalyzeAndCheck) {
  const std::string h5 = run_ci("diverged", 10, "", -1, {kDivergeAll});
  const std::string dir = (temp_dir() / "diverged-report").string();
  const Cli analyze = navmc("analyze '" + h5 + "' -o '" + dir + "' --no-plots");
  ASSERT_EQ(analyze.code, 0) << analyze.out;
  const std::string md = read_text(dir + "/report.md");
  std::smatch row;
  ASSERT_TRUE(std::regex_search(md, row, std::regex("\\| r_scale=1 \\|[^\n]*"))) << md;
  EXPECT_NE(row.str().find("no verdict (0 ok runs"), std::string::npos) << row.str();
  EXPECT_EQ(md.find("all tests consistent"), std::string::npos);
  EXPECT_EQ(md.find("store = \"summary\""), std::string::npos) << "the file is a full-store file";
  const Json c = cell_json(summary(dir), "r_scale=1");
  EXPECT_EQ(c["verdict"]["outcome"], "no verdict");
  EXPECT_EQ(c["diverged"], 10);
  EXPECT_EQ(c["anees"]["verdict"], "no verdict");
  EXPECT_FALSE(c["anees"]["passed"].get<bool>());
  const Cli check = navmc("check '" + h5 + "'");
  EXPECT_EQ(check.code, 4) << check.out;
  EXPECT_NE(check.out.find("NO VERDICT  r_scale=1: no verdict (0 ok runs"), std::string::npos) << check.out;
}

// A large error is a result: runs with a position error above large_error_position_m stay ok and
// in every statistic (they used to be "diverged" and dropped: survivorship bias); excluding them
// must be asked for, and is then counted in the report, summary.json and check.
TEST(Verdict, LargeErrorRunsStayInTheStatisticsUnlessExplicitlyExcluded) {
  const std::pair<std::string, std::string> threshold{"[scenario.filter]",
                                                      "[scenario.record]\nlarge_error_position_m = 2.0\n\n[scenario.filter]"};
  const std::string kept = run_ci("large-kept", 20, "", -1, {threshold});
  const std::string cut = run_ci("large-excluded", 20, "exclude_large_error_runs = true\n", -1, {threshold});
  const std::string dk = (temp_dir() / "large-kept-report").string(), dc = (temp_dir() / "large-cut-report").string();
  ASSERT_EQ(navmc("analyze '" + kept + "' -o '" + dk + "' --no-plots --force").code, 0);
  ASSERT_EQ(navmc("analyze '" + cut + "' -o '" + dc + "' --no-plots --force").code, 0);
  const Json k = cell_json(summary(dk), "r_scale=1"), x = cell_json(summary(dc), "r_scale=1");
  const int large = k["large_error"].get<int>();
  ASSERT_GT(large, 0) << "the 2 m threshold flags some runs";
  ASSERT_LT(large, 20);
  EXPECT_EQ(k["ok"], 20);
  EXPECT_EQ(k["diverged"], 0);
  EXPECT_EQ(k["statistics_runs"], 20);
  EXPECT_EQ(k["excluded_large_error"], 0);
  EXPECT_EQ(x["large_error"], large);
  EXPECT_EQ(x["statistics_runs"], 20 - large);
  EXPECT_EQ(x["excluded_large_error"], large);
  const std::string md = read_text(dc + "/report.md");
  EXPECT_NE(md.find("are excluded from every statistic below"), std::string::npos) << md;
  // stats/ in the file follows the same rule as the analysis.
  const h5::Id fk = h5::open_file(kept, false), fc = h5::open_file(cut, false);
  std::vector<std::int64_t> ck(1), cc(1);
  h5::read(h5::open_dataset(fk, "cells/cell_0000/stats/count"), {0}, {1}, ck.data());
  h5::read(h5::open_dataset(fc, "cells/cell_0000/stats/count"), {0}, {1}, cc.data());
  EXPECT_EQ(ck[0], 20);
  EXPECT_EQ(cc[0], 20 - large);
  const Cli check = navmc("check '" + cut + "' --cell r_scale=1");
  EXPECT_NE(check.out.find(std::to_string(large) + " of them large-error runs excluded from the statistics"),
            std::string::npos) << check.out;
}

// ---- check's exit codes and help ----

const std::string& small_file() {
  static const std::string h5 = run_ci("small", 12, "");
  return h5;
}

TEST(Verdict, NothingToTestHasItsOwnExitCode) {
  const Cli none = navmc("check '" + small_file() + "' --cell r_scale=0.5");
  EXPECT_EQ(none.code, 4) << none.out;
  EXPECT_NE(none.out.find("no matched-model cell"), std::string::npos) << none.out;
}

TEST(Verdict, CheckHelpStatesTheDriversRuleAndTheExitCodes) {
  const Cli help = navmc("check --help");
  ASSERT_EQ(help.code, 0);
  for (const mc::MatchedModelCondition& c : mc::matched_model_conditions())
    EXPECT_NE(help.out.find(c.text), std::string::npos) << c.text;
  for (const char* code : {"3 inconsistent", "4 nothing to test or no verdict", "5 the file is incomplete"})
    EXPECT_NE(help.out.find(code), std::string::npos) << code;
  EXPECT_NE(help.out.find("--completed-runs-only"), std::string::npos);
}

TEST(Verdict, SchemaDocumentStatesTheDriversRule) {
  std::string doc = read_text(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/SCHEMA.md");
  doc = std::regex_replace(doc, std::regex("\\s+"), " ");
  for (const mc::MatchedModelCondition& c : mc::matched_model_conditions())
    EXPECT_NE(doc.find(c.text), std::string::npos) << c.text;
}

// ---- defect 4: a non-finite ensemble value at an epoch with runs ----

TEST(Verdict, NanAneesAtAnEpochWithRunsIsOutsideTheBand) {
  const std::string h5 = (temp_dir() / "nan.h5").string();
  fs::copy_file(small_file(), h5, fs::copy_options::overwrite_existing);
  {
    const h5::Id f = h5::open_file(h5, true);
    const double nan = std::nan("");
    h5::write(h5::open_dataset(f, "cells/cell_0000/stats/nees_mean"), {5}, {1}, &nan);
  }
  const Cli check = navmc("check '" + h5 + "' --cell r_scale=1");
  EXPECT_EQ(check.code, 3) << check.out;
  EXPECT_NE(check.out.find("ANEES (17 states): optimistic"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find(": 1/151 epochs outside"), std::string::npos) << check.out;
}

// ---- 14.8: the critical epoch of a passing test ----

TEST(Verdict, PassingTestReportsTheEpochNearestItsBandEdge) {
  const std::string dir = (temp_dir() / "small-report").string();
  ASSERT_EQ(navmc("analyze '" + small_file() + "' -o '" + dir + "' --no-plots").code, 0);
  const Json s = summary(dir);
  int checked = 0;
  for (const Json& c : s["cells"])
    for (const Json& t : Json::array({c["anees"], c["block_nees"][0], c["nis"]})) {
      if (!t["passed"].get<bool>()) continue;
      const std::vector<double> time = t["t_s"], v = t["value"], lo = t["lo"], hi = t["hi"];
      std::size_t best = 0;
      double margin = INFINITY;
      bool upper = true;
      for (std::size_t k = 0; k < v.size(); ++k)
        for (bool up : {true, false}) {
          const double m = up ? std::log(hi[k] / v[k]) : std::log(v[k] / lo[k]);
          if (m < margin) {
            margin = m;
            best = k;
            upper = up;
          }
        }
      const Json& e = t["critical_epoch"];
      EXPECT_EQ(e["t_s"].get<double>(), time[best]) << t["name"];
      EXPECT_EQ(e["edge"], upper ? "upper" : "lower") << t["name"];
      EXPECT_DOUBLE_EQ(e["ratio"].get<double>(), v[best] / (upper ? hi[best] : lo[best])) << t["name"];
      EXPECT_NE(e["ratio"].get<double>(), 1.0);
      ++checked;
    }
  EXPECT_GE(checked, 3);
}

// ---- defect 2: outage window and outage length are different keys ----

TEST(Verdict, SummaryHasDistinctOutageWindowAndLengthKeysAndThePlotsUseThem) {
  // [output] is the campaign's last table; no truth/estimate figures keep the plotting short.
  const std::string h5 = run_ci("outages", 3, "trajectory_runs = 0\n", -1,
                                {{"r_scale = [1.0, 0.5]", "r_scale = 1.0"}, {"outage_s = 15", "outage_s = [5, 10]"}});
  const std::string dir = (temp_dir() / "outages-report").string();
  const Cli analyze = navmc("analyze '" + h5 + "' -o '" + dir + "'");
  ASSERT_EQ(analyze.code, 0) << analyze.out;
  const Json s = summary(dir);
  for (const Json& c : s["cells"]) {
    EXPECT_FALSE(c.contains("outage_s")) << c["name"];
    ASSERT_TRUE(c.contains("outage_window_s")) << c["name"];
    const double length = c["name"] == "outage_s=5" ? 5.0 : 10.0;
    EXPECT_EQ(c["outage_window_s"], Json::array({90.0, 90.0 + length})) << c["name"];
  }
  ASSERT_EQ(s["drift"].size(), 1u);
  const Json& points = s["drift"][0]["points"];
  ASSERT_EQ(points.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_FALSE(points[i].contains("outage_s"));
    EXPECT_EQ(points[i]["outage_length_s"], i == 0 ? 5.0 : 10.0);
  }
  if (analyze.out.find("figures not made: no Python 3") != std::string::npos)
    GTEST_SKIP() << "no Python 3 with matplotlib, h5py and numpy: the plotting script is not exercised";
  EXPECT_NE(analyze.out.find("figures in"), std::string::npos) << analyze.out;
  EXPECT_TRUE(fs::exists(dir + "/figures/drift_vs_outage.png")) << analyze.out;
  // The README's paper table comes from the same file by scripts/paper_table.py.
  std::string why, table;
  const std::string py = find_python("", {"json"}, why);
  ASSERT_EQ(run_python(py, {std::string(NAVMC_SOURCE_DIR) + "/scripts/paper_table.py", dir + "/summary.json"}, table), 0)
      << table;
  EXPECT_EQ(table.rfind("| quantity | 5 s outage | 10 s outage |\n", 0), 0u) << table;
  EXPECT_NE(table.find("| reconvergence after GPS returns (s) |"), std::string::npos) << table;
}

// ---- defect 3: format 1.0 files get the driver's rule ----

TEST(Verdict, Format10FilesAreJudgedByTheDriversRule) {
  // A filter bias model that is not the truth's: the driver's rule says "not matched"; the old
  // 1.0 fallback rule did not look at the filter's bias processes.
  const std::string src = run_ci("v11-rw", 3, "", -1,
                                 {{"[scenario.filter]", "[scenario.filter]\naccel_bias_random_walk_ug_per_sqrt_s = 30"}});
  std::vector<std::string> stored;
  {
    const h5::Id f = h5::open_file(src, false);
    for (const char* c : {"cells/cell_0000", "cells/cell_0001"})
      stored.push_back(h5::read_attr_string(h5::open_group(f, c), "matched_model_reason"));
  }
  EXPECT_NE(stored[0].find("filter bias process differs"), std::string::npos) << stored[0];
  const std::string h5 = (temp_dir() / "v10-rw.h5").string();
  fs::copy_file(src, h5, fs::copy_options::overwrite_existing);
  {
    const h5::Id f = h5::open_file(h5, true);
    h5::write_attr(f, "format_version", std::vector<std::int64_t>{1, 0});
    for (const char* c : {"cells/cell_0000", "cells/cell_0001"}) {
      const h5::Id g = h5::open_group(f, c);
      ASSERT_GE(H5Adelete(g.get(), "matched_model"), 0);
      ASSERT_GE(H5Adelete(g.get(), "matched_model_reason"), 0);
    }
  }
  const Cli check = navmc("check '" + h5 + "'");
  std::printf("%s", check.out.c_str());
  EXPECT_EQ(check.code, 4) << check.out;  // no matched-model cell
  EXPECT_NE(check.out.find("SKIP  r_scale=1: " + stored[0] + " ("), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("SKIP  r_scale=0.5: " + stored[1] + " ("), std::string::npos) << check.out;
}

// Keeps the files of a failed run for inspection.
class RemoveTempDirWhenAllPass : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(temp_dir());
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveTempDirWhenAllPass);

}  // namespace
}  // namespace navmc
