// Content digest of a results file: used by the reproducibility tests (1 vs N threads,
// interrupted + resumed vs uninterrupted) and available to users comparing campaigns.
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/results_schema.hpp"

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
  namespace r = schema::root;
  static const std::set<std::string> s = {r::kStartTime.name, r::kEndTime.name, r::kHost.name,
                                          r::kThreads.name, r::kSessions.name};
  return s;
}

// Type (class number, size), extent and payload, as stored (no conversion); VL strings by content.
std::uint64_t hash_content(const h5::RawContent& c) {
  Fnv f;
  f.add_value(c.type_class);
  f.add_value(c.type_size);
  f.add_value(static_cast<int>(c.extent.size()));
  if (!c.extent.empty()) f.add(c.extent.data(), c.extent.size() * sizeof(hsize_t));
  if (c.variable_strings) {
    for (const std::string& s : c.strings) {
      f.add_value(s.size());
      f.add(s.data(), s.size());
    }
  } else {
    f.add(c.bytes.data(), c.bytes.size());
  }
  return f.h;
}

bool is_timing_dataset(const std::string& path) {
  const std::string name = schema::ds::kRunWallTimeS;
  return path.size() >= name.size() && path.compare(path.size() - name.size(), name.size(), name) == 0;
}

}  // namespace

std::uint64_t digest_attribute(const h5::Id& loc, const std::string& name) {
  return hash_content(h5::read_attr_raw(loc, name));
}

std::vector<std::pair<std::string, std::uint64_t>> digest_results_file(const std::string& path,
                                                                       bool include_timing) {
  const h5::Id file = h5::open_file_for_reading(path);
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const h5::ObjectEntry& o : h5::list_objects(file)) {
    const std::string key = "/" + (o.path == "." ? std::string() : o.path);
    const h5::Id obj = h5::open_object(file, o.path);
    for (const std::string& a : h5::attr_names(obj)) {
      if (!include_timing && timing_attrs().count(a)) continue;
      out.emplace_back(key + "@" + a, hash_content(h5::read_attr_raw(obj, a)));
    }
    if (o.is_dataset && (include_timing || !is_timing_dataset(key)))
      out.emplace_back(key, hash_content(h5::read_dataset_raw(obj)));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace navmc::mc
