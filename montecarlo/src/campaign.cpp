// Campaign file reader and grid expansion. The keys are documented in montecarlo/campaigns/README.md.
#include "navmc/montecarlo/campaign.hpp"

#include "navmc/config/toml_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace navmc::mc {

const char* to_string(StoreMode m) { return m == StoreMode::kFull ? "full" : "summary"; }

namespace {

constexpr const char* kFactorKeys[] = {"trajectory",     "imu_grade",          "gps_rate_hz",
                                       "outage_start_s", "outage_s",           "outage_kind",
                                       "jamming_peak_js_db", "jamming_ramp_s", "coupling",
                                       "r_scale",        "q_scale",            "filter_states"};
static_assert(sizeof(kFactorKeys) / sizeof(kFactorKeys[0]) == static_cast<int>(FactorId::kCount));

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string known_factor_list() {
  std::string s;
  for (const char* k : kFactorKeys) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

std::optional<FactorId> factor_from_key(const std::string& key) {
  for (int i = 0; i < static_cast<int>(FactorId::kCount); ++i)
    if (key == kFactorKeys[i]) return static_cast<FactorId>(i);
  return std::nullopt;
}

FactorLevel numeric_level(double v) { return {fmt::format("{}", v), v}; }

// A grid value is a scalar (one level) or a non-empty array of levels.
std::vector<FactorLevel> read_levels(const TomlTable& grid, const std::string& key, bool numeric) {
  std::vector<FactorLevel> levels;
  if (numeric) {
    std::vector<double> v;
    try {
      v = grid.get_double_array(key);
    } catch (const ConfigError&) {
      v = {grid.get_double(key)};  // throws naming the key if it is neither
    }
    for (double x : v) levels.push_back(numeric_level(x));
  } else {
    std::vector<std::string> v;
    try {
      v = grid.get_string_array(key);
    } catch (const ConfigError&) {
      v = {grid.get_string(key)};
    }
    for (auto& x : v) levels.push_back({x, 0.0});
  }
  if (levels.empty()) grid.fail(key, "empty list: give at least one value");
  for (std::size_t i = 0; i < levels.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (levels[i] == levels[j]) grid.fail(key, "value " + levels[i].text + " is listed twice");
  return levels;
}

// Range and spelling checks of one factor's levels (so errors name the grid key, not a cell).
void check_levels(const TomlTable& grid, const std::string& key, const Factor& f,
                  const std::string& base_dir) {
  for (const FactorLevel& l : f.levels) {
    const double x = l.number;
    switch (f.id) {
      case FactorId::kTrajectory:
        if (l.text != "base" && l.text != "default") {
          Scenario probe;
          try {
            apply_trajectory(probe, l.text, base_dir);
          } catch (const ConfigError& e) {
            grid.fail(key, e.what());
          }
        }
        break;
      case FactorId::kImuGrade: {
        Scenario probe;
        try {
          apply_imu_grade(probe, l.text, base_dir);
        } catch (const std::exception& e) {
          grid.fail(key, e.what());
        }
        break;
      }
      case FactorId::kGpsRate:
        if (!(x > 0.0 && std::isfinite(x))) grid.fail(key, "must be > 0 (Hz)");
        break;
      case FactorId::kOutageStart:
      case FactorId::kOutageLength:
      case FactorId::kJammingRamp:
        if (!(x >= 0.0 && std::isfinite(x))) grid.fail(key, "must be >= 0 (s)");
        break;
      case FactorId::kJammingPeak:
        if (!(x > 0.0 && std::isfinite(x))) grid.fail(key, "must be > 0 (dB)");
        break;
      case FactorId::kOutageKind: {
        Scenario probe;
        OutageSpec spec;
        spec.start = 1.0;
        spec.length = 1.0;
        spec.kind = l.text;
        try {
          apply_outage(probe, spec);
        } catch (const ConfigError& e) {
          grid.fail(key, e.what());
        }
        break;
      }
      case FactorId::kCoupling: {
        Scenario probe;
        try {
          apply_coupling(probe, l.text);
        } catch (const ConfigError& e) {
          grid.fail(key, e.what());
        }
        break;
      }
      case FactorId::kRScale:
      case FactorId::kQScale:
        if (!(x > 0.0 && std::isfinite(x))) grid.fail(key, "must be > 0 (-)");
        break;
      case FactorId::kFilterStates:
        // Spelling only: whether a block has something to model depends on the cell's IMU and
        // GNSS, so that is checked per cell (the error names the cell).
        try {
          parse_filter_states(l.text);
        } catch (const ConfigError& e) {
          grid.fail(key, e.what());
        }
        break;
      case FactorId::kCount: break;
    }
  }
}

const Factor* find_factor(const std::vector<Factor>& fs, FactorId id) {
  for (const Factor& f : fs)
    if (f.id == id) return &f;
  return nullptr;
}

struct Exclusion {
  std::vector<std::pair<int, int>> factor_level;  // (index into factors, level index)
  std::string where;
};

}  // namespace

std::optional<std::string> OutputOptions::validate() const {
  if (compression_level < 0 || compression_level > 9)
    return fmt::format("output.compression_level = {}: must be in 0..9 (deflate level)", compression_level);
  if (trajectory_runs < 0)
    return fmt::format("output.trajectory_runs = {}: must be >= 0 (runs per cell whose truth and "
                       "estimate histories are stored; 0 disables)", trajectory_runs);
  if (every_n_gps_epochs && *every_n_gps_epochs < 1)
    return fmt::format("output.every_n_gps_epochs = {}: must be >= 1", *every_n_gps_epochs);
  return std::nullopt;
}

namespace {

void parse_output(const TomlTable& t, OutputOptions& o) {
  if (t.has("every_n_gps_epochs") && t.has("record_interval_s"))
    t.fail("record_interval_s", "give either every_n_gps_epochs or record_interval_s, not both");
  if (t.has("every_n_gps_epochs")) {
    const long long n = t.get_int("every_n_gps_epochs");
    if (n < 1) t.fail("every_n_gps_epochs", "must be >= 1");
    o.every_n_gps_epochs = static_cast<int>(n);
  }
  if (t.has("record_interval_s")) {
    const double dt = t.get_double("record_interval_s");
    if (!(dt > 0.0 && std::isfinite(dt))) t.fail("record_interval_s", "must be > 0 (s)");
    o.record_interval = dt;
  }
  if (t.has("full_covariance")) o.full_covariance = t.get_bool("full_covariance", false);
  const long long level = t.get_int("compression_level", o.compression_level);
  if (level < 0 || level > 9) t.fail("compression_level", "must be in 0..9 (deflate level)");
  o.compression_level = static_cast<int>(level);
  o.innovations = t.get_bool("innovations", o.innovations);
  o.exclude_large_error_runs = t.get_bool("exclude_large_error_runs", o.exclude_large_error_runs);
  o.lincov = t.get_bool("lincov", o.lincov);
  const long long k = t.get_int("trajectory_runs", o.trajectory_runs);
  if (k < 0 || k > std::numeric_limits<int>::max())
    t.fail("trajectory_runs", "must be >= 0 (runs per cell whose truth and estimate are stored; 0 disables)");
  o.trajectory_runs = static_cast<int>(k);
  if (auto m = o.validate()) t.fail("trajectory_runs", *m);
  t.finish();
}

std::string cell_name(const Campaign& c, const std::vector<int>& level) {
  std::string name;
  for (std::size_t i = 0; i < c.factors.size(); ++i) {
    const Factor& f = c.factors[i];
    if (!f.varies()) continue;
    if (!name.empty()) name += ", ";
    name += std::string(factor_key(f.id)) + "=" + f.levels[static_cast<std::size_t>(level[i])].text;
  }
  return name.empty() ? "base" : name;
}

}  // namespace

const char* factor_key(FactorId id) { return kFactorKeys[static_cast<int>(id)]; }

bool factor_is_numeric(FactorId id) {
  switch (id) {
    case FactorId::kTrajectory:
    case FactorId::kImuGrade:
    case FactorId::kOutageKind:
    case FactorId::kCoupling:
    case FactorId::kFilterStates: return false;
    default: return true;
  }
}

std::vector<const Factor*> Campaign::varying_factors() const {
  std::vector<const Factor*> v;
  for (const Factor& f : factors)
    if (f.varies()) v.push_back(&f);
  return v;
}

Scenario apply_cell_factors(const Campaign& c, const std::vector<int>& level) {
  Scenario s = c.base;
  s.seed = c.seed;
  auto lv = [&](FactorId id) -> const FactorLevel* {
    for (std::size_t i = 0; i < c.factors.size(); ++i)
      if (c.factors[i].id == id) return &c.factors[i].levels[static_cast<std::size_t>(level[i])];
    return nullptr;
  };
  if (const FactorLevel* l = lv(FactorId::kTrajectory)) apply_trajectory(s, l->text, c.base_dir);
  if (const FactorLevel* l = lv(FactorId::kImuGrade)) apply_imu_grade(s, l->text, c.base_dir);
  if (const FactorLevel* l = lv(FactorId::kGpsRate)) apply_gps_rate(s, l->number);
  if (const FactorLevel* len = lv(FactorId::kOutageLength)) {
    OutageSpec spec;
    spec.length = len->number;
    if (const FactorLevel* l = lv(FactorId::kOutageStart)) spec.start = l->number;
    else spec.start = c.base.gnss.outages.front().start;  // checked at parse time
    if (const FactorLevel* l = lv(FactorId::kOutageKind)) spec.kind = l->text;
    if (const FactorLevel* l = lv(FactorId::kJammingPeak)) spec.jamming_peak_db = l->number;
    if (const FactorLevel* l = lv(FactorId::kJammingRamp)) spec.jamming_ramp = l->number;
    apply_outage(s, spec);
  }
  if (const FactorLevel* l = lv(FactorId::kCoupling)) apply_coupling(s, l->text);
  if (const FactorLevel* l = lv(FactorId::kRScale)) apply_r_scale(s, l->number);
  if (const FactorLevel* l = lv(FactorId::kQScale)) apply_q_scale(s, l->number);
  if (const FactorLevel* l = lv(FactorId::kFilterStates)) apply_filter_states(s, l->text);

  const OutputOptions& o = c.output;
  // The campaign's record interval replaces the scenario's, IMU-step records included.
  if (o.every_n_gps_epochs || o.record_interval) s.record.every_n_imu_steps = 0;
  if (o.every_n_gps_epochs) s.record.every_n_gps_epochs = *o.every_n_gps_epochs;
  if (o.record_interval) {
    const double n = *o.record_interval * s.gnss.rate_hz;
    const double rounded = std::round(n);
    if (rounded < 1.0 || std::abs(n - rounded) > 1e-9 * std::max(1.0, n))
      throw ConfigError(fmt::format(
          "{}: key 'output.record_interval_s': {} s is not a whole number of GPS epochs at {} Hz",
          c.file_path, *o.record_interval, s.gnss.rate_hz));
    s.record.every_n_gps_epochs = static_cast<int>(rounded);
  }
  if (o.full_covariance) s.record.full_covariance = *o.full_covariance;
  // Summary campaigns never store P; do not make the runs carry it.
  if (c.store == StoreMode::kSummary) s.record.full_covariance = false;
  return s;
}

Campaign parse_campaign_string(const std::string& text, const std::string& name,
                               const std::string& base_dir,
                               const std::optional<std::string>& scenario_text) {
  const TomlTable root = TomlTable::parse_string(text, name);
  Campaign c;
  c.text = text;
  c.file_path = name;
  c.base_dir = base_dir;
  c.name = root.get_string("name");
  if (c.name.empty()) root.fail("name", "must not be empty");
  c.description = root.get_string("description", "");

  const long long runs = root.get_int("runs");
  if (runs < 1 || runs > static_cast<long long>(kMaxRunsPerCell))
    root.fail("runs", fmt::format("must be within [1, {}] (runs per cell)", kMaxRunsPerCell));
  c.runs = static_cast<std::uint32_t>(runs);

  const std::string store = root.get_string("store", "full");
  if (store == "full") c.store = StoreMode::kFull;
  else if (store == "summary") c.store = StoreMode::kSummary;
  else root.fail("store", "unknown value \"" + store + "\"; expected \"full\" or \"summary\"");

  // Base scenario: inline [scenario], a scenario file, or the built-in default.
  if (root.has("scenario_file") && root.has("scenario"))
    root.fail("scenario_file", "give either scenario_file or a [scenario] table, not both");
  if (root.has("scenario_file")) {
    std::filesystem::path p(root.get_string("scenario_file"));
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    const std::string path = p.lexically_normal().string();
    c.scenario_file = path;
    if (scenario_text) {
      c.scenario_text = *scenario_text;
      c.base = parse_scenario_string(*scenario_text, path, std::filesystem::path(path).parent_path().string());
    } else {
      if (!std::filesystem::is_regular_file(path)) root.fail("scenario_file", "file not found: " + path);
      c.scenario_text = read_text(path);
      c.base = parse_scenario_file(path);
    }
  } else if (auto sc = root.find_table("scenario")) {
    c.base = parse_scenario_table(*sc, base_dir);
  } else {
    c.base = default_scenario();
  }
  if (root.has("seed")) {
    const long long seed = root.get_int("seed");
    if (seed < 0) root.fail("seed", "must be >= 0");
    c.seed = static_cast<std::uint64_t>(seed);
  } else {
    c.seed = c.base.seed;
  }

  if (auto out = root.find_table("output")) parse_output(*out, c.output);

  // Grid.
  std::vector<std::string> grid_keys;
  if (auto grid = root.find_table("grid")) {
    for (const std::string& key : grid->keys()) {
      const auto id = factor_from_key(key);
      if (!id) grid->fail(key, "unknown factor; expected one of " + known_factor_list());
      Factor f;
      f.id = *id;
      f.levels = read_levels(*grid, key, factor_is_numeric(*id));
      check_levels(*grid, key, f, base_dir);
      c.factors.push_back(std::move(f));
    }
    const bool has_len = find_factor(c.factors, FactorId::kOutageLength) != nullptr;
    for (FactorId dep : {FactorId::kOutageStart, FactorId::kOutageKind, FactorId::kJammingPeak,
                         FactorId::kJammingRamp})
      if (find_factor(c.factors, dep) && !has_len)
        grid->fail(factor_key(dep), "needs grid.outage_s (the outage length list)");
    if (has_len && !find_factor(c.factors, FactorId::kOutageStart) && c.base.gnss.outages.empty())
      grid->fail("outage_s",
                 "set grid.outage_start_s: the base scenario has no outage to take the start from");
    // Two places naming the states would leave the reader guessing which one a cell has.
    if (find_factor(c.factors, FactorId::kFilterStates) && c.base.filter.has_augmented_states())
      grid->fail("filter_states", "the base scenario's [filter] states already sets optional states; "
                                  "give them in one place");
    grid->finish();
  }
  std::sort(c.factors.begin(), c.factors.end(),
            [](const Factor& a, const Factor& b) { return a.id < b.id; });

  // Exclusions.
  std::vector<Exclusion> excl;
  const std::vector<TomlTable> ex_tables = root.array_of_tables("exclude");
  for (std::size_t e = 0; e < ex_tables.size(); ++e) {
    const TomlTable& t = ex_tables[e];
    Exclusion x;
    x.where = fmt::format("{}: [[exclude]] #{}", name, e + 1);
    const std::vector<std::string> keys = t.keys();
    if (keys.empty()) throw ConfigError(x.where + " is empty");
    for (const std::string& key : keys) {
      const auto id = factor_from_key(key);
      if (!id) t.fail(key, "unknown factor; expected one of " + known_factor_list());
      int fi = -1;
      for (std::size_t i = 0; i < c.factors.size(); ++i)
        if (c.factors[i].id == *id) fi = static_cast<int>(i);
      if (fi < 0) t.fail(key, "is not a factor of [grid]");
      const FactorLevel value = factor_is_numeric(*id) ? numeric_level(t.get_double(key))
                                                        : FactorLevel{t.get_string(key), 0.0};
      const auto& levels = c.factors[static_cast<std::size_t>(fi)].levels;
      int li = -1;
      for (std::size_t i = 0; i < levels.size(); ++i)
        if (levels[i] == value) li = static_cast<int>(i);
      if (li < 0) t.fail(key, "value " + value.text + " is not one of the grid's levels");
      x.factor_level.emplace_back(fi, li);
    }
    t.finish();
    excl.push_back(std::move(x));
  }
  root.finish();

  // Expand: row-major over factors (the first factor varies slowest).
  std::vector<int> level(c.factors.size(), 0);
  std::vector<int> excl_hits(excl.size(), 0);
  for (bool done = false; !done;) {
    bool excluded = false;
    for (std::size_t e = 0; e < excl.size(); ++e) {
      bool match = true;
      for (const auto& [fi, li] : excl[e].factor_level)
        match = match && level[static_cast<std::size_t>(fi)] == li;
      if (match) {
        ++excl_hits[e];
        excluded = true;
      }
    }
    if (!excluded) {
      Cell cell;
      cell.index = static_cast<int>(c.cells.size());
      cell.level = level;
      cell.name = cell_name(c, level);
      try {
        cell.scenario = apply_cell_factors(c, level);
      } catch (const std::exception& e) {
        throw ConfigError(fmt::format("{}: cell '{}': {}", name, cell.name, e.what()));
      }
      cell.scenario.name = c.name + " / " + cell.name;
      if (auto m = cell.scenario.validate())
        throw ConfigError(fmt::format("{}: cell '{}': {}", name, cell.name, *m));
      c.cells.push_back(std::move(cell));
    }
    done = true;  // odometer step: the last factor varies fastest
    for (std::size_t i = c.factors.size(); i-- > 0;) {
      if (++level[i] < static_cast<int>(c.factors[i].levels.size())) {
        done = false;
        break;
      }
      level[i] = 0;
    }
  }
  for (std::size_t e = 0; e < excl.size(); ++e)
    if (excl_hits[e] == 0) throw ConfigError(excl[e].where + " matches no cell of the grid");
  if (c.cells.empty()) throw ConfigError(name + ": every cell of the grid is excluded by [[exclude]]");
  return c;
}

Campaign parse_campaign_file(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(path + ": campaign file not found");
  Campaign c = parse_campaign_string(read_text(path), path,
                                     std::filesystem::path(path).parent_path().string());
  c.input_files = digest_input_files(c);
  return c;
}

}  // namespace navmc::mc
