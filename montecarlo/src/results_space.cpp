// Results writer: a run is committed only when the output's file system has room for it. HDF5
// does not recover from a write that fails for lack of space (the file is left with metadata it
// could not flush, and the library crashes at exit), so the writer checks before each run that
// the free space (measured once per commit point, less the bounds of the runs written since)
// covers an upper bound of what the run allocates, and stops cleanly before the disk is full: every completed run stays in a valid file that --resume continues once space is freed.
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <sys/statvfs.h>

#include <filesystem>

namespace navmc::mc {
namespace {

using schema::Shape;

// Object headers, B-tree nodes and the session-end attributes close() writes.
constexpr std::uint64_t kMetadataMargin = 256 * 1024;

}  // namespace

std::uint64_t free_bytes(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return UINT64_MAX;  // unknown: let the write report it
  return static_cast<std::uint64_t>(st.f_bavail) * st.f_frsize;
}

std::uint64_t ResultsWriter::Impl::run_bytes_bound(const RunResult& run) {
  if (space_chunks_cell != cell) {
    // Chunk geometry of the open cell's datasets, queried once per cell (the serial stage calls
    // this for every run).
    space_chunks.clear();
    for (const auto& [name, id] : ds) {
      const std::vector<hsize_t> c = h5::chunk_shape(id);
      if (c.empty()) continue;
      std::uint64_t bytes = h5::element_size(id);
      for (hsize_t x : c) bytes *= x;
      space_chunks.push_back({schema::dataset(name).shape, bytes, c});
    }
    space_chunks_cell = cell;
  }
  const auto chunks = [](const SpaceChunk& sc, int axis, hsize_t extent) -> std::uint64_t {
    const hsize_t per = sc.shape[static_cast<std::size_t>(axis)];
    return sc.bytes * ((std::max<hsize_t>(extent, 1) + per - 1) / per);
  };
  const hsize_t n = run.records.size();
  const bool first_in_cell = space_cell != cell;
  std::uint64_t total = kMetadataMargin;
  for (const SpaceChunk& sc : space_chunks) {
    switch (sc.dataset_shape) {
      case Shape::kRunEpoch:
      case Shape::kRunEpochW:
      case Shape::kRunEpochCov: total += chunks(sc, 1, n); break;
      case Shape::kShowcase:
        if (run.run_index < showcase_runs()) total += chunks(sc, 1, n);
        break;
      case Shape::kInnovations: {
        std::uint64_t rows = 0;
        for (const EpochRecord& e : run.records) rows += e.innovations.size();
        total += chunks(sc, 0, rows) + sc.bytes;
        break;
      }
      // Allocated once per cell (the statistics again when a cell's are rewritten at its end).
      case Shape::kEpoch:
      case Shape::kEpochW:
        if (first_in_cell) total += 2 * chunks(sc, 0, std::max<hsize_t>(n, epochs));
        break;
      case Shape::kSlots:
        if (first_in_cell) total += 2 * chunks(sc, 1, std::max<hsize_t>(n, epochs));
        break;
      case Shape::kRun:
      case Shape::kRunKind:
      case Shape::kRunKindLag:
      case Shape::kSlotIndex:
        if (first_in_cell) total += sc.bytes;
        break;
    }
  }
  return total;
}

void ResultsWriter::Impl::check_space(const RunResult& run) {
  const std::uint64_t need = run_bytes_bound(run);
  // The file system is asked once per commit point (the first run after one), and when the
  // bounds taken off since would not leave room for this run: in between, the runs written
  // allocate at most their bounds, so what was free less those bounds is still free.
  if (pending.empty() || space_budget < need) space_budget = free_bytes(path);
  const std::uint64_t have = space_budget;
  if (have < need)
    throw NoSpaceError(fmt::format("no space left on device writing {} ({} kB free, the next run may need up to "
                                   "{} kB)",
                                   path, have / 1024, need / 1024));
  space_budget -= need;
  space_cell = cell;
}

void ResultsWriter::check_space(int cell, const RunResult& run) {
  impl_->open_cell(cell);
  impl_->check_space(run);
}

}  // namespace navmc::mc
