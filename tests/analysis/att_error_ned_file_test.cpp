// The NED small-angle attitude error in the campaign file (`att_error_ned_deg`, format 1.3,
// store = "full") and in the analysis: the dataset is the attitude error state of `error`
// resolved in NED at the true position (showcase runs carry that position); the accuracy table's
// "attitude (NED small angles)" rows are the RMS of the dataset over the ok runs and epochs; a
// file of an older format (without the dataset) still reads and its report says "not stored".
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include "navmc/analysis/report.hpp"
#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/run/run_record.hpp"
#include "navmc/units.hpp"

#include <Eigen/Core>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;
namespace h5 = mc::h5;

const std::string kCampaigns = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

fs::path temp_dir() { return test::scratch_dir("navmc_att_ned"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ci-consistency.toml, 6 runs of the matched cell, two showcase runs.
std::string campaign_file() {
  const std::string path = (temp_dir() / "att-ned.h5").string();
  if (fs::exists(path)) return path;
  std::string text = read_text(kCampaigns + "/ci-consistency.toml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("runs = 100", "runs = 6");
  replace("r_scale = [1.0, 0.5]", "r_scale = [1.0]");
  replace("full_covariance = true", "full_covariance = false\ntrajectory_runs = 2");
  const mc::Campaign c = mc::parse_campaign_string(text, kCampaigns + "/ci-consistency.toml", kCampaigns);
  mc::RunOptions o;
  o.output_path = path;
  o.force = true;
  o.threads = 2;
  EXPECT_TRUE(mc::run_campaign(c, o).complete);
  return path;
}

// [R][E][W] of a dataset of doubles.
std::vector<double> read_all(const h5::Id& g, const char* name) { return h5::read_all_double(h5::open_dataset(g, name)); }

TEST(AttErrorNedFile, IsTheAttitudeErrorStateResolvedInNed) {
  const std::string path = campaign_file();
  const h5::Id f = h5::open_file_for_reading(path);
  const h5::Id g = h5::open_group(f, "cells/cell_0000");
  const h5::Id d = h5::open_dataset(g, "att_error_ned_deg");
  EXPECT_EQ(h5::read_attr_string(d, "units"), "deg");
  const std::vector<hsize_t> dims = h5::dims(d);
  ASSERT_EQ(dims.size(), 3u);
  const std::size_t E = dims[1];
  const std::vector<double> ned = read_all(g, "att_error_ned_deg");
  const std::vector<double> err = read_all(g, "error");
  const std::vector<double> truth = read_all(g, "truth_states");
  const std::size_t X = h5::dims(h5::open_dataset(g, "error"))[2];
  const std::size_t W = h5::dims(h5::open_dataset(g, "truth_states"))[2];
  int checked = 0;
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t k = 0; k < E; ++k) {
      const double* tr = &truth[(r * E + k) * W];
      const Eigen::Matrix3d C_n_e = EarthModel::C_n_e(tr[kNavLat] * units::kDeg, tr[kNavLon] * units::kDeg);
      const Eigen::Vector3d psi = Eigen::Map<const Eigen::Vector3d>(&err[(r * E + k) * X + state::kAtt]);
      const Eigen::Vector3d expected = C_n_e.transpose() * psi / units::kDeg;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(ned[(r * E + k) * 3 + static_cast<std::size_t>(i)], expected(i), 1e-10);
      ++checked;
    }
  EXPECT_GT(checked, 200);
}

std::vector<const AccuracyRow*> ned_rows(const CellAnalysis& a) {
  std::vector<const AccuracyRow*> rows;
  for (const AccuracyRow& r : a.accuracy)
    if (r.group == "attitude (NED small angles)") rows.push_back(&r);
  return rows;
}

TEST(AttErrorNedFile, AccuracyRowsAreTheRmsOfTheStoredAngles) {
  const std::string path = campaign_file();
  std::vector<double> ned;
  {
    const h5::Id f = h5::open_file_for_reading(path);
    ned = read_all(h5::open_group(f, "cells/cell_0000"), "att_error_ned_deg");
  }
  const CampaignFile file(path);
  const std::vector<CellAnalysis> cells = analyze_campaign(file, AnalysisOptions{});
  ASSERT_EQ(cells.size(), 1u);
  ASSERT_TRUE(cells[0].info.has_att_error_ned);
  const std::vector<const AccuracyRow*> rows = ned_rows(cells[0]);
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    double sum2 = 0.0;
    long long n = 0;
    for (std::size_t j = i; j < ned.size(); j += 3) sum2 += ned[j] * ned[j], ++n;
    double pooled = 0.0;
    long long samples = 0;
    for (const AccuracyCell& c : rows[i]->phases)
      if (c.samples > 0) pooled += c.rms * c.rms * static_cast<double>(c.samples), samples += c.samples;
    EXPECT_EQ(samples, n);
    EXPECT_NEAR(std::sqrt(pooled / static_cast<double>(samples)), std::sqrt(sum2 / static_cast<double>(n)),
                1e-12 * std::sqrt(sum2 / static_cast<double>(n)));
    EXPECT_GT(sum2, 0.0);
  }
}

// A copy of the campaign file without att_error_ned_deg, marked as format 1.<minor>.
std::string without_dataset(const std::string& name, std::int64_t minor) {
  const std::string path = (temp_dir() / name).string();
  fs::copy_file(campaign_file(), path, fs::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  EXPECT_GE(H5Ldelete(f, "cells/cell_0000/att_error_ned_deg", H5P_DEFAULT), 0);
  const std::int64_t version[2] = {1, minor};
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, version);
  H5Aclose(a);
  H5Fclose(f);
  return path;
}

TEST(AttErrorNedFile, IsRequiredInAFullStoreFileOfFormat13) {
  try {
    const CampaignFile file(without_dataset("no-att-ned-13.h5", 3));
    ADD_FAILURE() << "a 1.3 full-store file without att_error_ned_deg was accepted";
  } catch (const AnalysisInputError& e) {
    EXPECT_NE(std::string(e.what()).find("att_error_ned_deg"), std::string::npos) << e.what();
  }
}

TEST(AttErrorNedFile, AnOlderFileWithoutItReadsAndSaysNotStored) {
  const CampaignFile file(without_dataset("no-att-ned-12.h5", 2));
  EXPECT_FALSE(file.cells().front().has_att_error_ned);
  const AnalysisOptions opt;
  const std::vector<CellAnalysis> cells = analyze_campaign(file, opt);
  EXPECT_TRUE(ned_rows(cells[0]).empty());
  EXPECT_FALSE(cells[0].accuracy.empty());
  ReportOptions ro;
  ro.out_dir = (temp_dir() / "report").string();
  ro.plots = false;
  fs::create_directories(ro.out_dir);
  const ReportResult r = write_report(file, cells, opt, ro);
  const std::string md = read_text(r.report_path);
  EXPECT_NE(md.find("not stored in this file (`att_error_ned_deg`"), std::string::npos);
  EXPECT_NE(read_text(r.json_path).find("\"att_error_ned\": \"not stored\""), std::string::npos);
}

}  // namespace
}  // namespace navmc::analysis
