// Issue 16: the results file's state vocabulary follows the filter's layout. A cell whose filter
// estimates scale factors records all 23 states (error, sigma, covariance), names them as its
// state::Layout does, and its NEES and block NEES are over those states with their joint P; a
// 17-state cell beside it keeps the 17-state datasets. Resume and the MPI message codec carry
// the wider records unchanged, merged shards equal the single-process file; the analysis takes
// its dof from the file.
#include "navmc/analysis/campaign_file.hpp"
#include "navmc/analysis/cell_analysis.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/merge.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/run_result_codec.hpp"
#include "navmc/run/recorded_states.hpp"
#include "navmc/run/single_run.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace navmc::mc {
namespace {

const std::string kCampaignDir = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";

// Two cells (17 states; 23 with scale factors), truth scale factors, 8 runs (two shard blocks) of a 24 s flight
// with a turn (the scale factors become observable), full covariance.
const char* const kCampaign = R"(name = "recorded-layout"
seed = 16
runs = 8
store = "full"
[scenario]
[scenario.imu]
grade_file = "../grades/matched-mems-scale-factor.toml"
[scenario.gnss]
iono = false
tropo = false
sat_clock = false
multipath = false
[scenario.trajectory]
source = "segments"
start_lat_deg = 52.0
start_lon_deg = -1.0
start_height_m = 1000.0
speed_mps = 80.0
heading_deg = 30.0
[[scenario.trajectory.segment]]
kind = "straight"
duration_s = 8.0
[[scenario.trajectory.segment]]
kind = "turn"
turn_rate_dps = 3.0
duration_s = 16.0
[scenario.filter]
coupling = "tight"
[grid]
filter_states = ["none", "scale_factors"]
[output]
record_interval_s = 1.0
full_covariance = true
)";

struct TempDir : test::TestDir {
  TempDir() : TestDir("navmc_layout") {}
};

// Named as if it lived among the shipped campaigns: merge re-reads it relative to that path.
Campaign campaign() { return parse_campaign_string(kCampaign, kCampaignDir + "/recorded-layout.toml", kCampaignDir); }

CampaignOutcome run(const Campaign& c, const std::string& out, long long stop_after = -1, bool resume = false,
                    const std::string& shard = "") {
  RunOptions o;
  o.output_path = out;
  o.threads = 2;
  o.stop_after_runs = stop_after;
  o.resume = resume;
  if (!shard.empty()) o.selection = RunSelection::parse(shard);
  return run_campaign(c, o);
}

void expect_same_content(const std::string& a, const std::string& b) {
  const auto da = digest_results_file(a), db = digest_results_file(b);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].first, db[i].first);
    EXPECT_EQ(da[i].second, db[i].second) << "differs: " << da[i].first;
  }
}

std::vector<double> doubles(const h5::Id& f, const std::string& path) {
  return h5::read_all_double(h5::open_dataset(f, path));
}

// The one campaign file of this test, written once.
const std::string& written_file() {
  static TempDir tmp;
  static const std::string path = [] {
    const std::string p = tmp.file("layout.h5");
    EXPECT_TRUE(run(campaign(), p).complete);
    return p;
  }();
  return path;
}

