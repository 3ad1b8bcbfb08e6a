#pragma once
/// @file
/// Thin RAII layer over the HDF5 C API: the only code in navmc's libraries and program that
/// calls H5* functions (montecarlo/src/h5*.cpp). The results writer, its digest and the analysis
/// reader use it; element types are named by h5::Type or deduced from the C++ type, so callers
/// never touch HDF5 type identifiers. (The tests fabricate and inspect files with the C API
/// directly, on purpose: an independent check of what this layer writes.)
///
/// Every failure throws std::runtime_error naming the operation and object, with the innermost
/// HDF5 error message; HDF5's own automatic error printing is silenced while these functions
/// run (QuietErrors), so a failure is reported once, by our message.
///
/// Thread use: calls must not run concurrently (the campaign writer is one serial pipeline stage).

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace navmc::mc::h5 {

/// Owns one HDF5 identifier (file, group, dataset, dataspace, datatype, property list, attribute).
class Id {
 public:
  Id() = default;
  explicit Id(hid_t id) : id_(id) {}
  ~Id() { reset(); }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Close now; returns false if HDF5 reported an error while closing.
  bool reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Silences HDF5's automatic error stack printing for its lifetime (restores the previous handler).
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Innermost message of the current HDF5 error stack ("" if empty).
std::string last_error();
/// Throw std::runtime_error("HDF5: <what>: <last_error()>").
[[noreturn]] void fail(const std::string& what);

// ---- element types ----
/// Numeric element types: stored as the little-endian standard type, read and written from the
/// native C++ type of the same name.
enum class Type { kF64, kF32, kI64, kI32, kI16, kI8, kU64, kU32, kU16, kU8 };
/// The Type of a C++ arithmetic type (compile error for others).
template <typename T>
constexpr Type type_of() {
  if constexpr (std::is_same_v<T, double>) return Type::kF64;
  else if constexpr (std::is_same_v<T, float>) return Type::kF32;
  else if constexpr (std::is_same_v<T, std::int64_t>) return Type::kI64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return Type::kI32;
  else if constexpr (std::is_same_v<T, std::int16_t>) return Type::kI16;
  else if constexpr (std::is_same_v<T, std::int8_t>) return Type::kI8;
  else if constexpr (std::is_same_v<T, std::uint64_t>) return Type::kU64;
  else if constexpr (std::is_same_v<T, std::uint32_t>) return Type::kU32;
  else if constexpr (std::is_same_v<T, std::uint16_t>) return Type::kU16;
  else {
    static_assert(std::is_same_v<T, std::uint8_t>, "no HDF5 element type for this C++ type");
    return Type::kU8;
  }
}
/// Class of a stored type, for validating what a file holds.
enum class TypeClass { kInteger, kFloat, kString, kCompound, kOther };
const char* to_string(TypeClass c);

/// One member of a compound type.
struct CompoundField {
  const char* name;
  std::size_t offset;  ///< byte offset in the record
  Type type;
};
/// Compound type of `size` bytes: with the standard little-endian member types (the stored
/// form) or the native ones (the in-memory form of the same record).
Id compound_type(std::size_t size, const std::vector<CompoundField>& fields, bool stored_form);
/// Fixed-length (NUL-padded) string type of `size` bytes.
Id fixed_string_type(std::size_t size);

// ---- files ----
/// Thrown by create_file/open_file when HDF5's file lock is held by another process (a
/// writer, or a reader that opened the file outside SWMR mode).
class FileLockedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Whether `path` is an HDF5 file (false for a missing or unreadable file).
bool is_hdf5(const std::string& path);
/// Create (truncate) a file in the latest file format (needed for SWMR).
Id create_file(const std::string& path);
/// Open an existing file. `swmr_write` opens for single-writer/multiple-reader appends;
/// `clear_status_flags` clears the "open for writing" marks a killed writer leaves in the
/// superblock (what `h5clear -s` does), so the file can be reopened for writing.
Id open_file(const std::string& path, bool write, bool swmr_write = false,
             bool swmr_read = false, bool clear_status_flags = false);
/// Open read-only for any reader: SWMR-read first (a file being written, or left by a killed
/// writer, opens only so), then a plain read-only open (a file not in the SWMR format).
Id open_file_for_reading(const std::string& path);
/// Switch a file opened (or created) for writing to SWMR appends on the same handle: unlike a
/// close and reopen, no other process can take the file's lock in between.
void start_swmr_write(const Id& file);
void flush(const Id& file);
/// Move the end-of-allocation to the end of the file (what `h5clear --increment` does).
void increment_filesize(const Id& file, const std::string& path);
/// Version of the HDF5 library in use, "major.minor.release".
std::string library_version();

// ---- groups and objects ----
Id create_group(const Id& loc, const std::string& name);
Id open_group(const Id& loc, const std::string& name);
/// Whether the link `path` (may contain '/') exists below `loc`; false if any part is missing.
bool exists(const Id& loc, const std::string& path);
/// Names of the links of a group, in name order.
std::vector<std::string> member_names(const Id& group);
struct ObjectEntry {
  std::string path;  ///< relative to the file root: "." for the root, "cells/cell_0000", ...
  bool is_dataset = false;
};
/// Every object of a file (groups, datasets, named types), the root first.
std::vector<ObjectEntry> list_objects(const Id& file);
Id open_object(const Id& loc, const std::string& path);

// ---- attributes (scalar or 1-D) ----
void write_attr(const Id& loc, const std::string& name, const std::string& value);
void write_attr(const Id& loc, const std::string& name, const char* value);
void write_attr(const Id& loc, const std::string& name, const std::vector<std::string>& values);
void write_attr(const Id& loc, const std::string& name, double value);
void write_attr(const Id& loc, const std::string& name, const std::vector<double>& values);
void write_attr(const Id& loc, const std::string& name, std::int64_t value);
void write_attr(const Id& loc, const std::string& name, const std::vector<std::int64_t>& values);
void write_attr_u64(const Id& loc, const std::string& name, std::uint64_t value);
bool has_attr(const Id& loc, const std::string& name);
/// Copy attribute `name` of `from` to `to` (replacing one of that name) in its stored type and
/// shape, bytes unchanged.
void copy_attr(const Id& from, const Id& to, const std::string& name);
/// Names of the attributes of an object, in name order.
std::vector<std::string> attr_names(const Id& loc);
struct AttrInfo {
  TypeClass type_class = TypeClass::kOther;
  std::uint64_t elements = 0;  ///< number of values (1 for a scalar)
  int rank = 0;                ///< 0 scalar, 1 array, ...
};
AttrInfo attr_info(const Id& loc, const std::string& name);
/// Readers convert to the C++ type (any stored numeric type to double / int64; fixed or
/// variable-length strings). The single-value forms fail unless the attribute has exactly one
/// value.
std::string read_attr_string(const Id& loc, const std::string& name);
std::vector<std::string> read_attr_strings(const Id& loc, const std::string& name);
double read_attr_double(const Id& loc, const std::string& name);
std::vector<double> read_attr_doubles(const Id& loc, const std::string& name);
std::int64_t read_attr_int(const Id& loc, const std::string& name);
std::vector<std::int64_t> read_attr_ints(const Id& loc, const std::string& name);
std::uint64_t read_attr_u64(const Id& loc, const std::string& name);

// ---- datasets ----
struct DatasetSpec {
  Type type = Type::kF64;              ///< stored element type (little-endian standard type)
  const Id* custom_type = nullptr;     ///< stored type instead of `type` (compound, fixed string)
  std::vector<hsize_t> dims;           ///< initial extent
  std::vector<hsize_t> max_dims;       ///< kUnlimited for extendible axes (empty = dims)
  std::vector<hsize_t> chunk;          ///< chunk shape (required)
  int deflate = 0;                     ///< 0 = no compression; shuffle is added with deflate
  /// Fill value, converted to the stored type (none: the library's fill, zero bytes).
  std::variant<std::monostate, double, std::int64_t> fill;
};
inline constexpr hsize_t kUnlimited = H5S_UNLIMITED;
Id create_dataset(const Id& loc, const std::string& name, const DatasetSpec& spec);
Id open_dataset(const Id& loc, const std::string& name);
std::vector<hsize_t> dims(const Id& dataset);
TypeClass type_class(const Id& dataset);
/// Chunk shape of a chunked dataset (empty for another layout).
std::vector<hsize_t> chunk_shape(const Id& dataset);
/// Bytes per element of the stored type.
std::size_t element_size(const Id& dataset);
/// Grow (never shrink) axis `axis` of `dataset` to at least `size`.
void grow(const Id& dataset, int axis, hsize_t size);
/// Set the full extent (may shrink an extendible axis).
void set_extent(const Id& dataset, const std::vector<hsize_t>& extent);
/// Write / read the hyperslab start/count from / into contiguous memory of element type
/// `mem_type`, or of the type `mem_type_id` (compound records, fixed strings).
void write(const Id& dataset, Type mem_type, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data);
void write(const Id& dataset, const Id& mem_type_id, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data);
void read(const Id& dataset, Type mem_type, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data);
void read(const Id& dataset, const Id& mem_type_id, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data);
template <typename T>
void write(const Id& dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
           const T* data) {
  write(dataset, type_of<T>(), start, count, data);
}
template <typename T>
void read(const Id& dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
          T* data) {
  read(dataset, type_of<T>(), start, count, data);
}
/// Read a whole dataset of doubles / int64 (converted by HDF5).
std::vector<double> read_all_double(const Id& dataset);
std::vector<std::int64_t> read_all_int(const Id& dataset);

// ---- chunks as stored (h5_chunks.cpp) ----
/// How a chunked dataset stores its chunks: what an encoder needs to build them itself.
struct ChunkLayout {
  std::vector<hsize_t> dims;        ///< current extent
  std::vector<hsize_t> chunk;       ///< chunk shape
  std::size_t element_size = 0;     ///< bytes per element of the stored type
  bool little_endian = false;       ///< stored type is little-endian (or single-byte / compound of those)
  std::vector<unsigned char> fill;  ///< fill value of one element in the stored type
  bool shuffle = false;             ///< pipeline: shuffle (element size) ...
  int deflate = 0;                  ///< ... then deflate at this level (0: none)
  bool other_filters = false;       ///< any filter besides shuffle/deflate (no direct writes)
};
/// @throws std::runtime_error for a dataset that is not chunked
ChunkLayout chunk_layout(const Id& dataset);
/// Store one chunk as given: `bytes` is the chunk after the dataset's filter pipeline
/// (`filter_mask` bit i set = filter i skipped), `offset` its first element (a multiple of the
/// chunk shape, inside the current extent). Bypasses the chunk cache and the type conversion.
void write_chunk(const Id& dataset, const std::vector<hsize_t>& offset, std::uint32_t filter_mask,
                 const void* bytes, std::size_t size);
/// One stored chunk: its offset, filter mask and bytes as in the file (still filtered).
struct StoredChunk {
  std::vector<hsize_t> offset;
  std::uint32_t filter_mask = 0;
  std::vector<unsigned char> bytes;
};
/// The stored chunk at `offset` (its first element), or false when it is not allocated.
bool read_chunk_at(const Id& dataset, const std::vector<hsize_t>& offset, StoredChunk& out);

// ---- raw contents (for digests) ----
/// The stored bytes of an attribute or dataset in its own file type (no conversion), with the
/// type's HDF5 class number and size and the extent; variable-length strings by content.
struct RawContent {
  int type_class = 0;            ///< H5T_class_t value
  std::size_t type_size = 0;     ///< bytes per element of the stored type
  std::vector<hsize_t> extent;   ///< empty for a scalar
  bool variable_strings = false; ///< `strings` holds the values, `bytes` is empty
  std::vector<std::string> strings;
  std::vector<unsigned char> bytes;
};
RawContent read_attr_raw(const Id& loc, const std::string& name);
RawContent read_dataset_raw(const Id& dataset);

}  // namespace navmc::mc::h5
