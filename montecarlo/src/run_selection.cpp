// Shard assignment of (cell, run) pairs (run_selection.hpp).
#include "navmc/montecarlo/run_selection.hpp"

#include "navmc/config/toml_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

namespace navmc::mc {

std::uint64_t RunSelection::owned_below(std::uint64_t g) const {
  const std::uint64_t cycle = static_cast<std::uint64_t>(block_runs) * count;
  const std::uint64_t rem = g % cycle;
  const std::uint64_t first = static_cast<std::uint64_t>(index - 1) * block_runs;
  const std::uint64_t partial = rem <= first ? 0 : std::min<std::uint64_t>(rem - first, block_runs);
  return (g / cycle) * block_runs + partial;
}

std::uint32_t RunSelection::owned_in_cell(std::uint64_t cell, std::uint32_t runs_per_cell) const {
  return static_cast<std::uint32_t>(owned_below((cell + 1) * runs_per_cell) - owned_below(cell * runs_per_cell));
}

std::uint32_t RunSelection::ordinal(std::uint64_t cell, std::uint32_t run, std::uint32_t runs_per_cell) const {
  return static_cast<std::uint32_t>(owned_below(cell * runs_per_cell + run) - owned_below(cell * runs_per_cell));
}

std::string RunSelection::to_string() const { return fmt::format("{}/{}", index, count); }

RunSelection RunSelection::parse(const std::string& text, const std::string& what) {
  const auto bad = [&] {
    return ConfigError(fmt::format("{} {}: expected K/N with 1 <= K <= N (shard K of N), e.g. 2/8", what, text));
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad();
  RunSelection s;
  const char* b = text.data();
  const char* e = text.data() + text.size();
  auto r1 = std::from_chars(b, b + slash, s.index);
  auto r2 = std::from_chars(b + slash + 1, e, s.count);
  if (r1.ec != std::errc() || r1.ptr != b + slash || r2.ec != std::errc() || r2.ptr != e) throw bad();
  if (s.count < 1 || s.index < 1 || s.index > s.count || s.count > 1000000) throw bad();
  return s;
}

}  // namespace navmc::mc
