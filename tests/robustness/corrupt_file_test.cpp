// Crafted or corrupted results files (issue 14): a small real file (ci-tiny, store = "full") is
// mutated in many deterministic ways (results_mutants.hpp) and read by the analysis, in process
// (Library.*: under ASan in CI, so an out-of-range read is caught where it happens) and through
// `navmc analyze` / `navmc check` (Cli.*): never a crash, a signal or an internal error; a file
// that does not follow the schema gives exit 2 and a message naming the file.
#include "navmc/analysis/campaign_file.hpp"
#include "navmc/analysis/report.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"

#include "results_mutants.hpp"
#include "spawn.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

namespace navmc::robustness {
namespace {

namespace fs = std::filesystem;

fs::path temp_root() {
  static const fs::path p = [] {
    fs::path d = fs::temp_directory_path() / ("navmc_corrupt_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return p;
}

class RemoveTempRootIfPassed : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(temp_root());
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveTempRootIfPassed);

// The unmutated file, written once per process.
const std::string& base_file() {
  static const std::string path = [] {
    const std::string out = (temp_root() / "base.h5").string();
    const mc::Campaign c = mc::parse_campaign_file(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml");
    mc::RunOptions o;
    o.output_path = out;
    o.threads = 2;
    mc::run_campaign(c, o);
    return out;
  }();
  return path;
}

std::string make_mutant(std::size_t k, const Mutation& m) {
  const std::string path = (temp_root() / ("mutant_" + std::to_string(k) + ".h5")).string();
  fs::copy_file(base_file(), path, fs::copy_options::overwrite_existing);
  const h5::Id f = h5::open_file(path, /*write=*/true);
  m.apply(f);
  return path;
}

// What `navmc analyze` and `navmc check --all` do, in process; "" when the file was read, else
// the input error's message. Any other exception is a defect (the CLI would call it a runtime
// error, exit 1).
std::string analyze_in_process(const std::string& path, const std::string& out_dir) {
  try {
    const analysis::CampaignFile file(path);
    (void)analysis::incomplete_notice(analysis::file_state(file), file.path());
    analysis::AnalysisOptions opt;
    opt.all_matched = true;
    const std::vector<analysis::CellAnalysis> cells = analysis::analyze_campaign(file, opt);
    (void)analysis::check_campaign(cells);
    analysis::ReportOptions ro;
    ro.out_dir = out_dir;
    ro.plots = false;
    fs::create_directories(out_dir);
    (void)analysis::write_report(file, cells, opt, ro);
    return "";
  } catch (const analysis::AnalysisInputError& e) {
    return e.what();
  }
}

TEST(Library, TheUnmutatedFileIsReadWithoutError) {
  EXPECT_EQ(analyze_in_process(base_file(), (temp_root() / "base_report").string()), "");
}

TEST(Library, EveryMutantIsReadOrRefusedWithAMessageNamingTheFile) {
  const std::vector<Mutation> ms = results_mutations();
  std::size_t refused = 0;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    SCOPED_TRACE(ms[k].name);
    const std::string path = make_mutant(k, ms[k]);
    std::string msg;
    try {
      msg = analyze_in_process(path, (temp_root() / ("report_" + std::to_string(k))).string());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutant `" << ms[k].name << "`: " << typeid(e).name() << ": " << e.what();
      continue;
    }
    if (!msg.empty()) {
      ++refused;
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
    }
    std::printf("%-55s %s\n", ms[k].name.c_str(), msg.empty() ? "read" : msg.substr(msg.find(".h5") + 5).c_str());
  }
  // Most mutations break the schema; the others (values within their types) are read.
  EXPECT_GT(refused, ms.size() / 2);
}

// Cut points of a results file: inside the signature and the superblock, early metadata, a
// fraction of the file, and one byte short.
std::vector<std::uintmax_t> cut_points(std::uintmax_t size) {
  return {0, 7, 40, 1024, size / 4, size / 2, size * 9 / 10, size - 1};
}

std::string make_truncated(std::uintmax_t at) {
  const std::string path = (temp_root() / ("cut_" + std::to_string(at) + ".h5")).string();
  fs::copy_file(base_file(), path, fs::copy_options::overwrite_existing);
  fs::resize_file(path, at);
  return path;
}

TEST(Library, TruncatedFilesAreReportedAsTruncatedWithWhatCanBeRecovered) {
  const std::uintmax_t size = fs::file_size(base_file());
  for (std::uintmax_t at : cut_points(size)) {
    SCOPED_TRACE(at);
    const std::string path = make_truncated(at);
    std::string msg;
    try {
      msg = analyze_in_process(path, (temp_root() / ("cut_report_" + std::to_string(at))).string());
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ASSERT_FALSE(msg.empty()) << "a file cut at " << at << " of " << size << " bytes was read";
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    if (at == 0) {
      EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
    } else {
      EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
      if (at > 100) {
      EXPECT_NE(msg.find(fmt::format("{} of the {} bytes", at, size)), std::string::npos) << msg;
    }
    }
    EXPECT_NE(msg.find("copy"), std::string::npos) << msg;  // what to do about it
  }
}

// The superblock's checksum damaged (a bit flip in the file's first bytes): refused at once,
// not after the SWMR reader's metadata retries (over 30 s before).
TEST(Library, ADamagedSuperblockIsRefusedAtOnce) {
  const std::string path = (temp_root() / "bad_checksum.h5").string();
  fs::copy_file(base_file(), path, fs::copy_options::overwrite_existing);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(46);  // inside the superblock checksum (version 3: bytes 44-47)
    f.put('\x00');
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = analyze_in_process(path, (temp_root() / "bad_checksum_report").string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  EXPECT_LT(seconds, 5.0);
}

#ifdef NAVMC_EXE
// Through the executable: the cases (n_states) and every 5th mutant (the in-process test
// covers all of them; a spawn costs a tenth of a second or more).
TEST(Cli, AnalyzeAndCheckNeverCrashOnAMutant) {
  const std::vector<Mutation> ms = results_mutations();
  const std::set<int> check_codes = {0, 2, 3, 4, 5};  // README: navmc check exit codes (1 = runtime error)
  for (std::size_t k = 0; k < ms.size(); ++k) {
    if (k % 5 != 0 && ms[k].name.find("n_states") == std::string::npos) continue;
    SCOPED_TRACE(ms[k].name);
    const std::string path = make_mutant(k, ms[k]);
    const std::string log = (temp_root() / ("cli_" + std::to_string(k))).string();
    const Exit a = spawn(NAVMC_EXE, {"analyze", path, "-o", log + "_report", "--no-plots", "--force"}, log + "_analyze");
    EXPECT_EQ(a.signal, 0) << "analyze killed by signal " << a.signal << "\n" << a.err;
    EXPECT_TRUE(a.exited_with(0) || a.exited_with(2)) << "analyze exit " << a.code << "\n" << a.err;
    if (a.exited_with(2)) {
      EXPECT_NE(a.err.find(path), std::string::npos) << a.err;
    }
    const Exit c = spawn(NAVMC_EXE, {"check", path, "--all", "--completed-runs-only"}, log + "_check");
    EXPECT_EQ(c.signal, 0) << "check killed by signal " << c.signal << "\n" << c.err;
    EXPECT_TRUE(c.signal == 0 && check_codes.count(c.code)) << "check exit " << c.code << "\n" << c.err;
    if (c.exited_with(2)) {
      EXPECT_NE(c.err.find(path), std::string::npos) << c.err;
    }
  }
}
TEST(Cli, TruncatedFilesExit2SayingSo) {
  const std::uintmax_t size = fs::file_size(base_file());
  for (std::uintmax_t at : cut_points(size)) {
    SCOPED_TRACE(at);
    const std::string path = make_truncated(at);
    const std::string log = (temp_root() / ("cut_cli_" + std::to_string(at))).string();
    const Exit a = spawn(NAVMC_EXE, {"analyze", path, "-o", log + "_report", "--no-plots"}, log + "_analyze");
    EXPECT_TRUE(a.exited_with(2)) << a.code << " signal " << a.signal << "\n" << a.err;
    EXPECT_NE(a.err.find(at == 0 ? "empty" : "truncated"), std::string::npos) << a.err;
    const Exit c = spawn(NAVMC_EXE, {"check", path}, log + "_check");
    EXPECT_TRUE(c.exited_with(2)) << c.code << " signal " << c.signal << "\n" << c.err;
    EXPECT_NE(c.err.find(at == 0 ? "empty" : "truncated"), std::string::npos) << c.err;
  }
}
#endif

}  // namespace
}  // namespace navmc::robustness
