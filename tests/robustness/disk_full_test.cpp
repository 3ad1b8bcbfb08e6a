// Disk full (issue 14): `navmc run` into a file system that fills up stops with one clear message
// ("no space left on device writing OUT.h5; N runs are complete; ... --resume"), exit 1, no
// crash and no HDF5 diagnostics; the completed runs are readable by `navmc analyze`; once the
// file system is enlarged, `--resume` completes the same file bitwise equal to an uninterrupted
// run. Needs a small tmpfs: mounted when permitted (root), otherwise skipped with the reason.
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
const std::string kCampaign = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int exit_code = -1;
  bool signalled = false;
  std::string out, err;
};

Result sh(const std::string& cmd, const fs::path& base) {
  const fs::path out = base.string() + ".out", err = base.string() + ".err";
  const int status = std::system((cmd + " > " + out.string() + " 2> " + err.string()).c_str());
  Result r;
  r.signalled = !WIFEXITED(status) || WEXITSTATUS(status) >= 128;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// A tmpfs mounted for the test's lifetime.
class SmallFileSystem {
 public:
  SmallFileSystem(const fs::path& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir_);
    if (::geteuid() != 0) {
      reason_ = "not running as root: cannot mount a tmpfs";
      return;
    }
    const std::string cmd = "mount -t tmpfs -o size=" + size + " navmc-disk-full " + dir_.string() + " 2>/dev/null";
    mounted_ = std::system(cmd.c_str()) == 0;
    if (!mounted_) reason_ = "mount -t tmpfs is not permitted here (container without CAP_SYS_ADMIN?)";
  }
  ~SmallFileSystem() {
    if (mounted_) (void)std::system(("umount " + dir_.string()).c_str());
  }
  bool mounted() const { return mounted_; }
  const std::string& reason() const { return reason_; }
  bool resize(const std::string& size) const {
    return std::system(("mount -o remount,size=" + size + " " + dir_.string()).c_str()) == 0;
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string reason_;
};

TEST(DiskFull, ClearMessageReadableRunsAndResumeAfterSpaceIsFreed) {
  const fs::path tmp = fs::temp_directory_path() / ("navmc_disk_full_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string ref = (tmp / "reference.h5").string();
  ASSERT_EQ(sh(kExe + " run " + kCampaign + " -q -o " + ref, tmp / "ref").exit_code, 0);
  {
    // 2 MiB holds the layout and a few of ci-tiny's 16 runs (the whole file is ~2.6 MB).
    const SmallFileSystem small(tmp / "mnt", "2m");
    if (!small.mounted()) {
      fs::remove_all(tmp);
      GTEST_SKIP() << small.reason();
    }
    const std::string out = (tmp / "mnt" / "out.h5").string();
    const Result full = sh(kExe + " run " + kCampaign + " -q -o " + out, tmp / "full");
    EXPECT_FALSE(full.signalled) << full.err;
    EXPECT_EQ(full.exit_code, 1) << full.err;
    EXPECT_NE(full.err.find("no space left on device writing " + out), std::string::npos) << full.err;
    EXPECT_NE(full.err.find("runs are complete"), std::string::npos) << full.err;
    EXPECT_NE(full.err.find("--resume"), std::string::npos) << full.err;
    EXPECT_EQ(std::count(full.err.begin(), full.err.end(), '\n'), 1) << "one message only:\n" << full.err;
    EXPECT_EQ(full.err.find("HDF5-DIAG"), std::string::npos);

    // The completed runs are readable as they are (no h5clear).
    const Result analyze =
        sh(kExe + " analyze --no-plots " + out + " -o " + (tmp / "analysis").string(), tmp / "analyze");
    EXPECT_EQ(analyze.exit_code, 0) << analyze.err;
    EXPECT_NE((analyze.out + analyze.err).find("runs done"), std::string::npos) << analyze.out << analyze.err;

    ASSERT_TRUE(small.resize("32m"));
    const Result resumed = sh(kExe + " run " + kCampaign + " -q --resume -o " + out, tmp / "resume");
    EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(digest_results_file(out), digest_results_file(ref));
  }
  if (!HasFailure()) fs::remove_all(tmp);
}

}  // namespace
}  // namespace navmc::mc
