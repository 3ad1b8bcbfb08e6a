// The analysis window (`navmc analyze/check --from-s T0`, AnalysisOptions::from_s): every
// statistic over the record epochs with t >= T0. On a small matched campaign whose filter starts
// with a fixed position error far outside its P0 (transient_campaign.hpp: an early transient,
// then steady state):
//  - the ANEES over the window equals the time mean of the stored per-epoch means, computed here
//    from the file with the HDF5 library directly;
//  - the transient fails the ANEES without a window and the steady state passes it with one;
//  - a window of one epoch leaves the whiteness test without a verdict (never a pass), and so
//    does any window on a file whose only whiteness data are the whole-run GPS-epoch sums;
//  - a T0 beyond the last epoch, negative or non-finite is an input error naming --from-s.
#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include "transient_campaign.hpp"

#include "navmc/analysis/report.hpp"
#include "navmc/montecarlo/h5.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;
namespace h5 = mc::h5;

fs::path temp_dir() { return test::scratch_dir("navmc_window"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

std::string transient_file(const std::string& store) {
  return test::transient_campaign_file(temp_dir(), store);
}

CellAnalysis analyse(const std::string& path, std::optional<double> from_s) {
  const CampaignFile file(path);
  AnalysisOptions o;
  o.from_s = from_s;
  o.all_matched = true;
  const std::vector<CellAnalysis> cells = analyze_campaign(file, o);
  EXPECT_EQ(cells.size(), 1u);
  return cells.front();
}

const HardTestResult* test_result(const CellAnalysis& a, HardTestKind kind, int index = 0) {
  for (const HardTestResult& r : a.verdict.tests)
    if (r.id.kind == kind && (kind != HardTestKind::kWhiteness || r.id.index == index)) return &r;
  return nullptr;
}

TEST(AnalysisWindow, AneesOverTheWindowIsTheTimeMeanOfTheStoredEpochMeans) {
  const std::string path = transient_file("full");
  const double t0 = 30.0;
  // Independent of the analysis reader: the datasets as SCHEMA.md documents them.
  std::vector<double> time, nees;
  std::vector<std::int64_t> count;
  {
    const h5::Id f = h5::open_file_for_reading(path);
    const h5::Id g = h5::open_group(f, "cells/cell_0000");
    time = h5::read_all_double(h5::open_dataset(g, "time"));
    nees = h5::read_all_double(h5::open_dataset(g, "stats/nees_mean"));
    count = h5::read_all_int(h5::open_dataset(g, "stats/count"));
  }
  ASSERT_EQ(time.size(), nees.size());
  double sum = 0.0;
  int epochs = 0;
  for (std::size_t k = 0; k < time.size(); ++k)
    if (time[k] >= t0 && count[k] > 0) sum += nees[k], ++epochs;
  ASSERT_GT(epochs, 100);

  const CellAnalysis a = analyse(path, t0);
  EXPECT_EQ(a.anees.epochs, epochs);
  EXPECT_NEAR(a.anees.mean_value, sum / epochs, 1e-12 * std::abs(sum / epochs));
  EXPECT_DOUBLE_EQ(a.window_start, t0);
  EXPECT_EQ(a.time.front(), t0);
  EXPECT_EQ(a.time.size(), static_cast<std::size_t>(std::count_if(time.begin(), time.end(),
                                                                   [&](double t) { return t >= t0; })));
  // The window is a suffix of the whole run: the same epochs carry the same values.
  const CellAnalysis whole = analyse(path, std::nullopt);
  ASSERT_EQ(whole.anees.per_epoch.size(), time.size());
  const std::size_t k0 = time.size() - a.anees.per_epoch.size();
  for (std::size_t k = 0; k < a.anees.per_epoch.size(); ++k)
    EXPECT_EQ(a.anees.per_epoch[k].value, whole.anees.per_epoch[k0 + k].value) << k;
  // T0 at or before the first epoch is the whole run, GPS-epoch whiteness included.
  const CellAnalysis zero = analyse(path, 0.0);
  EXPECT_EQ(zero.anees.mean_value, whole.anees.mean_value);
  EXPECT_TRUE(zero.whiteness_gps_epochs);
  EXPECT_EQ(zero.verdict.summary, whole.verdict.summary);
}

TEST(AnalysisWindow, TheTransientFailsTheWholeRunAndTheSteadyStatePasses) {
  const std::string path = transient_file("full");
  const CellAnalysis whole = analyse(path, std::nullopt);
  const HardTestResult* anees = test_result(whole, HardTestKind::kAnees);
  ASSERT_NE(anees, nullptr);
  EXPECT_EQ(anees->outcome, Outcome::kFail) << anees->detail;
  EXPECT_EQ(anees->direction, Verdict::kOptimistic);
  EXPECT_LT(whole.anees.critical.t, 10.0) << "the failure is the initial transient";
  EXPECT_EQ(whole.verdict.outcome, CellOutcome::kInconsistent) << whole.verdict.summary;

  const CellAnalysis late = analyse(path, 30.0);
  for (const HardTestResult& r : late.verdict.tests) EXPECT_EQ(r.outcome, Outcome::kPass) << r.name << ": " << r.detail;
  EXPECT_EQ(late.verdict.outcome, CellOutcome::kConsistent) << late.verdict.summary;
  // With the window, whiteness is tested on the stored record-epoch innovations.
  EXPECT_FALSE(late.whiteness_gps_epochs);
  EXPECT_TRUE(late.gps_whiteness.empty());
  EXPECT_FALSE(late.whiteness.empty());
}

TEST(AnalysisWindow, AWindowTooShortForATestLeavesItWithoutAVerdict) {
  const std::string path = transient_file("full");
  const CampaignFile file(path);
  const double last = file.stats(file.cells().front()).time.back();
  const CellAnalysis a = analyse(path, last);
  EXPECT_EQ(a.anees.epochs, 1);
  const HardTestResult* w = test_result(a, HardTestKind::kWhiteness, 0);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->outcome, Outcome::kNoVerdict) << w->detail;
  EXPECT_EQ(a.verdict.outcome, CellOutcome::kNoVerdict) << a.verdict.summary;
  EXPECT_NE(a.verdict.outcome, CellOutcome::kConsistent);
}

TEST(AnalysisWindow, WholeRunWhitenessSumsCannotTestAWindow) {
  const std::string path = transient_file("summary");
  const CellAnalysis whole = analyse(path, std::nullopt);
  const HardTestResult* w0 = test_result(whole, HardTestKind::kWhiteness, 0);
  ASSERT_NE(w0, nullptr);
  EXPECT_NE(w0->outcome, Outcome::kNoVerdict) << w0->detail;
  const CellAnalysis a = analyse(path, 30.0);
  for (int kind : {0, 1}) {
    const HardTestResult* w = test_result(a, HardTestKind::kWhiteness, kind);
    ASSERT_NE(w, nullptr);
    EXPECT_EQ(w->outcome, Outcome::kNoVerdict);
    EXPECT_NE(w->detail.find("--from-s"), std::string::npos) << w->detail;
  }
  EXPECT_EQ(a.verdict.outcome, CellOutcome::kNoVerdict) << a.verdict.summary;
}

TEST(AnalysisWindow, AWindowStartingInsideTheOutageHasNoOutageStatisticsAndNoBeforePhase) {
  const std::string path = transient_file("full");
  const CampaignFile file(path);
  AnalysisOptions o;
  o.from_s = 95.0;  // the outage is 90-105 s
  const std::vector<CellAnalysis> cells = analyze_campaign(file, o);
  const CellAnalysis& a = cells.front();
  EXPECT_FALSE(a.outage.available);
  ASSERT_EQ(a.phases, (std::vector<std::string>{"before", "during", "after"}));
  ASSERT_FALSE(a.accuracy.empty());
  for (const AccuracyRow& r : a.accuracy) {
    EXPECT_EQ(r.phases[0].samples, 0) << r.group << " " << r.quantity;
    EXPECT_TRUE(std::isnan(r.phases[0].rms)) << r.group << " " << r.quantity;
    EXPECT_GT(r.phases[2].samples, 0) << r.group << " " << r.quantity;
  }
  ReportOptions ro;
  ro.out_dir = (temp_dir() / "inside-outage").string();
  ro.plots = false;
  fs::create_directories(ro.out_dir);
  const ReportResult r = write_report(file, cells, o, ro);
  std::ifstream in(r.report_path);
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Not analysed: the analysis window (t ≥ 95 s, --from-s) starts after the outage began"),
            std::string::npos);
}

TEST(AnalysisWindow, BadWindowsAreInputErrorsNamingTheOption) {
  const std::string path = transient_file("full");
  const CampaignFile file(path);
  for (double t0 : {1e6, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    AnalysisOptions o;
    o.from_s = t0;
    try {
      (void)analyze_campaign(file, o);
      ADD_FAILURE() << "no error for --from-s " << t0;
    } catch (const AnalysisInputError& e) {
      EXPECT_NE(std::string(e.what()).find("--from-s"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace navmc::analysis
