#pragma once
/// @file
/// Which (cell, run) pairs of a campaign one results file owns: `navmc run --shard K/N`.
/// The runs are numbered globally in cell-major order, g = cell * R + run, and cut into blocks of
/// `block_runs` consecutive runs; block b belongs to shard (b mod N) + 1. Blocks are dealt out in
/// turn so that every shard gets a share of every cell (cells of different cost stay balanced),
/// and the assignment depends only on (K, N, block_runs, R): any scheduler can start the N shards
/// in any order on any machines. Shard 1 of 1 owns every run (a single-process campaign).

#include <cstdint>
#include <string>

namespace navmc::mc {

struct RunSelection {
  /// Runs per block (fixed, recorded in the file as shard_block_runs).
  static constexpr std::uint32_t kDefaultBlockRuns = 4;
  std::uint32_t index = 1;  ///< K, 1-based (1..count)
  std::uint32_t count = 1;  ///< N >= 1
  std::uint32_t block_runs = kDefaultBlockRuns;

  bool all() const { return count == 1; }
  bool owns(std::uint64_t cell, std::uint32_t run, std::uint32_t runs_per_cell) const {
    return owns_global(cell * runs_per_cell + run);
  }
  bool owns_global(std::uint64_t g) const { return (g / block_runs) % count == index - 1; }
  /// Owned global run numbers below g.
  std::uint64_t owned_below(std::uint64_t g) const;
  /// Owned runs of `cell`.
  std::uint32_t owned_in_cell(std::uint64_t cell, std::uint32_t runs_per_cell) const;
  /// Position of (cell, run) among the owned runs of the cell (= run for shard 1 of 1).
  std::uint32_t ordinal(std::uint64_t cell, std::uint32_t run, std::uint32_t runs_per_cell) const;
  /// "K/N"
  std::string to_string() const;
  /// Parse "K/N" (1 <= K <= N <= 1e6). @throws ConfigError naming `what` and the value
  static RunSelection parse(const std::string& text, const std::string& what = "--shard");
};

}  // namespace navmc::mc
