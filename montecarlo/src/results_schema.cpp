// The results-file schema (results_schema.hpp): the dataset catalogue, the stored vocabulary and
// the reader-side checks.
#include "navmc/montecarlo/results_schema.hpp"

#include "navmc/filter/state_layout.hpp"
#include "navmc/montecarlo/accumulator.hpp"
#include "navmc/run/innovation_whiteness.hpp"
#include "navmc/run/run_record.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstddef>

namespace navmc::mc::schema {
namespace {

constexpr int kNx = kStatesWidth;
constexpr int kCellBlocks = kBlocksWidth;

template <std::size_t N>
std::vector<std::string> strings(const std::array<const char*, N>& a) {
  return std::vector<std::string>(a.begin(), a.end());
}

}  // namespace

std::string cell_group_name(int index) { return fmt::format("cell_{:04d}", index); }

const std::vector<AttrDef>& root_attrs() {
  using namespace root;
  static const std::vector<AttrDef> a = {
      kFormat, kFormatVersion, kNavmcVersion, kGitRevision, kHdf5Version, kCampaignName,
      kCampaignDescription, kCampaignFile, kCampaignText, kScenarioText, kInputFiles, kInputDigests, kCampaignSeed, kRunsPerCell,
      kNCells, kStore, kGridFactors, kVaryingFactors, kRng, kRngAddressing, kStateNames, kStateUnits,
      kStateFrame, kErrorDefinition, kNedNames, kNedUnits, kNeesBlocks, kNeesBlockDof, kNeesConvention,
      kInnovationKinds, kEventBits, kStatisticsRuns, kState, kRunsCompleted, kStartTime, kEndTime,
      kHost, kThreads, kSessions, kBuildCompiler, kBuildFlags, kBuildIsa, kBuildNative, kMixedBuilds,
      kShardIndex, kShardCount, kShardBlockRuns};
  return a;
}

const std::vector<AttrDef>& build_identity_attrs() {
  using namespace root;
  static const std::vector<AttrDef> a = {kNavmcVersion, kGitRevision, kBuildCompiler,
                                         kBuildFlags,   kBuildIsa,    kBuildNative};
  return a;
}

bool is_per_file_root_attr(std::string_view name) {
  using namespace root;
  for (const AttrDef& d : {kState, kRunsCompleted, kStartTime, kEndTime, kHost, kThreads, kSessions,
                           kCampaignFile, kHdf5Version, kMixedBuilds, kShardIndex, kShardCount,
                           kShardBlockRuns})
    if (name == d.name) return true;
  for (const AttrDef& d : build_identity_attrs())
    if (name == d.name) return true;
  return false;
}

const std::vector<AttrDef>& cell_attrs() {
  using namespace cell;
  static const std::vector<AttrDef> a = {
      kIndex, kName, kFactors, kRuns, kNStates, kCoupling, kImuGrade, kFilterImuGrade, kTrajectory,
      kImuRateHz, kGpsRateHz, kEveryNGpsEpochs, kRecordIntervalS, kFullCovariance, kRScale, kQScale,
      kOutageStartS, kOutageLengthS, kOutageKind, kJammingTimeS, kJammingJsDb, kMatchedModel,
      kMatchedModelReason, kDenialKind, kLargeErrorPositionM, kExcludeLargeErrors, kInitialError,
      kCellStateNames, kCellStateUnits, kCellNeesBlocks, kCellNeesBlockDof};
  return a;
}

std::string denial_kind(const std::vector<std::string>& outage_kinds, bool jamming) {
  std::vector<std::string> kinds = outage_kinds;
  if (jamming) kinds.emplace_back(kJammingDenial);
  return kinds.empty() ? std::string(kNoDenial) : fmt::format("{}", fmt::join(kinds, "+"));
}

const std::vector<DatasetDef>& cell_datasets() {
  static const std::vector<DatasetDef> d = {
      // per run
      {ds::kRunDone, Shape::kRun, 0, Element::kU8, Fill::kZero, "", "1 once the run is completely written (committed last)", Presence::kAlways, 0},
      {ds::kRunStatus, Shape::kRun, 0, Element::kI8, Fill::kMinus1, "", "-1 not run, 0 ok, 1 diverged, 2 failed", Presence::kAlways, 0},
      {ds::kRunReason, Shape::kRun, 0, Element::kReason, Fill::kZero, "", "why the run diverged or failed (empty when ok)", Presence::kAlways, 0},
      {ds::kRunIndex, Shape::kRun, 0, Element::kU32, Fill::kZero, "", "run index: with campaign_seed it selects every random stream", Presence::kAlways, 0},
      {ds::kRunNStates, Shape::kRun, 0, Element::kI8, Fill::kZero, "", "recorded filter states = NEES dof (17 tight, 15 loose / INS-only, more with [filter] states)", Presence::kAlways, 0},
      {ds::kRunWallTimeS, Shape::kRun, 0, Element::kF64, Fill::kNaN, "s", "wall-clock time of the run", Presence::kAlways, 0},
      {ds::kRunNEpochs, Shape::kRun, 0, Element::kI32, Fill::kZero, "", "recorded epochs of the run (fewer than the cell's when it diverged)", Presence::kAlways, 0},
      {ds::kRunGpsEpochs, Shape::kRun, 0, Element::kI64, Fill::kZero, "", "GPS epochs processed (all, not only recorded)", Presence::kAlways, 0},
      {ds::kRunUpdates, Shape::kRun, 0, Element::kI64, Fill::kZero, "", "epochs with a measurement update", Presence::kAlways, 0},
      {ds::kRunMeasurements, Shape::kRun, 0, Element::kI64, Fill::kZero, "", "scalar measurements processed", Presence::kAlways, 0},
      {ds::kRunRejected, Shape::kRun, 0, Element::kI64, Fill::kZero, "", "scalar measurements rejected by the innovation gate", Presence::kAlways, 0},
      {ds::kRunMinSatellites, Shape::kRun, 0, Element::kI16, Fill::kMinus1, "", "fewest satellites at a GPS epoch", Presence::kAlways, 0},
      {ds::kRunMaxSatellites, Shape::kRun, 0, Element::kI16, Fill::kMinus1, "", "most satellites at a GPS epoch", Presence::kAlways, 0},
      {ds::kRunMeanSatellites, Shape::kRun, 0, Element::kF64, Fill::kNaN, "", "mean satellites per GPS epoch", Presence::kAlways, 0},
      {ds::kRunFinalTimeS, Shape::kRun, 0, Element::kF64, Fill::kNaN, "s", "time of the last record", Presence::kAlways, 0},
      {ds::kRunFinalHorizontalErrorM, Shape::kRun, 0, Element::kF64, Fill::kNaN, "m", "sqrt(N^2 + E^2) position error at the last record", Presence::kAlways, 0},
      {ds::kRunMaxHorizontalErrorM, Shape::kRun, 0, Element::kF64, Fill::kNaN, "m", "largest horizontal position error over the records", Presence::kAlways, 0},
      {ds::kRunRmsHorizontalErrorM, Shape::kRun, 0, Element::kF64, Fill::kNaN, "m", "RMS horizontal position error over the records", Presence::kAlways, 0},
      {ds::kRunFinalNees, Shape::kRun, 0, Element::kF64, Fill::kNaN, "", "full-state NEES at the last record", Presence::kAlways, 0},
      // GPS-denial window of the run (format 1.2)
      {ds::kRunDenialStartS, Shape::kRun, 0, Element::kF64, Fill::kNaN, "s", "start of the run's GPS-denial window: time of the first GPS epoch with a scheduled full or partial outage, or with the jammer on (J/S > 0) and a satellite out of lock or fewer than 4 delivered; NaN: never denied", Presence::kAlways, 2},
      {ds::kRunDenialEndS, Shape::kRun, 0, Element::kF64, Fill::kNaN, "s", "end of the run's GPS-denial window: time of the first GPS epoch after the last denied one (that epoch + one GPS interval when the run ended denied); NaN: never denied", Presence::kAlways, 2},
      // large errors (format 1.3): a result, the run went on
      {ds::kRunLargeError, Shape::kRun, 0, Element::kU8, Fill::kZero, "", "1 if the true position error exceeded eff_large_error_position_m at some GPS epoch (the run continued; it is in the statistics unless statistics_exclude_large_errors = 1)", Presence::kAlways, 3},
      {ds::kRunLargeErrorTimeS, Shape::kRun, 0, Element::kF64, Fill::kNaN, "s", "first GPS epoch with the position error above eff_large_error_position_m; NaN: never", Presence::kAlways, 3},
      {ds::kRunInnovationStart, Shape::kRun, 0, Element::kI64, Fill::kMinus1, "", "first row of the run in `innovations`", Presence::kInnovations, 0},
      {ds::kRunInnovationCount, Shape::kRun, 0, Element::kI64, Fill::kZero, "", "rows of the run in `innovations`", Presence::kInnovations, 0},
      // innovation whiteness over every GPS epoch of the run (format 1.1)
      {ds::kRunWhitenessLagSum, Shape::kRunKindLag, 0, Element::kF64, Fill::kZero, "", "sum over consecutive-GPS-epoch pairs of z(k) z(k-l), z = nu/sqrt(S) accepted, per kind (innovation_kinds) and lag l = 1..10 GPS epochs", Presence::kAlways, 1},
      {ds::kRunWhitenessLagCount, Shape::kRunKindLag, 0, Element::kI64, Fill::kZero, "", "number of pairs N_l in run_whiteness_lag_sum", Presence::kAlways, 1},
      {ds::kRunWhitenessSqSum, Shape::kRunKind, 0, Element::kF64, Fill::kZero, "", "sum of z^2 over every accepted normalised innovation of the run, per kind", Presence::kAlways, 1},
      {ds::kRunWhitenessSqCount, Shape::kRunKind, 0, Element::kI64, Fill::kZero, "", "number of accepted normalised innovations in run_whiteness_sq_sum, per kind", Presence::kAlways, 1},
      // per epoch of the cell
      {ds::kTime, Shape::kEpoch, 0, Element::kF64, Fill::kNaN, "s", "record time since run start (identical for every run of the cell)", Presence::kAlways, 0},
      // per run and epoch (store = "full")
      {ds::kError, Shape::kRunEpochW, kNx, Element::kF64, Fill::kNaN, "see state_units", "estimation error x_hat - x (error_definition)", Presence::kFullStore, 0},
      {ds::kSigma, Shape::kRunEpochW, kNx, Element::kF64, Fill::kNaN, "see state_units", "filter standard deviation sqrt(diag P)", Presence::kFullStore, 0},
      {ds::kCovariance, Shape::kRunEpochCov, kNx, Element::kF64, Fill::kNaN, "products of state_units", "full filter covariance P (row-major, NaN rows/cols 15-16 for 15 states)", Presence::kFullCovariance, 0},
      {ds::kNees, Shape::kRunEpoch, 0, Element::kF64, Fill::kNaN, "", "e^T P^-1 e over the filter's n_states", Presence::kFullStore, 0},
      {ds::kNeesBlock, Shape::kRunEpochW, kCellBlocks, Element::kF64, Fill::kNaN, "", "NEES of each block (nees_blocks), NaN clock for 15 states", Presence::kFullStore, 0},
      {ds::kNis, Shape::kRunEpoch, 0, Element::kF64, Fill::kNaN, "", "sum of accepted normalised innovations squared", Presence::kFullStore, 0},
      {ds::kNisDof, Shape::kRunEpoch, 0, Element::kI16, Fill::kMinus1, "", "accepted scalar measurements (NIS degrees of freedom)", Presence::kFullStore, 0},
      {ds::kNSatellites, Shape::kRunEpoch, 0, Element::kI16, Fill::kMinus1, "", "satellites delivered by the receiver", Presence::kFullStore, 0},
      {ds::kNRejected, Shape::kRunEpoch, 0, Element::kI16, Fill::kMinus1, "", "scalar measurements rejected by the gate", Presence::kFullStore, 0},
      {ds::kEvents, Shape::kRunEpoch, 0, Element::kU32, Fill::kZero, "", "GnssEventFlags bit mask (event_bits)", Presence::kFullStore, 0},
      {ds::kPosErrorNed, Shape::kRunEpochW, 3, Element::kF64, Fill::kNaN, "m", "position error north, east, down", Presence::kFullStore, 0},
      {ds::kVelErrorNed, Shape::kRunEpochW, 3, Element::kF64, Fill::kNaN, "m/s", "velocity error north, east, down", Presence::kFullStore, 0},
      {ds::kAttErrorRpyDeg, Shape::kRunEpochW, 3, Element::kF64, Fill::kNaN, "deg", "roll, pitch, yaw of estimate minus truth, wrapped to (-180, 180]", Presence::kFullStore, 0},
      {ds::kAttErrorNedDeg, Shape::kRunEpochW, 3, Element::kF64, Fill::kNaN, "deg", "attitude error as small angles about north, east, down: C_hat_b_n = (I - [dpsi x]) C_b_n, dpsi = C_e_n psi (error_definition)", Presence::kFullStore, 3},
      {ds::kInnovationOffset, Shape::kRunEpoch, 0, Element::kI64, Fill::kMinus1, "", "first row of the epoch in `innovations`", Presence::kInnovations, 0},
      {ds::kInnovationCount, Shape::kRunEpoch, 0, Element::kI16, Fill::kZero, "", "rows of the epoch in `innovations`", Presence::kInnovations, 0},
      {ds::kInnovations, Shape::kInnovations, 0, Element::kInnovation, Fill::kZero, "", "every scalar processed: prn, kind (innovation_kinds), accepted, normalized = nu/sqrt(S)", Presence::kInnovations, 0},
      // showcase runs (format 1.1, both store modes)
      {ds::kTruthStates, Shape::kShowcase, kNavComponents, Element::kF64, Fill::kNaN, "see component_units", "true navigation state of the first K runs in human units (components)", Presence::kShowcase, 1},
      {ds::kEstimateStates, Shape::kShowcase, kNavComponents, Element::kF64, Fill::kNaN, "see component_units", "filter estimate of the same, same components (clock NaN for 15-state filters)", Presence::kShowcase, 1},
      // statistics
      {ds::kAccumulator, Shape::kSlots, kAccumulatorWidth, Element::kF64, Fill::kZero, "see columns", "Welford accumulator, two alternating slots [slot, epoch, column]", Presence::kAlways, 0},
      {ds::kAccumulatorLastRun, Shape::kSlotIndex, 0, Element::kI64, Fill::kMinus1, "", "run index of the last run folded into each slot", Presence::kAlways, 0},
      {ds::kCount, Shape::kEpoch, 0, Element::kI64, Fill::kZero, "", "ok runs that reached the epoch", Presence::kAlways, 0},
      {ds::kErrorMean, Shape::kEpochW, kNx, Element::kF64, Fill::kNaN, "see state_units", "mean estimation error over ok runs", Presence::kAlways, 0},
      {ds::kErrorRms, Shape::kEpochW, kNx, Element::kF64, Fill::kNaN, "see state_units", "RMS estimation error over ok runs", Presence::kAlways, 0},
      {ds::kErrorStd, Shape::kEpochW, kNx, Element::kF64, Fill::kNaN, "see state_units", "sample standard deviation (n-1) of the error", Presence::kAlways, 0},
      {ds::kVarianceMean, Shape::kEpochW, kNx, Element::kF64, Fill::kNaN, "squares of state_units", "mean filter variance (diag P)", Presence::kAlways, 0},
      {ds::kNeesMean, Shape::kEpoch, 0, Element::kF64, Fill::kNaN, "", "average NEES (ANEES, not divided by n_states)", Presence::kAlways, 0},
      {ds::kNeesBlockMean, Shape::kEpochW, kCellBlocks, Element::kF64, Fill::kNaN, "", "average block NEES (nees_blocks)", Presence::kAlways, 0},
      {ds::kNisMean, Shape::kEpoch, 0, Element::kF64, Fill::kNaN, "", "average NIS over ok runs", Presence::kAlways, 0},
      {ds::kNisSum, Shape::kEpoch, 0, Element::kF64, Fill::kZero, "", "sum of NIS over ok runs", Presence::kAlways, 0},
      {ds::kNisDofSum, Shape::kEpoch, 0, Element::kI64, Fill::kZero, "", "sum of NIS degrees of freedom over ok runs", Presence::kAlways, 0},
      {ds::kNedErrorMean, Shape::kEpochW, kNedComponents, Element::kF64, Fill::kNaN, "see ned_units", "mean of pos NED (m), vel NED (m/s), attitude rpy (deg) errors", Presence::kAlways, 0},
      {ds::kNedErrorRms, Shape::kEpochW, kNedComponents, Element::kF64, Fill::kNaN, "see ned_units", "RMS of the same", Presence::kAlways, 0},
      {ds::kNedErrorStd, Shape::kEpochW, kNedComponents, Element::kF64, Fill::kNaN, "see ned_units", "sample standard deviation of the same", Presence::kAlways, 0},
      {ds::kHorizontalErrorRms, Shape::kEpoch, 0, Element::kF64, Fill::kNaN, "m", "sqrt(rms_north^2 + rms_east^2)", Presence::kAlways, 0},
  };
  return d;
}

const DatasetDef& dataset(std::string_view name) {
  for (const DatasetDef& d : cell_datasets())
    if (name == d.name) return d;
  throw std::logic_error("results schema: no dataset named " + std::string(name));
}

bool has_epoch_axis(Shape s) {
  return s == Shape::kRunEpoch || s == Shape::kRunEpochW || s == Shape::kRunEpochCov ||
         s == Shape::kEpoch || s == Shape::kEpochW || s == Shape::kSlots || s == Shape::kShowcase;
}

int epoch_axis(Shape s) { return (s == Shape::kEpoch || s == Shape::kEpochW) ? 0 : 1; }

hsize_t width_of(const DatasetDef& d, const CellExtent& e) {
  switch (d.width) {
    case kStatesWidth: return e.states;
    case kBlocksWidth: return e.blocks;
    case kAccumulatorWidth:
      return static_cast<hsize_t>(AccLayout{static_cast<int>(e.states), static_cast<int>(e.blocks)}.width());
    default: return static_cast<hsize_t>(d.width);
  }
}

std::vector<hsize_t> shape_of(const DatasetDef& d, const CellExtent& e) {
  const hsize_t R = e.runs, E = e.epochs, K = e.showcase_runs, w = width_of(d, e);
  const hsize_t kinds = kWhitenessKinds, lags = kWhitenessLags;
  switch (d.shape) {
    case Shape::kRun: return {R};
    case Shape::kRunEpoch: return {R, E};
    case Shape::kRunEpochW: return {R, E, w};
    case Shape::kRunEpochCov: return {R, E, w, w};
    case Shape::kEpoch: return {E};
    case Shape::kEpochW: return {E, w};
    case Shape::kInnovations: return {0};
    case Shape::kSlots: return {2, E, w};
    case Shape::kSlotIndex: return {2};
    case Shape::kRunKind: return {R, kinds};
    case Shape::kRunKindLag: return {R, kinds, lags};
    case Shape::kShowcase: return {K, E, w};
  }
  return {};
}

std::string axes_of(const DatasetDef& d, const CellExtent& e) {
  const std::string w = std::to_string(width_of(d, e));
  const std::string kinds = std::to_string(kWhitenessKinds), lags = std::to_string(kWhitenessLags);
  switch (d.shape) {
    case Shape::kRun: return "[runs]";
    case Shape::kRunEpoch: return "[runs, epochs]";
    case Shape::kRunEpochW: return "[runs, epochs, " + w + "]";
    case Shape::kRunEpochCov: return "[runs, epochs, " + w + ", " + w + "]";
    case Shape::kEpoch: return "[epochs]";
    case Shape::kEpochW: return "[epochs, " + w + "]";
    case Shape::kInnovations: return "[rows]";
    case Shape::kSlots: return "[2 slots, epochs, " + w + "]";
    case Shape::kSlotIndex: return "[2 slots]";
    case Shape::kRunKind: return "[runs, " + kinds + " kinds]";
    case Shape::kRunKindLag: return "[runs, " + kinds + " kinds, " + lags + " lags]";
    case Shape::kShowcase: return "[showcase runs, epochs, " + w + "]";
  }
  return "?";
}

namespace {

std::string shape_text(const std::vector<hsize_t>& s) { return fmt::format("[{}]", fmt::join(s, ", ")); }

h5::TypeClass class_of(Element e) {
  switch (e) {
    case Element::kF64: return h5::TypeClass::kFloat;
    case Element::kReason: return h5::TypeClass::kString;
    case Element::kInnovation: return h5::TypeClass::kCompound;
    default: return h5::TypeClass::kInteger;
  }
}

}  // namespace

void check_shape(const DatasetDef& d, const std::vector<hsize_t>& found, const CellExtent& e,
                 const std::string& where) {
  std::vector<hsize_t> want = shape_of(d, e);
  // The row count of `innovations` is not an axis of the cell: only its rank is fixed.
  if (d.shape == Shape::kInnovations && found.size() == 1) want = found;
  if (found != want)
    throw FormatError(fmt::format("{}: dataset `{}` has shape {}; expected {} {}", where, d.name,
                                  shape_text(found), shape_text(want), axes_of(d, e)));
}

h5::Id open_checked(const h5::Id& cell_group, const DatasetDef& d, const CellExtent& e,
                    const std::string& where) {
  if (!h5::exists(cell_group, d.name))
    throw FormatError(fmt::format("{}: dataset `{}` missing", where, d.name));
  h5::Id id = h5::open_dataset(cell_group, d.name);
  const h5::TypeClass found = h5::type_class(id), want = class_of(d.element);
  if (found != want)
    throw FormatError(fmt::format("{}: dataset `{}` holds {} values; expected {}", where, d.name,
                                  h5::to_string(found), h5::to_string(want)));
  check_shape(d, h5::dims(id), e, where);
  return id;
}

h5::Id innovation_type(bool stored_form) {
  using h5::Type;
  // The stored form is packed at fixed offsets; the in-memory form uses the struct's own.
  if (stored_form)
    return h5::compound_type(8, {{"prn", 0, Type::kI16}, {"kind", 2, Type::kU8},
                                 {"accepted", 3, Type::kU8}, {"normalized", 4, Type::kF32}},
                             true);
  return h5::compound_type(sizeof(InnovationRecord),
                           {{"prn", offsetof(InnovationRecord, prn), Type::kI16},
                            {"kind", offsetof(InnovationRecord, kind), Type::kU8},
                            {"accepted", offsetof(InnovationRecord, accepted), Type::kU8},
                            {"normalized", offsetof(InnovationRecord, normalized), Type::kF32}},
                           false);
}

std::vector<std::string> state_names() { return strings(state::kStateNames); }
std::vector<std::string> state_units() { return strings(state::kStateUnits); }
std::vector<std::string> ned_names() { return strings(kNedComponentNames); }
std::vector<std::string> ned_units() { return strings(kNedComponentUnits); }
std::vector<std::string> nees_block_names() { return strings(state::kBlockNames); }
std::vector<std::int64_t> nees_block_dof() {
  return std::vector<std::int64_t>(state::kBlockNeesDof.begin(), state::kBlockNeesDof.end());
}
std::vector<std::string> innovation_kinds() { return {"pseudorange", "pseudorange_rate", "fix_component"}; }
std::vector<std::string> event_bits() {
  return {"1 full outage", "2 partial outage", "4 jamming (J/S > 0)", "8 random dropout", "16 loss of lock"};
}
std::vector<std::string> nav_component_names() { return strings(kNavComponentNames); }
std::vector<std::string> nav_component_units() { return strings(kNavComponentUnits); }

const char* const kStateFrameText =
    "ECEF for position, velocity and attitude (psi angle); body for biases; receiver clock for clock";
const char* const kErrorDefinitionText =
    "estimate minus truth in error-state coordinates (include/navmc/filter/state_layout.hpp): "
    "dr = r_hat - r, dv = v_hat - v (ECEF), psi with C_hat_b_e = (I - [psi x]) C_b_e, "
    "db = b_hat - b (body), clock = c*dt_hat - c*dt";

// ---- typed attributes ----

namespace {

void expect(const AttrDef& a, AttrType t) {
  if (a.type != t) throw std::logic_error(std::string("results schema: attribute ") + a.name + " written with another type");
}

const char* type_text(AttrType t) {
  switch (t) {
    case AttrType::kString: return "a string";
    case AttrType::kStrings: return "a string array";
    case AttrType::kF64: return "a number";
    case AttrType::kF64s: return "a number array";
    case AttrType::kI64: return "an integer";
    case AttrType::kI64s: return "an integer array";
    case AttrType::kU64: return "an unsigned integer";
  }
  return "?";
}

}  // namespace

void put(const h5::Id& loc, const AttrDef& a, const std::string& v) {
  expect(a, AttrType::kString);
  h5::write_attr(loc, a.name, v);
}
void put(const h5::Id& loc, const AttrDef& a, const char* v) { put(loc, a, std::string(v)); }
void put(const h5::Id& loc, const AttrDef& a, const std::vector<std::string>& v) {
  expect(a, AttrType::kStrings);
  h5::write_attr(loc, a.name, v);
}
void put(const h5::Id& loc, const AttrDef& a, double v) {
  expect(a, AttrType::kF64);
  h5::write_attr(loc, a.name, v);
}
void put(const h5::Id& loc, const AttrDef& a, const std::vector<double>& v) {
  expect(a, AttrType::kF64s);
  h5::write_attr(loc, a.name, v);
}
void put(const h5::Id& loc, const AttrDef& a, std::int64_t v) {
  expect(a, AttrType::kI64);
  h5::write_attr(loc, a.name, v);
}
void put(const h5::Id& loc, const AttrDef& a, const std::vector<std::int64_t>& v) {
  expect(a, AttrType::kI64s);
  h5::write_attr(loc, a.name, v);
}
void put_u64(const h5::Id& loc, const AttrDef& a, std::uint64_t v) {
  expect(a, AttrType::kU64);
  h5::write_attr_u64(loc, a.name, v);
}

void AttrReader::check(const AttrDef& a, bool strings, bool scalar) const {
  if (!h5::has_attr(loc_, a.name))
    throw FormatError(fmt::format("{}: required attribute `{}` missing{}", where_, a.name,
                                  a.since_minor > 0 ? fmt::format(" (written since format 1.{})", a.since_minor) : ""));
  const h5::AttrInfo info = h5::attr_info(loc_, a.name);
  const bool is_string = info.type_class == h5::TypeClass::kString;
  const bool is_number = info.type_class == h5::TypeClass::kInteger || info.type_class == h5::TypeClass::kFloat;
  const bool right_class = strings ? is_string : is_number;
  // A scalar is one value; arrays are 1-D (an empty one holds no values).
  const bool right_shape = scalar ? info.elements == 1 : info.rank == 1;
  if (!right_class || !right_shape)
    throw FormatError(fmt::format("{}: attribute `{}` is not {} ({} {} value(s), rank {})", where_, a.name,
                                  type_text(a.type), info.elements, h5::to_string(info.type_class), info.rank));
}

template <>
std::string AttrReader::get<std::string>(const AttrDef& a) const {
  check(a, true, true);
  return h5::read_attr_string(loc_, a.name);
}
template <>
std::vector<std::string> AttrReader::get<std::vector<std::string>>(const AttrDef& a) const {
  check(a, true, false);
  return h5::read_attr_strings(loc_, a.name);
}
template <>
double AttrReader::get<double>(const AttrDef& a) const {
  check(a, false, true);
  return h5::read_attr_double(loc_, a.name);
}
template <>
std::vector<double> AttrReader::get<std::vector<double>>(const AttrDef& a) const {
  check(a, false, false);
  return h5::read_attr_doubles(loc_, a.name);
}
template <>
std::int64_t AttrReader::get<std::int64_t>(const AttrDef& a) const {
  check(a, false, true);
  return h5::read_attr_int(loc_, a.name);
}
template <>
std::vector<std::int64_t> AttrReader::get<std::vector<std::int64_t>>(const AttrDef& a) const {
  check(a, false, false);
  return h5::read_attr_ints(loc_, a.name);
}
template <>
std::uint64_t AttrReader::get<std::uint64_t>(const AttrDef& a) const {
  check(a, false, true);
  return h5::read_attr_u64(loc_, a.name);
}

}  // namespace navmc::mc::schema
