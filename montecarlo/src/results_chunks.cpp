// Encoding a run's histories into stored chunks off the serial writer stage (results_chunks.hpp).
#include "results_chunks.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <string_view>

namespace navmc::mc {
namespace {

namespace ds = schema::ds;
using schema::Element;

std::size_t size_of(Element e) {
  switch (e) {
    case Element::kF64:
    case Element::kI64: return 8;
    case Element::kI32:
    case Element::kU32: return 4;
    case Element::kI16: return 2;
    case Element::kI8:
    case Element::kU8: return 1;
    case Element::kReason:
    case Element::kInnovation: break;
  }
  return 0;
}

// n rows of w values f(k, j), as T.
template <typename T, typename F>
std::vector<unsigned char> rows_of(hsize_t n, hsize_t w, F f) {
  std::vector<unsigned char> out(n * w * sizeof(T));
  T* p = reinterpret_cast<T*>(out.data());
  for (hsize_t k = 0; k < n; ++k)
    for (hsize_t j = 0; j < w; ++j) p[k * w + j] = static_cast<T>(f(k, j));
  return out;
}

void check_width(const char* name, hsize_t have, hsize_t want) {
  if (have != want)
    throw std::logic_error(std::string("results writer: dataset ") + name + " has " + std::to_string(want) +
                           " values per epoch, the run " + std::to_string(have));
}

// HDF5's shuffle filter (H5Zshuffle.c): byte b of element i goes to b * n + i.
void shuffle(std::vector<unsigned char>& buf, std::size_t element_size) {
  const std::size_t n = buf.size() / element_size;
  if (element_size <= 1 || n <= 1) return;
  std::vector<unsigned char> out(buf.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < element_size; ++b) out[b * n + i] = buf[i * element_size + b];
  buf.swap(out);
}

// HDF5's deflate filter (H5Zdeflate.c) is compress2 at the dataset's level: the same stream.
std::vector<unsigned char> deflate(const std::vector<unsigned char>& in, int level) {
  uLongf size = compressBound(static_cast<uLong>(in.size()));
  std::vector<unsigned char> out(size);
  if (compress2(out.data(), &size, in.data(), static_cast<uLong>(in.size()), level) != Z_OK)
    throw std::runtime_error("results writer: zlib compress2 failed");
  out.resize(size);
  return out;
}

}  // namespace

bool ChunkPlan::supported(const h5::ChunkLayout& l) {
  if constexpr (std::endian::native != std::endian::little) return false;
  if (!l.little_endian || l.other_filters || l.chunk.size() < 2 || l.chunk.size() != l.dims.size()) return false;
  if (l.chunk[0] != 1) return false;
  for (std::size_t a = 2; a < l.chunk.size(); ++a)
    if (l.chunk[a] != l.dims[a]) return false;
  return true;
}

namespace {
// The plan of chunks whose axis `epoch_axis` runs over epochs and whose later axes are whole.
ChunkPlan plan_over_epochs(const char* name, Element element, const h5::ChunkLayout& l, std::size_t epoch_axis) {
  ChunkPlan p;
  p.name = name;
  p.element = element;
  p.rank = l.chunk.size();
  p.epochs_per_chunk = l.chunk[epoch_axis];
  p.row_elements = 1;
  for (std::size_t a = epoch_axis + 1; a < l.chunk.size(); ++a) p.row_elements *= l.chunk[a];
  p.element_size = l.element_size;
  p.fill = l.fill;
  p.shuffle = l.shuffle;
  p.deflate = l.deflate;
  return p;
}
}  // namespace

ChunkPlan ChunkPlan::from(const char* name, Element element, const h5::ChunkLayout& l) {
  if (size_of(element) != l.element_size)
    throw std::logic_error(std::string("results writer: dataset ") + name + " stores " +
                           std::to_string(l.element_size) + "-byte elements, the schema " +
                           std::to_string(size_of(element)));
  return plan_over_epochs(name, element, l, 1);
}

bool ChunkPlan::matches(const h5::ChunkLayout& l) const {
  if (!supported(l) || l.chunk.size() != rank || l.chunk[1] != epochs_per_chunk) return false;
  hsize_t row = 1;
  for (std::size_t a = 2; a < l.chunk.size(); ++a) row *= l.chunk[a];
  return row == row_elements && l.element_size == element_size && l.fill == fill && l.shuffle == shuffle &&
         l.deflate == deflate;
}

namespace {
const ChunkPlan* find_in(const std::vector<ChunkPlan>& plans, const char* name) {
  for (const ChunkPlan& p : plans)
    if (std::string_view(p.name) == name) return &p;
  return nullptr;
}
}  // namespace

const ChunkPlan* CellChunkPlans::find(const char* name) const { return find_in(plans, name); }

const ChunkPlan* CellChunkPlans::find_stats(const char* name) const { return find_in(stats, name); }

std::optional<ChunkPlan> epoch_chunk_plan(const char* name, Element element, const h5::ChunkLayout& l) {
  if constexpr (std::endian::native != std::endian::little) return std::nullopt;
  if (!l.little_endian || l.other_filters || (!l.shuffle && l.deflate <= 0) || l.chunk.empty() ||
      l.chunk.size() != l.dims.size() || l.element_size != size_of(element))
    return std::nullopt;
  for (std::size_t a = 1; a < l.chunk.size(); ++a)
    if (l.chunk[a] != l.dims[a]) return std::nullopt;
  return plan_over_epochs(name, element, l, 0);
}

std::vector<EncodedChunk> encode_rows(const ChunkPlan& plan, const void* rows, hsize_t n_rows) {
  const std::size_t row_bytes = plan.row_elements * plan.element_size;
  const std::size_t chunk_bytes = plan.epochs_per_chunk * row_bytes;
  std::vector<EncodedChunk> out;
  for (hsize_t e0 = 0; e0 < n_rows; e0 += plan.epochs_per_chunk) {
    const hsize_t n = std::min(plan.epochs_per_chunk, n_rows - e0);
    std::vector<unsigned char> buf(chunk_bytes);
    std::memcpy(buf.data(), static_cast<const unsigned char*>(rows) + e0 * row_bytes, n * row_bytes);
    for (std::size_t b = n * row_bytes; b < chunk_bytes; b += plan.element_size)
      std::memcpy(buf.data() + b, plan.fill.data(), plan.element_size);
    if (plan.shuffle) shuffle(buf, plan.element_size);
    EncodedChunk c;
    c.epoch = e0;
    c.bytes = plan.deflate > 0 ? deflate(buf, plan.deflate) : std::move(buf);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<unsigned char> history_rows(const char* name, const RunResult& run, hsize_t w,
                                        std::int64_t innovation_start) {
  const std::vector<EpochRecord>& rec = run.records;
  const hsize_t n = rec.size();
  const std::string_view s(name);
  const auto at = [&](hsize_t k) -> const EpochRecord& { return rec[k]; };
  if (s == ds::kError || s == ds::kSigma) {
    const bool err = s == ds::kError;
    if (n) check_width(name, static_cast<hsize_t>(at(0).error.size()), w);
    return rows_of<double>(n, w, [&](hsize_t k, hsize_t j) {
      return err ? at(k).error(static_cast<int>(j)) : at(k).sigma(static_cast<int>(j));
    });
  }
  if (s == ds::kCovariance) {
    if (n) check_width(name, static_cast<hsize_t>(run.covariances[0].size()), w);
    const hsize_t side = n ? static_cast<hsize_t>(run.covariances[0].rows()) : 0;
    return rows_of<double>(n, w, [&](hsize_t k, hsize_t j) {
      return run.covariances[k](static_cast<int>(j / side), static_cast<int>(j % side));
    });
  }
  if (s == ds::kNees) return rows_of<double>(n, 1, [&](hsize_t k, hsize_t) { return at(k).nees; });
  if (s == ds::kNis) return rows_of<double>(n, 1, [&](hsize_t k, hsize_t) { return at(k).nis; });
  if (s == ds::kNeesBlock) {
    if (n) check_width(name, static_cast<hsize_t>(at(0).block_nees.size()), w);
    return rows_of<double>(n, w, [&](hsize_t k, hsize_t j) { return at(k).block_nees(static_cast<Eigen::Index>(j)); });
  }
  if (s == ds::kNisDof) return rows_of<std::int16_t>(n, 1, [&](hsize_t k, hsize_t) { return at(k).nis_dof; });
  if (s == ds::kNSatellites)
    return rows_of<std::int16_t>(n, 1, [&](hsize_t k, hsize_t) { return at(k).n_satellites; });
  if (s == ds::kNRejected) return rows_of<std::int16_t>(n, 1, [&](hsize_t k, hsize_t) { return at(k).n_rejected; });
  if (s == ds::kEvents) return rows_of<std::uint32_t>(n, 1, [&](hsize_t k, hsize_t) { return at(k).events; });
  if (s == ds::kPosErrorNed || s == ds::kVelErrorNed || s == ds::kAttErrorRpyDeg || s == ds::kAttErrorNedDeg) {
    check_width(name, 3, w);
    const Eigen::Vector3d EpochRecord::*field = s == ds::kPosErrorNed      ? &EpochRecord::pos_error_ned
                                                : s == ds::kVelErrorNed    ? &EpochRecord::vel_error_ned
                                                : s == ds::kAttErrorRpyDeg ? &EpochRecord::att_error_rpy_deg
                                                                           : &EpochRecord::att_error_ned_deg;
    return rows_of<double>(n, w, [&](hsize_t k, hsize_t j) { return (at(k).*field)(static_cast<int>(j)); });
  }
  if (s == ds::kInnovationCount)
    return rows_of<std::int16_t>(n, 1, [&](hsize_t k, hsize_t) { return at(k).innovations.size(); });
  if (s == ds::kInnovationOffset) {
    std::vector<std::int64_t> start(n);
    std::int64_t next = innovation_start;
    for (hsize_t k = 0; k < n; ++k) {
      start[k] = next;
      next += static_cast<std::int64_t>(at(k).innovations.size());
    }
    return rows_of<std::int64_t>(n, 1, [&](hsize_t k, hsize_t) { return start[k]; });
  }
  if (s == ds::kTruthStates || s == ds::kEstimateStates) {
    check_width(name, kNavComponents, w);
    const bool truth = s == ds::kTruthStates;
    return rows_of<double>(n, w, [&](hsize_t k, hsize_t j) {
      return truth ? at(k).truth_states[j] : at(k).estimate_states[j];
    });
  }
  throw std::logic_error(std::string("results writer: no history rows for dataset ") + name);
}

std::optional<ChunkPlan> innovation_chunk_plan(const h5::ChunkLayout& l) {
  if constexpr (std::endian::native != std::endian::little) return std::nullopt;
  if (!l.little_endian || l.other_filters || l.chunk.size() != 1 || l.dims.size() != 1 ||
      l.element_size != sizeof(schema::InnovationRecord))
    return std::nullopt;
  ChunkPlan p;
  p.name = ds::kInnovations;
  p.element = Element::kInnovation;
  p.rank = 1;
  p.epochs_per_chunk = l.chunk[0];  // rows per chunk
  p.row_elements = 1;
  p.element_size = l.element_size;
  p.fill = l.fill;
  p.shuffle = l.shuffle;
  p.deflate = l.deflate;
  return p;
}

std::vector<schema::InnovationRecord> innovation_rows(const RunResult& run) {
  std::size_t m = 0;
  for (const EpochRecord& e : run.records) m += e.innovations.size();
  std::vector<schema::InnovationRecord> rows;
  rows.reserve(m);
  for (const EpochRecord& e : run.records)
    for (const SatelliteInnovation& s : e.innovations)
      rows.push_back({static_cast<std::int16_t>(s.prn), static_cast<std::uint8_t>(s.kind),
                      static_cast<std::uint8_t>(s.accepted ? 1 : 0), s.normalized});
  return rows;
}

EncodedRun encode_run_histories(const CellChunkPlans& plans, const RunResult& run, bool showcase) {
  EncodedRun out;
  if (run.records.empty()) return out;
  const bool covariance = run.covariances.size() == run.records.size();
  for (const ChunkPlan& p : plans.plans) {
    const std::string_view s(p.name);
    if (s == ds::kInnovationOffset) continue;
    if (s == ds::kCovariance && !covariance) continue;
    if ((s == ds::kTruthStates || s == ds::kEstimateStates) && !showcase) continue;
    const std::vector<unsigned char> rows = history_rows(p.name, run, p.row_elements);
    out.datasets.push_back({p.name, encode_rows(p, rows.data(), run.records.size())});
  }
  return out;
}

}  // namespace navmc::mc
