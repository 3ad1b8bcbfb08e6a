// `navmc analyze --from-s T0` and `navmc check --from-s T0` as a user runs them, on the campaign
// of transient_campaign.hpp (an early transient, then a consistent steady state): the window is
// stated in report.md's header and in summary.json (`from_s`), check's verdict changes with it,
// and a T0 beyond the last epoch, negative or not finite exits 2 naming --from-s.
#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include "transient_campaign.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

fs::path temp_dir() { return test::scratch_dir("navmc_window_cli"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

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

Cli navmc(const std::string& args) {
  Cli r;
  std::string cmd;
  cmd.append("'").append(NAVMC_EXE).append("' ").append(args).append(" 2>&1");
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string file() {
  std::string quoted;  // append only (GCC 12's false -Wrestrict on operator+)
  return quoted.append("'").append(test::transient_campaign_file(temp_dir(), "full")).append("'");
}

TEST(AnalysisWindowCli, TheReportStatesItsWindow) {
  const std::string dir = (temp_dir() / "steady").string();
  const Cli a = navmc("analyze " + file() + " -o '" + dir + "' --no-plots --from-s 30");
  ASSERT_EQ(a.code, 0) << a.out;
  const std::string md = read_text(dir + "/report.md");
  EXPECT_NE(md.find("Analysis window: t ≥ 30 s (`--from-s`)"), std::string::npos) << md.substr(0, 2000);
  EXPECT_LT(md.find("Analysis window"), md.find("## Overview"));
  const Json s = Json::parse(read_text(dir + "/summary.json"));
  EXPECT_EQ(s["from_s"].get<double>(), 30.0);
  EXPECT_EQ(s["cells"][0]["window_first_epoch_s"].get<double>(), 30.0);
  EXPECT_EQ(s["cells"][0]["anees"]["t_s"][0].get<double>(), 30.0);

  const std::string whole = (temp_dir() / "whole").string();
  ASSERT_EQ(navmc("analyze " + file() + " -o '" + whole + "' --no-plots").code, 0);
  EXPECT_NE(read_text(whole + "/report.md").find("Analysis window: the whole run"), std::string::npos);
  EXPECT_TRUE(Json::parse(read_text(whole + "/summary.json"))["from_s"].is_null());
}

TEST(AnalysisWindowCli, CheckJudgesTheWindow) {
  const Cli whole = navmc("check " + file() + " --all");
  EXPECT_EQ(whole.code, 3) << whole.out;
  EXPECT_NE(whole.out.find("ANEES (17 states): optimistic"), std::string::npos) << whole.out;
  const Cli steady = navmc("check " + file() + " --all --from-s 30");
  EXPECT_EQ(steady.code, 0) << steady.out;
}

TEST(AnalysisWindowCli, BadWindowsExit2NamingTheOption) {
  for (const char* t0 : {"1e6", "-1", "inf", "nan", "x"})
    for (const char* cmd : {"check", "analyze"}) {
      // append only: operator+ on short literals trips GCC 12's false -Wrestrict
      std::string args;
      args.append(cmd).append(" ").append(file()).append(" --from-s ").append(t0);
      if (std::string(cmd) == "analyze")
        args.append(" --no-plots --force -o '").append((temp_dir() / "bad").string()).append("'");
      const Cli r = navmc(args);
      EXPECT_EQ(r.code, 2) << cmd << " --from-s " << t0 << ": " << r.out;
      EXPECT_NE(r.out.find("--from-s"), std::string::npos) << r.out;
    }
}

}  // namespace
}  // namespace navmc
