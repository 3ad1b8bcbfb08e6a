// Reader of the campaign results file: the schema module (navmc/montecarlo/results_schema.hpp,
// montecarlo/SCHEMA.md) names, types and versions everything read here, and all HDF5 access goes
// through navmc/montecarlo/h5.hpp.
#include "navmc/analysis/campaign_file.hpp"

#include "navmc/filter/state_layout.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/file_extent.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_schema.hpp"
#include "navmc/run/run_record.hpp"
#include "denial_window.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>

namespace navmc::analysis {
namespace {

namespace h5 = mc::h5;
namespace schema = mc::schema;
namespace ds = schema::ds;
using schema::AttrReader;
using schema::CellExtent;
using schema::DatasetDef;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

static_assert(sizeof(StoredInnovation) == sizeof(schema::InnovationRecord) &&
                  offsetof(StoredInnovation, prn) == offsetof(schema::InnovationRecord, prn) &&
                  offsetof(StoredInnovation, kind) == offsetof(schema::InnovationRecord, kind) &&
                  offsetof(StoredInnovation, accepted) == offsetof(schema::InnovationRecord, accepted) &&
                  offsetof(StoredInnovation, normalized) == offsetof(schema::InnovationRecord, normalized),
              "StoredInnovation is read with the schema's in-memory innovation type");

// Schema and HDF5 errors become AnalysisInputError; the schema's messages name the file already,
// HDF5's get it prepended.
template <typename F>
auto guarded(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const AnalysisInputError&) {
    throw;
  } catch (const schema::FormatError& e) {
    throw AnalysisInputError(e.what());
  } catch (const std::runtime_error& e) {
    throw AnalysisInputError(path + ": " + e.what());
  }
}

std::string cell_where(const std::string& path, const CellInfo& c) {
  return fmt::format("{}: cell `{}` ({})", path, c.name, c.group);
}

// The cell's own vocabulary (1.3), else the base state table's first n_states states and the
// blocks inside them (what the 17- and 15-state filters of older files had).
void read_state_vocabulary(const AttrReader& a, CellInfo& c) {
  namespace k = schema::cell;
  if (auto v = a.get_if_written<std::vector<std::string>>(k::kCellStateNames)) {
    c.state_names = *v;
    c.state_units = a.get<std::vector<std::string>>(k::kCellStateUnits);
    c.nees_blocks = a.get<std::vector<std::string>>(k::kCellNeesBlocks);
    c.nees_block_dof = a.get<std::vector<std::int64_t>>(k::kCellNeesBlockDof);
    if (static_cast<int>(c.state_names.size()) != c.n_states || c.state_units.size() != c.state_names.size() ||
        c.nees_block_dof.size() != c.nees_blocks.size() || c.nees_blocks.empty() ||
        c.nees_blocks.size() > static_cast<std::size_t>(kMaxRecordedBlocks))
      throw schema::FormatError(fmt::format("{}: state_names/state_units ({}/{}) do not match n_states = {}, or "
                                            "nees_blocks/nees_block_dof differ in length or exceed {}",
                                            a.where(), c.state_names.size(), c.state_units.size(), c.n_states,
                                            kMaxRecordedBlocks));
    std::int64_t dof = 0;
    for (std::int64_t d : c.nees_block_dof) dof += d;
    if (dof != c.n_states)
      throw schema::FormatError(fmt::format("{}: nees_block_dof sums to {}, not n_states = {}", a.where(), dof,
                                            c.n_states));
    return;
  }
  for (const state::StateBlock& b : state::kStateBlocks) {
    if (b.offset + b.size > c.n_states) break;
    for (int i = 0; i < b.size; ++i) {
      c.state_names.emplace_back(b.names[static_cast<std::size_t>(i)]);
      c.state_units.emplace_back(b.units[static_cast<std::size_t>(i)]);
    }
    c.nees_blocks.emplace_back(b.name);
    c.nees_block_dof.push_back(b.nees_dof);
  }
}

// Check that an attribute of the schema is there with its type, whatever the type.
void require(const AttrReader& a, const schema::AttrDef& d) {
  if (!a.written(d)) return;
  switch (d.type) {
    case schema::AttrType::kString: a.get<std::string>(d); break;
    case schema::AttrType::kStrings: a.get<std::vector<std::string>>(d); break;
    case schema::AttrType::kF64: a.get<double>(d); break;
    case schema::AttrType::kF64s: a.get<std::vector<double>>(d); break;
    case schema::AttrType::kI64: a.get<std::int64_t>(d); break;
    case schema::AttrType::kI64s: a.get<std::vector<std::int64_t>>(d); break;
    case schema::AttrType::kU64: a.get<std::uint64_t>(d); break;
  }
}

// Root values every reader path relies on, checked against each other (a crafted or damaged
// file must give a message, not an out-of-range index later).
void check_root_values(const AttrReader& root, const std::string& path) {
  namespace r = schema::root;
  if (const auto paths = root.get_if_written<std::vector<std::string>>(r::kInputFiles)) {
    const auto digests = root.get<std::vector<std::string>>(r::kInputDigests);
    if (paths->size() != digests.size())
      throw AnalysisInputError(fmt::format("{}: root attributes `input_files` ({} entries) and `input_digests` ({}) "
                                           "differ in length",
                                           path, paths->size(), digests.size()));
  }
  const std::int64_t runs = root.get<std::int64_t>(r::kRunsPerCell);
  if (runs < 1 || runs > static_cast<std::int64_t>(mc::kMaxRunsPerCell))
    throw AnalysisInputError(fmt::format("{}: root attribute `runs_per_cell` = {} is outside [1, {}]", path, runs,
                                         mc::kMaxRunsPerCell));
  const std::string store = root.get<std::string>(r::kStore);
  if (store != "full" && store != "summary")
    throw AnalysisInputError(fmt::format("{}: root attribute `store` = \"{}\"; expected \"full\" or \"summary\"",
                                         path, store));
}

// ---- opening ----

struct FileContext {
  const std::string& path;
  int minor;
  std::string store;
  std::int64_t runs;  ///< root runs_per_cell
};

// An int attribute as int; values outside int's range become -1, which every check below refuses
// (a plain cast would wrap 2^32 + 4 to a plausible 4).
int narrow(std::int64_t v) {
  return v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max() ? static_cast<int>(v) : -1;
}

// Cell values the analysis indexes or divides by, checked before any use: a crafted `n_states`
// or `runs` would otherwise size arrays wrongly (out-of-range reads), a zero interval divide.
void check_cell_values(const FileContext& fc, const AttrReader& a, const CellInfo& c) {
  namespace k = schema::cell;
  auto bad = [&](const schema::AttrDef& d, const std::string& value, const std::string& expected) {
    throw AnalysisInputError(fmt::format("{}: attribute `{}` = {}; expected {}", a.where(), d.name, value, expected));
  };
  if (c.runs != fc.runs) bad(k::kRuns, std::to_string(c.runs), fmt::format("{} (root runs_per_cell)", fc.runs));
  if (c.coupling != "tight" && c.coupling != "loose" && c.coupling != "ins-only")
    bad(k::kCoupling, "\"" + c.coupling + "\"", "\"tight\", \"loose\" or \"ins-only\"");
  // A tightly coupled filter records 17 states, more with optional blocks (format >= 1.3: the
  // cell's state vocabulary names them).
  const bool tight = c.coupling == "tight";
  const bool cell_vocabulary = a.written(k::kCellStateNames);
  if (tight ? !(c.n_states == 17 || (cell_vocabulary && c.n_states > 17 && c.n_states <= kMaxRecordedStates))
            : c.n_states != 15)
    bad(k::kNStates, std::to_string(c.n_states),
        tight ? fmt::format("17 (or up to {} with optional states) for coupling \"tight\"", kMaxRecordedStates)
              : fmt::format("15 for coupling \"{}\"", c.coupling));
  if (!(c.record_interval > 0.0 && std::isfinite(c.record_interval)))
    bad(k::kRecordIntervalS, fmt::format("{}", c.record_interval), "a finite interval > 0 (s)");
  if (c.outage_start.size() != c.outage_length.size() || c.outage_start.size() != c.outage_kind.size())
    bad(k::kOutageLengthS, fmt::format("{} entries", c.outage_length.size()),
        fmt::format("as many as eff_outage_start_s and eff_outage_kind ({}, {})", c.outage_start.size(),
                    c.outage_kind.size()));
  if (c.jamming_time.size() != c.jamming_js_db.size())
    bad(k::kJammingJsDb, fmt::format("{} entries", c.jamming_js_db.size()),
        fmt::format("as many as eff_jamming_time_s ({})", c.jamming_time.size()));
}

void read_cell_attrs(const FileContext& fc, const AttrReader& a, const h5::Id& g, CellInfo& c) {
  namespace k = schema::cell;
  c.index = narrow(a.get<std::int64_t>(k::kIndex));
  c.runs = narrow(a.get<std::int64_t>(k::kRuns));
  c.n_states = narrow(a.get<std::int64_t>(k::kNStates));
  c.coupling = a.get<std::string>(k::kCoupling);
  c.imu_grade = a.get<std::string>(k::kImuGrade);
  c.filter_imu_grade = a.get<std::string>(k::kFilterImuGrade);
  c.r_scale = a.get<double>(k::kRScale);
  c.q_scale = a.get<double>(k::kQScale);
  c.record_interval = a.get<double>(k::kRecordIntervalS);
  c.gps_rate_hz = a.get<double>(k::kGpsRateHz);
  c.outage_start = a.get<std::vector<double>>(k::kOutageStartS);
  c.outage_length = a.get<std::vector<double>>(k::kOutageLengthS);
  c.outage_kind = a.get<std::vector<std::string>>(k::kOutageKind);
  c.jamming_time = a.get<std::vector<double>>(k::kJammingTimeS);
  c.jamming_js_db = a.get<std::vector<double>>(k::kJammingJsDb);
  if (const auto m = a.get_if_written<std::int64_t>(k::kMatchedModel)) c.matched_model = *m != 0;
  if (const auto x = a.get_if_written<double>(k::kLargeErrorPositionM)) c.large_error_position = *x;
  if (const auto x = a.get_if_written<std::int64_t>(k::kExcludeLargeErrors)) c.exclude_large_errors = *x != 0;
  c.matched_model_reason = a.get_if_written<std::string>(k::kMatchedModelReason).value_or("");
  const bool jammer = std::any_of(c.jamming_js_db.begin(), c.jamming_js_db.end(), [](double x) { return x > 0.0; });
  c.denial_kind =
      a.get_if_written<std::string>(k::kDenialKind).value_or(schema::denial_kind(c.outage_kind, jammer));
  for (const schema::AttrDef& d : schema::cell_attrs()) require(a, d);
  check_cell_values(fc, a, c);
  read_state_vocabulary(a, c);
  c.width = recorded_width(c.n_states);
  c.block_width = recorded_block_width(static_cast<int>(c.nees_blocks.size()));
  c.factors = a.get<std::vector<std::string>>(k::kFactors);
  for (const std::string& key : c.factors) {
    if (!h5::has_attr(g, key))
      throw schema::FormatError(fmt::format("{}: attribute `{}` (a varying factor) missing", a.where(), key));
    if (h5::attr_info(g, key).type_class == h5::TypeClass::kString)
      c.factor_values.push_back(h5::read_attr_string(g, key));
    else
      c.factor_values.push_back(fmt::format("{}", h5::read_attr_double(g, key)));
  }
}

// Every dataset this cell must hold in the file's version, checked for type and shape.
void check_cell_datasets(const FileContext& fc, const h5::Id& g, const CellExtent& e, const std::string& where,
                         CellInfo& c, bool full_covariance) {
  using schema::Presence;
  const bool full = fc.store == "full";
  for (const DatasetDef& d : schema::cell_datasets()) {
    if (d.since_minor > fc.minor) continue;
    const bool present = h5::exists(g, d.name);
    bool required = false;
    switch (d.presence) {
      case Presence::kAlways: required = true; break;
      case Presence::kFullStore: required = full; break;
      case Presence::kFullCovariance: required = full && full_covariance; break;
      case Presence::kInnovations: required = full && h5::exists(g, ds::kInnovations); break;
      case Presence::kShowcase: required = h5::exists(g, ds::kTruthStates) || h5::exists(g, ds::kEstimateStates); break;
    }
    if (required || present) schema::open_checked(g, d, e, where);
  }
  c.has_histories = full;
  c.has_covariance = full && full_covariance;
  c.has_innovations = full && h5::exists(g, ds::kInnovations);
  c.has_att_error_ned = full && h5::exists(g, ds::kAttErrorNedDeg);
  c.has_gps_whiteness = fc.minor >= schema::dataset(ds::kRunWhitenessLagSum).since_minor;
}

CellInfo read_cell(const FileContext& fc, const h5::Id& file, const std::string& group_name) {
  CellInfo c;
  c.group = std::string(schema::kCellsGroup) + "/" + group_name;
  const h5::Id g = h5::open_group(file, c.group);
  {
    const AttrReader named(g, fmt::format("{}: cell group `{}`", fc.path, c.group), fc.minor);
    c.name = named.get<std::string>(schema::cell::kName);
    if (c.name.empty()) c.name = group_name;
  }
  const std::string where = cell_where(fc.path, c);
  const AttrReader a(g, where, fc.minor);
  read_cell_attrs(fc, a, g, c);
  CellExtent e;
  e.runs = static_cast<hsize_t>(std::max(0, c.runs));
  e.states = static_cast<hsize_t>(c.width);
  e.blocks = static_cast<hsize_t>(c.block_width);
  if (!h5::exists(g, ds::kTime)) throw schema::FormatError(where + ": dataset `time` missing");
  e.epochs = h5::dims(h5::open_dataset(g, ds::kTime)).at(0);
  if (h5::exists(g, ds::kTruthStates)) {
    const std::vector<hsize_t> d = h5::dims(h5::open_dataset(g, ds::kTruthStates));
    e.showcase_runs = d.empty() ? 0 : std::min(d[0], e.runs);
  }
  check_cell_datasets(fc, g, e, where, c, a.get<std::int64_t>(schema::cell::kFullCovariance) == 1);
  c.trajectory_runs = static_cast<int>(e.showcase_runs);
  const bool has_run_windows = fc.minor >= schema::dataset(ds::kRunDenialStartS).since_minor;
  if (!has_run_windows || !detail::window_from_runs(g, e, where, c)) detail::window_from_schedule(c);
  return c;
}

}  // namespace

