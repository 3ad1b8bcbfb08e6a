#pragma once
/// @file
/// The identity of the navmc build that wrote a results file. The per-run results are a pure
/// function of (campaign text, input files, run index) only for one build: the compiler, its
/// flags and the target instruction set (-march=native, FMA, AVX widths) change the last bits.
/// Every file records it (root attributes build_*, navmc_version, git_revision); `navmc merge`
/// and `navmc run --resume` refuse to combine files of different builds unless asked to, and then
/// the file lists every build in `mixed_builds`.

#include "navmc/montecarlo/h5.hpp"

#include <string>
#include <vector>

namespace navmc::mc {

struct BuildIdentity {
  std::string navmc_version, git_revision, compiler, flags, isa;
  bool native = false;
  /// One line naming every field (the entries of `mixed_builds`).
  std::string summary() const;
  bool operator==(const BuildIdentity&) const = default;
};

/// The build of this program.
BuildIdentity this_build();
/// Write the identity (and an empty `mixed_builds`) as root attributes of `file`.
void write_build_identity(const h5::Id& file, const BuildIdentity& id);
/// Read it; a file without the attributes (written before they existed) reads as "unknown" fields.
BuildIdentity read_build_identity(const h5::Id& file);
/// The file's `mixed_builds` (empty if absent).
std::vector<std::string> read_mixed_builds(const h5::Id& file);
/// `mixed_builds` for a file combining `sources` (their own mixed lists included): empty when
/// they are all one build.
std::vector<std::string> combine_builds(const std::vector<BuildIdentity>& builds,
                                        const std::vector<std::vector<std::string>>& mixed_lists);

}  // namespace navmc::mc