TEST(RecordedLayout, ScaleFactorCellRecordsItsLayout) {
  const Campaign c = campaign();
  ASSERT_EQ(c.cells.size(), 2u);
  const state::Layout layout = recorded_layout(c.cells[1].scenario);
  ASSERT_EQ(layout.size(), 23);
  const h5::Id f = h5::open_file_for_reading(written_file());
  const std::string g = "cells/cell_0001";
  const h5::Id grp = h5::open_group(f, g);
  EXPECT_EQ(h5::read_attr_int(grp, "n_states"), 23);
  EXPECT_EQ(h5::read_attr_strings(grp, "state_names"), layout.state_names());
  EXPECT_EQ(h5::read_attr_strings(grp, "state_units"), layout.state_units());
  EXPECT_EQ(h5::read_attr_strings(grp, "nees_blocks"),
            (std::vector<std::string>{"position", "velocity", "attitude", "accel_bias", "gyro_bias", "clock",
                                      "accel_scale_factor", "gyro_scale_factor"}));
  EXPECT_EQ(h5::read_attr_ints(grp, "nees_block_dof"), (std::vector<std::int64_t>{3, 3, 3, 3, 3, 2, 3, 3}));
  const h5::Id err_ds = h5::open_dataset(f, g + "/error");
  EXPECT_EQ(h5::read_attr_strings(err_ds, "components"), layout.state_names());
  const std::vector<double> time = doubles(f, g + "/time");
  const hsize_t R = c.runs, E = time.size();
  ASSERT_GT(E, 20u);
  EXPECT_EQ(h5::dims(err_ds), (std::vector<hsize_t>{R, E, 23}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/sigma")), (std::vector<hsize_t>{R, E, 23}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/covariance")), (std::vector<hsize_t>{R, E, 23, 23}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/nees_block")), (std::vector<hsize_t>{R, E, 8}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/stats/error_mean")), (std::vector<hsize_t>{E, 23}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/stats/nees_block_mean")), (std::vector<hsize_t>{E, 8}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g + "/stats/accumulator")),
            (std::vector<hsize_t>{2, E, static_cast<hsize_t>(AccLayout{23, 8}.width())}));
  // The 17-state cell beside it: the datasets every 15/17-state file has.
  const std::string g0 = "cells/cell_0000";
  EXPECT_EQ(h5::read_attr_int(h5::open_group(f, g0), "n_states"), 17);
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g0 + "/error")), (std::vector<hsize_t>{R, E, 17}));
  EXPECT_EQ(h5::dims(h5::open_dataset(f, g0 + "/nees_block")), (std::vector<hsize_t>{R, E, 6}));
}

TEST(RecordedLayout, NeesIsOverAllRecordedStatesWithTheirJointCovariance) {
  const h5::Id f = h5::open_file_for_reading(written_file());
  const std::string g = "cells/cell_0001";
  const std::vector<double> err = doubles(f, g + "/error"), cov = doubles(f, g + "/covariance");
  const std::vector<double> nees = doubles(f, g + "/nees"), blk = doubles(f, g + "/nees_block");
  const state::Layout layout = recorded_layout(campaign().cells[1].scenario);
  const std::size_t n = 23, B = 8, E = doubles(f, g + "/time").size(), R = campaign().runs;
  int checked = 0;
  double sf_nees_sum = 0.0;
  for (std::size_t r = 0; r < R; ++r)
    for (std::size_t k = 0; k < E; ++k) {
      const std::size_t row = r * E + k;
      const Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(&err[row * n], static_cast<Eigen::Index>(n));
      // Row-major in the file; P is symmetric, so the column-major map is the same matrix.
      const Eigen::MatrixXd P =
          Eigen::Map<const Eigen::MatrixXd>(&cov[row * n * n], static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
      ASSERT_TRUE(e.allFinite() && P.allFinite()) << "run " << r << " epoch " << k;
      const double full = e.dot(P.llt().solve(e));
      EXPECT_NEAR(nees[row], full, 1e-9 * std::max(1.0, full)) << "run " << r << " epoch " << k;
      for (std::size_t b = 0; b < B; ++b) {
        const state::LayoutBlock& lb = layout.blocks()[b];
        const Eigen::VectorXd eb = e.segment(lb.offset, lb.size);
        const Eigen::MatrixXd Pbb = P.block(lb.offset, lb.offset, lb.size, lb.size);
        const double want = eb.dot(Pbb.llt().solve(eb));
        EXPECT_NEAR(blk[row * B + b], want, 1e-9 * std::max(1.0, want)) << lb.name << " run " << r << " epoch " << k;
        if (lb.offset >= state::kNx) sf_nees_sum += want;
      }
      ++checked;
    }
  EXPECT_EQ(checked, static_cast<int>(R * E));
  // The scale-factor errors are real (truth drawn per run), not zeros.
  EXPECT_GT(sf_nees_sum, 0.0);
}

TEST(RecordedLayout, ScaleFactorErrorIsEstimateMinusTruth) {
  // At t = 0 the filter's scale factors are zero, so the recorded error is minus the truth
  // (diag of the IMU's I + S + M, less 1), within 1e-12.
  const Campaign c = campaign();
  const PreparedScenario prep = prepare_scenario(c.cells[1].scenario);
  const RunResult r = run_single(prep, 1);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.reason;
  ASSERT_EQ(r.n_states, 23);
  ASSERT_EQ(r.records.front().error.size(), 23);
  const ImuRunErrors truth = draw_imu_run_errors(prep.scenario.imu, prep.scenario.seed, 1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.records.front().error(17 + i), -(truth.accel_matrix(i, i) - 1.0), 1e-12);
    EXPECT_NEAR(r.records.front().error(20 + i), -(truth.gyro_matrix(i, i) - 1.0), 1e-12);
  }
  EXPECT_GT(std::abs(truth.accel_matrix(0, 0) - 1.0), 1e-6);
}