std::string CellInfo::factor(const std::string& key) const {
  for (std::size_t i = 0; i < factors.size(); ++i)
    if (factors[i] == key && i < factor_values.size()) return factor_values[i];
  return "";
}

bool CellInfo::denial_window(double& start, double& end) const {
  if (denial_source == DenialSource::kNone || !(denial_end > denial_start)) return false;
  start = denial_start;
  end = denial_end;
  return true;
}

struct CampaignFile::Impl {
  h5::Id file;
  int minor = 0;
};

CampaignFile::CampaignFile(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  if (!std::filesystem::exists(path)) throw AnalysisInputError(path + ": no such file");
  if (const auto problem = mc::truncation_problem(path)) throw AnalysisInputError(*problem);
  if (!h5::is_hdf5(path))
    throw AnalysisInputError(path + ": not an HDF5 file (expected a campaign written by `navmc run`)");
  guarded(path, [&] {
    try {
      // A file no writer has open needs no SWMR read, whose metadata retries would make a
      // damaged superblock (bad checksum) take minutes to fail; a plain read-only open fails at once.
      impl_->file = mc::hdf5_extent(path).open_for_writing ? h5::open_file_for_reading(path) : h5::open_file(path, false);
    } catch (const std::runtime_error& e) {
      throw AnalysisInputError(path + ": cannot open the HDF5 file (" + e.what() + ")");
    }
    const h5::Id& f = impl_->file;
    namespace r = schema::root;
    const bool has_format = h5::has_attr(f, r::kFormat.name) &&
                            h5::attr_info(f, r::kFormat.name).type_class == h5::TypeClass::kString;
    const std::string format = has_format ? h5::read_attr_string(f, r::kFormat.name) : "";
    if (format != schema::kFormatName)
      throw AnalysisInputError(fmt::format(
          "{}: not a navmc campaign file (root attribute `format` is {}, expected \"{}\")", path,
          has_format ? "\"" + format + "\"" : "missing", schema::kFormatName));
    const std::vector<std::int64_t> v = h5::has_attr(f, r::kFormatVersion.name)
                                            ? h5::read_attr_ints(f, r::kFormatVersion.name)
                                            : std::vector<std::int64_t>{};
    if (v.size() != 2)
      throw AnalysisInputError(path + ": root attribute `format_version` missing or not {major, minor}");
    version_ = {v[0], v[1]};
    if (version_[0] != schema::kFormatMajor)
      throw AnalysisInputError(fmt::format(
          "{}: campaign format version {}.{} is not supported (this navmc reads {}.x); use the navmc "
          "version that wrote it",
          path, version_[0], version_[1], schema::kFormatMajor));
    impl_->minor = static_cast<int>(std::max<std::int64_t>(0, version_[1]));
    const AttrReader root(f, path + ": root group", impl_->minor);
    for (const schema::AttrDef& d : schema::root_attrs()) require(root, d);
    check_root_values(root, path);
    const FileContext fc{path, impl_->minor, root.get<std::string>(r::kStore), root.get<std::int64_t>(r::kRunsPerCell)};
    if (!h5::exists(f, schema::kCellsGroup)) throw AnalysisInputError(path + ": group `/cells` missing");
    std::vector<std::string> names = h5::member_names(h5::open_group(f, schema::kCellsGroup));
    std::sort(names.begin(), names.end());
    const std::int64_t n_cells = root.get<std::int64_t>(r::kNCells);
    if (n_cells != static_cast<std::int64_t>(names.size()))
      throw AnalysisInputError(fmt::format("{}: root attribute `n_cells` = {} but group `/cells` holds {} cell groups",
                                           path, n_cells, names.size()));
    for (const std::string& n : names) {
      cells_.push_back(read_cell(fc, f, n));
      if (n != schema::cell_group_name(cells_.back().index))
        throw AnalysisInputError(fmt::format("{}: cell group `{}` has attribute `index` = {}", path, n,
                                             cells_.back().index));
    }
  });
  if (cells_.empty()) throw AnalysisInputError(path + ": the campaign has no cells");
}

