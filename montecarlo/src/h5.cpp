#include "navmc/montecarlo/h5.hpp"

#include <stdexcept>

namespace navmc::mc::h5 {

bool Id::reset() {
  if (id_ < 0) return true;
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  herr_t status = 0;
  switch (H5Iget_type(id)) {
    case H5I_FILE: status = H5Fclose(id); break;
    case H5I_GROUP: status = H5Gclose(id); break;
    case H5I_DATASET: status = H5Dclose(id); break;
    case H5I_DATASPACE: status = H5Sclose(id); break;
    case H5I_DATATYPE: status = H5Tclose(id); break;
    case H5I_ATTR: status = H5Aclose(id); break;
    case H5I_GENPROP_LST: status = H5Pclose(id); break;
    default: status = H5Idec_ref(id); break;
  }
  return status >= 0;
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

namespace {

herr_t walk_cb(unsigned n, const H5E_error2_t* err, void* client) {
  auto* out = static_cast<std::string*>(client);
  // The innermost (n == 0) entry says what failed in the library's terms; keep the first
  // description, which is the most specific.
  if (n == 0 && err->desc) *out = err->desc;
  return 0;
}

Id simple_space(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& max_dims = {}) {
  return own(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                              max_dims.empty() ? nullptr : max_dims.data()),
             "create dataspace");
}

Id vl_string_type() {
  Id t = own(H5Tcopy(H5T_C_S1), "copy string type");
  check(H5Tset_size(t.get(), H5T_VARIABLE), "set string size");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "set string charset");
  return t;
}

Id replace_attr(const Id& loc, const std::string& name, hid_t type, hid_t space) {
  if (H5Aexists(loc.get(), name.c_str()) > 0)
    check(H5Adelete(loc.get(), name.c_str()), "delete attribute " + name);
  return own(H5Acreate2(loc.get(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
             "create attribute " + name);
}

template <typename T>
void write_numeric_attr(const Id& loc, const std::string& name, hid_t file_type, hid_t mem_type,
                        const T* values, hsize_t n, bool scalar) {
  QuietErrors q;
  Id space = scalar ? own(H5Screate(H5S_SCALAR), "create scalar space") : simple_space({n});
  Id a = replace_attr(loc, name, file_type, space.get());
  if (n == 0) return;  // an empty 1-D attribute has nothing to write
  check(H5Awrite(a.get(), mem_type, values), "write attribute " + name);
}

Id open_attr(const Id& loc, const std::string& name) {
  return own(H5Aopen(loc.get(), name.c_str(), H5P_DEFAULT), "open attribute " + name);
}

hsize_t attr_size(const Id& a) {
  Id space = own(H5Aget_space(a.get()), "attribute space");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  return n < 0 ? 0 : static_cast<hsize_t>(n);
}

Id selection(const Id& dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count) {
  Id fs = own(H5Dget_space(dataset.get()), "dataset space");
  check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select hyperslab");
  return fs;
}

}  // namespace

std::string last_error() {
  std::string msg;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_cb, &msg);
  return msg;
}

namespace {
std::string error_message(const std::string& what) {
  const std::string detail = last_error();
  return "HDF5: " + what + (detail.empty() ? "" : ": " + detail);
}
}  // namespace

void fail(const std::string& what) { throw std::runtime_error(error_message(what)); }

Id own(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return Id(id);
}

namespace {

// File access list shared by create and open: the latest format (SWMR needs it) and, for
// writing, a bounded metadata cache.
Id file_access(bool write, bool clear_status_flags) {
  Id fapl = own(H5Pcreate(H5P_FILE_ACCESS), "create file access list");
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "set format bounds");
  if (clear_status_flags) {
    // The property h5clear uses (H5F_ACS_CLEAR_STATUS_FLAGS_NAME in HDF5 1.10/1.12).
    hbool_t clear = true;
    check(H5Pset(fapl.get(), "clear_status_flags", &clear), "set clear_status_flags");
  }
  if (write) {
    // Bound HDF5's metadata cache (default adaptive up to 32 MiB): the chunk indexes of a
    // campaign grow with its run count, and the writer's memory must not.
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    check(H5Pget_mdc_config(fapl.get(), &mdc), "get metadata cache config");
    mdc.set_initial_size = true;
    mdc.initial_size = 1 << 20;
    mdc.min_size = 1 << 20;
    mdc.max_size = 4 << 20;
    check(H5Pset_mdc_config(fapl.get(), &mdc), "set metadata cache config");
  }
  return fapl;
}

herr_t find_lock_cb(unsigned, const H5E_error2_t* err, void* client) {
  if (err->min_num == H5E_CANTLOCKFILE) *static_cast<bool*>(client) = true;
  return 0;
}

// Another process has the file open in a way that excludes this one: say so with a type of
// its own, so a caller can wait for it instead of failing.
Id own_file(hid_t id, const std::string& what) {
  if (id >= 0) return Id(id);
  bool locked = false;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, find_lock_cb, &locked);
  if (locked) throw FileLockedError(error_message(what));
  fail(what);
}

}  // namespace

