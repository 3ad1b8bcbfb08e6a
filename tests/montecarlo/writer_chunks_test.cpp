// The results writer stores each run's histories as chunks it builds and deflates itself, off
// the serial writer stage (issue 15 §1). Checked against HDF5 itself, through the C API: every
// stored chunk of every per-run history must be byte-for-byte the chunk HDF5's own pipeline
// (fill, shuffle, deflate) makes from the values it decodes, so the file is the one ordinary
// H5Dwrite calls would have written and every HDF5 reader decodes it.
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include "scratch_dir.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <utility>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
const std::string kCi = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";

Campaign ci_tiny() {
  std::ifstream in(kCi);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_campaign_string(ss.str(), kCi, fs::path(kCi).parent_path().string());
}

std::vector<hsize_t> extent(hid_t set) {
  const hid_t space = H5Dget_space(set);
  hsize_t d4[H5S_MAX_RANK] = {};
  const int rank = H5Sget_simple_extent_dims(space, d4, nullptr);
  std::vector<hsize_t> d(d4, d4 + std::max(0, rank));
  H5Sclose(space);
  return d;
}

std::vector<unsigned char> raw_chunk(hid_t set, const std::vector<hsize_t>& offset, std::uint32_t* mask) {
  hsize_t size = 0;
  EXPECT_GE(H5Dget_chunk_storage_size(set, offset.data(), &size), 0);
  std::vector<unsigned char> bytes(size);
  EXPECT_GE(H5Dread_chunk(set, H5P_DEFAULT, offset.data(), mask, bytes.data()), 0);
  return bytes;
}

