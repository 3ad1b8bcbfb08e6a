// Bad-input handling of the campaign reader: each problem gives one clear AnalysisInputError.
// The files are built here with the HDF5 C API: a minimal valid campaign (root `format` and
// `format_version`, one cell with the datasets the reader requires), then variants with exactly
// one thing wrong.
#include <gtest/gtest.h>

#include "navmc/analysis/campaign_file.hpp"

#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace navmc::analysis {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return (fs::temp_directory_path() / ("navmc_analysis_" + name)).string();
}

void str_attr(hid_t loc, const char* name, const std::string& v) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, v.size() + 1);
  const hid_t s = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(loc, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t, v.c_str());
  H5Aclose(a);
  H5Sclose(s);
  H5Tclose(t);
}

void i64_attr(hid_t loc, const char* name, std::vector<std::int64_t> v) {
  const hsize_t n = v.size();
  const hid_t s = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(loc, name, H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, v.data());
  H5Aclose(a);
  H5Sclose(s);
}

void dataset(hid_t loc, const char* name, hsize_t n) {
  const hid_t s = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(loc, name, H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> zero(n, 0.0);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zero.data());
  H5Dclose(d);
  H5Sclose(s);
}

struct Variant {
  bool format = true;
  std::int64_t major = 1;
  bool nees_mean = true;
};

std::string make_file(const std::string& name, const Variant& v) {
  const std::string path = tmp(name);
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (v.format) str_attr(f, "format", "navmc-campaign");
  i64_attr(f, "format_version", {v.major, 0});
  const hid_t cells = H5Gcreate2(f, "cells", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t g = H5Gcreate2(cells, "cell_0000", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  str_attr(g, "name", "coupling=tight");
  i64_attr(g, "index", {0});
  for (const char* d : {"time", "run_done", "run_status"}) dataset(g, d, 3);
  const hid_t st = H5Gcreate2(g, "stats", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  dataset(st, "count", 3);
  if (v.nees_mean) dataset(st, "nees_mean", 3);
  H5Gclose(st);
  H5Gclose(g);
  H5Gclose(cells);
  H5Fclose(f);
  return path;
}

std::string message_of(const std::string& path) {
  try {
    CampaignFile f(path);
  } catch (const AnalysisInputError& e) {
    return e.what();
  }
  return "";
}

TEST(CampaignFile, MinimalValidFileOpens) {
  const std::string p = make_file("valid.h5", {});
  const CampaignFile f(p);
  ASSERT_EQ(f.cells().size(), 1u);
  EXPECT_EQ(f.cells()[0].name, "coupling=tight");
  EXPECT_FALSE(f.cells()[0].has_histories);
  EXPECT_EQ(&f.cell("coupling=tight"), &f.cells()[0]);
  EXPECT_EQ(&f.cell("cell_0000"), &f.cells()[0]);
  EXPECT_EQ(&f.cell("0"), &f.cells()[0]);
  fs::remove(p);
}

TEST(CampaignFile, NotAnHdf5File) {
  const std::string p = tmp("text.h5");
  std::ofstream(p) << "name = \"not hdf5\"\n";
  EXPECT_NE(message_of(p).find("not an HDF5 file"), std::string::npos) << message_of(p);
  fs::remove(p);
  EXPECT_NE(message_of(tmp("does-not-exist.h5")).find("no such file"), std::string::npos);
}

TEST(CampaignFile, Hdf5WithoutFormatAttribute) {
  const std::string p = make_file("noformat.h5", {.format = false});
  const std::string m = message_of(p);
  EXPECT_NE(m.find("not a navmc campaign file"), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
  fs::remove(p);
}

TEST(CampaignFile, WrongMajorVersion) {
  const std::string p = make_file("v2.h5", {.major = 2});
  const std::string m = message_of(p);
  EXPECT_NE(m.find("format version 2.0 is not supported"), std::string::npos) << m;
  fs::remove(p);
}

TEST(CampaignFile, MissingDataset) {
  const std::string p = make_file("nodata.h5", {.nees_mean = false});
  const std::string m = message_of(p);
  EXPECT_NE(m.find("dataset `stats/nees_mean` missing"), std::string::npos) << m;
  EXPECT_NE(m.find("coupling=tight"), std::string::npos) << m;
  fs::remove(p);
}

TEST(CampaignFile, UnknownCellNameListsTheCells) {
  const std::string p = make_file("cells.h5", {});
  const CampaignFile f(p);
  try {
    f.cell("coupling=loose");
    FAIL() << "no exception";
  } catch (const AnalysisInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no cell named `coupling=loose`"), std::string::npos) << m;
    EXPECT_NE(m.find("coupling=tight (0)"), std::string::npos) << m;
  }
  // Reading histories of a summary-only cell is a clear error too.
  try {
    f.read_run(f.cells()[0], 0, RunFields{});
    FAIL() << "no exception";
  } catch (const AnalysisInputError& e) {
    EXPECT_NE(std::string(e.what()).find("no per-run histories"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

}  // namespace
}  // namespace navmc::analysis
