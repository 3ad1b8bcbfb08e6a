// Content digest of a results file: used by the reproducibility tests (1 vs N threads,
// interrupted + resumed vs uninterrupted) and available to users comparing campaigns.
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include <algorithm>
#include <cstring>
#include <set>
#include <stdexcept>

namespace navmc::mc {
namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  template <typename T>
  void add_value(const T& v) { add(&v, sizeof v); }
};

const std::set<std::string>& timing_attrs() {
  static const std::set<std::string> s = {"start_time", "end_time", "host", "threads", "sessions"};
  return s;
}

void hash_type(Fnv& f, hid_t type) {
  f.add_value(static_cast<int>(H5Tget_class(type)));
  f.add_value(H5Tget_size(type));
}

void hash_space(Fnv& f, hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  f.add_value(rank);
  if (rank > 0) {
    std::vector<hsize_t> d(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, d.data(), nullptr);
    f.add(d.data(), d.size() * sizeof(hsize_t));
  }
}

// Attribute or dataset payload, read in its own file type (no conversion), VL strings by content.
std::uint64_t hash_attr(hid_t loc, const std::string& name) {
  h5::Id a = h5::own(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "open attribute " + name);
  h5::Id type = h5::own(H5Aget_type(a.get()), "attribute type");
  h5::Id space = h5::own(H5Aget_space(a.get()), "attribute space");
  Fnv f;
  hash_type(f, type.get());
  hash_space(f, space.get());
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return f.h;
  if (H5Tis_variable_str(type.get()) > 0) {
    std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
    h5::check(H5Aread(a.get(), type.get(), p.data()), "read attribute " + name);
    for (char* s : p) {
      const std::size_t len = s ? std::strlen(s) : 0;
      f.add_value(len);
      f.add(s, len);
    }
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, p.data());
  } else {
    std::vector<unsigned char> buf(static_cast<std::size_t>(n) * H5Tget_size(type.get()));
    h5::check(H5Aread(a.get(), type.get(), buf.data()), "read attribute " + name);
    f.add(buf.data(), buf.size());
  }
  return f.h;
}

std::uint64_t hash_dataset(hid_t ds) {
  h5::Id type = h5::own(H5Dget_type(ds), "dataset type");
  h5::Id space = h5::own(H5Dget_space(ds), "dataset space");
  Fnv f;
  hash_type(f, type.get());
  hash_space(f, space.get());
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n > 0) {
    std::vector<unsigned char> buf(static_cast<std::size_t>(n) * H5Tget_size(type.get()));
    h5::check(H5Dread(ds, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read dataset");
    f.add(buf.data(), buf.size());
  }
  return f.h;
}

// The callbacks run inside HDF5's C code: they must never throw through it (HDF5 would keep its
// API lock), so errors are stored and the walk is stopped with -1.
struct Walk {
  bool include_timing = false;
  std::string error;
  std::vector<std::pair<std::string, std::uint64_t>> out;
};

herr_t attr_cb(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto* w = static_cast<std::pair<Walk*, std::string>*>(data);
  if (!w->first->include_timing && timing_attrs().count(name)) return 0;
  try {
    w->first->out.emplace_back(w->second + "@" + name, hash_attr(loc, name));
  } catch (const std::exception& e) {
    w->first->error = e.what();
    return -1;
  }
  return 0;
}

herr_t visit_cb(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto* w = static_cast<Walk*>(data);
  try {
    const std::string path = std::string("/") + (std::strcmp(name, ".") == 0 ? "" : name);
    h5::Id obj = h5::own(H5Oopen(root, name, H5P_DEFAULT), "open object " + path);
    std::pair<Walk*, std::string> ctx{w, path};
    hsize_t idx = 0;
    h5::check(H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, attr_cb, &ctx),
              "iterate attributes of " + path);
    if (info->type == H5O_TYPE_DATASET) {
      const bool timing =
          path.size() >= 15 && path.compare(path.size() - 15, 15, "run_wall_time_s") == 0;
      if (w->include_timing || !timing) w->out.emplace_back(path, hash_dataset(obj.get()));
    }
  } catch (const std::exception& e) {
    if (w->error.empty()) w->error = e.what();
    return -1;
  }
  return 0;
}

}  // namespace

std::vector<std::pair<std::string, std::uint64_t>> digest_results_file(const std::string& path,
                                                                       bool include_timing) {
  h5::Id file;
  try {
    file = h5::open_file(path, false, false, /*swmr_read=*/true);
  } catch (const std::runtime_error&) {
    file = h5::open_file(path, false);
  }
  h5::QuietErrors q;
  Walk w;
  w.include_timing = include_timing;
  const herr_t status = H5Ovisit2(file.get(), H5_INDEX_NAME, H5_ITER_INC, visit_cb, &w, H5O_INFO_BASIC);
  if (!w.error.empty()) throw std::runtime_error(w.error);
  h5::check(status, "walk " + path);
  std::sort(w.out.begin(), w.out.end());
  return w.out;
}

}  // namespace navmc::mc
