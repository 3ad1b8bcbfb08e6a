// Output size estimate and the free-space refusal (issue 14): a campaign whose results cannot fit
// is refused before anything is written, with the estimate and the free space; the refusal bound
// never exceeds the size the file really takes (so a campaign that fits is not refused).
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/size_estimate.hpp"

#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;

struct Dir : test::TestDir {
  Dir() : TestDir("navmc_size_estimate") {}
};

std::string ci_tiny_text() {
  std::ifstream in(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Campaign variant(const std::string& edit_from, const std::string& edit_to) {
  std::string text = ci_tiny_text();
  if (!edit_from.empty()) text.replace(text.find(edit_from), edit_from.size(), edit_to);
  return parse_campaign_string(text, "ci-tiny-variant.toml", std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns");
}

TEST(SizeEstimate, ACampaignThatCannotFitIsRefusedWithTheEstimateAndTheFreeSpaceAndNothingIsWritten) {
  Dir d;
  const Campaign c = variant("", "");
  RunOptions o;
  o.output_path = d.file("out.h5");
  o.free_space = [](const std::string&) { return std::uint64_t{20'000}; };
  try {
    run_campaign(c, o);
    ADD_FAILURE() << "ran with 20 kB free";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(o.output_path), std::string::npos) << msg;
    EXPECT_NE(msg.find("not enough free space"), std::string::npos) << msg;
    EXPECT_NE(msg.find("20 kB free"), std::string::npos) << msg;
    EXPECT_NE(msg.find("needs at least"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(o.output_path));
  EXPECT_FALSE(fs::exists(o.output_path + ".lock"));
}

// For several layouts: the refusal bound is at most the real file size (a campaign that fits
// with no byte to spare still runs), and the expected size is within a factor 2 of it.
TEST(SizeEstimate, TheRefusalBoundNeverExceedsTheRealSize) {
  Dir d;
  const std::pair<std::string, std::string> edits[] = {
      {"", ""},
      {"store = \"full\"", "store = \"summary\""},
      {"full_covariance = true", "full_covariance = false"},
      {"[output]", "[output]\ncompression_level = 0"},
      {"[output]", "[output]\ncompression_level = 9"},
      {"runs = 4", "runs = 12"},
      // IMU-step records (400 per run, a quarter without innovations).
      {"[output]\nrecord_interval_s = 1.0\nfull_covariance = true",
       "[scenario.record]\nevery_n_imu_steps = 5\n[output]\nfull_covariance = false"},
  };
  int k = 0;
  for (const auto& [from, to] : edits) {
    SCOPED_TRACE(from + " -> " + to);
    const Campaign c = variant(from, to);
    const SizeEstimate est = estimate_output_size(c, preflight_campaign(c));
    RunOptions o;
    o.output_path = d.file("fit" + std::to_string(k++) + ".h5");
    // Exactly the bound free: must run.
    o.free_space = [&](const std::string&) { return est.minimum_bytes; };
    ASSERT_TRUE(run_campaign(c, o).complete);
    const std::uint64_t real = fs::file_size(o.output_path);
    EXPECT_LE(est.minimum_bytes, real);
    EXPECT_GT(est.minimum_bytes, 0u);
    // Uncompressed chunks are padded to their full epoch length (256-1024 epochs; these runs have
    // 41), which the estimate does not model.
    if (to.find("compression_level = 0") == std::string::npos) {
      EXPECT_LT(est.expected_bytes, 2 * real) << "expected " << est.expected_bytes << ", real " << real;
      EXPECT_GT(2 * est.expected_bytes, real) << "expected " << est.expected_bytes << ", real " << real;
    }
    std::printf("%-45s minimum %10llu  expected %10llu  uncompressed %10llu  real %10llu (ratio %.2f)\n",
                (from + " -> " + to).c_str(), static_cast<unsigned long long>(est.minimum_bytes),
                static_cast<unsigned long long>(est.expected_bytes),
                static_cast<unsigned long long>(est.uncompressed_bytes), static_cast<unsigned long long>(real),
                static_cast<double>(est.uncompressed_bytes) / static_cast<double>(real));
  }
}

// Records at every 10th IMU step of a 100 Hz IMU with 10 Hz GPS are the GPS-rate records: the same
// estimate to the byte. At every step: 10x the records, the innovations of the GPS epochs only.
TEST(SizeEstimate, ImuStepRecordsCountAsTheirEpochs) {
  const std::string no_override = "[output]\nrecord_interval_s = 1.0\nfull_covariance = true";
  const auto with_record = [&](const std::string& record, const std::string& output = "full_covariance = true") {
    return variant(no_override, "[scenario.record]\n" + record + "\n[output]\n" + output);
  };
  const Campaign gps = with_record("every_n_gps_epochs = 1");
  const Campaign imu10 = with_record("every_n_imu_steps = 10");
  const Campaign imu1 = with_record("every_n_imu_steps = 1");
  ASSERT_EQ(imu1.cells.at(0).scenario.record.every_n_imu_steps, 1);
  const std::vector<double> durations = preflight_campaign(gps);
  const SizeEstimate e_gps = estimate_output_size(gps, durations);
  const SizeEstimate e10 = estimate_output_size(imu10, durations);
  const SizeEstimate e1 = estimate_output_size(imu1, durations);
  EXPECT_EQ(e10.uncompressed_bytes, e_gps.uncompressed_bytes);
  EXPECT_EQ(e10.record_epochs, e_gps.record_epochs);
  const std::uint64_t runs_x_cells = static_cast<std::uint64_t>(gps.runs) * gps.cells.size();
  EXPECT_EQ(e_gps.record_epochs, runs_x_cells * (40 * 10 + 1));  // 40 s flights
  EXPECT_EQ(e1.record_epochs, runs_x_cells * (40 * 100 + 1));
  EXPECT_LT(e1.uncompressed_bytes, 10 * e_gps.uncompressed_bytes);  // innovations only at GPS epochs
  EXPECT_GT(e1.uncompressed_bytes, 5 * e_gps.uncompressed_bytes);
  // The per-run-second cost quoted in `navmc run --help` and README.md ([record]): runs that are
  // not showcase runs (trajectory_runs = 0), tight coupling cells only would differ little.
  const double run_seconds = 40.0 * static_cast<double>(runs_x_cells);
  const auto per_run_second_kb = [&](const std::string& output) {
    const Campaign c = with_record("every_n_imu_steps = 1", output + "\ntrajectory_runs = 0");
    const SizeEstimate e = estimate_output_size(c, durations);
    return static_cast<double>(e.uncompressed_bytes) / run_seconds / 1e3;
  };
  std::printf("IMU-rate records at 100 Hz, uncompressed kB per run-second: %.1f with covariance, %.1f without\n",
              per_run_second_kb("full_covariance = true"), per_run_second_kb("full_covariance = false"));
}

}  // namespace
}  // namespace navmc::mc
