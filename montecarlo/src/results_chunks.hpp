#pragma once
// A run's per-epoch histories encoded as the file stores them (results_chunks.cpp): built by the
// campaign's parallel stage, so that the serial writer stage only stores finished chunks
// (h5::write_chunk). Private to the montecarlo library.

#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_schema.hpp"
#include "navmc/run/run_record.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace navmc::mc {

/// How one per-run history dataset ([R, E, ...], one run per chunk) stores a chunk: taken from
/// the dataset in the file (h5::chunk_layout), never from the schema's widths, so that any state
/// dimension a cell has is encoded as its datasets were created.
struct ChunkPlan {
  const char* name = nullptr;         ///< dataset (schema::ds)
  schema::Element element{};          ///< in-memory element type of its rows
  hsize_t rank = 0;                   ///< of the dataset
  hsize_t epochs_per_chunk = 0;       ///< chunk length along the epoch axis
  hsize_t row_elements = 0;           ///< elements of one epoch (product of the inner axes)
  std::size_t element_size = 0;       ///< bytes
  std::vector<unsigned char> fill;    ///< one element
  bool shuffle = false;
  int deflate = 0;
  /// Whether a chunk layout can be encoded here: [1, epochs_per_chunk, inner axes whole],
  /// little-endian on a little-endian host, no filters but shuffle + deflate.
  static bool supported(const h5::ChunkLayout& l);
  static ChunkPlan from(const char* name, schema::Element element, const h5::ChunkLayout& l);
  /// Whether a dataset of layout `l` stores this plan's chunks byte for byte alike.
  bool matches(const h5::ChunkLayout& l) const;
};

/// The per-run history datasets a cell's plans cover (those of its datasets the encoder can
/// build; the writer stores the rest through ordinary writes).
struct CellChunkPlans {
  std::vector<ChunkPlan> plans;
  const ChunkPlan* find(const char* name) const;
  bool innovation_table = false;  ///< the cell stores the innovations table
  /// How its chunks are stored when the encoder can build them (rank 1, 1 x InnovationRecord
  /// per element, shuffle + deflate only); else absent and the table goes through H5Dwrite.
  std::optional<ChunkPlan> innovations;
  /// The compressed epoch-indexed datasets (stats/, [E] or [E, W], chunked along E) the writer
  /// encodes itself at the end of the cell (results_stats.cpp).
  std::vector<ChunkPlan> stats;
  const ChunkPlan* find_stats(const char* name) const;
};

/// One stored chunk of a run: its first epoch, the filter mask and the filtered bytes.
struct EncodedChunk {
  hsize_t epoch = 0;
  std::uint32_t filter_mask = 0;
  std::vector<unsigned char> bytes;
};
struct EncodedDataset {
  const char* name = nullptr;
  std::vector<EncodedChunk> chunks;
};
/// A run's histories, ready to store (empty `datasets` when the run has no records).
struct EncodedRun {
  int cell = -1;
  std::vector<EncodedDataset> datasets;
  /// A chunk plan for an epoch-indexed dataset `name` ([E] or [E, W], chunked along E with the
/// inner axes whole) if it is compressed and the encoder reproduces its layout `l`; an
/// uncompressed one needs no encoding (HDF5 writes it as it is).
std::optional<ChunkPlan> epoch_chunk_plan(const char* name, schema::Element element, const h5::ChunkLayout& l);

/// The run's rows of the innovations table in the stored form (when the cell has the table):
  /// where they go depends on the runs before it, so the serial stage places (and chunks) them.
  bool has_innovations = false;
  std::vector<schema::InnovationRecord> innovations;
};

/// A chunk plan for the innovations table ([N] of InnovationRecord, chunked along N) if the
/// encoder reproduces its layout `l`.
std::optional<ChunkPlan> innovation_chunk_plan(const h5::ChunkLayout& l);

/// A chunk plan for an epoch-indexed dataset `name` ([E] or [E, W], chunked along E with the
/// inner axes whole) if it is compressed and the encoder reproduces its layout `l`; an
/// uncompressed one needs no encoding (HDF5 writes it as it is).
std::optional<ChunkPlan> epoch_chunk_plan(const char* name, schema::Element element, const h5::ChunkLayout& l);

/// The run's rows of the innovations table, epoch by epoch, in the stored form.
std::vector<schema::InnovationRecord> innovation_rows(const RunResult& run);

/// Chunks of `n_rows` epochs of `rows` (row-major, in the plan's element type and size): each
/// chunk full-size, the part past the last row at the fill value, then shuffled and deflated as
/// HDF5's own pipeline does (a plain zlib stream at the dataset's level), so that the ordinary
/// H5Dread decodes it. Thread-safe (no HDF5 calls).
std::vector<EncodedChunk> encode_rows(const ChunkPlan& plan, const void* rows, hsize_t n_rows);

/// Every planned history of `run` (those in `plans`, the innovation offsets excepted: they depend
/// on the rows committed before the run); `showcase` whether the run is one of the first K.
/// Thread-safe.
EncodedRun encode_run_histories(const CellChunkPlans& plans, const RunResult& run, bool showcase);

/// The rows of history `name` of `run` in its element type (row-major, `row_elements` per
/// epoch): the one gathering used by both the encoder and the ordinary writes. `innovation_start`
/// is the run's first row in `innovations` (for innovation_offset only).
std::vector<unsigned char> history_rows(const char* name, const RunResult& run, hsize_t row_elements,
                                        std::int64_t innovation_start = 0);

}  // namespace navmc::mc
