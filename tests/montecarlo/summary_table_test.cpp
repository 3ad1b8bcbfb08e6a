// The `navmc run` summary table against the results file it summarises: h_end recomputed from
// pos_error_ned at each ok run's last record, t_end from `time`, ANEES/n end from stats/, for
// every cell of ci-tiny with some runs flagged large-error and left out of the statistics (so
// "over which runs" is pinned too). The tally is compared at full precision, because the tight
// and loose cells of ci-tiny agree in h_end to the 4th digit the table prints (same GPS errors).
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"

#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::mc {
namespace {

const std::string kCi = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ci-tiny with a large-error threshold below the spread of the initial position error (P0 5 m),
// and such runs excluded from the statistics.
std::string campaign_text() {
  std::string t = read_text(kCi);
  const std::size_t grid = t.find("[grid]");
  EXPECT_NE(grid, std::string::npos);
  t.insert(grid, "[scenario.record]\nlarge_error_position_m = 6\n\n");
  return t + "exclude_large_error_runs = true\n";
}

struct Row {
  std::string runs;
  std::uint32_t ok = 0, large = 0, diverged = 0, failed = 0;
  double t_end = NAN, h_mean = NAN, h_max = NAN, anees = NAN;
};

Row table_row(const std::string& table, const std::string& cell) {
  std::istringstream in(table);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(cell + "  ", 0) != 0) continue;
    std::istringstream r(line.substr(cell.size()));
    Row row;
    r >> row.runs >> row.ok >> row.large >> row.diverged >> row.failed >> row.t_end >> row.h_mean >> row.h_max >>
        row.anees;
    EXPECT_FALSE(r.fail()) << line;
    return row;
  }
  ADD_FAILURE() << "no row for cell '" << cell << "' in\n" << table;
  return {};
}

// The file's own answer for one cell.
struct FromFile {
  std::uint32_t ok = 0, large = 0;
  double t_end = 0.0, h_mean = 0.0, h_max = 0.0, anees = NAN;
  std::int64_t stats_count = 0;
};

FromFile from_file(const h5::Id& f, int cell) {
  const std::string g = "cells/cell_000" + std::to_string(cell) + "/";
  const h5::Id grp = h5::open_group(f, g);
  const auto runs = static_cast<std::size_t>(h5::read_attr_int(grp, "runs"));
  const auto n_states = static_cast<double>(h5::read_attr_int(grp, "n_states"));
  const auto status = h5::read_all_int(h5::open_dataset(f, g + "run_status"));
  const auto large = h5::read_all_int(h5::open_dataset(f, g + "run_large_error"));
  const auto n_epochs = h5::read_all_int(h5::open_dataset(f, g + "run_n_epochs"));
  const auto pos = h5::read_all_double(h5::open_dataset(f, g + "pos_error_ned"));  // [R, E, 3]
  const auto time = h5::read_all_double(h5::open_dataset(f, g + "time"));
  const auto nees_mean = h5::read_all_double(h5::open_dataset(f, g + "stats/nees_mean"));
  const auto count = h5::read_all_int(h5::open_dataset(f, g + "stats/count"));
  const std::size_t epochs = time.size();
  EXPECT_EQ(pos.size(), runs * epochs * 3);
  FromFile out;
  double sum = 0.0;
  for (std::size_t r = 0; r < runs; ++r) {
    if (status[r] != 0) continue;
    ++out.ok;
    out.large += large[r] != 0 ? 1 : 0;
    const auto k = static_cast<std::size_t>(n_epochs[r] - 1);
    const double h = std::hypot(pos[(r * epochs + k) * 3], pos[(r * epochs + k) * 3 + 1]);
    sum += h;
    out.h_max = std::max(out.h_max, h);
    out.t_end = std::max(out.t_end, time[k]);
  }
  out.h_mean = sum / out.ok;
  out.anees = nees_mean.back() / n_states;
  out.stats_count = count.back();
  return out;
}

TEST(SummaryTable, ColumnsAreTheFilesValuesOverTheRunsTheFootnoteNames) {
  test::TestDir tmp("navmc_summary");
  const Campaign c = parse_campaign_string(campaign_text(), "ci-tiny-large.toml", "");
  RunOptions opt;
  opt.output_path = tmp.file("s.h5");
  opt.threads = 2;
  const CampaignOutcome o = run_campaign(c, opt);
  ASSERT_TRUE(o.complete);
  const std::string table = format_summary(o);
  const h5::Id f = h5::open_file(opt.output_path, false);
  std::uint32_t excluded = 0;
  for (std::size_t i = 0; i < c.cells.size(); ++i) {
    SCOPED_TRACE(c.cells[i].name);
    const FromFile want = from_file(f, static_cast<int>(i));
    const CellTally& tally = o.cells[i].tally;
    EXPECT_EQ(tally.ok, want.ok);
    EXPECT_EQ(tally.large_error, want.large);
    EXPECT_NEAR(tally.mean_final_horizontal_error, want.h_mean, 1e-12 * want.h_mean);
    EXPECT_DOUBLE_EQ(tally.max_final_horizontal_error, want.h_max);
    EXPECT_DOUBLE_EQ(o.cells[i].final_time, want.t_end);
    EXPECT_NEAR(o.cells[i].final_anees, want.anees, 1e-12 * want.anees);
    // The statistics hold the ok runs that are not large errors; h_end holds every ok run.
    EXPECT_EQ(want.stats_count, static_cast<std::int64_t>(want.ok - want.large));
    excluded += want.large;

    const Row row = table_row(table, c.cells[i].name);
    EXPECT_EQ(row.runs, std::to_string(c.runs));
    EXPECT_EQ(row.ok, want.ok);
    EXPECT_EQ(row.large, want.large);
    // Printed with 4 significant digits (h_end), 1 decimal (t_end), 3 decimals (ANEES/n).
    EXPECT_NEAR(row.h_mean, want.h_mean, 5e-4 * want.h_mean);
    EXPECT_NEAR(row.h_max, want.h_max, 5e-4 * want.h_max);
    EXPECT_NEAR(row.t_end, want.t_end, 0.05);
    EXPECT_NEAR(row.anees, want.anees, 5e-4 + 1e-9 * want.anees);
  }
  // Without flagged runs the "large-error runs included" half of the check would be vacuous.
  EXPECT_GT(excluded, 0u);
  EXPECT_NE(table.find("h_end: horizontal position error sqrt(N^2 + E^2) at each ok run's last record"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("large-error runs included"), std::string::npos) << table;
  EXPECT_NE(table.find("the runs in the statistics (stats/)"), std::string::npos) << table;
}

}  // namespace
}  // namespace navmc::mc
