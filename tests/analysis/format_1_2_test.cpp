// Format 1.2 of the campaign file (montecarlo/SCHEMA.md): the reader's one GPS-denial window per
// cell — the hull of the completed runs' windows, the schedule for files before 1.2 or while no
// run is complete — and the cell attribute eff_denial_kind, on the campaign of denial_campaign.hpp
// (outages and a jammer plateau of 15 s from t = 20 s; J/S > 0 on (15, 40) s).
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include "../montecarlo/denial_campaign.hpp"

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include <hdf5.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;


fs::path temp_dir() { return test::scratch_dir("navmc_format12"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

const mc::Campaign& campaign() {
  static const mc::Campaign c = mc::parse_campaign_string(test::denial_campaign("summary"), "denial.toml", "");
  return c;
}

std::string complete_file() {
  const std::string path = (temp_dir() / "complete.h5").string();
  if (fs::exists(path)) return path;
  mc::RunOptions o;
  o.output_path = path;
  o.threads = 2;
  EXPECT_TRUE(mc::run_campaign(campaign(), o).complete);
  return path;
}

std::string edited(const std::string& name, const std::function<void(hid_t)>& edit) {
  const std::string path = (temp_dir() / name).string();
  fs::copy_file(complete_file(), path, fs::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  edit(f);
  H5Fclose(f);
  return path;
}

void write_run_values(hid_t f, const std::string& dataset, hid_t mem_type, const void* values) {
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << dataset;
  H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
  H5Dclose(d);
}

std::pair<double, double> window(const CellInfo& c) {
  double s = 0.0, e = 0.0;
  EXPECT_TRUE(c.denial_window(s, e)) << c.name;
  return {s, e};
}

TEST(Format12, EveryKindHasAWindowFromItsRuns) {
  const CampaignFile f(complete_file());
  EXPECT_GE(f.format_version()[1], 2);
  for (const char* kind : {"full", "partial-3", "jamming"}) {
    const CellInfo& c = f.cell(std::string("outage_kind=") + kind);
    EXPECT_EQ(c.denial_kind, kind);
    EXPECT_EQ(c.denial_source, DenialSource::kRuns) << kind;
  }
  EXPECT_EQ(window(f.cell("outage_kind=full")), std::make_pair(20.0, 35.0));
  EXPECT_EQ(window(f.cell("outage_kind=partial-3")), std::make_pair(20.0, 35.0));
  const auto [s, e] = window(f.cell("outage_kind=jamming"));
  EXPECT_GT(s, 15.0);
  EXPECT_LE(e, 40.0);
}

// The cell's window spans the earliest start and the latest end over the completed runs only.
TEST(Format12, CellWindowIsTheHullOverCompletedRuns) {
  const std::string p = edited("hull.h5", [](hid_t f) {
    const std::string g = "cells/cell_0000/";  // full outage, [20, 35) in every run
    const double start[3] = {20.0, 18.0, 5.0};
    const double end[3] = {35.0, 36.0, 50.0};
    const std::uint8_t done[3] = {1, 1, 0};  // run 2's window must not count
    write_run_values(f, g + "run_denial_start_s", H5T_NATIVE_DOUBLE, start);
    write_run_values(f, g + "run_denial_end_s", H5T_NATIVE_DOUBLE, end);
    write_run_values(f, g + "run_done", H5T_NATIVE_UINT8, done);
  });
  EXPECT_EQ(window(CampaignFile(p).cell("outage_kind=full")), std::make_pair(18.0, 36.0));
}

// Completed runs that were never denied: no window, whatever was scheduled (a jammer too weak to
// break lock is not an outage).
TEST(Format12, NoDeniedRunNoWindow) {
  const std::string p = edited("undenied.h5", [](hid_t f) {
    const double nan[3] = {std::nan(""), std::nan(""), std::nan("")};
    write_run_values(f, "cells/cell_0002/run_denial_start_s", H5T_NATIVE_DOUBLE, nan);
    write_run_values(f, "cells/cell_0002/run_denial_end_s", H5T_NATIVE_DOUBLE, nan);
  });
  const CellInfo& c = CampaignFile(p).cell("outage_kind=jamming");
  double s, e;
  EXPECT_FALSE(c.denial_window(s, e));
  EXPECT_FALSE(c.outage(s, e));
  EXPECT_EQ(c.denial_source, DenialSource::kNone);
}

// A 1.1 file (the same file without the 1.2 objects): the window comes from the schedule, the
// jammer's as the interval where its J/S is above 0 dB; the kind is derived the same way.
TEST(Format12, OlderFilesFallBackToTheSchedule) {
  const std::string p = edited("v11.h5", [](hid_t f) {
    const std::int64_t v11[2] = {1, 1};
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, v11);
    H5Aclose(a);
    for (const char* cell : {"cells/cell_0000", "cells/cell_0001", "cells/cell_0002"}) {
      const hid_t g = H5Gopen2(f, cell, H5P_DEFAULT);
      EXPECT_GE(H5Ldelete(g, "run_denial_start_s", H5P_DEFAULT), 0);
      EXPECT_GE(H5Ldelete(g, "run_denial_end_s", H5P_DEFAULT), 0);
      EXPECT_GE(H5Adelete(g, "eff_denial_kind"), 0);
      H5Gclose(g);
    }
  });
  const CampaignFile f(p);
  for (const char* kind : {"full", "partial-3", "jamming"}) {
    const CellInfo& c = f.cell(std::string("outage_kind=") + kind);
    EXPECT_EQ(c.denial_kind, kind);
    EXPECT_EQ(c.denial_source, DenialSource::kSchedule) << kind;
  }
  EXPECT_EQ(window(f.cell("outage_kind=full")), std::make_pair(20.0, 35.0));
  EXPECT_EQ(window(f.cell("outage_kind=jamming")), std::make_pair(15.0, 40.0));
}

// A 1.2 file in which no run is complete yet: the schedule too.
TEST(Format12, NoCompletedRunFallsBackToTheSchedule) {
  const std::string p = (temp_dir() / "empty.h5").string();
  {
    auto w = mc::ResultsWriter::create(p, campaign(), mc::SessionInfo{});
    w->close("interrupted", "", 0);
  }
  const CampaignFile f(p);
  const CellInfo& c = f.cell("outage_kind=jamming");
  EXPECT_EQ(c.denial_source, DenialSource::kSchedule);
  EXPECT_EQ(window(c), std::make_pair(15.0, 40.0));
}

}  // namespace
}  // namespace navmc::analysis
