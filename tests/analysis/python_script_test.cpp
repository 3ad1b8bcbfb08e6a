// The one Python launcher (navmc/config/python_script.hpp) used by `navmc analyze` and `navmc
// characterize`: candidate order (NAVMC_PYTHON first), skipping of unusable interpreters,
// argument quoting, and that `navmc characterize` honours NAVMC_PYTHON like `navmc analyze`.
#include <gtest/gtest.h>

#include "navmc/config/python_script.hpp"
#include "navmc/random/philox_stream.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("navmc_python_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// An "interpreter" that accepts everything and records its arguments, one per line.
std::string fake_python(const std::string& log) {
  const std::string path = (temp_dir() / "fake-python").string();
  std::ofstream(path) << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done >> '" << log << "'\nexit 0\n";
  ::chmod(path.c_str(), 0755);
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class NavmcPython {  // sets NAVMC_PYTHON for one test
 public:
  explicit NavmcPython(const std::string& v) { ::setenv("NAVMC_PYTHON", v.c_str(), 1); }
  ~NavmcPython() { ::unsetenv("NAVMC_PYTHON"); }
};

TEST(PythonScript, CandidatesStartWithTheRequestedThenNavmcPython) {
  const NavmcPython env("/opt/py/bin/python3");
  const std::vector<std::string> c = python_candidates("/given/python");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0], "/given/python");
  EXPECT_EQ(c[1], "/opt/py/bin/python3");
  EXPECT_EQ(c[2], "python3");
  EXPECT_EQ(c[3], "/usr/bin/python3");
}

TEST(PythonScript, AnUnusableCandidateIsSkippedAndNamed) {
  const NavmcPython env("/nonexistent/python3");
  std::string why;
  const std::string py = find_python("", {"sys"}, why);
  EXPECT_NE(why.find("/nonexistent/python3"), std::string::npos) << why;
  if (py.empty()) GTEST_SKIP() << "no python3 on this machine: " << why;
  EXPECT_NE(py, "/nonexistent/python3");
}

TEST(PythonScript, EveryArgumentArrivesUnchanged) {
  std::string why;
  const std::string py = find_python("", {"sys"}, why);
  if (py.empty()) GTEST_SKIP() << "no python3 on this machine: " << why;
  const std::vector<std::string> args = {"it's a b", "$HOME", "`false`", "a\\b", "; exit 3"};
  std::vector<std::string> call = {"-c", "import sys; print('\\n'.join(sys.argv[1:]))"};
  call.insert(call.end(), args.begin(), args.end());
  std::string out;
  ASSERT_EQ(run_python(py, call, out), 0) << out;
  std::string expected;
  for (const std::string& a : args) expected += a + "\n";
  EXPECT_EQ(out, expected);
}

class ScopedEnv {  // sets or clears one environment variable for one test
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) {
      old_ = old;
      had_ = true;
    }
    if (value != nullptr)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(PlotScript, GivenPathAndEnvironmentComeFirst) {
  std::string tried;
  EXPECT_EQ(find_plot_script("navmc_plots.py", "/given/x.py", "NAVMC_TEST_PLOTS", "", tried), "/given/x.py");
  const ScopedEnv env("NAVMC_TEST_PLOTS", "/from/env.py");
  EXPECT_EQ(find_plot_script("navmc_plots.py", "", "NAVMC_TEST_PLOTS", "", tried), "/from/env.py");
}

TEST(PlotScript, FoundInTheSourceTreeAndNamedWhenMissing) {
  const ScopedEnv src("NAVMC_SOURCE_DIR", nullptr);
  const fs::path tree = temp_dir() / "tree";
  fs::create_directories(tree / "analysis" / "plots");
  std::ofstream(tree / "analysis" / "plots" / "p.py") << "\n";
  std::string tried;
  EXPECT_EQ(find_plot_script("p.py", "", nullptr, tree.string(), tried), (tree / "analysis/plots/p.py").string());
  EXPECT_EQ(find_plot_script("absent_plot_script.py", "", nullptr, tree.string(), tried), "");
  // Every place looked at is named, the installed location among them.
  EXPECT_NE(tried.find((tree / "analysis/plots/absent_plot_script.py").string()), std::string::npos) << tried;
  EXPECT_NE(tried.find("share/navmc/plots/absent_plot_script.py"), std::string::npos) << tried;
}

TEST(PlotScript, FoundFromTheExecutablesDirectoryInABuildTreeInsideTheSources) {
  // No environment and no compiled-in source tree: only the walk up from the executable's
  // directory (this test's binary, build/tests/analysis/) can find the repository's script.
  const ScopedEnv src("NAVMC_SOURCE_DIR", nullptr);
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path source = fs::weakly_canonical(NAVMC_SOURCE_DIR);
  const std::string exe_s = exe.string();
  if (exe_s.rfind(source.string() + "/", 0) != 0)
    GTEST_SKIP() << "build tree " << exe_s << " is outside the source tree " << source.string();
  const fs::path cwd = fs::current_path();
  fs::current_path(temp_dir());  // not below the sources either
  std::string tried;
  const std::string p = find_plot_script("navmc_plots.py", "", nullptr, "", tried);
  fs::current_path(cwd);
  EXPECT_EQ(fs::weakly_canonical(p), source / "analysis/plots/navmc_plots.py") << tried;
}

TEST(PythonScript, CharacterizeRunsItsPlotsWithNavmcPython) {
  // A static log of white noise, 200 s at 100 Hz.
  const std::string csv = (temp_dir() / "static.csv").string();
  {
    std::ofstream f(csv);
    f << "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
    const PhiloxStream s(5, 0, NoiseSource::kInitialError);
    std::uint64_t i = 0;
    for (int k = 0; k < 20000; ++k) {
      f << k * 0.01;
      for (int j = 0; j < 6; ++j) f << ',' << 0.01 * s.normal(i++) + (j == 5 ? -9.81 : 0.0);
      f << '\n';
    }
  }
  const std::string log = (temp_dir() / "fake-python.log").string();
  const NavmcPython env(fake_python(log));
  const std::string report = (temp_dir() / "report").string();
  const std::string cmd = std::string("'") + NAVMC_EXE + "' characterize '" + csv + "' -o '" +
                          (temp_dir() / "unit.toml").string() + "' --report-dir '" + report + "' > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << cmd;
  const std::string calls = read_text(log);
  // The probe, then the plotting script with the report directory.
  EXPECT_NE(calls.find("import matplotlib, numpy"), std::string::npos) << calls;
  EXPECT_NE(calls.find("characterize_plots.py\n" + report + "\n"), std::string::npos) << calls;
  fs::remove_all(temp_dir());
}

}  // namespace
}  // namespace navmc
