// Bad-input handling of the campaign reader: each problem gives one clear AnalysisInputError
// naming the file, the cell and the object. A small campaign is written by the writer (the code
// `navmc run` uses), then copies with exactly one thing broken are made with the HDF5 C API
// (independently of navmc's own HDF5 layer).
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <hdf5.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() { return test::scratch_dir("navmc_campaign_file"); }
[[maybe_unused]] ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new test::RemoveScratchDir(&temp_dir));

// Two cells (tight, loose) of two 5 s stationary runs, `store` = "full" or "summary".
std::string written(const std::string& store) {
  const std::string path = (temp_dir() / ("valid-" + store + ".h5")).string();
  if (fs::exists(path)) return path;
  const std::string text = "name = \"tiny\"\nruns = 2\nseed = 1\nstore = \"" + store + R"("
[scenario.trajectory]
source = "stationary"
lat_deg = 45
duration_s = 5
[grid]
coupling = ["tight", "loose"]
)";
  const mc::Campaign c = mc::parse_campaign_string(text, "tiny.toml", "");
  mc::RunOptions o;
  o.output_path = path;
  o.threads = 1;
  EXPECT_TRUE(mc::run_campaign(c, o).complete);
  return path;
}

// A copy of the full-store file with `edit` applied to it (opened read-write).
std::string broken(const std::string& name, const std::function<void(hid_t)>& edit) {
  const std::string path = (temp_dir() / name).string();
  fs::copy_file(written("full"), path, fs::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  edit(f);
  H5Fclose(f);
  return path;
}

void delete_attr(hid_t f, const char* object, const char* name) {
  const hid_t o = H5Oopen(f, object, H5P_DEFAULT);
  EXPECT_GE(H5Adelete(o, name), 0) << object << "@" << name;
  H5Oclose(o);
}

void set_version(hid_t f, std::int64_t major, std::int64_t minor) {
  const std::int64_t v[2] = {major, minor};
  const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, v);
  H5Aclose(a);
}

// Replace dataset `path` by a zero-filled one of `dims` and type `type`.
void replace_dataset(hid_t f, const char* path, std::vector<hsize_t> dims, hid_t type) {
  EXPECT_GE(H5Ldelete(f, path, H5P_DEFAULT), 0) << path;
  const hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, path, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  H5Dclose(d);
  H5Sclose(s);
}