CampaignFile::~CampaignFile() = default;

const CellInfo& CampaignFile::cell(const std::string& name) const {
  for (const CellInfo& c : cells_)
    if (c.name == name || c.group == std::string(schema::kCellsGroup) + "/" + name || c.group == name) return c;
  for (const CellInfo& c : cells_)
    if (fmt::format("{}", c.index) == name) return c;
  std::string list;
  for (const CellInfo& c : cells_) list += fmt::format("\n  {} ({})", c.name, c.index);
  throw AnalysisInputError(fmt::format("{}: no cell named `{}`; the cells are:{}", path_, name, list));
}

std::vector<std::pair<std::string, std::string>> CampaignFile::input_files() const {
  return guarded(path_, [&] {
    std::vector<std::pair<std::string, std::string>> out;
    const AttrReader root(impl_->file, path_ + ": root group", impl_->minor);
    const auto paths = root.get_if_written<std::vector<std::string>>(schema::root::kInputFiles);
    const auto digests = root.get_if_written<std::vector<std::string>>(schema::root::kInputDigests);
    if (!paths || !digests) return out;
    for (std::size_t i = 0; i < paths->size() && i < digests->size(); ++i) out.emplace_back((*paths)[i], (*digests)[i]);
    return out;
  });
}

std::string CampaignFile::root_string(const std::string& name) const {
  return guarded(path_, [&]() -> std::string {
    const h5::Id& f = impl_->file;
    const auto& defs = schema::root_attrs();
    const auto def = std::find_if(defs.begin(), defs.end(), [&](const schema::AttrDef& d) { return name == d.name; });
    if (def == defs.end() && !h5::has_attr(f, name)) return "";
    const schema::AttrDef d = def != defs.end() ? *def : schema::AttrDef{name.c_str(), schema::AttrType::kString, 0};
    if (d.type != schema::AttrType::kString)
      throw AnalysisInputError(fmt::format("{}: root attribute `{}` is not a string", path_, name));
    return AttrReader(f, path_ + ": root group", impl_->minor).get<std::string>(d);
  });
}

