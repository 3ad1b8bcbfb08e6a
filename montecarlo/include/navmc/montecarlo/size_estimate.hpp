#pragma once
/// @file
/// How large a campaign's results file gets, estimated before anything is written, so a campaign
/// that cannot fit on the output's file system is refused up front instead of failing hours in
/// (issue 14). The dataset sizes come from the schema (results_schema.hpp: every dataset's
/// shape and element type for the cell's runs and record epochs); compression makes the file
/// smaller by a factor that depends on the data, so the estimate is a range:
///
///  - `uncompressed_bytes`: every dataset at its full extent without compression (the innovation
///    rows at kInnovationRowsPerEpoch a record epoch);
///  - `expected_bytes`: with the deflate ratio navmc's files typically reach, plus each cell's
///    metadata (size_estimate.cpp gives the measured figures);
///  - `minimum_bytes`: the least the file can take: no innovation rows, no metadata, and the
///    data compressed ten times better than measured on navmc's files. A campaign is refused only
///    when the free space is below this bound, so a campaign that fits is not refused (unless its
///    data compress ten times better than navmc's: only runs that end at once, all fill values).
///    Uncompressed files of short runs are larger than `uncompressed_bytes`: chunks are padded to
///    their full epoch length.

#include <cstdint>
#include <string>
#include <vector>

namespace navmc::mc {

struct Campaign;

struct SizeEstimate {
  std::uint64_t uncompressed_bytes = 0;
  std::uint64_t expected_bytes = 0;
  std::uint64_t minimum_bytes = 0;
  std::uint64_t record_epochs = 0;  ///< record epochs over all runs of all cells
};

/// Estimate for `campaign`, whose cell i lasts `cell_duration_s[i]` seconds (preflight_campaign()).
SizeEstimate estimate_output_size(const Campaign& campaign, const std::vector<double>& cell_duration_s);

/// "1.23 GB", "456 kB", "12 B" (SI prefixes).
std::string format_bytes(std::uint64_t bytes);

}  // namespace navmc::mc
