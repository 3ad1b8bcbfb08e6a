#pragma once
/// @file
/// Thin RAII layer over the HDF5 C API: the only code in navmc that calls H5* functions
/// (results_file.cpp and results_digest.cpp use it). Every failure throws std::runtime_error
/// naming the operation and object, with the innermost HDF5 error message; HDF5's own
/// automatic error printing is silenced while these functions run.
///
/// Thread use: calls must not run concurrently (the campaign writer is one serial pipeline stage).

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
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
/// Throws via fail(what) when `status` < 0; returns status.
inline herr_t check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
  return status;
}
/// Throws via fail(what) when `id` < 0; returns an owning Id.
Id own(hid_t id, const std::string& what);

// ---- files ----
/// Thrown by create_file/open_file when HDF5's file lock is held by another process (a
/// writer, or a reader that opened the file outside SWMR mode).
class FileLockedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Create (truncate) a file in the latest file format (needed for SWMR).
Id create_file(const std::string& path);
/// Open an existing file. `swmr_write` opens for single-writer/multiple-reader appends;
/// `clear_status_flags` clears the "open for writing" marks a killed writer leaves in the
/// superblock (what `h5clear -s` does), so the file can be reopened for writing.
Id open_file(const std::string& path, bool write, bool swmr_write = false,
             bool swmr_read = false, bool clear_status_flags = false);
/// Switch a file opened (or created) for writing to SWMR appends on the same handle: unlike a
/// close and reopen, no other process can take the file's lock in between.
void start_swmr_write(const Id& file);
void flush(const Id& file);

// ---- groups ----
Id create_group(const Id& loc, const std::string& name);
Id open_group(const Id& loc, const std::string& name);
bool exists(const Id& loc, const std::string& name);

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
std::string read_attr_string(const Id& loc, const std::string& name);
std::vector<std::string> read_attr_strings(const Id& loc, const std::string& name);
double read_attr_double(const Id& loc, const std::string& name);
std::int64_t read_attr_int(const Id& loc, const std::string& name);
std::uint64_t read_attr_u64(const Id& loc, const std::string& name);

// ---- datasets ----
struct DatasetSpec {
  hid_t file_type = H5T_IEEE_F64LE;  ///< stored type (little-endian standard types)
  std::vector<hsize_t> dims;          ///< initial extent
  std::vector<hsize_t> max_dims;      ///< H5S_UNLIMITED for extendible axes (empty = dims)
  std::vector<hsize_t> chunk;         ///< chunk shape (required)
  int deflate = 0;                    ///< 0 = no compression; shuffle is added with deflate
  hid_t fill_type = -1;               ///< memory type of *fill (-1: library default fill 0)
  const void* fill = nullptr;
};
Id create_dataset(const Id& loc, const std::string& name, const DatasetSpec& spec);
Id open_dataset(const Id& loc, const std::string& name);
std::vector<hsize_t> dims(const Id& dataset);
/// Grow (never shrink) axis `axis` of `dataset` to at least `size`.
void grow(const Id& dataset, int axis, hsize_t size);
/// Set the full extent (may shrink an extendible axis).
void set_extent(const Id& dataset, const std::vector<hsize_t>& extent);
/// Write the hyperslab start/count from contiguous memory of type `mem_type`.
void write(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data);
/// Read the hyperslab start/count into contiguous memory of type `mem_type`.
void read(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data);
/// Read a whole dataset of doubles / int64 (converted by HDF5).
std::vector<double> read_all_double(const Id& dataset);
std::vector<std::int64_t> read_all_int(const Id& dataset);

/// Fixed-length (NUL-padded) string type of `size` bytes.
Id fixed_string_type(std::size_t size);

}  // namespace navmc::mc::h5
