// The HDF5 layer (h5.hpp): attributes.
#include "h5_detail.hpp"

#include <algorithm>

namespace navmc::mc::h5 {

using namespace detail;

namespace detail {

Id open_attr(const Id& loc, const std::string& name) {
  return own(H5Aopen(loc.get(), name.c_str(), H5P_DEFAULT), "open attribute " + name);
}

AttrParts open_attr_parts(const Id& loc, const std::string& name) {
  AttrParts p;
  p.attr = open_attr(loc, name);
  p.type = own(H5Aget_type(p.attr.get()), "attribute type " + name);
  p.space = own(H5Aget_space(p.attr.get()), "attribute space " + name);
  return p;
}

}  // namespace detail

namespace {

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

hsize_t attr_size(const Id& a) {
  Id space = own(H5Aget_space(a.get()), "attribute space");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  return n < 0 ? 0 : static_cast<hsize_t>(n);
}


}  // namespace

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

std::vector<std::string> attr_names(const Id& loc) {
  QuietErrors q;
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Aiterate2(loc.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name_cb<H5A_info_t>, &names),
        "list attributes");
  return names;
}

AttrInfo attr_info(const Id& loc, const std::string& name) {
  QuietErrors q;
  const AttrParts a = open_attr_parts(loc, name);
  AttrInfo info;
  info.type_class = class_of(a.type.get());
  info.elements = attr_size(a.attr);
  info.rank = H5Sget_simple_extent_ndims(a.space.get());
  return info;
}

std::vector<std::string> read_attr_strings(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  Id ftype = own(H5Aget_type(a.get()), "attribute type " + name);
  if (H5Tget_class(ftype.get()) != H5T_STRING) fail("attribute " + name + " is not a string");
  const hsize_t n = attr_size(a);
  std::vector<std::string> out;
  if (n == 0) return out;
  // Read in the stored character set: HDF5 does not convert between ASCII and UTF-8.
  const H5T_cset_t cset = H5Tget_cset(ftype.get());
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Id t = vl_string_type();
    check(H5Tset_cset(t.get(), cset), "set string charset");
    std::vector<char*> p(n, nullptr);
    check(H5Aread(a.get(), t.get(), p.data()), "read attribute " + name);
    for (char* s : p) out.emplace_back(s ? s : "");
    Id space = own(H5Aget_space(a.get()), "attribute space");
    H5Dvlen_reclaim(t.get(), space.get(), H5P_DEFAULT, p.data());
  } else {
    const std::size_t size = H5Tget_size(ftype.get());
    std::vector<char> buf(size * n);
    Id t = fixed_string_type(size);
    check(H5Tset_cset(t.get(), cset), "set string charset");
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

namespace {

template <typename T>
std::vector<T> read_numeric_attr(const Id& loc, const std::string& name) {
  QuietErrors q;
  Id a = open_attr(loc, name);
  Id t = own(H5Aget_type(a.get()), "attribute type " + name);
  const TypeClass c = class_of(t.get());
  if (c != TypeClass::kInteger && c != TypeClass::kFloat) fail("attribute " + name + " is not numeric");
  std::vector<T> v(attr_size(a));
  if (v.empty()) return v;
  check(H5Aread(a.get(), native_type(type_of<T>()), v.data()), "read attribute " + name);
  return v;
}

template <typename T>
T read_single(const Id& loc, const std::string& name) {
  const std::vector<T> v = read_numeric_attr<T>(loc, name);
  if (v.size() != 1) fail("attribute " + name + " is not a single number");
  return v.front();
}

}  // namespace

double read_attr_double(const Id& loc, const std::string& name) { return read_single<double>(loc, name); }

std::vector<double> read_attr_doubles(const Id& loc, const std::string& name) {
  return read_numeric_attr<double>(loc, name);
}

std::int64_t read_attr_int(const Id& loc, const std::string& name) {
  return read_single<std::int64_t>(loc, name);
}

std::vector<std::int64_t> read_attr_ints(const Id& loc, const std::string& name) {
  return read_numeric_attr<std::int64_t>(loc, name);
}

std::uint64_t read_attr_u64(const Id& loc, const std::string& name) {
  return read_single<std::uint64_t>(loc, name);
}

}  // namespace navmc::mc::h5

namespace navmc::mc::h5 {

void copy_attr(const Id& from, const Id& to, const std::string& name) {
  QuietErrors q;
  AttrParts src = open_attr_parts(from, name);
  const hssize_t n = H5Sget_simple_extent_npoints(src.space.get());
  const std::size_t size = H5Tget_size(src.type.get());
  std::vector<unsigned char> buf(static_cast<std::size_t>(std::max<hssize_t>(n, 0)) * size + 1);
  // Read in the stored type (variable-length strings as pointers HDF5 allocates).
  Id mem = own(H5Tget_native_type(src.type.get(), H5T_DIR_DEFAULT), "attribute memory type " + name);
  if (H5Tis_variable_str(src.type.get()) > 0) mem = own(H5Tcopy(src.type.get()), "copy attribute type " + name);
  if (n > 0) check(H5Aread(src.attr.get(), mem.get(), buf.data()), "read attribute " + name);
  Id dst = replace_attr(to, name, src.type.get(), src.space.get());
  herr_t status = n > 0 ? H5Awrite(dst.get(), mem.get(), buf.data()) : 0;
  if (n > 0 && H5Tdetect_class(src.type.get(), H5T_VLEN) + H5Tis_variable_str(src.type.get()) > 0)
    H5Dvlen_reclaim(mem.get(), src.space.get(), H5P_DEFAULT, buf.data());
  check(status, "write attribute " + name);
}

}  // namespace navmc::mc::h5