namespace {

// Opens the datasets of one cell, checked against the cell's current extent (the epoch axis of
// a file still being written grows).
struct CellReader {
  const std::string& path;
  const CellInfo& cell;
  h5::Id group;
  CellExtent extent;
  std::string where;

  CellReader(const h5::Id& file, const std::string& p, const CellInfo& c)
      : path(p), cell(c), group(h5::open_group(file, c.group)), where(cell_where(p, c)) {
    extent.runs = static_cast<hsize_t>(std::max(0, c.runs));
    extent.epochs = h5::dims(h5::open_dataset(group, ds::kTime)).at(0);
    extent.showcase_runs = static_cast<hsize_t>(std::max(0, c.trajectory_runs));
    extent.states = static_cast<hsize_t>(c.width);
    extent.blocks = static_cast<hsize_t>(c.block_width);
  }
  h5::Id open(const char* name) const { return schema::open_checked(group, schema::dataset(name), extent, where); }
  template <typename T>
  std::vector<T> whole(const char* name) const {
    const h5::Id d = open(name);
    const std::vector<hsize_t> dims = h5::dims(d);
    hsize_t n = 1;
    for (hsize_t x : dims) n *= x;
    std::vector<T> out(n);
    h5::read(d, std::vector<hsize_t>(dims.size(), 0), dims, out.data());
    return out;
  }
  // Row `run` of a [R, E] (width 0) or [R, E, width] dataset.
  template <typename T>
  void run_row(const char* name, hsize_t run, hsize_t width, std::vector<T>& out, T fill) const {
    const hsize_t E = extent.epochs;
    out.assign(E * std::max<hsize_t>(width, 1), fill);
    if (width == 0) h5::read(open(name), {run, 0}, {1, E}, out.data());
    else h5::read(open(name), {run, 0, 0}, {1, E, width}, out.data());
  }
};

}  // namespace

