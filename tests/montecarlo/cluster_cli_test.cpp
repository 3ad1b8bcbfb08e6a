// The documented plain-shell shard example (montecarlo/cluster/run-shards.sh) with the built
// navmc: 3 shards in parallel + merge equal the single-process file; `navmc merge` with a shard
// missing exits 2, names the missing runs and writes nothing.
#include "navmc/montecarlo/results_file.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
const std::string kExe = NAVMC_EXE;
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

TEST(ClusterCli, ShellShardExampleEqualsSingleProcessAndMergeRefusesAMissingShard) {
  const fs::path tmp = fs::temp_directory_path() / ("navmc_cluster_cli_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string campaign = kSource + "/montecarlo/campaigns/ci-tiny.toml";
  const std::string single = (tmp / "single.h5").string(), merged = (tmp / "merged.h5").string();
  // A copy of the campaign with 6 runs per cell (24 runs: 6 blocks of 4, two per shard).
  {
    std::string text = read_text(campaign);
    const std::size_t at = text.find("runs = 4");
    ASSERT_NE(at, std::string::npos);
    std::ofstream(tmp / "ci-tiny-6.toml") << text.substr(0, at) << "runs = 6" << text.substr(at + 8);
  }
  ASSERT_EQ(sh(kExe + " run " + (tmp / "ci-tiny-6.toml").string() + " -q -o " + single + " > /dev/null"), 0);
  const std::string script = kSource + "/montecarlo/cluster/run-shards.sh";
  ASSERT_EQ(sh("NAVMC=" + kExe + " bash " + script + " " + (tmp / "ci-tiny-6.toml").string() + " " + merged +
               " 3 1 > " + (tmp / "script.log").string() + " 2>&1"),
            0)
      << read_text(tmp / "script.log");
  EXPECT_EQ(digest_results_file(single), digest_results_file(merged));

  const std::string refused = (tmp / "refused.h5").string();
  const int rc = sh(kExe + " merge -q -o " + refused + " " + merged + ".shard-1-of-3.h5 " + merged +
                    ".shard-3-of-3.h5 2> " + (tmp / "merge.err").string());
  EXPECT_EQ(rc, 2);
  const std::string err = read_text(tmp / "merge.err");
  EXPECT_NE(err.find("runs in no input"), std::string::npos) << err;
  EXPECT_NE(err.find("cell 0: runs 4-5"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(refused));
  if (!HasFailure()) fs::remove_all(tmp);
}

}  // namespace
}  // namespace navmc::mc
