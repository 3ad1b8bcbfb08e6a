// Results writer: the cell's named statistics datasets (stats/), written once the cell's last run
// is in. Their chunks are built and deflated by the writer itself, byte for byte as HDF5's
// pipeline would (results_chunks.cpp), in parallel over the chunks (tbb::parallel_for), so that
// the deflate is no longer one serial pass inside the flush; the serial stage only stores them
// (h5::write_chunk). They are stored where the ordinary writes were, before the cell's flush, so
// the commit protocol (and what --resume repairs) is unchanged.
#include "results_writer_impl.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <ctime>
#include <type_traits>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;
constexpr hsize_t kNed = kNedComponents;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One chunk of one statistics dataset, encoded by the parallel loop.
struct StatsChunk {
  const ChunkPlan* plan = nullptr;
  const char* name = nullptr;
  const unsigned char* rows = nullptr;  // the chunk's first row
  hsize_t first = 0, n = 0;             // epochs
  EncodedChunk chunk;
};

}  // namespace

void ResultsWriter::Impl::write_stats(const EnsembleAccumulator& acc) {
  commit_pending(acc);
  const hsize_t E = epochs;
  // Widths of the cell's datasets (its recorded layout). An accumulator that saw no records may
  // still have the base layout: its statistics are all NaN, at the cell's widths.
  const hsize_t kNx = h5::dims(d(ds::kErrorMean))[1], kBlocks = h5::dims(d(ds::kNeesBlockMean))[1];
  const AccLayout cell_layout{static_cast<int>(kNx), static_cast<int>(kBlocks)};
  if (!(acc.layout() == cell_layout) && acc.epochs() > 0)
    throw std::logic_error(fmt::format("results writer: cell {}: accumulator of {} states, {} blocks for datasets of "
                                       "{}, {}", cell, acc.layout().nx, acc.layout().nb, kNx, kBlocks));
  const NamedStatistics st = named_statistics(acc.layout() == cell_layout ? acc : EnsembleAccumulator(cell_layout),
                                              static_cast<std::size_t>(E));
  // Resume repairs a complete cell's statistics before the plans are built: HDF5 writes them
  // then (the same chunks).
  const CellChunkPlans* cp = static_cast<std::size_t>(cell) < plans.size() ? &plans[static_cast<std::size_t>(cell)]
                                                                             : nullptr;
  std::vector<StatsChunk> parts;
  const auto put = [&](const char* name, const auto& v, hsize_t w) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if (v.size() != E * w)
      throw std::logic_error(fmt::format("results writer: {}: {} values for {} epochs of {}", name, v.size(), E, w));
    const ChunkPlan* p = cp ? cp->find_stats(name) : nullptr;
    if (p && p->row_elements == w && p->element_size == sizeof(T)) {
      const auto* rows = reinterpret_cast<const unsigned char*>(v.data());
      for (hsize_t e0 = 0; e0 < E; e0 += p->epochs_per_chunk)
        parts.push_back({p, name, rows + e0 * w * sizeof(T), e0, std::min(p->epochs_per_chunk, E - e0), {}});
    } else if (h5::dims(d(name)).size() == 1) {
      h5::write(d(name), {0}, {E}, v.data());
    } else {
      h5::write(d(name), {0, 0}, {E, w}, v.data());
    }
  };
  put(ds::kCount, st.count, 1);
  put(ds::kErrorMean, st.error_mean, kNx);
  put(ds::kErrorRms, st.error_rms, kNx);
  put(ds::kErrorStd, st.error_std, kNx);
  put(ds::kVarianceMean, st.variance_mean, kNx);
  put(ds::kNeesMean, st.nees_mean, 1);
  put(ds::kNeesBlockMean, st.nees_block_mean, kBlocks);
  put(ds::kNisMean, st.nis_mean, 1);
  put(ds::kNisSum, st.nis_sum, 1);
  put(ds::kNisDofSum, st.nis_dof_sum, 1);
  put(ds::kNedErrorMean, st.ned_mean, kNed);
  put(ds::kNedErrorRms, st.ned_rms, kNed);
  put(ds::kNedErrorStd, st.ned_std, kNed);
  put(ds::kHorizontalErrorRms, st.horizontal_rms, 1);
  // Isolated: a thread waiting here must not pick up another run of the pipeline (it would hold
  // the serial stage for a whole run).
  const double cpu0 = thread_cpu_seconds();
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(std::size_t{0}, parts.size(), [&](std::size_t i) {
      StatsChunk& c = parts[i];
      c.chunk = std::move(encode_rows(*c.plan, c.rows, c.n).at(0));
    });
  });
  stats_encode_cpu_s += thread_cpu_seconds() - cpu0;
  for (const StatsChunk& c : parts) {
    std::vector<hsize_t> at(c.plan->rank, 0);
    at[0] = c.first;
    h5::write_chunk(d(c.name), at, c.chunk.filter_mask, c.chunk.bytes.data(), c.chunk.bytes.size());
  }
  h5::flush(file);
}

}  // namespace navmc::mc