std::vector<int> CampaignFile::run_status(const CellInfo& cell) const {
  return guarded(path_, [&] {
    const CellReader c(impl_->file, path_, cell);
    const std::vector<std::uint8_t> done = c.whole<std::uint8_t>(ds::kRunDone);
    const std::vector<std::int8_t> status = c.whole<std::int8_t>(ds::kRunStatus);
    std::vector<int> out(status.size(), -1);
    for (std::size_t i = 0; i < status.size() && i < done.size(); ++i)
      out[i] = done[i] ? static_cast<int>(status[i]) : -1;
    return out;
  });
}

std::vector<int> CampaignFile::ok_runs(const CellInfo& cell) const {
  std::vector<int> out;
  const std::vector<int> s = run_status(cell);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] == 0) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> CampaignFile::run_large_error(const CellInfo& cell) const {
  return guarded(path_, [&] {
    if (version_[1] < schema::dataset(ds::kRunLargeError).since_minor)
      return std::vector<int>(static_cast<std::size_t>(std::max(0, cell.runs)), 0);
    const CellReader c(impl_->file, path_, cell);
    const std::vector<std::uint8_t> flag = c.whole<std::uint8_t>(ds::kRunLargeError);
    return std::vector<int>(flag.begin(), flag.end());
  });
}

