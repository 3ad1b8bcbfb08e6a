// The HDF5 layer (h5.hpp): datasets, and the raw contents of datasets and attributes.
#include "h5_detail.hpp"

#include <algorithm>

namespace navmc::mc::h5 {

using namespace detail;

namespace {

Id selection(const Id& dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count) {
  Id fs = own(H5Dget_space(dataset.get()), "dataset space");
  check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select hyperslab");
  return fs;
}

hsize_t elements(const std::vector<hsize_t>& count) {
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  return n;
}

void write_slab(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, const void* data) {
  QuietErrors q;
  if (elements(count) == 0) return;
  Id fs = selection(dataset, start, count);
  Id ms = simple_space(count);
  check(H5Dwrite(dataset.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "write dataset");
}

void read_slab(const Id& dataset, hid_t mem_type, const std::vector<hsize_t>& start,
               const std::vector<hsize_t>& count, void* data) {
  QuietErrors q;
  if (elements(count) == 0) return;
  Id fs = selection(dataset, start, count);
  Id ms = simple_space(count);
  check(H5Dread(dataset.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "read dataset");
}

// Shared by attributes and datasets: `read(type, buffer)` reads the whole object in `type`.
template <typename Read>
RawContent raw_content(hid_t type, hid_t space, Read read, const std::string& what) {
  RawContent c;
  c.type_class = static_cast<int>(H5Tget_class(type));
  c.type_size = H5Tget_size(type);
  c.extent = extent_of(space);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n <= 0) return c;
  if (H5Tis_variable_str(type) > 0) {
    c.variable_strings = true;
    std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
    check(read(type, p.data()), "read " + what);
    for (char* s : p) c.strings.emplace_back(s ? s : "");
    H5Dvlen_reclaim(type, space, H5P_DEFAULT, p.data());
  } else {
    c.bytes.resize(static_cast<std::size_t>(n) * c.type_size);
    check(read(type, c.bytes.data()), "read " + what);
  }
  return c;
}

}  // namespace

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
  if (const double* f = std::get_if<double>(&spec.fill))
    check(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, f), "set fill of " + name);
  else if (const std::int64_t* i = std::get_if<std::int64_t>(&spec.fill))
    check(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_INT64, i), "set fill of " + name);
  // Allocate chunks only when written, and always write the fill value into new chunks, so
  // unwritten entries read back as the documented fill.
  check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_ALLOC), "set fill time of " + name);
  const hid_t type = spec.custom_type ? spec.custom_type->get() : stored_type(spec.type);
  return own(H5Dcreate2(loc.get(), name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
             "create dataset " + name);
}

Id open_dataset(const Id& loc, const std::string& name) {
  QuietErrors q;
  return own(H5Dopen2(loc.get(), name.c_str(), H5P_DEFAULT), "open dataset " + name);
}

std::vector<hsize_t> dims(const Id& dataset) {
  QuietErrors q;
  Id space = own(H5Dget_space(dataset.get()), "dataset space");
  return extent_of(space.get());
}

std::vector<hsize_t> chunk_shape(const Id& dataset) {
  QuietErrors q;
  Id plist = own(H5Dget_create_plist(dataset.get()), "dataset creation properties");
  if (H5Pget_layout(plist.get()) != H5D_CHUNKED) return {};
  std::vector<hsize_t> c(static_cast<std::size_t>(std::max(0, H5Pget_chunk(plist.get(), 0, nullptr))));
  if (!c.empty()) check(H5Pget_chunk(plist.get(), static_cast<int>(c.size()), c.data()), "dataset chunk shape");
  return c;
}

std::size_t element_size(const Id& dataset) {
  QuietErrors q;
  Id t = own(H5Dget_type(dataset.get()), "dataset type");
  return H5Tget_size(t.get());
}

TypeClass type_class(const Id& dataset) {
  QuietErrors q;
  Id t = own(H5Dget_type(dataset.get()), "dataset type");
  return class_of(t.get());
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

void write(const Id& dataset, Type mem_type, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data) {
  write_slab(dataset, native_type(mem_type), start, count, data);
}

void write(const Id& dataset, const Id& mem_type_id, const std::vector<hsize_t>& start,
           const std::vector<hsize_t>& count, const void* data) {
  write_slab(dataset, mem_type_id.get(), start, count, data);
}

void read(const Id& dataset, Type mem_type, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data) {
  read_slab(dataset, native_type(mem_type), start, count, data);
}

void read(const Id& dataset, const Id& mem_type_id, const std::vector<hsize_t>& start,
          const std::vector<hsize_t>& count, void* data) {
  read_slab(dataset, mem_type_id.get(), start, count, data);
}

namespace {

template <typename T>
std::vector<T> read_all(const Id& dataset) {
  const std::vector<hsize_t> d = dims(dataset);
  std::vector<T> out(elements(d));
  read(dataset, std::vector<hsize_t>(d.size(), 0), d, out.data());
  return out;
}

}  // namespace

std::vector<double> read_all_double(const Id& dataset) { return read_all<double>(dataset); }
std::vector<std::int64_t> read_all_int(const Id& dataset) { return read_all<std::int64_t>(dataset); }

RawContent read_attr_raw(const Id& loc, const std::string& name) {
  QuietErrors q;
  const AttrParts a = open_attr_parts(loc, name);
  return raw_content(a.type.get(), a.space.get(),
                     [&](hid_t t, void* buf) { return H5Aread(a.attr.get(), t, buf); }, "attribute " + name);
}

RawContent read_dataset_raw(const Id& dataset) {
  QuietErrors q;
  Id type = own(H5Dget_type(dataset.get()), "dataset type");
  Id space = own(H5Dget_space(dataset.get()), "dataset space");
  return raw_content(type.get(), space.get(),
                     [&](hid_t t, void* buf) {
                       return H5Dread(dataset.get(), t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
                     },
                     "dataset");
}

}  // namespace navmc::mc::h5
