// Results writer, part 1: the layout of a new file (groups, datasets, attributes) as
// results_schema.hpp and montecarlo/SCHEMA.md define it.
#include "navmc/filter/layout.hpp"
#include "navmc/montecarlo/build_identity.hpp"
#include "navmc/montecarlo/lincov_output.hpp"
#include "navmc/montecarlo/matched_model.hpp"
#include "navmc/run/recorded_states.hpp"
#include "navmc/units.hpp"
#include "results_writer_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace navmc::mc {

h5::Type numeric_type(schema::Element e) {
  using schema::Element;
  switch (e) {
    case Element::kF64: return h5::Type::kF64;
    case Element::kI64: return h5::Type::kI64;
    case Element::kI32: return h5::Type::kI32;
    case Element::kI16: return h5::Type::kI16;
    case Element::kI8: return h5::Type::kI8;
    case Element::kU8: return h5::Type::kU8;
    case Element::kU32: return h5::Type::kU32;
    case Element::kReason:
    case Element::kInnovation: break;
  }
  throw std::logic_error("results writer: no numeric HDF5 type for a string or record dataset");
}

namespace {

namespace ds = schema::ds;
namespace dsattr = schema::dsattr;
using schema::DatasetDef;
using schema::Element;
using schema::Fill;
using schema::Shape;

// Chunks: one run per chunk along the run axis (a run is written, and usually read, whole);
// ~32-70 KiB per chunk, under the 1 MiB default chunk cache.
std::vector<hsize_t> chunk_of(const DatasetDef& d, const schema::CellExtent& e) {
  const hsize_t runs = e.runs, w = schema::width_of(d, e);
  const hsize_t epochs_per_chunk = w > 8 ? 256u : 1024u;
  switch (d.shape) {
    case Shape::kRun: return {std::min<hsize_t>(runs, 4096)};
    case Shape::kRunEpoch: return {1, 1024};
    case Shape::kRunEpochW: return {1, epochs_per_chunk, w};
    case Shape::kRunEpochCov: return {1, 32, w, w};
    case Shape::kEpoch: return {1024};
    case Shape::kEpochW: return {epochs_per_chunk, w};
    case Shape::kInnovations: return {4096};
    case Shape::kSlots: return {1, 64, w};
    case Shape::kSlotIndex: return {2};
    case Shape::kRunKind: return {std::min<hsize_t>(runs, 1024), kWhitenessKinds};
    case Shape::kRunKindLag: return {std::min<hsize_t>(runs, 256), kWhitenessKinds, kWhitenessLags};
    case Shape::kShowcase: return {1, 256, w};
  }
  return {};
}

// Compress the bulky histories; run flags and the accumulator stay uncompressed (small,
// rewritten often).
bool compressed(Shape s) {
  return s == Shape::kRunEpoch || s == Shape::kRunEpochW || s == Shape::kRunEpochCov ||
         s == Shape::kInnovations || s == Shape::kEpochW || s == Shape::kShowcase;
}

// The extent of a new cell (no epochs yet) recording `layout`.
schema::CellExtent new_cell_extent(hsize_t runs, hsize_t showcase_runs, const state::Layout& layout) {
  schema::CellExtent e{runs, 0, showcase_runs};
  e.states = static_cast<hsize_t>(recorded_width(layout.size()));
  e.blocks = static_cast<hsize_t>(recorded_block_width(static_cast<int>(layout.blocks().size())));
  return e;
}

// Component names of the state and block datasets: the base vocabulary (17 states, 6 blocks,
// as every 1.0-1.2 file) unless the layout records more.
std::vector<std::string> state_components(const state::Layout& l) {
  return l.size() > state::kNx ? l.state_names() : schema::state_names();
}
std::vector<std::string> state_component_units(const state::Layout& l) {
  return l.size() > state::kNx ? l.state_units() : schema::state_units();
}
std::vector<std::string> block_components(const state::Layout& l) {
  return static_cast<int>(l.blocks().size()) > kNeesBlocks ? l.block_names() : schema::nees_block_names();
}

void write_dataset_attrs(const h5::Id& ds_id, const DatasetDef& d, const state::Layout& layout) {
  if (d.units[0]) h5::write_attr(ds_id, dsattr::kUnits, d.units);
  h5::write_attr(ds_id, dsattr::kDescription, d.description);
  const std::string name = d.name;
  if (name == ds::kError || name == ds::kSigma || name == ds::kCovariance || name.find("stats/error") == 0 ||
      name == ds::kVarianceMean) {
    h5::write_attr(ds_id, dsattr::kFrame, schema::kStateFrameText);
    h5::write_attr(ds_id, dsattr::kComponents, state_components(layout));
    h5::write_attr(ds_id, dsattr::kComponentUnits, state_component_units(layout));
  } else if (name == ds::kAttErrorNedDeg) {
    h5::write_attr(ds_id, dsattr::kFrame, "local-level NED at the true position (small angles about north, east, down)");
  } else if (name.find("ned") != std::string::npos || name == ds::kAttErrorRpyDeg) {
    h5::write_attr(ds_id, dsattr::kFrame, "local-level NED at the true position (attitude: Euler z-y-x w.r.t. NED)");
  }
  if (name == ds::kAccumulator) {
    const AccLayout acc = AccLayout::of(layout.size(), static_cast<int>(layout.blocks().size()));
    h5::write_attr(ds_id, dsattr::kColumns, accumulator_column_names(acc, block_components(layout)));
  }
  if (d.shape == Shape::kShowcase) {
    h5::write_attr(ds_id, dsattr::kComponents, schema::nav_component_names());
    h5::write_attr(ds_id, dsattr::kComponentUnits, schema::nav_component_units());
    h5::write_attr(ds_id, dsattr::kFrame,
                   "geodetic (WGS84) latitude/longitude/height; velocity NED at the state's own position; "
                   "attitude Euler z-y-x of body w.r.t. that NED; biases body axes");
    h5::write_attr(ds_id, dsattr::kRuns, "row k is run index k (the first K runs of the cell)");
  }
  if (d.shape == Shape::kRunKind || d.shape == Shape::kRunKindLag) {
    h5::write_attr(ds_id, dsattr::kKinds, schema::innovation_kinds());
    if (d.shape == Shape::kRunKindLag) {
      std::vector<std::int64_t> lags;
      for (int l = 1; l <= kWhitenessLags; ++l) lags.push_back(l);
      h5::write_attr(ds_id, dsattr::kLagsGpsEpochs, lags);
    }
  }
  if (name == ds::kNeesBlock || name == ds::kNeesBlockMean)
    h5::write_attr(ds_id, dsattr::kBlocks, block_components(layout));
}

void create_cell_dataset(const h5::Id& group, const DatasetDef& d, const state::Layout& layout, hsize_t runs,
                         hsize_t showcase_runs, int deflate) {
  h5::DatasetSpec spec;
  const schema::CellExtent extent = new_cell_extent(runs, showcase_runs, layout);
  spec.dims = schema::shape_of(d, extent);
  if (schema::has_epoch_axis(d.shape) || d.shape == Shape::kInnovations) {
    spec.max_dims = spec.dims;
    spec.max_dims[static_cast<std::size_t>(d.shape == Shape::kInnovations ? 0 : schema::epoch_axis(d.shape))] =
        h5::kUnlimited;
  }
  spec.chunk = chunk_of(d, extent);
  spec.deflate = compressed(d.shape) ? deflate : 0;
  h5::Id custom;
  if (d.element == Element::kReason) {
    custom = h5::fixed_string_type(schema::kReasonBytes);
    spec.custom_type = &custom;
  } else if (d.element == Element::kInnovation) {
    custom = schema::innovation_type(/*stored_form=*/true);
    spec.custom_type = &custom;
  } else {
    spec.type = numeric_type(d.element);
    if (d.fill == Fill::kNaN) spec.fill = std::numeric_limits<double>::quiet_NaN();
    else if (d.fill == Fill::kMinus1) spec.fill = std::int64_t{-1};
  }
  const h5::Id ds_id = h5::create_dataset(group, d.name, spec);
  write_dataset_attrs(ds_id, d, layout);
}

std::string describe_trajectory(const Scenario& s) {
  switch (s.trajectory.source) {
    case TrajectorySource::kSegments:
      return fmt::format("segments ({} segments, {:.1f} s)", s.trajectory.segments.segments.size(),
                         s.trajectory.segments.total_duration());
    case TrajectorySource::kStationary:
      return fmt::format("stationary ({:.1f} s)", s.trajectory.stationary.duration);
    case TrajectorySource::kProfile: return "profile " + s.trajectory.profile_file;
  }
  return "?";
}

void write_factor_attrs(const h5::Id& g, const Campaign& c, const Cell& cell) {
  std::vector<std::string> varying;
  for (std::size_t i = 0; i < c.factors.size(); ++i) {
    const Factor& f = c.factors[i];
    if (!f.varies()) continue;
    varying.emplace_back(factor_key(f.id));
    const FactorLevel& l = f.levels[static_cast<std::size_t>(cell.level[i])];
    if (factor_is_numeric(f.id)) h5::write_attr(g, factor_key(f.id), l.number);
    else h5::write_attr(g, factor_key(f.id), l.text);
  }
  schema::put(g, schema::cell::kFactors, varying);
}

void write_schedule_attrs(const h5::Id& g, const Scenario& s) {
  namespace a = schema::cell;
  std::vector<double> ostart, olen;
  std::vector<std::string> okind;
  for (const OutageConfig& o : s.gnss.outages) {
    ostart.push_back(o.start);
    olen.push_back(o.duration);
    okind.push_back(o.kind == OutageKind::kFull ? "full" : fmt::format("partial-{}", o.keep));
  }
  schema::put(g, a::kOutageStartS, ostart);
  schema::put(g, a::kOutageLengthS, olen);
  schema::put(g, a::kOutageKind, okind);
  std::vector<double> jt, js;
  bool jammer_on = false;
  for (const JammingPoint& p : s.gnss.jamming.profile) {
    jt.push_back(p.t);
    js.push_back(p.js_db);
    jammer_on = jammer_on || p.js_db > 0.0;
  }
  schema::put(g, a::kJammingTimeS, jt);
  schema::put(g, a::kJammingJsDb, js);
  const MatchedModel m = matched_model(s);
  schema::put(g, a::kMatchedModel, static_cast<std::int64_t>(m.matched ? 1 : 0));
  schema::put(g, a::kMatchedModelReason, m.reason);
  schema::put(g, a::kDenialKind, schema::denial_kind(okind, jammer_on));
}

// `[filter.initial_error]` in its keys' units (schema::kInitialErrorComponents), NaN = drawn.
std::vector<double> initial_error_values(const InitialErrorSpec& e) {
  std::vector<double> v;
  v.reserve(schema::kInitialErrorComponents.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto add3 = [&](const std::optional<Eigen::Vector3d>& x, double unit) {
    for (int i = 0; i < 3; ++i) v.push_back(x ? (*x)(i) / unit : nan);
  };
  add3(e.position_ned, 1.0);
  add3(e.velocity_ned, 1.0);
  add3(e.attitude_ned, units::kDeg);
  add3(e.attitude_rpy, units::kDeg);
  add3(e.accel_bias, units::kMicroG);
  add3(e.gyro_bias, units::kDegPerHour);
  v.push_back(e.clock_bias.value_or(nan));
  v.push_back(e.clock_drift.value_or(nan));
  return v;
}

void write_cell_attrs(const h5::Id& g, const Campaign& c, const Cell& cell) {
  namespace a = schema::cell;
  const Scenario& s = cell.scenario;
  schema::put(g, a::kIndex, static_cast<std::int64_t>(cell.index));
  schema::put(g, a::kName, cell.name);
  write_factor_attrs(g, c, cell);
  schema::put(g, a::kRuns, static_cast<std::int64_t>(c.runs));
  // Effective settings of the cell (whether or not a factor set them).
  const state::Layout layout = recorded_layout(s);
  schema::put(g, a::kNStates, static_cast<std::int64_t>(layout.size()));
  schema::put(g, a::kCoupling, to_string(s.coupling));
  schema::put(g, a::kImuGrade, s.imu_grade);
  schema::put(g, a::kFilterImuGrade, s.filter_imu_grade.empty() ? s.imu_grade : s.filter_imu_grade);
  schema::put(g, a::kTrajectory, describe_trajectory(s));
  schema::put(g, a::kImuRateHz, s.imu_rate_hz);
  schema::put(g, a::kGpsRateHz, s.gnss.rate_hz);
  schema::put(g, a::kEveryNGpsEpochs, static_cast<std::int64_t>(s.record.every_n_gps_epochs));
  if (s.record.every_n_imu_steps > 0) {
    schema::put(g, a::kRecordIntervalS, s.record.every_n_imu_steps / s.imu_rate_hz);
    schema::put(g, a::kEveryNImuSteps, static_cast<std::int64_t>(s.record.every_n_imu_steps));
  } else {
    schema::put(g, a::kRecordIntervalS, s.record.every_n_gps_epochs / s.gnss.rate_hz);
  }
  schema::put(g, a::kFullCovariance,
              static_cast<std::int64_t>(c.store == StoreMode::kFull && s.record.full_covariance));
  schema::put(g, a::kRScale, s.filter.pseudorange_variance_scale);
  schema::put(g, a::kQScale, s.filter.process_noise_scale);
  schema::put(g, a::kLargeErrorPositionM, s.record.large_error_position);
  schema::put(g, a::kExcludeLargeErrors, static_cast<std::int64_t>(c.output.exclude_large_error_runs ? 1 : 0));
  schema::put(g, a::kInitialError, initial_error_values(s.initial_error));
  schema::put(g, a::kCellStateNames, layout.state_names());
  schema::put(g, a::kCellStateUnits, layout.state_units());
  schema::put(g, a::kCellNeesBlocks, layout.block_names());
  schema::put(g, a::kCellNeesBlockDof, layout.block_dof());
  write_schedule_attrs(g, s);
}

void write_root_attrs(const h5::Id& f, const Campaign& c, const RunSelection& selection) {
  namespace a = schema::root;
  schema::put(f, a::kFormat, schema::kFormatName);
  schema::put(f, a::kFormatVersion, std::vector<std::int64_t>{schema::kFormatMajor, schema::kFormatMinor});
  write_build_identity(f, this_build());
  schema::put(f, a::kShardIndex, static_cast<std::int64_t>(selection.index));
  schema::put(f, a::kShardCount, static_cast<std::int64_t>(selection.count));
  schema::put(f, a::kShardBlockRuns, static_cast<std::int64_t>(selection.block_runs));
  schema::put(f, a::kHdf5Version, h5::library_version());
  schema::put(f, a::kCampaignName, c.name);
  schema::put(f, a::kCampaignDescription, c.description);
  schema::put(f, a::kCampaignFile, c.file_path);
  schema::put(f, a::kCampaignText, c.text);
  schema::put(f, a::kScenarioText, c.scenario_text);
  write_input_attrs(f, c.input_files);
  schema::put_u64(f, a::kCampaignSeed, c.seed);
  schema::put(f, a::kRunsPerCell, static_cast<std::int64_t>(c.runs));
  schema::put(f, a::kNCells, static_cast<std::int64_t>(c.cells.size()));
  schema::put(f, a::kStore, to_string(c.store));
  std::vector<std::string> keys, varying;
  for (const Factor& fa : c.factors) {
    keys.emplace_back(factor_key(fa.id));
    if (fa.varies()) varying.emplace_back(factor_key(fa.id));
  }
  schema::put(f, a::kGridFactors, keys);
  schema::put(f, a::kVaryingFactors, varying);
  schema::put(f, a::kRng, "Philox4x32-10 (Random123), navmc::PhiloxStream");
  schema::put(f, a::kRngAddressing,
              "key = campaign_seed; counter = {run_index, (noise source << 16) | substream, "
              "sample block}; every cell uses run indices 0..runs_per_cell-1 (common random numbers)");
  schema::put(f, a::kStateNames, schema::state_names());
  schema::put(f, a::kStateUnits, schema::state_units());
  schema::put(f, a::kStateFrame, schema::kStateFrameText);
  schema::put(f, a::kErrorDefinition, schema::kErrorDefinitionText);
  schema::put(f, a::kNedNames, schema::ned_names());
  schema::put(f, a::kNedUnits, schema::ned_units());
  schema::put(f, a::kNeesBlocks, schema::nees_block_names());
  schema::put(f, a::kNeesBlockDof, schema::nees_block_dof());
  schema::put(f, a::kNeesConvention, "sum over states (E[NEES] = n_states), ANEES = mean over ok runs");
  schema::put(f, a::kInnovationKinds, schema::innovation_kinds());
  schema::put(f, a::kEventBits, schema::event_bits());
  schema::put(f, a::kStatisticsRuns,
              "runs with status ok enter stats/, in run-index order, large-error runs included unless "
              "the cell's statistics_exclude_large_errors = 1; diverged and failed runs never");
  schema::put(f, a::kSessions, std::int64_t{1});
  schema::put(f, a::kRunsCompleted, std::int64_t{0});
}

}  // namespace

void write_session_attrs(const h5::Id& f, const SessionInfo& s) {
  namespace a = schema::root;
  schema::put(f, a::kStartTime, s.start_time_utc);
  schema::put(f, a::kHost, s.host);
  schema::put(f, a::kThreads, static_cast<std::int64_t>(s.threads));
  schema::put(f, a::kEndTime, "");
  schema::put(f, a::kState, "running");
}

hsize_t ResultsWriter::Impl::showcase_runs() const {
  return std::min<hsize_t>(static_cast<hsize_t>(std::max(0, campaign->output.trajectory_runs)), campaign->runs);
}

bool ResultsWriter::Impl::stored_in(const DatasetDef& d, const Cell& c) const {
  using schema::Presence;
  const bool full = campaign->store == StoreMode::kFull;
  switch (d.presence) {
    case Presence::kAlways: return true;
    case Presence::kFullStore: return full || summary_shard();
    case Presence::kFullCovariance: return full && c.scenario.record.full_covariance;
    case Presence::kInnovations: return full && campaign->output.innovations;
    case Presence::kShowcase: return showcase_runs() > 0;
  }
  return false;
}

void ResultsWriter::Impl::create_layout(const SessionInfo& session) {
  const Campaign& c = *campaign;
  write_root_attrs(file, c, options.selection);
  write_session_attrs(file, session);
  const h5::Id cells = h5::create_group(file, schema::kCellsGroup);
  for (const Cell& cell_spec : c.cells) {
    const h5::Id g = h5::create_group(cells, schema::cell_group_name(cell_spec.index));
    write_cell_attrs(g, c, cell_spec);
    const h5::Id stats = h5::create_group(g, schema::kStatsGroup);
    const state::Layout layout = recorded_layout(cell_spec.scenario);
    for (const DatasetDef& d : schema::cell_datasets())
      if (stored_in(d, cell_spec)) create_cell_dataset(g, d, layout, c.runs, showcase_runs(), deflate);
    if (c.output.lincov) write_cell_lincov(g, cell_spec.scenario);
  }
}

}  // namespace navmc::mc