std::vector<int> CampaignFile::statistics_runs(const CellInfo& cell) const {
  const std::vector<int> status = run_status(cell);
  const std::vector<int> large = run_large_error(cell);
  std::vector<int> out;
  for (std::size_t i = 0; i < status.size(); ++i)
    if (schema::enters_statistics(status[i], i < large.size() && large[i] != 0, cell.exclude_large_errors))
      out.push_back(static_cast<int>(i));
  return out;
}

std::vector<double> CampaignFile::run_scalar(const CellInfo& cell, const std::string& dataset) const {
  const auto& defs = schema::cell_datasets();
  const auto d = std::find_if(defs.begin(), defs.end(), [&](const DatasetDef& x) { return dataset == x.name; });
  if (d == defs.end() || d->shape != schema::Shape::kRun || d->since_minor > impl_->minor)
    throw AnalysisInputError(fmt::format("{}: `{}` is not a per-run dataset of format {}.{} files", cell_where(path_, cell),
                                         dataset, version_[0], version_[1]));
  return guarded(path_, [&] { return CellReader(impl_->file, path_, cell).whole<double>(d->name); });
}

AccumulatorSlots CampaignFile::accumulator(const CellInfo& cell) const {
  return guarded(path_, [&] {
    const CellReader c(impl_->file, path_, cell);
    AccumulatorSlots a;
    for (double x : c.whole<std::int64_t>(ds::kAccumulatorLastRun)) a.last_run.push_back(static_cast<double>(x));
    a.values = c.whole<double>(ds::kAccumulator);
    return a;
  });
}