// Every chunk of run `r` of `name` in `file` against the chunk HDF5 builds from the same run's
// values in a dataset of the same type, creation properties and extent (one run) in `scratch`.
// Returns the number of chunks compared.
int compare_run_chunks(hid_t cell, std::size_t cell_index, hid_t scratch, const std::string& name, hsize_t r) {
  const hid_t set = H5Dopen2(cell, name.c_str(), H5P_DEFAULT);
  const hid_t type = H5Dget_type(set);
  const hid_t dcpl = H5Dget_create_plist(set);
  const std::vector<hsize_t> dims = extent(set);
  hsize_t chunk[H5S_MAX_RANK] = {};
  H5Pget_chunk(dcpl, H5S_MAX_RANK, chunk);
  // The run's values as HDF5 decodes them (its whole epoch extent: fill past its records).
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = r;
  count[0] = 1;
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  std::vector<unsigned char> values(n * H5Tget_size(type));
  const hid_t fs_ = H5Dget_space(set);
  H5Sselect_hyperslab(fs_, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t ms = H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr);
  EXPECT_GE(H5Dread(set, type, ms, fs_, H5P_DEFAULT, values.data()), 0);
  // ... written by HDF5 into run 0 of a twin dataset.
  std::vector<hsize_t> max = count;
  max[1] = H5S_UNLIMITED;
  const hid_t ss = H5Screate_simple(static_cast<int>(count.size()), count.data(), max.data());
  const std::string twin = name + "_" + std::to_string(cell_index) + "_" + std::to_string(r);
  const hid_t tset = H5Dcreate2(scratch, twin.c_str(), type, ss, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  EXPECT_GE(H5Dwrite(tset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dflush(tset);
  int compared = 0;
  for (hsize_t e = 0; e < dims[1]; e += chunk[1]) {
    std::vector<hsize_t> at(dims.size(), 0), at0(dims.size(), 0);
    at[0] = r;
    at[1] = at0[1] = e;
    unsigned stored = 0;
    if (H5Dget_chunk_info_by_coord(set, at.data(), &stored, nullptr, nullptr) < 0) continue;
    hsize_t size = 0;
    H5Dget_chunk_storage_size(set, at.data(), &size);
    if (size == 0) continue;  // a diverged run stops early: its later chunks are unallocated
    std::uint32_t mask_file = 0, mask_hdf5 = 0;
    const std::vector<unsigned char> ours = raw_chunk(set, at, &mask_file);
    const std::vector<unsigned char> theirs = raw_chunk(tset, at0, &mask_hdf5);
    EXPECT_EQ(mask_file, mask_hdf5) << name << " run " << r << " epoch " << e;
    EXPECT_EQ(ours, theirs) << name << " run " << r << " epoch " << e << ": " << ours.size() << " vs "
                            << theirs.size() << " bytes";
    ++compared;
  }
  H5Dclose(tset);
  H5Sclose(ss);
  H5Sclose(ms);
  H5Sclose(fs_);
  H5Pclose(dcpl);
  H5Tclose(type);
  H5Dclose(set);
  return compared;
}

// Every chunk of the dataset `name` of `cell`, chunked along its first axis ([E] or [E, W]: the
// statistics; [N]: the innovations table), against the chunks HDF5 writes for the same values in
// a twin dataset (same type, creation properties and extent). Returns the number of chunks compared.
int compare_epoch_chunks(hid_t cell, std::size_t cell_index, hid_t scratch, const std::string& name) {
  const hid_t set = H5Dopen2(cell, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(set, 0) << name;
  const hid_t type = H5Dget_type(set);
  const hid_t dcpl = H5Dget_create_plist(set);
  const std::vector<hsize_t> dims = extent(set);
  hsize_t chunk[H5S_MAX_RANK] = {};
  H5Pget_chunk(dcpl, H5S_MAX_RANK, chunk);
  hsize_t n = 1;
  for (hsize_t c : dims) n *= c;
  std::vector<unsigned char> values(n * H5Tget_size(type));
  EXPECT_GE(H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  std::vector<hsize_t> max = dims;
  max[0] = H5S_UNLIMITED;
  const hid_t ss = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data());
  std::string twin = name + "_" + std::to_string(cell_index);
  std::replace(twin.begin(), twin.end(), '/', '_');
  const hid_t tset = H5Dcreate2(scratch, twin.c_str(), type, ss, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  EXPECT_GE(H5Dwrite(tset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dflush(tset);
  int compared = 0;
  for (hsize_t e = 0; e < dims[0]; e += chunk[0]) {
    std::vector<hsize_t> at(dims.size(), 0);
    at[0] = e;
    std::uint32_t mask_file = 0, mask_hdf5 = 0;
    const std::vector<unsigned char> ours = raw_chunk(set, at, &mask_file);
    const std::vector<unsigned char> theirs = raw_chunk(tset, at, &mask_hdf5);
    EXPECT_EQ(mask_file, mask_hdf5) << name << " epoch " << e;
    EXPECT_EQ(ours, theirs) << name << " epoch " << e << ": " << ours.size() << " vs " << theirs.size() << " bytes";
    ++compared;
  }
  H5Dclose(tset);
  H5Sclose(ss);
  H5Pclose(dcpl);
  H5Tclose(type);
  H5Dclose(set);
  return compared;
}

// Every chunk of each cell's innovations table ([N] records appended run after run, so chunks
// span runs) against the chunks HDF5 writes for the same N records in a twin dataset (same type,
// creation properties and extent). Returns the number of chunks compared.
int compare_innovation_chunks(const std::string& path, const std::string& scratch_path, std::size_t cells) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  const hid_t scratch = H5Fcreate(scratch_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(scratch, 0);
  int compared = 0;
  for (std::size_t k = 0; k < cells; ++k) {
    const hid_t cell = H5Gopen2(f, ("cells/cell_000" + std::to_string(k)).c_str(), H5P_DEFAULT);
    EXPECT_GE(cell, 0) << "cell " << k;
    compared += compare_epoch_chunks(cell, k, scratch, "innovations");
    H5Gclose(cell);
  }
  H5Fclose(scratch);
  H5Fclose(f);
  return compared;
}

TEST(WriterChunks, EveryHistoryChunkIsTheOneHdf5Writes) {
  test::TestDir dir("navmc_writer_chunks");
  const Campaign c = ci_tiny();  // full store, full covariance, innovations, a showcase run
  RunOptions o;
  o.output_path = dir.file("tiny.h5");
  o.threads = 2;
  const CampaignOutcome out = run_campaign(c, o);
  ASSERT_TRUE(out.complete);

  const hid_t f = H5Fopen(o.output_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::string scratch_path = dir.file("twin.h5");
  const hid_t scratch = H5Fcreate(scratch_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(scratch, 0);
  const std::vector<std::string> histories = {
      "error",       "sigma",         "covariance",       "nees",          "nees_block",
      "nis",         "nis_dof",       "n_satellites",     "n_rejected",    "events",
      "pos_error_ned", "vel_error_ned", "att_error_rpy_deg", "innovation_offset", "innovation_count",
      "truth_states", "estimate_states"};
  const std::vector<std::string> statistics = {
      "stats/count",         "stats/error_mean",     "stats/error_rms",      "stats/error_std",
      "stats/variance_mean", "stats/nees_mean",      "stats/nees_block_mean", "stats/nis_mean",
      "stats/nis_sum",       "stats/nis_dof_sum",    "stats/ned_error_mean", "stats/ned_error_rms",
      "stats/ned_error_std", "stats/horizontal_error_rms"};
  int compared = 0, datasets = 0, stats_compared = 0;
  for (std::size_t k = 0; k < c.cells.size(); ++k) {
    const std::string group = "cells/cell_000" + std::to_string(k);
    const hid_t cell = H5Gopen2(f, group.c_str(), H5P_DEFAULT);
    ASSERT_GE(cell, 0) << group;
    for (const std::string& name : histories) {
      ASSERT_GT(H5Lexists(cell, name.c_str(), H5P_DEFAULT), 0) << group << "/" << name;
      ++datasets;
      const hid_t set = H5Dopen2(cell, name.c_str(), H5P_DEFAULT);
      const hsize_t runs = extent(set)[0];
      H5Dclose(set);
      for (hsize_t r = 0; r < runs; ++r) compared += compare_run_chunks(cell, k, scratch, name, r);
    }
    // The statistics, encoded by the writer at the end of the cell (the compressed ones) or
    // written by HDF5 (the others: compared all the same).
    for (const std::string& name : statistics) {
      ASSERT_GT(H5Lexists(cell, name.c_str(), H5P_DEFAULT), 0) << group << "/" << name;
      stats_compared += compare_epoch_chunks(cell, k, scratch, name);
    }
    H5Gclose(cell);
  }
  H5Fclose(scratch);
  H5Fclose(f);
  // 4 cells x (15 histories x 4 runs + 2 showcase histories x 1 run), at least one chunk each.
  EXPECT_EQ(datasets, 4 * 17);
  EXPECT_GE(compared, 4 * (15 * 4 + 2));
  EXPECT_GE(stats_compared, 4 * 14);  // 4 cells x 14 statistics, at least one chunk each
  EXPECT_GE(compare_innovation_chunks(o.output_path, dir.file("twin_innovations.h5"), c.cells.size()), 4);
}

// h5stat -S: "Unaccounted space" (bytes that are neither metadata, raw data nor tracked free
// space: what chunks rewritten in a new place leave behind) and "Total space"; nullopt without
// h5stat.
std::optional<std::pair<double, double>> dead_and_total_bytes(const std::string& path) {
  FILE* p = ::popen(("h5stat -S '" + path + "' 2>/dev/null").c_str(), "r");
  if (!p) return std::nullopt;
  double dead = -1.0, total = -1.0;
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    std::sscanf(line, " Unaccounted space: %lf", &dead);
    std::sscanf(line, "Total space: %lf", &total);
  }
  if (::pclose(p) != 0 || dead < 0.0 || total <= 0.0) return std::nullopt;
  return std::make_pair(dead, total);
}

// Runs are committed in groups (every 32 runs of a cell, 2 s, the end of a cell, a stop): with 40
// runs per cell the commit points fall at different places for a straight run, an interrupted
// one (stopped in the middle of the second cell's first group) and its resume, and the
// accumulator slots must still end as a run-by-run commit leaves them, so the files are equal.
TEST(WriterCommitPoints, InterruptedAndResumedEqualsStraight) {
  test::TestDir dir("navmc_writer_commit");
  std::ifstream in(kCi);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("runs = 4"), 8, "runs = 40");
  const Campaign c = parse_campaign_string(text, kCi, fs::path(kCi).parent_path().string());
  ASSERT_EQ(c.cells.size(), 4u);
  RunOptions o;
  o.output_path = dir.file("straight.h5");
  o.threads = 2;
  ASSERT_TRUE(run_campaign(c, o).complete);
  // No dead space: chunks are written once (the histories) or rewritten in place (the
  // uncompressed run rows and accumulator); only the innovations' last chunk and HDF5's own
  // metadata are rewritten elsewhere, at commit points. (Per-run flushes left 7 % here.)
  if (const auto dt = dead_and_total_bytes(o.output_path)) {
    EXPECT_LE(dt->first, 0.02 * dt->second) << dt->first << " dead bytes of " << dt->second;
  } else {
    ADD_FAILURE() << "h5stat (hdf5-tools) not found or failed: the dead-space check needs it";
  }

  RunOptions a = o;
  a.output_path = dir.file("resumed.h5");
  a.threads = 1;
  a.stop_after_runs = 40 + 13;
  const CampaignOutcome first = run_campaign(c, a);
  ASSERT_FALSE(first.complete);
  EXPECT_EQ(first.runs_done_now, 53u);  // a stop commits every run written
  a.stop_after_runs = -1;
  a.resume = true;
  a.threads = 2;
  const CampaignOutcome second = run_campaign(c, a);
  ASSERT_TRUE(second.complete);
  EXPECT_EQ(second.runs_done_before, 53u);
  const auto da = digest_results_file(o.output_path), db = digest_results_file(a.output_path);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) EXPECT_EQ(da[i], db[i]) << da[i].first;
  // 40 runs per cell fill several innovation chunks, each spanning runs (and, in the resumed
  // file, the stop): every one is the chunk HDF5 makes of the same rows.
  EXPECT_GT(compare_innovation_chunks(o.output_path, dir.file("twin_straight.h5"), c.cells.size()), 4 * 2);
  EXPECT_GT(compare_innovation_chunks(a.output_path, dir.file("twin_resumed.h5"), c.cells.size()), 4 * 2);
}

}  // namespace
}  // namespace navmc::mc