hsize_t epochs_of(hid_t f) {
  const hid_t d = H5Dopen2(f, "cells/cell_0000/time", H5P_DEFAULT);
  const hid_t s = H5Dget_space(d);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(s, &n, nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return n;
}

std::string message_of(const std::string& path) {
  try {
    CampaignFile f(path);
  } catch (const AnalysisInputError& e) {
    return e.what();
  }
  return "";
}

TEST(CampaignFile, AFileOfTheWriterOpens) {
  const std::string p = written("full");
  const CampaignFile f(p);
  ASSERT_EQ(f.cells().size(), 2u);
  EXPECT_EQ(f.cells()[0].name, "coupling=tight");
  EXPECT_EQ(f.cells()[0].coupling, "tight");
  EXPECT_EQ(f.cells()[1].n_states, 15);
  // Per-cell state vocabulary (1.3): the cell's filter layout, not the file's base table.
  EXPECT_EQ(f.cells()[0].state_names.size(), 17u);
  EXPECT_EQ(f.cells()[0].state_names.back(), "clock_drift");
  EXPECT_EQ(f.cells()[0].nees_blocks.back(), "clock");
  EXPECT_EQ(f.cells()[1].state_names.size(), 15u);
  EXPECT_EQ(f.cells()[1].state_units.back(), "rad/s");
  EXPECT_EQ(f.cells()[1].nees_blocks.back(), "gyro_bias");
  EXPECT_EQ(f.cells()[1].nees_block_dof, (std::vector<std::int64_t>{3, 3, 3, 3, 3}));
  EXPECT_TRUE(f.cells()[0].has_histories);
  EXPECT_EQ(f.cells()[0].denial_kind, "none");
  double s, e;
  EXPECT_FALSE(f.cells()[0].outage(s, e));
  EXPECT_EQ(&f.cell("coupling=tight"), &f.cells()[0]);
  EXPECT_EQ(&f.cell("cell_0001"), &f.cells()[1]);
  EXPECT_EQ(&f.cell("1"), &f.cells()[1]);
  EXPECT_EQ(f.root_string("campaign_name"), "tiny");
  EXPECT_EQ(f.root_string("no_such_attribute"), "");  // outside the schema: optional
  const RunHistory h = f.read_run(f.cells()[0], 1, RunFields{});
  EXPECT_EQ(h.epochs, 6);  // t = 0 .. 5 s at the default 1 Hz record interval
  EXPECT_EQ(f.ok_runs(f.cells()[0]), (std::vector<int>{0, 1}));
}

TEST(CampaignFile, NotAnHdf5File) {
  const std::string p = (temp_dir() / "text.h5").string();
  std::ofstream(p) << "name = \"not hdf5\"\n";
  EXPECT_NE(message_of(p).find("not an HDF5 file"), std::string::npos) << message_of(p);
  EXPECT_NE(message_of((temp_dir() / "does-not-exist.h5").string()).find("no such file"), std::string::npos);
}

TEST(CampaignFile, Hdf5WithoutFormatAttribute) {
  const std::string p = broken("noformat.h5", [](hid_t f) { delete_attr(f, "/", "format"); });
  const std::string m = message_of(p);
  EXPECT_NE(m.find("not a navmc campaign file"), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
}

TEST(CampaignFile, WrongMajorVersion) {
  const std::string p = broken("v2.h5", [](hid_t f) { set_version(f, 2, 0); });
  const std::string m = message_of(p);
  EXPECT_NE(m.find("format version 2.0 is not supported"), std::string::npos) << m;
}

TEST(CampaignFile, MissingDatasetNamesCellAndDataset) {
  const std::string p = broken("nodata.h5", [](hid_t f) {
    EXPECT_GE(H5Ldelete(f, "cells/cell_0001/stats/nees_mean", H5P_DEFAULT), 0);
  });
  const std::string m = message_of(p);
  EXPECT_NE(m.find(p), std::string::npos) << m;
  EXPECT_NE(m.find("cell `coupling=loose`"), std::string::npos) << m;
  EXPECT_NE(m.find("dataset `stats/nees_mean` missing"), std::string::npos) << m;
}

// The reader used to return "" for a missing attribute (a cell without a coupling, a campaign
// without its text); a required attribute is now an error naming it.
TEST(CampaignFile, MissingRequiredAttributeIsNamed) {
  const std::string p = broken("nocoupling.h5", [](hid_t f) { delete_attr(f, "cells/cell_0000", "eff_coupling"); });
  const std::string m = message_of(p);
  EXPECT_NE(m.find("cell `coupling=tight`"), std::string::npos) << m;
  EXPECT_NE(m.find("required attribute `eff_coupling` missing"), std::string::npos) << m;
  const std::string q = broken("notext.h5", [](hid_t f) { delete_attr(f, "/", "campaign_text"); });
  const std::string n = message_of(q);
  EXPECT_NE(n.find("root group: required attribute `campaign_text` missing"), std::string::npos) << n;
}

TEST(CampaignFile, AttributeOfAWrongTypeIsNamed) {
  const std::string p = broken("runs-as-text.h5", [](hid_t f) {
    const hid_t g = H5Gopen2(f, "cells/cell_0000", H5P_DEFAULT);
    H5Adelete(g, "runs");
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, 4);
    const hid_t s = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(g, "runs", t, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, "two");
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    H5Gclose(g);
  });
  const std::string m = message_of(p);
  EXPECT_NE(m.find("attribute `runs` is not an integer"), std::string::npos) << m;
}

// Attributes and datasets newer than the file's minor version are optional: a 1.0 file without
// the 1.1 and 1.2 objects opens.
TEST(CampaignFile, ObjectsOfLaterMinorVersionsAreOptional) {
  const std::string p = broken("v10.h5", [](hid_t f) {
    set_version(f, 1, 0);
    for (const char* cell : {"cells/cell_0000", "cells/cell_0001"}) {
      for (const char* a : {"matched_model", "matched_model_reason", "eff_denial_kind"}) delete_attr(f, cell, a);
      const hid_t g = H5Gopen2(f, cell, H5P_DEFAULT);
      for (const char* d : {"truth_states", "estimate_states", "run_whiteness_lag_sum", "run_whiteness_lag_count",
                            "run_whiteness_sq_sum", "run_whiteness_sq_count", "run_denial_start_s", "run_denial_end_s"})
        EXPECT_GE(H5Ldelete(g, d, H5P_DEFAULT), 0) << d;
      H5Gclose(g);
    }
  });
  const CampaignFile f(p);
  EXPECT_FALSE(f.cells()[0].matched_model.has_value());
  EXPECT_FALSE(f.cells()[0].has_gps_whiteness);
  EXPECT_EQ(f.cells()[0].trajectory_runs, 0);
  EXPECT_EQ(f.cells()[0].denial_kind, "none");  // derived from the schedule
  // Without per-cell vocabulary (before 1.3): the base table cut to the cell's n_states.
  EXPECT_EQ(f.cells()[0].state_names.size(), 17u);
  EXPECT_EQ(f.cells()[1].state_names.size(), 15u);
  EXPECT_EQ(f.cells()[1].nees_blocks.size(), 5u);
  // The same objects missing from a 1.2 file are errors.
  const std::string q = broken("v12-missing.h5", [](hid_t f) {
    EXPECT_GE(H5Ldelete(f, "cells/cell_0000/run_denial_end_s", H5P_DEFAULT), 0);
  });
  EXPECT_NE(message_of(q).find("dataset `run_denial_end_s` missing"), std::string::npos) << message_of(q);
}

// A dataset of the wrong shape is reported with the expected and found extents, at open, instead
// of a failed read later.
TEST(CampaignFile, WrongShapeNamesExpectedAndFound) {
  hsize_t E = 0;
  const std::string p = broken("shape.h5", [&](hid_t f) {
    E = epochs_of(f);
    replace_dataset(f, "cells/cell_0000/error", {2, E, 16}, H5T_IEEE_F64LE);
  });
  const std::string m = message_of(p);
  const std::string want = "cell `coupling=tight` (cells/cell_0000): dataset `error` has shape [2, " +
                           std::to_string(E) + ", 16]; expected [2, " + std::to_string(E) + ", 17] [runs, epochs, 17]";
  EXPECT_NE(m.find(want), std::string::npos) << m;
  EXPECT_NE(m.find(p), std::string::npos) << m;
  const std::string q = broken("runs.h5", [](hid_t f) {
    replace_dataset(f, "cells/cell_0001/run_status", {3}, H5T_STD_I8LE);
  });
  EXPECT_NE(message_of(q).find("dataset `run_status` has shape [3]; expected [2] [runs]"), std::string::npos)
      << message_of(q);
}

TEST(CampaignFile, WrongElementTypeIsNamed) {
  const std::string p = broken("type.h5", [](hid_t f) {
    replace_dataset(f, "cells/cell_0000/run_done", {2}, H5T_IEEE_F64LE);
  });
  const std::string m = message_of(p);
  EXPECT_NE(m.find("dataset `run_done` holds floating-point values; expected integer"), std::string::npos) << m;
}

TEST(CampaignFile, UnknownCellNameListsTheCells) {
  const CampaignFile f(written("full"));
  try {
    f.cell("coupling=ins-only");
    FAIL() << "no exception";
  } catch (const AnalysisInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no cell named `coupling=ins-only`"), std::string::npos) << m;
    EXPECT_NE(m.find("coupling=tight (0)"), std::string::npos) << m;
  }
  try {
    f.run_scalar(f.cells()[0], "error");
    FAIL() << "no exception";
  } catch (const AnalysisInputError& e) {
    EXPECT_NE(std::string(e.what()).find("`error` is not a per-run dataset"), std::string::npos) << e.what();
  }
}

TEST(CampaignFile, SummaryStoreHasNoHistories) {
  const CampaignFile f(written("summary"));
  EXPECT_FALSE(f.cells()[0].has_histories);
  try {
    f.read_run(f.cells()[0], 0, RunFields{});
    FAIL() << "no exception";
  } catch (const AnalysisInputError& e) {
    EXPECT_NE(std::string(e.what()).find("no per-run histories"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navmc::analysis
