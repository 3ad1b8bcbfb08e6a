#pragma once
/// @file
/// Is a results file whole? HDF5's superblock records the file's end-of-file address; a file
/// shorter than that was cut (a copy interrupted, a disk that filled, a partial download). HDF5
/// refuses such a file with a terse "truncated file: eof = ..., stored_eof = ..." (and a file cut
/// inside its superblock made navmc's SWMR-first open hang: no answer after 20 s);
/// readers check here first and say what happened and what can be recovered.

#include <cstdint>
#include <optional>
#include <string>

namespace navmc::mc {

/// What the first bytes of a file say about its size (superblock versions 0-3, HDF5 1.10 format
/// specification, "Superblock"; navmc writes version 3).
struct Hdf5Extent {
  std::uint64_t size = 0;           ///< bytes on disk
  /// The HDF5 signature was found (at 0, 512, 1024, ...), or the file is shorter than the
  /// signature and holds its first bytes.
  bool signature = false;
  bool complete_superblock = false; ///< the superblock's fields up to the end-of-file address are there
  int superblock_version = -1;
  std::uint64_t stored_end = 0;     ///< base address + end-of-file address: the bytes the file should have
  bool open_for_writing = false;    ///< status flags (v2/v3): a writer had it open, killed or still running
};

/// @throws nothing; a file that cannot be read gives size 0 and no signature
Hdf5Extent hdf5_extent(const std::string& path);

/// A message saying that `path` is truncated or damaged and what can be recovered, or nullopt
/// when the file is as long as its superblock says (or is not HDF5 at all: the caller's "not an
/// HDF5 file" applies). A file a writer still has open (or was killed in) may legitimately be
/// shorter than its recorded end while the writer's last allocations are unwritten; it is not
/// reported (its completed runs are all on disk, SCHEMA.md "Reading state").
std::optional<std::string> truncation_problem(const std::string& path);

}  // namespace navmc::mc