Id create_file(const std::string& path) {
  QuietErrors q;
  Id fapl = file_access(/*write=*/true, false);
  return own_file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "create file " + path);
}

Id open_file(const std::string& path, bool write, bool swmr_write, bool swmr_read,
             bool clear_status_flags) {
  QuietErrors q;
  Id fapl = file_access(write, clear_status_flags);
  unsigned flags = write ? H5F_ACC_RDWR : H5F_ACC_RDONLY;
  if (swmr_write) flags |= H5F_ACC_SWMR_WRITE;
  if (swmr_read) flags |= H5F_ACC_SWMR_READ;
  return own_file(H5Fopen(path.c_str(), flags, fapl.get()), "open file " + path);
}

void start_swmr_write(const Id& file) {
  QuietErrors q;
  check(H5Fstart_swmr_write(file.get()), "start SWMR writing");
}

void flush(const Id& file) {
  QuietErrors q;
  check(H5Fflush(file.get(), H5F_SCOPE_LOCAL), "flush file");
}

Id create_group(const Id& loc, const std::string& name) {
  QuietErrors q;
  return own(H5Gcreate2(loc.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             "create group " + name);
}

Id open_group(const Id& loc, const std::string& name) {
  QuietErrors q;
  return own(H5Gopen2(loc.get(), name.c_str(), H5P_DEFAULT), "open group " + name);
}

bool exists(const Id& loc, const std::string& name) {
  QuietErrors q;
  return H5Lexists(loc.get(), name.c_str(), H5P_DEFAULT) > 0;
}

void write_attr(const Id& loc, const std::string& name, const std::string& value) {
  QuietErrors q;
  Id t = vl_string_type();
  Id space = own(H5Screate(H5S_SCALAR), "create scalar space");
  Id a = replace_attr(loc, name, t.get(), space.get());
  const char* p = value.c_str();
  check(H5Awrite(a.get(), t.get(), &p), "write attribute " + name);
}

void write_attr(const Id& loc, const std::string& name, const char* value) {
  write_attr(loc, name, std::string(value));
}

void write_attr(const Id& loc, const std::string& name, const std::vector<std::string>& values) {
  QuietErrors q;
  Id t = vl_string_type();
  Id space = simple_space({static_cast<hsize_t>(values.size())});
  Id a = replace_attr(loc, name, t.get(), space.get());
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  if (p.empty()) return;
  check(H5Awrite(a.get(), t.get(), p.data()), "write attribute " + name);
}

void write_attr(const Id& loc, const std::string& name, double value) {
  write_numeric_attr(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, 1, true);
}
void write_attr(const Id& loc, const std::string& name, const std::vector<double>& values) {
  write_numeric_attr(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), values.size(), false);
}
void write_attr(const Id& loc, const std::string& name, std::int64_t value) {
  write_numeric_attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, 1, true);
}
void write_attr(const Id& loc, const std::string& name, const std::vector<std::int64_t>& values) {
  write_numeric_attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, values.data(), values.size(), false);
}
void write_attr_u64(const Id& loc, const std::string& name, std::uint64_t value) {
  write_numeric_attr(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value, 1, true);
}

bool has_attr(const Id& loc, const std::string& name) {
  QuietErrors q;
  return H5Aexists(loc.get(), name.c_str()) > 0;
}

std::vector<std::string> read_attr_strings(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  Id ftype = own(H5Aget_type(a.get()), "attribute type " + name);
  if (H5Tget_class(ftype.get()) != H5T_STRING) fail("attribute " + name + " is not a string");
  const hsize_t n = attr_size(a);
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Id t = vl_string_type();
    std::vector<char*> p(n, nullptr);
    check(H5Aread(a.get(), t.get(), p.data()), "read attribute " + name);
    for (char* s : p) out.emplace_back(s ? s : "");
    Id space = own(H5Aget_space(a.get()), "attribute space");
    H5Dvlen_reclaim(t.get(), space.get(), H5P_DEFAULT, p.data());
  } else {
    const std::size_t size = H5Tget_size(ftype.get());
    std::vector<char> buf(size * n);
    Id t = fixed_string_type(size);
    check(H5Aread(a.get(), t.get(), buf.data()), "read attribute " + name);
    for (hsize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * size;
      std::size_t len = 0;
      while (len < size && s[len]) ++len;
      out.emplace_back(s, len);
    }
  }
  return out;
}

