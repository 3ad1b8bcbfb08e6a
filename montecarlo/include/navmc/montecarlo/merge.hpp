#pragma once
/// @file
/// `navmc merge -o OUT.h5 IN.h5...`: one campaign file from shard files (`navmc run --shard K/N`)
/// or any files that together hold every run of one campaign exactly once.
///
/// The inputs must agree on every root attribute that describes the campaign (all but the
/// per-file ones, schema::is_per_file_root_attr: campaign and scenario text, seed, runs, store,
/// input digests, ...) and on the build (schema::build_identity_attrs, this program's build
/// included, since merge recomputes the statistics), and cover every (cell, run) exactly once.
/// The output is written by the same writer as `navmc run`, run by run in run order, from runs
/// read back bit for bit, with the statistics accumulated in run order as a single process does:
/// it is the file a single process would have written (digest_results_file equal; timing/host
/// fields aside). Memory is one run plus one cell's run flags per input.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace navmc::mc {

struct MergeOptions {
  std::string output_path;
  std::vector<std::string> inputs;
  bool force = false;               ///< overwrite an existing output
  bool allow_mixed_builds = false;  ///< merge files of different builds (recorded in mixed_builds)
  std::FILE* progress = nullptr;    ///< progress line destination (nullptr: none)
};

struct MergeOutcome {
  std::uint64_t runs = 0;   ///< runs written
  std::size_t cells = 0;
  std::vector<std::string> mixed_builds;  ///< empty unless builds were mixed
};

/// @throws ConfigError (inputs that do not make one campaign: the message names the file and
/// the attribute, or the missing / duplicated runs), std::runtime_error (I/O)
MergeOutcome merge_campaign_files(const MergeOptions& options);

}  // namespace navmc::mc
