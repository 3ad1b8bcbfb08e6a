// `navmc analyze` streams: it reads the per-run histories one run at a time and never holds the
// [R, E, X] datasets of a cell. A campaign file with ~490 MB of uncompressed histories is
// fabricated through the results-file writer (ResultsWriter, the same code `navmc run` uses; the
// records are Gaussian errors consistent with their sigmas, not simulated flights, so the file is
// made in a few seconds), then `navmc analyze --no-plots` runs as a child process and its
// peak resident set size (wait4 rusage ru_maxrss) must stay far below the history size.
#include <gtest/gtest.h>

#include "navmc/montecarlo/accumulator.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/random/philox_stream.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace navmc {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kRuns = 400;
constexpr int kEpochs = 2400;
constexpr int kSatellites = 10;

// Bytes per run and epoch of the [R, E, ...] history datasets as stored (montecarlo/SCHEMA.md):
// error, sigma (17 f8 each), nees, nis (f8), nees_block (6 f8), nis_dof, n_satellites,
// n_rejected, innovation_count (i2), events (u4), pos/vel/att NED (3 f8 each),
// innovation_offset (i8), plus kSatellites innovation rows of 8 bytes.
constexpr double kBytesPerEpoch = 2 * 17 * 8 + 2 * 8 + 6 * 8 + 4 * 2 + 4 + 9 * 8 + 8 + kSatellites * 8;

RunResult fabricate(std::uint32_t run) {
  const PhiloxStream s(99, run, NoiseSource::kInitialError);
  RunResult r;
  r.seed = 99;
  r.run_index = run;
  r.n_states = 17;
  r.gps_epochs = kEpochs;
  r.records.resize(kEpochs);
  std::uint64_t i = 0;
  for (int k = 0; k < kEpochs; ++k) {
    EpochRecord& e = r.records[static_cast<std::size_t>(k)];
    e.t = k;
    double nees = 0.0;
    for (int j = 0; j < 17; ++j) {
      e.sigma(j) = 1.0 + 0.1 * j;
      const double z = s.normal(i++);
      e.error(j) = z * e.sigma(j);
      nees += z * z;
    }
    e.nees = nees;
    e.nees_dof = 17;
    e.block_nees.fill(3.0);
    e.nis_dof = kSatellites;
    e.n_satellites = kSatellites;
    e.pos_error_ned = e.error.segment<3>(0);
    e.vel_error_ned = e.error.segment<3>(3);
    e.att_error_rpy_deg = e.error.segment<3>(6);
    e.innovations.resize(kSatellites);
    for (int m = 0; m < kSatellites; ++m) {
      const double z = s.normal(i++);
      e.innovations[static_cast<std::size_t>(m)] = {m + 1, filter::MeasurementKind::kPseudorange,
                                                   static_cast<float>(z), true};
      e.nis += z * z;
    }
    for (int j = 0; j < kNavComponents; ++j) {
      e.truth_states[static_cast<std::size_t>(j)] = j;
      e.estimate_states[static_cast<std::size_t>(j)] = j + 0.01 * e.error(j % 17);
    }
  }
  return r;
}

TEST(AnalyzeStreaming, PeakMemoryFarBelowHistorySize) {
  const fs::path dir = fs::temp_directory_path() / ("navmc_streaming_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string h5 = (dir / "big.h5").string();
  const std::string campaign_text = R"(
name = "streaming-memory"
seed = 99
runs = )" + std::to_string(kRuns) + R"(
store = "full"
[scenario]
name = "fabricated"
[grid]
r_scale = 1.0
[output]
compression_level = 0
full_covariance = false
)";
  const mc::Campaign c = mc::parse_campaign_string(campaign_text, "streaming.toml", dir.string());
  {
    auto w = mc::ResultsWriter::create(h5, c, {"2026-01-01T00:00:00Z", "test", 1});
    mc::EnsembleAccumulator acc;
    for (std::uint32_t r = 0; r < kRuns; ++r) {
      const RunResult run = fabricate(r);
      acc.add(run);
      w->write_run(0, run, acc);
    }
    w->write_cell_stats(0, acc);
    w->close("complete", "2026-01-01T00:00:01Z", kRuns);
  }
  const double history_bytes = kBytesPerEpoch * kEpochs * kRuns;
  ASSERT_GT(static_cast<double>(fs::file_size(h5)), 0.9 * history_bytes);  // uncompressed on disk

  const std::string exe = NAVMC_EXE;
  const std::string out = (dir / "report").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) ::dup2(devnull, 1);
    ::execl(exe.c_str(), exe.c_str(), "analyze", h5.c_str(), "-o", out.c_str(), "--no-plots",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  ASSERT_EQ(::wait4(pid, &status, 0, &ru), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  ASSERT_TRUE(fs::exists(out + "/report.md"));
  const double peak_bytes = static_cast<double>(ru.ru_maxrss) * 1024.0;  // ru_maxrss in KiB (Linux)
  std::printf("histories %.1f MB uncompressed (file %.1f MB), navmc analyze peak RSS %.1f MB (%.1f %%)\n",
              history_bytes / 1e6, static_cast<double>(fs::file_size(h5)) / 1e6, peak_bytes / 1e6,
              100.0 * peak_bytes / history_bytes);
  // Holding even one [R, E, 17] dataset (error: 131 MB here) would exceed this; the streaming
  // reader needs O(E x 17^2) doubles (Li-Zhao MSE matrices, 5.5 MB) plus one run.
  EXPECT_LT(peak_bytes, 0.1 * history_bytes);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace navmc
