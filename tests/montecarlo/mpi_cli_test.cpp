// MPI campaigns with the built navmc under mpirun (issue 15 §3): a 2-rank run equals the
// single-process file and the 3-shard merge bitwise (timing/host fields aside); a rank killed
// mid-campaign keeps what was committed and `--resume` (without MPI) completes the file
// bitwise-identically; --shard with several ranks, and ranks that read different campaigns, are
// refused with a message and no output. Skipped, saying why, when navmc was built without MPI
// (NAVMC_MPI=OFF) or no mpirun was found.
#include "navmc/montecarlo/results_file.hpp"

#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
std::filesystem::path reference_dir() { return test::scratch_dir("navmc_mpi_cli_ref"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&reference_dir));
const std::string kExe = NAVMC_EXE;
const std::string kMpirun = NAVMC_MPIEXEC;
const std::string kSource = NAVMC_SOURCE_DIR;

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Two ranks on a 2-core CI machine (oversubscribed if need be), as root only when we are root.
std::string mpirun(int ranks) {
  return kMpirun + " -n " + std::to_string(ranks) + " --oversubscribe" + (::geteuid() == 0 ? " --allow-run-as-root" : "") +
         " ";
}

class MpiCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!NAVMC_MPI_BUILT) GTEST_SKIP() << "navmc was built without MPI (NAVMC_MPI=OFF): nothing to test";
    if (kMpirun.empty() || !fs::exists(kMpirun)) GTEST_SKIP() << "no mpirun found by CMake (MPIEXEC_EXECUTABLE)";
    // ci-tiny (4 cells) with 6 runs per cell: 24 runs, blocks of 4 cross cells.
    std::string text = read_text(kSource + "/montecarlo/campaigns/ci-tiny.toml");
    const std::size_t at = text.find("runs = 4");
    ASSERT_NE(at, std::string::npos);
    // One copy for the program: the file records the campaign's path, and the reference is shared.
    campaign_ = (reference_dir() / "ci-tiny.toml").string();
    std::ofstream(campaign_) << text.substr(0, at) << "runs = 6" << text.substr(at + 8);
  }
  std::string out(const std::string& name) const { return dir_.file(name); }
  std::string log(const std::string& name) const { return dir_.file(name); }
  // The single-process reference, made once for the program.
  std::string single() {
    const std::string f = (reference_dir() / "single.h5").string();
    if (!fs::exists(f)) {
      EXPECT_EQ(sh(kExe + " run " + campaign_ + " --threads 1 -q -o " + f + " > /dev/null"), 0);
    }
    return f;
  }
  test::TestDir dir_{"navmc_mpi_cli"};
  std::string campaign_;
};

TEST_F(MpiCli, TwoRanksEqualTheSingleProcessFileBitwise) {
  const std::string mpi = out("mpi.h5");
  // Two threads per rank: several blocks in flight on each rank, results arriving out of order.
  const int rc = sh(mpirun(2) + kExe + " run " + campaign_ + " --threads 2 -o " + mpi + " > " + log("mpi.out") +
                    " 2> " + log("mpi.err"));
  ASSERT_EQ(rc, 0) << read_text(log("mpi.out")) << read_text(log("mpi.err"));
  EXPECT_EQ(digest_results_file(single()), digest_results_file(mpi));
  // ... and the merge of 3 shards (the documented shell example).
  const std::string merged = out("merged.h5");
  ASSERT_EQ(sh("NAVMC=" + kExe + " bash " + kSource + "/montecarlo/cluster/run-shards.sh " + campaign_ + " " + merged +
               " 3 1 > " + log("shards.log") + " 2>&1"),
            0)
      << read_text(log("shards.log"));
  EXPECT_EQ(digest_results_file(merged), digest_results_file(mpi));
  // One summary and one header, from rank 0 only.
  const std::string summary = read_text(log("mpi.out")), header = read_text(log("mpi.err"));
  EXPECT_NE(summary.find("24 runs of 24 complete"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("runs of 24 complete"), summary.rfind("runs of 24 complete")) << summary;
  EXPECT_EQ(header.find("navmc run: campaign"), header.rfind("navmc run: campaign")) << header;
}

TEST_F(MpiCli, AKilledRankLosesNothingCommittedAndResumeCompletesTheFile) {
  const std::string mpi = out("killed.h5");
  const int rc = sh("NAVMC_TEST_MPI_RANK1_DIE_AFTER_RESULTS=4 " + mpirun(2) + kExe + " run " + campaign_ +
                    " --threads 1 -q -o " + mpi + " > " + log("killed.out") + " 2> " + log("killed.err"));
  EXPECT_NE(rc, 0) << "mpirun should report the killed rank";
  ASSERT_TRUE(fs::exists(mpi)) << read_text(log("killed.err"));
  ASSERT_EQ(sh(kExe + " run " + campaign_ + " --threads 1 -q --resume -o " + mpi + " > " + log("resume.out") +
               " 2> " + log("resume.err")),
            0)
      << read_text(log("resume.err"));
  const std::string summary = read_text(log("resume.out"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex(R"((\d+) runs of 24 complete \((\d+) this session)")))
      << summary;
  EXPECT_EQ(m[1], "24");
  EXPECT_LT(std::stoi(m[2]), 24) << "nothing of the killed session was kept: " << summary;
  EXPECT_EQ(digest_results_file(single()), digest_results_file(mpi));
}

TEST_F(MpiCli, AShardWithSeveralRanksIsRefused) {
  const std::string mpi = out("shard.h5");
  const int rc = sh(mpirun(2) + kExe + " run " + campaign_ + " --shard 1/2 -q -o " + mpi + " > /dev/null 2> " +
                    log("shard.err"));
  EXPECT_EQ(rc, 2);
  const std::string err = read_text(log("shard.err"));
  EXPECT_NE(err.find("--shard 1/2 with 2 MPI ranks"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(mpi));
}

// Each rank reads the campaign itself: a rank that sees another campaign text (here: another file
// of the same name, through its own working directory) must stop the job before any work.
TEST_F(MpiCli, RanksThatReadDifferentCampaignsAreRefused) {
  for (int r = 0; r < 2; ++r) {
    fs::create_directories(dir_.file("rank" + std::to_string(r)));
    std::string text = read_text(campaign_);
    if (r == 1) text = "# rank 1's copy differs in this comment only\n" + text;
    std::ofstream(dir_.file("rank" + std::to_string(r) + "/c.toml")) << text;
  }
  const int rc = sh(mpirun(2) + "sh -c 'cd " + dir_.file("rank") + "$OMPI_COMM_WORLD_RANK && exec " + kExe +
                    " run c.toml -q -o out.h5' > /dev/null 2> " + log("mismatch.err"));
  EXPECT_EQ(rc, 2);
  const std::string err = read_text(log("mismatch.err"));
  EXPECT_NE(err.find("MPI rank 1 read another campaign text"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_.file("rank0/out.h5")));
  EXPECT_FALSE(fs::exists(dir_.file("rank1/out.h5")));
}

}  // namespace
}  // namespace navmc::mc
