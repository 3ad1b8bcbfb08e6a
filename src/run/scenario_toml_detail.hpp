#pragma once
// Internal to the scenario loader (src/run/scenario_toml.cpp, src/run/filter_toml.cpp).

#include "navmc/config/toml_table.hpp"
#include "navmc/run/scenario.hpp"

#include <filesystem>
#include <string>
#include <utility>

namespace navmc::detail {

inline std::string resolve_path(const std::string& path, const std::string& base_dir) {
  if (path.empty()) return path;
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

/// Reads `[filter]` and `[filter.initial_error]` into s.coupling, s.init, s.filter_imu_grade,
/// s.filter and s.initial_error. s.imu and s.gnss must already be parsed (the defaults are
/// derived from them). Calls t.finish().
void parse_filter_table(const TomlTable& t, const std::string& base_dir, Scenario& s);

}  // namespace navmc::detail