CellStats CampaignFile::stats(const CellInfo& cell) const {
  return guarded(path_, [&] {
    const CellReader c(impl_->file, path_, cell);
    CellStats s;
    s.width = cell.width;
    s.block_width = cell.block_width;
    s.time = c.whole<double>(ds::kTime);
    s.count = c.whole<std::int64_t>(ds::kCount);
    s.error_mean = c.whole<double>(ds::kErrorMean);
    s.error_std = c.whole<double>(ds::kErrorStd);
    s.error_rms = c.whole<double>(ds::kErrorRms);
    s.variance_mean = c.whole<double>(ds::kVarianceMean);
    s.nees_mean = c.whole<double>(ds::kNeesMean);
    s.nees_block_mean = c.whole<double>(ds::kNeesBlockMean);
    s.nis_sum = c.whole<double>(ds::kNisSum);
    s.nis_dof_sum = c.whole<std::int64_t>(ds::kNisDofSum);
    s.ned_rms = c.whole<double>(ds::kNedErrorRms);
    s.ned_mean = c.whole<double>(ds::kNedErrorMean);
    s.horizontal_rms = c.whole<double>(ds::kHorizontalErrorRms);
    return s;
  });
}

namespace {

void read_innovations(const CellReader& c, hsize_t r, RunHistory& h) {
  const hsize_t E = c.extent.epochs;
  c.run_row(ds::kInnovationOffset, r, 0, h.innovation_offset, std::int64_t{-1});
  c.run_row(ds::kInnovationCount, r, 0, h.innovation_count, std::int16_t{0});
  std::int64_t first = std::numeric_limits<std::int64_t>::max(), last = -1;
  for (hsize_t k = 0; k < E; ++k)
    if (h.innovation_offset[k] >= 0 && h.innovation_count[k] > 0) {
      first = std::min(first, h.innovation_offset[k]);
      last = std::max(last, h.innovation_offset[k] + h.innovation_count[k]);
    }
  if (last <= first) return;
  const h5::Id rows = c.open(ds::kInnovations);
  if (static_cast<hsize_t>(last) > h5::dims(rows)[0])
    throw AnalysisInputError(fmt::format("{} run {}: `innovation_offset` points past the end of `innovations`",
                                         c.where, r));
  h.innovations.resize(static_cast<std::size_t>(last - first));
  h.innovation_first = first;
  h5::read(rows, schema::innovation_type(/*stored_form=*/false), {static_cast<hsize_t>(first)},
           {static_cast<hsize_t>(last - first)}, h.innovations.data());
}

}  // namespace