std::string read_attr_string(const Id& loc, const std::string& name) {
  const std::vector<std::string> v = read_attr_strings(loc, name);
  if (v.size() != 1) fail("attribute " + name + " is not a single string");
  return v.front();
}

double read_attr_double(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  double v = 0.0;
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
  return v;
}

std::int64_t read_attr_int(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), "read attribute " + name);
  return v;
}

std::uint64_t read_attr_u64(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  std::uint64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_UINT64, &v), "read attribute " + name);
  return v;
}

Id create_dataset(const Id& loc, const std::string& name, const DatasetSpec& spec) {
  QuietErrors q;
  Id space = simple_space(spec.dims, spec.max_dims.empty() ? spec.dims : spec.max_dims);
  Id dcpl = own(H5Pcreate(H5P_DATASET_CREATE), "create dataset property list");
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(spec.chunk.size()), spec.chunk.data()),
        "set chunk shape of " + name);
  if (spec.deflate > 0) {
    check(H5Pset_shuffle(dcpl.get()), "set shuffle filter of " + name);
    check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(spec.deflate)), "set deflate of " + name);
  }
  if (spec.fill) check(H5Pset_fill_value(dcpl.get(), spec.fill_type, spec.fill), "set fill of " + name);
  // Allocate chunks only when written, and always write the fill value into new chunks, so
  // unwritten entries read back as the documented fill.
  check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_ALLOC), "set fill time of " + name);
  return own(H5Dcreate2(loc.get(), name.c_str(), spec.file_type, space.get(), H5P_DEFAULT,
                        dcpl.get(), H5P_DEFAULT),
             "create dataset " + name);
}

Id open_dataset(const Id& loc, const std::string& name) {
  QuietErrors q;
  return own(H5Dopen2(loc.get(), name.c_str(), H5P_DEFAULT), "open dataset " + name);
}

std::vector<hsize_t> dims(const Id& dataset) {
  QuietErrors q;
  Id space = own(H5Dget_space(dataset.get()), "dataset space");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("dataset rank");
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return d;
}

void grow(const Id& dataset, int axis, hsize_t size) {
  std::vector<hsize_t> d = dims(dataset);
  if (d[static_cast<std::size_t>(axis)] >= size) return;
  d[static_cast<std::size_t>(axis)] = size;
  QuietErrors q;
  check(H5Dset_extent(dataset.get(), d.data()), "extend dataset");
}

void set_extent(const Id& dataset, const std::vector<hsize_t>& extent) {
  QuietErrors q;
  check(H5Dset_extent(dataset.get(), extent.data()), "set dataset extent");
}

void write(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data) {
  QuietErrors q;
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  if (n == 0) return;
  Id fs = selection(dataset, start, count);
  Id ms = simple_space(count);
  check(H5Dwrite(dataset.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "write dataset");
}

void read(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data) {
  QuietErrors q;
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  if (n == 0) return;
  Id fs = selection(dataset, start, count);
  Id ms = simple_space(count);
  check(H5Dread(dataset.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "read dataset");
}

std::vector<double> read_all_double(const Id& dataset) {
  const std::vector<hsize_t> d = dims(dataset);
  hsize_t n = 1;
  for (hsize_t x : d) n *= x;
  std::vector<double> out(n);
  read(dataset, H5T_NATIVE_DOUBLE, std::vector<hsize_t>(d.size(), 0), d, out.data());
  return out;
}

std::vector<std::int64_t> read_all_int(const Id& dataset) {
  const std::vector<hsize_t> d = dims(dataset);
  hsize_t n = 1;
  for (hsize_t x : d) n *= x;
  std::vector<std::int64_t> out(n);
  read(dataset, H5T_NATIVE_INT64, std::vector<hsize_t>(d.size(), 0), d, out.data());
  return out;
}

Id fixed_string_type(std::size_t size) {
  Id t = own(H5Tcopy(H5T_C_S1), "copy string type");
  check(H5Tset_size(t.get(), size), "set string size");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), "set string padding");
  return t;
}

}  // namespace navmc::mc::h5
