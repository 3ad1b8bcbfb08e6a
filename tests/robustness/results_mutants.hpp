#pragma once
// Deterministic mutations of a small real results file (ci-tiny, store = "full", 4 cells x 4
// runs): attribute values and types, dataset presence, shape, type, extent and values. Used by
// corrupt_file_test.cpp in process (under ASan in CI) and through the `navmc` executable.
#include "navmc/montecarlo/h5.hpp"

#include <hdf5.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace navmc::robustness {

namespace h5 = mc::h5;

struct Mutation {
  std::string name;
  std::function<void(const h5::Id& file)> apply;
};

// ci-tiny's cells: 0 tight no outage, 1 loose no outage, 2 tight 5 s outage, 3 loose 5 s outage.
inline const char* const kTight = "cells/cell_0000";
inline const char* const kLoose = "cells/cell_0001";
inline const char* const kTightOutage = "cells/cell_0002";

inline void set_int(const h5::Id& f, const std::string& obj, const std::string& attr, std::int64_t v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
inline void set_double(const h5::Id& f, const std::string& obj, const std::string& attr, double v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
inline void set_string(const h5::Id& f, const std::string& obj, const std::string& attr, const std::string& v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
inline void set_strings(const h5::Id& f, const std::string& obj, const std::string& attr,
                        const std::vector<std::string>& v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
inline void set_ints(const h5::Id& f, const std::string& obj, const std::string& attr,
                     const std::vector<std::int64_t>& v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
inline void set_doubles(const h5::Id& f, const std::string& obj, const std::string& attr,
                        const std::vector<double>& v) {
  h5::write_attr(h5::open_object(f, obj), attr, v);
}
// The wrappers have no unlink (the writer never deletes): the C API, on purpose, for the test.
inline void unlink(const h5::Id& f, const std::string& path) {
  if (H5Ldelete(f.get(), path.c_str(), H5P_DEFAULT) < 0) h5::fail("delete " + path);
}
// Replace a dataset by one of another element type / shape (contiguous values `fill`).
inline void replace(const h5::Id& f, const std::string& path, h5::Type type, std::vector<hsize_t> dims,
                    double fill) {
  unlink(f, path);
  h5::DatasetSpec s;
  s.type = type;
  s.dims = dims;
  s.chunk = dims;
  for (hsize_t& c : s.chunk) c = c == 0 ? 1 : c;
  s.fill = fill;
  h5::create_dataset(f, path, s);
}
inline std::vector<hsize_t> dims_of(const h5::Id& f, const std::string& path) {
  return h5::dims(h5::open_dataset(f, path));
}
// Every element of a dataset set to `v` (converted to its stored type).
inline void fill_values(const h5::Id& f, const std::string& path, double v) {
  const h5::Id d = h5::open_dataset(f, path);
  const std::vector<hsize_t> dims = h5::dims(d);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  if (n == 0) return;
  const std::vector<double> values(n, v);
  h5::write(d, std::vector<hsize_t>(dims.size(), 0), dims, values.data());
}
inline void set_first_values(const h5::Id& f, const std::string& path, const std::vector<double>& v) {
  h5::write(h5::open_dataset(f, path), {0}, {static_cast<hsize_t>(v.size())}, v.data());
}
inline void extent(const h5::Id& f, const std::string& path, std::vector<hsize_t> e) {
  h5::set_extent(h5::open_dataset(f, path), e);
}

inline std::vector<Mutation> results_mutations() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const std::string t = kTight, l = kLoose, o = kTightOutage;
  std::vector<Mutation> m;
  auto add = [&](std::string name, std::function<void(const h5::Id&)> f) { m.push_back({std::move(name), std::move(f)}); };
  // ---- cell attributes ----
  for (std::int64_t v : {18LL, 1000LL, 0LL, -1LL, 15LL, 1LL << 40})
    add("tight n_states = " + std::to_string(v), [=](const h5::Id& f) { set_int(f, t, "n_states", v); });
  add("loose n_states = 17", [=](const h5::Id& f) { set_int(f, l, "n_states", 17); });
  add("n_states a string", [=](const h5::Id& f) { set_string(f, t, "n_states", "17"); });
  add("n_states a double", [=](const h5::Id& f) { set_double(f, t, "n_states", 17.5); });
  for (std::int64_t v : {0LL, 5LL, 1000LL, -1LL, (1LL << 32) + 4})
    add("cell runs = " + std::to_string(v), [=](const h5::Id& f) { set_int(f, t, "runs", v); });
  add("cell index = 7", [=](const h5::Id& f) { set_int(f, t, "index", 7); });
  add("cell index = -1", [=](const h5::Id& f) { set_int(f, o, "index", -1); });
  add("cell name empty", [=](const h5::Id& f) { set_string(f, t, "name", ""); });
  add("cell name duplicate", [=](const h5::Id& f) { set_string(f, o, "name", "coupling=tight, outage_s=0"); });
  add("eff_coupling empty", [=](const h5::Id& f) { set_string(f, t, "eff_coupling", ""); });
  add("eff_coupling bogus", [=](const h5::Id& f) { set_string(f, l, "eff_coupling", "bogus"); });
  add("eff_record_interval_s = 0", [=](const h5::Id& f) { set_double(f, t, "eff_record_interval_s", 0.0); });
  add("eff_record_interval_s = nan", [=](const h5::Id& f) { set_double(f, t, "eff_record_interval_s", kNaN); });
  add("eff_gps_rate_hz = 0", [=](const h5::Id& f) { set_double(f, t, "eff_gps_rate_hz", 0.0); });
  add("eff_every_n_gps_epochs = 0", [=](const h5::Id& f) { set_int(f, t, "eff_every_n_gps_epochs", 0); });
  add("eff_outage_start_s longer than eff_outage_length_s",
      [=](const h5::Id& f) { set_doubles(f, o, "eff_outage_start_s", {1.0, 2.0, 3.0}); });
  add("eff_outage_kind emptied", [=](const h5::Id& f) { set_strings(f, o, "eff_outage_kind", {}); });
  add("eff_jamming_js_db longer than eff_jamming_time_s",
      [=](const h5::Id& f) { set_doubles(f, t, "eff_jamming_js_db", {10.0, 20.0, 30.0}); });
  add("eff_outage_length_s nan", [=](const h5::Id& f) { set_doubles(f, o, "eff_outage_length_s", {kNaN}); });
  add("eff_large_error_position_m = -1", [=](const h5::Id& f) { set_double(f, t, "eff_large_error_position_m", -1.0); });
  add("eff_imu_grade empty", [=](const h5::Id& f) { set_string(f, t, "eff_imu_grade", ""); });
  add("eff_filter_imu_grade empty", [=](const h5::Id& f) { set_string(f, t, "eff_filter_imu_grade", ""); });
  add("matched_model = 5", [=](const h5::Id& f) { set_int(f, t, "matched_model", 5); });
  add("factors names a missing attribute", [=](const h5::Id& f) { set_strings(f, t, "factors", {"nonexistent"}); });
  add("factors emptied", [=](const h5::Id& f) { set_strings(f, t, "factors", {}); });
  add("cell attribute n_states deleted", [=](const h5::Id& f) { H5Adelete(h5::open_object(f, t).get(), "n_states"); });
  // ---- root attributes ----
  for (std::int64_t v : {0LL, 5LL, 1000LL, -3LL})
    add("runs_per_cell = " + std::to_string(v), [=](const h5::Id& f) { set_int(f, ".", "runs_per_cell", v); });
  for (std::int64_t v : {0LL, 3LL, 99LL})
    add("n_cells = " + std::to_string(v), [=](const h5::Id& f) { set_int(f, ".", "n_cells", v); });
  add("format_version = [1, 99]", [](const h5::Id& f) { set_ints(f, ".", "format_version", {1, 99}); });
  add("format_version = [2, 0]", [](const h5::Id& f) { set_ints(f, ".", "format_version", {2, 0}); });
  add("format_version = [1]", [](const h5::Id& f) { set_ints(f, ".", "format_version", {1}); });
  add("format_version = [1, -1]", [](const h5::Id& f) { set_ints(f, ".", "format_version", {1, -1}); });
  add("format_version = [1, 0]", [](const h5::Id& f) { set_ints(f, ".", "format_version", {1, 0}); });
  add("format_version a string", [](const h5::Id& f) { set_string(f, ".", "format_version", "1.3"); });
  add("format emptied", [](const h5::Id& f) { set_string(f, ".", "format", ""); });
  for (const char* s : {"", "bogus", "running", "interrupted", "failed"})
    add(std::string("state = \"") + s + "\"", [=](const h5::Id& f) { set_string(f, ".", "state", s); });
  add("state an integer", [](const h5::Id& f) { set_int(f, ".", "state", 1); });
  for (const char* s : {"", "summary", "x"})
    add(std::string("store = \"") + s + "\"", [=](const h5::Id& f) { set_string(f, ".", "store", s); });
  for (const char* a : {"campaign_text", "scenario_text", "campaign_name", "navmc_version", "campaign_file"})
    add(std::string(a) + " emptied", [=](const h5::Id& f) { set_string(f, ".", a, ""); });
  for (const char* a : {"state_names", "state_units", "nees_blocks", "grid_factors", "varying_factors",
                        "input_files"})
    add(std::string(a) + " emptied", [=](const h5::Id& f) { set_strings(f, ".", a, {}); });
  add("nees_block_dof emptied", [](const h5::Id& f) { set_ints(f, ".", "nees_block_dof", {}); });
  add("runs_completed = -5", [](const h5::Id& f) { set_int(f, ".", "runs_completed", -5); });
  // ---- datasets: presence, type, shape, extent ----
  for (const char* d : {"run_done", "run_status", "time", "error", "sigma", "nees", "innovations", "stats/count",
                        "stats/accumulator", "stats/nees_mean", "run_whiteness_lag_sum", "run_large_error"})
    add(std::string("delete ") + d, [=](const h5::Id& f) { unlink(f, t + "/" + d); });
  add("delete /cells", [](const h5::Id& f) { unlink(f, "cells"); });
  add("delete a whole cell", [=](const h5::Id& f) { unlink(f, o); });
  add("delete a cell's stats group", [=](const h5::Id& f) { unlink(f, t + "/stats"); });
  add("run_status as f64", [=](const h5::Id& f) { replace(f, t + "/run_status", h5::Type::kF64, {4}, 0.0); });
  add("run_done longer", [=](const h5::Id& f) { replace(f, t + "/run_done", h5::Type::kU8, {5}, 1.0); });
  add("error with 16 components", [=](const h5::Id& f) {
    const auto d = dims_of(f, t + "/error");
    replace(f, t + "/error", h5::Type::kF64, {d[0], d[1], 16}, 0.0);
  });
  add("time as integers", [=](const h5::Id& f) {
    replace(f, t + "/time", h5::Type::kI64, dims_of(f, t + "/time"), 1.0);
  });
  add("time 2-D", [=](const h5::Id& f) {
    replace(f, t + "/time", h5::Type::kF64, {dims_of(f, t + "/time")[0], 2}, 1.0);
  });
  add("stats/count shorter", [=](const h5::Id& f) { replace(f, t + "/stats/count", h5::Type::kI64, {3}, 4.0); });
  add("time truncated by one epoch", [=](const h5::Id& f) { extent(f, t + "/time", {dims_of(f, t + "/time")[0] - 1}); });
  add("time truncated to 0 epochs", [=](const h5::Id& f) { extent(f, t + "/time", {0}); });
  add("every epoch dataset of a cell truncated to 1 epoch", [=](const h5::Id& f) {
    for (const char* d : {"time", "stats/count", "stats/nees_mean", "stats/horizontal_error_rms"})
      extent(f, t + "/" + d, {1});
  });
  add("innovations truncated to 0 rows", [=](const h5::Id& f) { extent(f, t + "/innovations", {0}); });
  add("innovations truncated to half", [=](const h5::Id& f) {
    extent(f, t + "/innovations", {dims_of(f, t + "/innovations")[0] / 2});
  });
  // ---- dataset values ----
  add("run_done = 7", [=](const h5::Id& f) { fill_values(f, t + "/run_done", 7.0); });
  add("run_done not a prefix", [=](const h5::Id& f) { set_first_values(f, t + "/run_done", {1, 0, 1, 1}); });
  add("run_done all 0", [=](const h5::Id& f) { fill_values(f, t + "/run_done", 0.0); });
  for (double v : {5.0, -7.0, 100.0, -1.0, 1.0, 2.0})
    add("run_status = " + std::to_string(static_cast<int>(v)), [=](const h5::Id& f) { fill_values(f, t + "/run_status", v); });
  add("run_large_error = 9", [=](const h5::Id& f) { fill_values(f, t + "/run_large_error", 9.0); });
  add("innovation_offset huge", [=](const h5::Id& f) { fill_values(f, t + "/innovation_offset", 1e15); });
  add("innovation_offset negative", [=](const h5::Id& f) { fill_values(f, t + "/innovation_offset", -5.0); });
  add("innovation_count max", [=](const h5::Id& f) { fill_values(f, t + "/innovation_count", 32767.0); });
  add("innovation_count negative", [=](const h5::Id& f) { fill_values(f, t + "/innovation_count", -3.0); });
  add("run_innovation_start huge", [=](const h5::Id& f) { fill_values(f, t + "/run_innovation_start", 1e15); });
  add("stats/count = -5", [=](const h5::Id& f) { fill_values(f, t + "/stats/count", -5.0); });
  add("stats/count = 1000", [=](const h5::Id& f) { fill_values(f, t + "/stats/count", 1000.0); });
  add("stats/count = 0", [=](const h5::Id& f) { fill_values(f, t + "/stats/count", 0.0); });
  add("nis_dof = -3", [=](const h5::Id& f) { fill_values(f, t + "/nis_dof", -3.0); });
  add("stats/nis_dof_sum = -3", [=](const h5::Id& f) { fill_values(f, t + "/stats/nis_dof_sum", -3.0); });
  add("accumulator_last_run bogus", [=](const h5::Id& f) {
    set_first_values(f, t + "/stats/accumulator_last_run", {99.0, 1e6});
  });
  add("accumulator values nan", [=](const h5::Id& f) { fill_values(f, t + "/stats/accumulator", kNaN); });
  add("nees nan", [=](const h5::Id& f) { fill_values(f, t + "/nees", kNaN); });
  add("nees inf", [=](const h5::Id& f) { fill_values(f, t + "/nees", 1e308 * 10); });
  add("sigma negative", [=](const h5::Id& f) { fill_values(f, t + "/sigma", -1.0); });
  add("time nan", [=](const h5::Id& f) { fill_values(f, t + "/time", kNaN); });
  add("time constant", [=](const h5::Id& f) { fill_values(f, t + "/time", 3.0); });
  add("run_whiteness_lag_count negative", [=](const h5::Id& f) { fill_values(f, t + "/run_whiteness_lag_count", -9.0); });
  add("run_denial_start_s nan", [=](const h5::Id& f) { fill_values(f, o + "/run_denial_start_s", kNaN); });
  add("run_n_epochs huge", [=](const h5::Id& f) { fill_values(f, t + "/run_n_epochs", 1e12); });
  return m;
}

}  // namespace navmc::robustness