TEST(RecordedLayout, ResumeGivesTheUninterruptedFile) {
  TempDir tmp;
  const Campaign c = campaign();
  EXPECT_FALSE(run(c, tmp.file("r.h5"), 11).complete);
  EXPECT_TRUE(run(c, tmp.file("r.h5"), -1, true).complete);
  expect_same_content(written_file(), tmp.file("r.h5"));
}

TEST(RecordedLayout, MergedShardsGiveTheSingleProcessFile) {
  TempDir tmp;
  const Campaign c = campaign();
  EXPECT_EQ(run(c, tmp.file("s1.h5"), -1, false, "1/2").runs_done_now, 8u);  // runs 0-3 of each cell
  EXPECT_EQ(run(c, tmp.file("s2.h5"), -1, false, "2/2").runs_done_now, 8u);
  MergeOptions o;
  o.output_path = tmp.file("merged.h5");
  o.inputs = {tmp.file("s1.h5"), tmp.file("s2.h5")};
  merge_campaign_files(o);
  expect_same_content(written_file(), tmp.file("merged.h5"));
}

TEST(RecordedLayout, MessageCodecCarriesTheWideRecordsBitwise) {
  Scenario s = campaign().cells[1].scenario;
  s.record.full_covariance = true;
  const RunResult r = run_single(prepare_scenario(s), 0);
  ASSERT_EQ(r.covariances.size(), r.records.size());
  const std::string bytes = encode_run_result(r);
  const RunResult back = decode_run_result(bytes);
  EXPECT_EQ(encode_run_result(back), bytes);
  ASSERT_EQ(back.records.size(), r.records.size());
  EXPECT_EQ(back.records.back().error.size(), 23);
  EXPECT_EQ(back.records.back().block_nees.size(), 8);
  EXPECT_EQ(back.covariances.back().rows(), 23);
  EXPECT_EQ(back.records.back().error(22), r.records.back().error(22));
}

TEST(RecordedLayout, AnalysisTakesTheDofFromTheFile) {
  const analysis::CampaignFile file(written_file());
  const analysis::CellInfo& cell = file.cells().at(1);
  EXPECT_EQ(cell.n_states, 23);
  EXPECT_EQ(cell.width, 23);
  const analysis::CellAnalysis a = analysis::analyze_cell(file, cell, analysis::AnalysisOptions{});
  EXPECT_EQ(a.anees.dof, 23);
  ASSERT_EQ(a.blocks.size(), 8u);
  EXPECT_EQ(a.blocks[6].name, "NEES accel_scale_factor");
  EXPECT_EQ(a.blocks[7].dof, 3);
  ASSERT_EQ(a.states.size(), 23u);
  EXPECT_EQ(a.states[22].name, "gyro_scale_factor_z");
  const analysis::CellAnalysis a0 = analysis::analyze_cell(file, file.cells().at(0), analysis::AnalysisOptions{});
  EXPECT_EQ(a0.anees.dof, 17);
  EXPECT_EQ(a0.blocks.size(), 6u);
}

}  // namespace
}  // namespace navmc::mc