RunHistory CampaignFile::read_run(const CellInfo& cell, int run, const RunFields& fl) const {
  if (!cell.has_histories)
    throw AnalysisInputError(fmt::format(
        "{}: cell `{}` has no per-run histories (campaign written with store = \"summary\")", path_,
        cell.name));
  if (run < 0 || run >= cell.runs) throw AnalysisInputError(fmt::format("{} run {}: no such run", cell_where(path_, cell), run));
  return guarded(path_, [&] {
    const CellReader c(impl_->file, path_, cell);
    const hsize_t r = static_cast<hsize_t>(run);
    RunHistory h;
    h.epochs = static_cast<int>(c.extent.epochs);
    if (fl.nees) c.run_row(ds::kNees, r, 0, h.nees, kNaN);
    h.width = cell.width;
    h.block_width = cell.block_width;
    const auto w = static_cast<hsize_t>(cell.width), bw = static_cast<hsize_t>(cell.block_width);
    if (fl.error) c.run_row(ds::kError, r, w, h.error, kNaN);
    if (fl.sigma) c.run_row(ds::kSigma, r, w, h.sigma, kNaN);
    if (fl.nees_block) c.run_row(ds::kNeesBlock, r, bw, h.nees_block, kNaN);
    if (fl.nis) {
      c.run_row(ds::kNis, r, 0, h.nis, kNaN);
      c.run_row(ds::kNisDof, r, 0, h.nis_dof, std::int16_t{0});
    }
    if (fl.ned) {
      c.run_row(ds::kPosErrorNed, r, 3, h.pos_ned, kNaN);
      c.run_row(ds::kVelErrorNed, r, 3, h.vel_ned, kNaN);
      c.run_row(ds::kAttErrorRpyDeg, r, 3, h.att_rpy_deg, kNaN);
      if (cell.has_att_error_ned) c.run_row(ds::kAttErrorNedDeg, r, 3, h.att_ned_deg, kNaN);
    }
    if (fl.innovations && cell.has_innovations) read_innovations(c, r, h);
    return h;
  });
}

std::array<WhitenessSums, kWhitenessKinds> CampaignFile::gps_whiteness(const CellInfo& cell,
                                                                      const std::vector<int>& runs) const {
  if (!cell.has_gps_whiteness)
    throw AnalysisInputError(fmt::format("{}: no GPS-epoch whiteness sums (written since format 1.1; this file is {}.{})",
                                         cell_where(path_, cell), version_[0], version_[1]));
  return guarded(path_, [&] {
    const CellReader c(impl_->file, path_, cell);
    const h5::Id ls = c.open(ds::kRunWhitenessLagSum), lc = c.open(ds::kRunWhitenessLagCount);
    const h5::Id qs = c.open(ds::kRunWhitenessSqSum), qc = c.open(ds::kRunWhitenessSqCount);
    std::array<WhitenessSums, kWhitenessKinds> out{};
    // Blocks of runs: a few hundred KiB whatever R is.
    constexpr hsize_t kBlock = 4096;
    const hsize_t K = kWhitenessKinds, L = kWhitenessLags;
    std::vector<double> a(kBlock * K * L), sq(kBlock * K);
    std::vector<std::int64_t> b(kBlock * K * L), n_sq(kBlock * K);
    std::size_t i = 0;
    while (i < runs.size()) {
      const hsize_t first = static_cast<hsize_t>(runs[i]);
      hsize_t last = first;  // the block covers runs [first, first + kBlock)
      std::size_t j = i;
      while (j < runs.size() && static_cast<hsize_t>(runs[j]) < first + kBlock) last = static_cast<hsize_t>(runs[j++]);
      if (last >= c.extent.runs) throw AnalysisInputError(fmt::format("{}: run {} outside run_whiteness_*", c.where, last));
      const hsize_t n = last - first + 1;
      h5::read(ls, {first, 0, 0}, {n, K, L}, a.data());
      h5::read(lc, {first, 0, 0}, {n, K, L}, b.data());
      h5::read(qs, {first, 0}, {n, K}, sq.data());
      h5::read(qc, {first, 0}, {n, K}, n_sq.data());
      for (; i < j; ++i) {
        const hsize_t r = static_cast<hsize_t>(runs[i]) - first;
        for (hsize_t m = 0; m < K; ++m) {
          WhitenessSums& s = out[m];
          for (hsize_t l = 0; l < L; ++l) {
            s.lag_sum[l] += a[(r * K + m) * L + l];
            s.lag_count[l] += b[(r * K + m) * L + l];
          }
          s.sq_sum += sq[r * K + m];
          s.sq_count += n_sq[r * K + m];
        }
      }
    }
    return out;
  });
}

}  // namespace navmc::analysis
