// Writer of the campaign results file; the layout is documented in montecarlo/SCHEMA.md and
// must change only together with it (and kFormatMajor/kFormatMinor).
#include "navmc/montecarlo/results_file.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/matched_model.hpp"
#include "navmc/version.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <thread>

namespace navmc::mc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kNx = state::kNx;
constexpr hsize_t kUnlimited = H5S_UNLIMITED;

const std::vector<std::string>& state_names() {
  static const std::vector<std::string> n = {
      "pos_x", "pos_y", "pos_z", "vel_x", "vel_y", "vel_z", "att_x", "att_y", "att_z",
      "accel_bias_x", "accel_bias_y", "accel_bias_z", "gyro_bias_x", "gyro_bias_y",
      "gyro_bias_z", "clock_bias", "clock_drift"};
  return n;
}
const std::vector<std::string>& state_units() {
  static const std::vector<std::string> u = {"m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad",
                                             "rad", "m/s^2", "m/s^2", "m/s^2", "rad/s", "rad/s",
                                             "rad/s", "m", "m/s"};
  return u;
}
const std::vector<std::string>& ned_names() {
  static const std::vector<std::string> n = {"pos_north", "pos_east", "pos_down", "vel_north",
                                             "vel_east", "vel_down", "roll", "pitch", "yaw"};
  return n;
}
const std::vector<std::string>& ned_units() {
  static const std::vector<std::string> u = {"m", "m", "m", "m/s", "m/s", "m/s", "deg", "deg", "deg"};
  return u;
}
constexpr const char* kStateFrame =
    "ECEF for position, velocity and attitude (psi angle); body for biases; receiver clock for clock";
constexpr const char* kErrorDefinition =
    "estimate minus truth in error-state coordinates (include/navmc/filter/state_layout.hpp): "
    "dr = r_hat - r, dv = v_hat - v (ECEF), psi with C_hat_b_e = (I - [psi x]) C_b_e, "
    "db = b_hat - b (body), clock = c*dt_hat - c*dt";

// Innovation record as stored (packed, 8 bytes).
struct InnovationRecord {
  std::int16_t prn;
  std::uint8_t kind;      // filter::MeasurementKind: 0 pseudorange, 1 rate, 2 LC fix component
  std::uint8_t accepted;  // 1 passed the gate
  float normalized;       // nu / sqrt(S)
};
static_assert(sizeof(InnovationRecord) == 8);

h5::Id innovation_file_type() {
  h5::Id t = h5::own(H5Tcreate(H5T_COMPOUND, 8), "create compound type");
  h5::check(H5Tinsert(t.get(), "prn", 0, H5T_STD_I16LE), "compound prn");
  h5::check(H5Tinsert(t.get(), "kind", 2, H5T_STD_U8LE), "compound kind");
  h5::check(H5Tinsert(t.get(), "accepted", 3, H5T_STD_U8LE), "compound accepted");
  h5::check(H5Tinsert(t.get(), "normalized", 4, H5T_IEEE_F32LE), "compound normalized");
  return t;
}
h5::Id innovation_mem_type() {
  h5::Id t = h5::own(H5Tcreate(H5T_COMPOUND, sizeof(InnovationRecord)), "create compound type");
  h5::check(H5Tinsert(t.get(), "prn", HOFFSET(InnovationRecord, prn), H5T_NATIVE_INT16), "prn");
  h5::check(H5Tinsert(t.get(), "kind", HOFFSET(InnovationRecord, kind), H5T_NATIVE_UINT8), "kind");
  h5::check(H5Tinsert(t.get(), "accepted", HOFFSET(InnovationRecord, accepted), H5T_NATIVE_UINT8),
            "accepted");
  h5::check(H5Tinsert(t.get(), "normalized", HOFFSET(InnovationRecord, normalized), H5T_NATIVE_FLOAT),
            "normalized");
  return t;
}

std::string cell_group_name(int index) { return fmt::format("cell_{:04d}", index); }

// ---- dataset catalogue ----

// kRunKind: [R, kinds]; kRunKindLag: [R, kinds, lags]; kShowcase: [K, E, width] for the first K
// = min(trajectory_runs, R) runs.
enum class Shape { kRun, kRunEpoch, kRunEpochW, kRunEpochCov, kEpoch, kEpochW, kInnovations, kSlots, kSlotIndex,
                   kRunKind, kRunKindLag, kShowcase };
enum class Fill { kNaN, kZero, kMinus1 };
enum class Kind { kF64, kF32, kI64, kI32, kI16, kI8, kU8, kU32, kReason, kInnovation };

struct Def {
  const char* name;
  Shape shape;
  int width;  // trailing dimension for kRunEpochW / kEpochW
  Kind kind;
  Fill fill;
  const char* units;
  const char* description;
  bool per_epoch_history;  // only with store = "full"
};

// Every per-cell dataset. Statistics live in the "stats" subgroup (prefix "stats/").
const std::vector<Def>& cell_defs() {
  static const std::vector<Def> d = {
      // per run
      {"run_done", Shape::kRun, 0, Kind::kU8, Fill::kZero, "", "1 once the run is completely written (committed last)", false},
      {"run_status", Shape::kRun, 0, Kind::kI8, Fill::kMinus1, "", "-1 not run, 0 ok, 1 diverged, 2 failed", false},
      {"run_reason", Shape::kRun, 0, Kind::kReason, Fill::kZero, "", "why the run diverged or failed (empty when ok)", false},
      {"run_index", Shape::kRun, 0, Kind::kU32, Fill::kZero, "", "run index: with campaign_seed it selects every random stream", false},
      {"run_n_states", Shape::kRun, 0, Kind::kI8, Fill::kZero, "", "filter state dimension (17 tight, 15 loose / INS-only)", false},
      {"run_wall_time_s", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "s", "wall-clock time of the run", false},
      {"run_n_epochs", Shape::kRun, 0, Kind::kI32, Fill::kZero, "", "recorded epochs of the run (fewer than the cell's when it diverged)", false},
      {"run_gps_epochs", Shape::kRun, 0, Kind::kI64, Fill::kZero, "", "GPS epochs processed (all, not only recorded)", false},
      {"run_updates", Shape::kRun, 0, Kind::kI64, Fill::kZero, "", "epochs with a measurement update", false},
      {"run_measurements", Shape::kRun, 0, Kind::kI64, Fill::kZero, "", "scalar measurements processed", false},
      {"run_rejected", Shape::kRun, 0, Kind::kI64, Fill::kZero, "", "scalar measurements rejected by the innovation gate", false},
      {"run_min_satellites", Shape::kRun, 0, Kind::kI16, Fill::kMinus1, "", "fewest satellites at a GPS epoch", false},
      {"run_max_satellites", Shape::kRun, 0, Kind::kI16, Fill::kMinus1, "", "most satellites at a GPS epoch", false},
      {"run_mean_satellites", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "", "mean satellites per GPS epoch", false},
      {"run_final_time_s", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "s", "time of the last record", false},
      {"run_final_horizontal_error_m", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "m", "sqrt(N^2 + E^2) position error at the last record", false},
      {"run_max_horizontal_error_m", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "m", "largest horizontal position error over the records", false},
      {"run_rms_horizontal_error_m", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "m", "RMS horizontal position error over the records", false},
      {"run_final_nees", Shape::kRun, 0, Kind::kF64, Fill::kNaN, "", "full-state NEES at the last record", false},
      {"run_innovation_start", Shape::kRun, 0, Kind::kI64, Fill::kMinus1, "", "first row of the run in `innovations`", true},
      {"run_innovation_count", Shape::kRun, 0, Kind::kI64, Fill::kZero, "", "rows of the run in `innovations`", true},
      // innovation whiteness over every GPS epoch of the run (format 1.1)
      {"run_whiteness_lag_sum", Shape::kRunKindLag, 0, Kind::kF64, Fill::kZero, "", "sum over consecutive-GPS-epoch pairs of z(k) z(k-l), z = nu/sqrt(S) accepted, per kind (innovation_kinds) and lag l = 1..10 GPS epochs", false},
      {"run_whiteness_lag_count", Shape::kRunKindLag, 0, Kind::kI64, Fill::kZero, "", "number of pairs N_l in run_whiteness_lag_sum", false},
      {"run_whiteness_sq_sum", Shape::kRunKind, 0, Kind::kF64, Fill::kZero, "", "sum of z^2 over every accepted normalised innovation of the run, per kind", false},
      {"run_whiteness_sq_count", Shape::kRunKind, 0, Kind::kI64, Fill::kZero, "", "number of accepted normalised innovations in run_whiteness_sq_sum, per kind", false},
      // per epoch of the cell
      {"time", Shape::kEpoch, 0, Kind::kF64, Fill::kNaN, "s", "record time since run start (identical for every run of the cell)", false},
      // per run and epoch (store = "full")
      {"error", Shape::kRunEpochW, kNx, Kind::kF64, Fill::kNaN, "see state_units", "estimation error x_hat - x (error_definition)", true},
      {"sigma", Shape::kRunEpochW, kNx, Kind::kF64, Fill::kNaN, "see state_units", "filter standard deviation sqrt(diag P)", true},
      {"covariance", Shape::kRunEpochCov, kNx, Kind::kF64, Fill::kNaN, "products of state_units", "full filter covariance P (row-major, NaN rows/cols 15-16 for 15 states)", true},
      {"nees", Shape::kRunEpoch, 0, Kind::kF64, Fill::kNaN, "", "e^T P^-1 e over the filter's n_states", true},
      {"nees_block", Shape::kRunEpochW, kNeesBlocks, Kind::kF64, Fill::kNaN, "", "NEES of each block (nees_blocks), NaN clock for 15 states", true},
      {"nis", Shape::kRunEpoch, 0, Kind::kF64, Fill::kNaN, "", "sum of accepted normalised innovations squared", true},
      {"nis_dof", Shape::kRunEpoch, 0, Kind::kI16, Fill::kMinus1, "", "accepted scalar measurements (NIS degrees of freedom)", true},
      {"n_satellites", Shape::kRunEpoch, 0, Kind::kI16, Fill::kMinus1, "", "satellites delivered by the receiver", true},
      {"n_rejected", Shape::kRunEpoch, 0, Kind::kI16, Fill::kMinus1, "", "scalar measurements rejected by the gate", true},
      {"events", Shape::kRunEpoch, 0, Kind::kU32, Fill::kZero, "", "GnssEventFlags bit mask (event_bits)", true},
      {"pos_error_ned", Shape::kRunEpochW, 3, Kind::kF64, Fill::kNaN, "m", "position error north, east, down", true},
      {"vel_error_ned", Shape::kRunEpochW, 3, Kind::kF64, Fill::kNaN, "m/s", "velocity error north, east, down", true},
      {"att_error_rpy_deg", Shape::kRunEpochW, 3, Kind::kF64, Fill::kNaN, "deg", "roll, pitch, yaw of estimate minus truth, wrapped to (-180, 180]", true},
      {"innovation_offset", Shape::kRunEpoch, 0, Kind::kI64, Fill::kMinus1, "", "first row of the epoch in `innovations`", true},
      {"innovation_count", Shape::kRunEpoch, 0, Kind::kI16, Fill::kZero, "", "rows of the epoch in `innovations`", true},
      {"innovations", Shape::kInnovations, 0, Kind::kInnovation, Fill::kZero, "", "every scalar processed: prn, kind (innovation_kinds), accepted, normalized = nu/sqrt(S)", true},
      // showcase runs (format 1.1, both store modes)
      {"truth_states", Shape::kShowcase, kNavComponents, Kind::kF64, Fill::kNaN, "see component_units", "true navigation state of the first K runs in human units (components)", false},
      {"estimate_states", Shape::kShowcase, kNavComponents, Kind::kF64, Fill::kNaN, "see component_units", "filter estimate of the same, same components (clock NaN for 15-state filters)", false},
      // statistics
      {"stats/accumulator", Shape::kSlots, kAccWidth, Kind::kF64, Fill::kZero, "see columns", "Welford accumulator, two alternating slots [slot, epoch, column]", false},
      {"stats/accumulator_last_run", Shape::kSlotIndex, 0, Kind::kI64, Fill::kMinus1, "", "run index of the last run folded into each slot", false},
      {"stats/count", Shape::kEpoch, 0, Kind::kI64, Fill::kZero, "", "ok runs that reached the epoch", false},
      {"stats/error_mean", Shape::kEpochW, kNx, Kind::kF64, Fill::kNaN, "see state_units", "mean estimation error over ok runs", false},
      {"stats/error_rms", Shape::kEpochW, kNx, Kind::kF64, Fill::kNaN, "see state_units", "RMS estimation error over ok runs", false},
      {"stats/error_std", Shape::kEpochW, kNx, Kind::kF64, Fill::kNaN, "see state_units", "sample standard deviation (n-1) of the error", false},
      {"stats/variance_mean", Shape::kEpochW, kNx, Kind::kF64, Fill::kNaN, "squares of state_units", "mean filter variance (diag P)", false},
      {"stats/nees_mean", Shape::kEpoch, 0, Kind::kF64, Fill::kNaN, "", "average NEES (ANEES, not divided by n_states)", false},
      {"stats/nees_block_mean", Shape::kEpochW, kNeesBlocks, Kind::kF64, Fill::kNaN, "", "average block NEES (nees_blocks)", false},
      {"stats/nis_mean", Shape::kEpoch, 0, Kind::kF64, Fill::kNaN, "", "average NIS over ok runs", false},
      {"stats/nis_sum", Shape::kEpoch, 0, Kind::kF64, Fill::kZero, "", "sum of NIS over ok runs", false},
      {"stats/nis_dof_sum", Shape::kEpoch, 0, Kind::kI64, Fill::kZero, "", "sum of NIS degrees of freedom over ok runs", false},
      {"stats/ned_error_mean", Shape::kEpochW, 9, Kind::kF64, Fill::kNaN, "see ned_units", "mean of pos NED (m), vel NED (m/s), attitude rpy (deg) errors", false},
      {"stats/ned_error_rms", Shape::kEpochW, 9, Kind::kF64, Fill::kNaN, "see ned_units", "RMS of the same", false},
      {"stats/ned_error_std", Shape::kEpochW, 9, Kind::kF64, Fill::kNaN, "see ned_units", "sample standard deviation of the same", false},
      {"stats/horizontal_error_rms", Shape::kEpoch, 0, Kind::kF64, Fill::kNaN, "m", "sqrt(rms_north^2 + rms_east^2)", false},
  };
  return d;
}

hid_t file_type(Kind k) {
  switch (k) {
    case Kind::kF64: return H5T_IEEE_F64LE;
    case Kind::kF32: return H5T_IEEE_F32LE;
    case Kind::kI64: return H5T_STD_I64LE;
    case Kind::kI32: return H5T_STD_I32LE;
    case Kind::kI16: return H5T_STD_I16LE;
    case Kind::kI8: return H5T_STD_I8LE;
    case Kind::kU8: return H5T_STD_U8LE;
    case Kind::kU32: return H5T_STD_U32LE;
    default: return -1;
  }
}

bool is_epoch_axis_dataset(Shape s) {
  return s == Shape::kRunEpoch || s == Shape::kRunEpochW || s == Shape::kRunEpochCov ||
         s == Shape::kEpoch || s == Shape::kEpochW || s == Shape::kSlots || s == Shape::kShowcase;
}
// Index of the epoch axis.
int epoch_axis(Shape s) { return (s == Shape::kEpoch || s == Shape::kEpochW) ? 0 : 1; }

void create_cell_dataset(const h5::Id& group, const Def& d, hsize_t runs, hsize_t showcase_runs, int deflate) {
  h5::DatasetSpec spec;
  const hsize_t R = runs;
  const hsize_t w = static_cast<hsize_t>(d.width);
  // Chunks: one run per chunk along the run axis (a run is written, and usually read, whole);
  // ~32-70 KiB per chunk, under the 1 MiB default chunk cache.
  switch (d.shape) {
    case Shape::kRun:
      spec.dims = {R};
      spec.chunk = {std::min<hsize_t>(R, 4096)};
      break;
    case Shape::kRunEpoch:
      spec.dims = {R, 0};
      spec.max_dims = {R, kUnlimited};
      spec.chunk = {1, 1024};
      break;
    case Shape::kRunEpochW:
      spec.dims = {R, 0, w};
      spec.max_dims = {R, kUnlimited, w};
      spec.chunk = {1, w > 8 ? 256u : 1024u, w};
      break;
    case Shape::kRunEpochCov:
      spec.dims = {R, 0, w, w};
      spec.max_dims = {R, kUnlimited, w, w};
      spec.chunk = {1, 32, w, w};
      break;
    case Shape::kEpoch:
      spec.dims = {0};
      spec.max_dims = {kUnlimited};
      spec.chunk = {1024};
      break;
    case Shape::kEpochW:
      spec.dims = {0, w};
      spec.max_dims = {kUnlimited, w};
      spec.chunk = {w > 8 ? 256u : 1024u, w};
      break;
    case Shape::kInnovations:
      spec.dims = {0};
      spec.max_dims = {kUnlimited};
      spec.chunk = {4096};
      break;
    case Shape::kSlots:
      spec.dims = {2, 0, w};
      spec.max_dims = {2, kUnlimited, w};
      spec.chunk = {1, 64, w};
      break;
    case Shape::kSlotIndex:
      spec.dims = {2};
      spec.chunk = {2};
      break;
    case Shape::kRunKind:
      spec.dims = {R, kWhitenessKinds};
      spec.chunk = {std::min<hsize_t>(R, 1024), kWhitenessKinds};
      break;
    case Shape::kRunKindLag:
      spec.dims = {R, kWhitenessKinds, kWhitenessLags};
      spec.chunk = {std::min<hsize_t>(R, 256), kWhitenessKinds, kWhitenessLags};
      break;
    case Shape::kShowcase:
      spec.dims = {showcase_runs, 0, w};
      spec.max_dims = {showcase_runs, kUnlimited, w};
      spec.chunk = {1, 256, w};
      break;
  }
  // Compress the bulky histories; run flags and the accumulator stay uncompressed (small,
  // rewritten often).
  const bool compress = d.shape == Shape::kRunEpoch || d.shape == Shape::kRunEpochW ||
                        d.shape == Shape::kRunEpochCov || d.shape == Shape::kInnovations ||
                        d.shape == Shape::kEpochW || d.shape == Shape::kShowcase;
  spec.deflate = compress ? deflate : 0;
  const double nan = kNaN;
  const std::int64_t minus1 = -1;
  h5::Id reason_type, innov_type;
  if (d.kind == Kind::kReason) {
    reason_type = h5::fixed_string_type(kReasonBytes);
    spec.file_type = reason_type.get();
  } else if (d.kind == Kind::kInnovation) {
    innov_type = innovation_file_type();
    spec.file_type = innov_type.get();
  } else {
    spec.file_type = file_type(d.kind);
    if (d.fill == Fill::kNaN) {
      spec.fill_type = H5T_NATIVE_DOUBLE;
      spec.fill = &nan;
    } else if (d.fill == Fill::kMinus1) {
      spec.fill_type = H5T_NATIVE_INT64;
      spec.fill = &minus1;
    }
  }
  h5::Id ds = h5::create_dataset(group, d.name, spec);
  if (d.units[0]) h5::write_attr(ds, "units", d.units);
  h5::write_attr(ds, "description", d.description);
  const std::string name = d.name;
  if (name == "error" || name == "sigma" || name == "covariance" || name.find("stats/error") == 0 ||
      name == "stats/variance_mean") {
    h5::write_attr(ds, "frame", kStateFrame);
    h5::write_attr(ds, "components", state_names());
    h5::write_attr(ds, "component_units", state_units());
  } else if (name.find("ned") != std::string::npos || name == "pos_error_ned" ||
             name == "vel_error_ned" || name == "att_error_rpy_deg") {
    h5::write_attr(ds, "frame", "local-level NED at the true position (attitude: Euler z-y-x w.r.t. NED)");
  }
  if (name == "stats/accumulator") h5::write_attr(ds, "columns", accumulator_column_names());
  if (d.shape == Shape::kShowcase) {
    h5::write_attr(ds, "components", std::vector<std::string>(kNavComponentNames.begin(), kNavComponentNames.end()));
    h5::write_attr(ds, "component_units", std::vector<std::string>(kNavComponentUnits.begin(), kNavComponentUnits.end()));
    h5::write_attr(ds, "frame",
                   "geodetic (WGS84) latitude/longitude/height; velocity NED at the state's own position; "
                   "attitude Euler z-y-x of body w.r.t. that NED; biases body axes");
    h5::write_attr(ds, "runs", "row k is run index k (the first K runs of the cell)");
  }
  if (d.shape == Shape::kRunKind || d.shape == Shape::kRunKindLag) {
    h5::write_attr(ds, "kinds", std::vector<std::string>{"pseudorange", "pseudorange_rate", "fix_component"});
    if (d.shape == Shape::kRunKindLag) {
      std::vector<std::int64_t> lags;
      for (int l = 1; l <= kWhitenessLags; ++l) lags.push_back(l);
      h5::write_attr(ds, "lags_gps_epochs", lags);
    }
  }
  if (name == "nees_block" || name == "stats/nees_block_mean") {
    std::vector<std::string> b(kNeesBlockNames.begin(), kNeesBlockNames.end());
    h5::write_attr(ds, "blocks", b);
  }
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

void write_cell_attrs(const h5::Id& g, const Campaign& c, const Cell& cell) {
  const Scenario& s = cell.scenario;
  h5::write_attr(g, "index", static_cast<std::int64_t>(cell.index));
  h5::write_attr(g, "name", cell.name);
  std::vector<std::string> varying;
  for (std::size_t i = 0; i < c.factors.size(); ++i) {
    const Factor& f = c.factors[i];
    if (!f.varies()) continue;
    varying.emplace_back(factor_key(f.id));
    const FactorLevel& l = f.levels[static_cast<std::size_t>(cell.level[i])];
    if (factor_is_numeric(f.id)) h5::write_attr(g, factor_key(f.id), l.number);
    else h5::write_attr(g, factor_key(f.id), l.text);
  }
  h5::write_attr(g, "factors", varying);
  h5::write_attr(g, "runs", static_cast<std::int64_t>(c.runs));
  // Effective settings of the cell (whether or not a factor set them).
  h5::write_attr(g, "n_states", static_cast<std::int64_t>(s.coupling == Coupling::kTight ? 17 : 15));
  h5::write_attr(g, "eff_coupling", to_string(s.coupling));
  h5::write_attr(g, "eff_imu_grade", s.imu_grade);
  h5::write_attr(g, "eff_filter_imu_grade", s.filter_imu_grade.empty() ? s.imu_grade : s.filter_imu_grade);
  h5::write_attr(g, "eff_trajectory", describe_trajectory(s));
  h5::write_attr(g, "eff_imu_rate_hz", s.imu_rate_hz);
  h5::write_attr(g, "eff_gps_rate_hz", s.gnss.rate_hz);
  h5::write_attr(g, "eff_every_n_gps_epochs", static_cast<std::int64_t>(s.record.every_n_gps_epochs));
  h5::write_attr(g, "eff_record_interval_s", s.record.every_n_gps_epochs / s.gnss.rate_hz);
  h5::write_attr(g, "eff_full_covariance",
                 static_cast<std::int64_t>(c.store == StoreMode::kFull && s.record.full_covariance));
  h5::write_attr(g, "eff_r_scale", s.filter.pseudorange_variance_scale);
  h5::write_attr(g, "eff_q_scale", s.filter.process_noise_scale);
  std::vector<double> ostart, olen;
  std::vector<std::string> okind;
  for (const OutageConfig& o : s.gnss.outages) {
    ostart.push_back(o.start);
    olen.push_back(o.duration);
    okind.push_back(o.kind == OutageKind::kFull ? "full" : fmt::format("partial-{}", o.keep));
  }
  h5::write_attr(g, "eff_outage_start_s", ostart);
  h5::write_attr(g, "eff_outage_length_s", olen);
  h5::write_attr(g, "eff_outage_kind", okind);
  std::vector<double> jt, js;
  for (const JammingPoint& p : s.gnss.jamming.profile) {
    jt.push_back(p.t);
    js.push_back(p.js_db);
  }
  h5::write_attr(g, "eff_jamming_time_s", jt);
  h5::write_attr(g, "eff_jamming_js_db", js);
  const MatchedModel m = matched_model(s);
  h5::write_attr(g, "matched_model", static_cast<std::int64_t>(m.matched ? 1 : 0));
  h5::write_attr(g, "matched_model_reason", m.reason);
}

void write_session_attrs(const h5::Id& f, const SessionInfo& s) {
  h5::write_attr(f, "start_time", s.start_time_utc);
  h5::write_attr(f, "host", s.host);
  h5::write_attr(f, "threads", static_cast<std::int64_t>(s.threads));
  h5::write_attr(f, "end_time", "");
  h5::write_attr(f, "state", "running");
}

void write_root_attrs(const h5::Id& f, const Campaign& c) {
  h5::write_attr(f, "format", kFormatName);
  h5::write_attr(f, "format_version", std::vector<std::int64_t>{kFormatMajor, kFormatMinor});
  h5::write_attr(f, "navmc_version", kVersion);
  h5::write_attr(f, "git_revision", kGitRevision);
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  h5::write_attr(f, "hdf5_version", fmt::format("{}.{}.{}", maj, min, rel));
  h5::write_attr(f, "campaign_name", c.name);
  h5::write_attr(f, "campaign_description", c.description);
  h5::write_attr(f, "campaign_file", c.file_path);
  h5::write_attr(f, "campaign_text", c.text);
  h5::write_attr(f, "scenario_text", c.scenario_text);
  h5::write_attr_u64(f, "campaign_seed", c.seed);
  h5::write_attr(f, "runs_per_cell", static_cast<std::int64_t>(c.runs));
  h5::write_attr(f, "n_cells", static_cast<std::int64_t>(c.cells.size()));
  h5::write_attr(f, "store", to_string(c.store));
  std::vector<std::string> keys, varying;
  for (const Factor& fa : c.factors) {
    keys.emplace_back(factor_key(fa.id));
    if (fa.varies()) varying.emplace_back(factor_key(fa.id));
  }
  h5::write_attr(f, "grid_factors", keys);
  h5::write_attr(f, "varying_factors", varying);
  h5::write_attr(f, "rng", "Philox4x32-10 (Random123), navmc::PhiloxStream");
  h5::write_attr(f, "rng_addressing",
                 "key = campaign_seed; counter = {run_index, (noise source << 16) | substream, "
                 "sample block}; every cell uses run indices 0..runs_per_cell-1 (common random numbers)");
  h5::write_attr(f, "state_names", state_names());
  h5::write_attr(f, "state_units", state_units());
  h5::write_attr(f, "state_frame", kStateFrame);
  h5::write_attr(f, "error_definition", kErrorDefinition);
  h5::write_attr(f, "ned_names", ned_names());
  h5::write_attr(f, "ned_units", ned_units());
  std::vector<std::string> blocks(kNeesBlockNames.begin(), kNeesBlockNames.end());
  h5::write_attr(f, "nees_blocks", blocks);
  h5::write_attr(f, "nees_block_dof", std::vector<std::int64_t>{3, 3, 3, 3, 3, 2});
  h5::write_attr(f, "nees_convention", "sum over states (E[NEES] = n_states), ANEES = mean over ok runs");
  h5::write_attr(f, "innovation_kinds", std::vector<std::string>{"pseudorange", "pseudorange_rate",
                                                                 "fix_component"});
  h5::write_attr(f, "event_bits",
                 std::vector<std::string>{"1 full outage", "2 partial outage", "4 jamming (J/S > 0)",
                                          "8 random dropout", "16 loss of lock"});
  h5::write_attr(f, "statistics_runs", "only runs with status ok enter stats/, in run-index order");
  h5::write_attr(f, "sessions", static_cast<std::int64_t>(1));
  h5::write_attr(f, "runs_completed", static_cast<std::int64_t>(0));
}

std::vector<std::uint8_t> read_u8(const h5::Id& g, const std::string& name, std::size_t n) {
  std::vector<std::uint8_t> v(n);
  h5::Id ds = h5::open_dataset(g, name);
  h5::read(ds, H5T_NATIVE_UINT8, {0}, {n}, v.data());
  return v;
}

}  // namespace

void CellTally::add(RunStatus status, const std::string& reason, double final_h, double t_end) {
  switch (status) {
    case RunStatus::kOk: {
      ++ok;
      final_time = std::max(final_time, t_end);
      mean_final_horizontal_error += (final_h - mean_final_horizontal_error) / ok;
      max_final_horizontal_error = std::max(max_final_horizontal_error, final_h);
      return;
    }
    case RunStatus::kDiverged: ++diverged; break;
    case RunStatus::kFailed: ++failed; break;
  }
  for (auto& [r, n] : reasons)
    if (r == reason) {
      ++n;
      return;
    }
  if (reasons.size() < 16) reasons.emplace_back(reason, 1);
  else ++other_reasons;
}

RunScalars run_scalars(const RunResult& run) {
  RunScalars s;
  if (run.records.empty()) {
    s.final_time = s.final_horizontal_error = s.max_horizontal_error = s.rms_horizontal_error =
        s.final_nees = kNaN;
    return s;
  }
  double sum2 = 0.0;
  for (const EpochRecord& r : run.records) {
    const double h2 = r.pos_error_ned(0) * r.pos_error_ned(0) + r.pos_error_ned(1) * r.pos_error_ned(1);
    sum2 += h2;
    s.max_horizontal_error = std::max(s.max_horizontal_error, std::sqrt(h2));
  }
  const EpochRecord& last = run.records.back();
  s.final_time = last.t;
  s.final_horizontal_error = std::hypot(last.pos_error_ned(0), last.pos_error_ned(1));
  s.rms_horizontal_error = std::sqrt(sum2 / static_cast<double>(run.records.size()));
  s.final_nees = last.nees;
  return s;
}

// ---------------------------------------------------------------------------------------------

struct ResultsWriter::Impl {
  std::string path;
  const Campaign* campaign = nullptr;
  int deflate = 4;
  h5::Id file;
  // Open datasets of the current cell.
  int cell = -1;
  h5::Id group;
  std::map<std::string, h5::Id> ds;
  std::vector<double> times;      // record times of the current cell
  hsize_t epochs = 0;             // epoch extent of the current cell
  std::int64_t innovation_end = 0;
  bool closed = false;

  bool stored(const Def& d) const { return stored_in(d, campaign->cells[static_cast<std::size_t>(cell)]); }
  hsize_t showcase_runs() const {
    return std::min<hsize_t>(static_cast<hsize_t>(std::max(0, campaign->output.trajectory_runs)), campaign->runs);
  }
  bool stored_in(const Def& d, const Cell& c) const {
    if (d.per_epoch_history && campaign->store == StoreMode::kSummary) return false;
    if (d.shape == Shape::kShowcase && showcase_runs() == 0) return false;
    const std::string n = d.name;
    if (n == "covariance") return campaign->store == StoreMode::kFull && c.scenario.record.full_covariance;
    if (!campaign->output.innovations &&
        (n == "innovations" || n == "innovation_offset" || n == "innovation_count" ||
         n == "run_innovation_start" || n == "run_innovation_count"))
      return false;
    return true;
  }

  void create_layout(const SessionInfo& session) {
    const Campaign& c = *campaign;
    write_root_attrs(file, c);
    write_session_attrs(file, session);
    h5::Id cells = h5::create_group(file, "cells");
    for (const Cell& cell_spec : c.cells) {
      h5::Id g = h5::create_group(cells, cell_group_name(cell_spec.index));
      write_cell_attrs(g, c, cell_spec);
      h5::Id stats = h5::create_group(g, "stats");
      for (const Def& d : cell_defs())
        if (stored_in(d, cell_spec)) create_cell_dataset(g, d, c.runs, showcase_runs(), deflate);
    }
  }

  void open_cell(int index) {
    if (cell == index) return;
    close_cell();
    cell = index;
    group = h5::open_group(file, "cells/" + cell_group_name(index));
    for (const Def& d : cell_defs())
      if (stored(d)) ds.emplace(d.name, h5::open_dataset(group, d.name));
    const h5::Id& t = ds.at("time");
    epochs = h5::dims(t)[0];
    times.assign(epochs, 0.0);
    h5::read(t, H5T_NATIVE_DOUBLE, {0}, {epochs}, times.data());
    innovation_end = 0;
    if (ds.count("innovations")) innovation_end = static_cast<std::int64_t>(h5::dims(ds.at("innovations"))[0]);
  }

  void close_cell() {
    ds.clear();
    group.reset();
    cell = -1;
  }

  const h5::Id& d(const char* name) const { return ds.at(name); }
  bool has(const char* name) const { return ds.count(name) != 0; }

  // Grow every epoch-axis dataset of the open cell to `n` epochs.
  void grow_epochs(hsize_t n) {
    if (n <= epochs) return;
    for (const Def& def : cell_defs()) {
      auto it = ds.find(def.name);
      if (it == ds.end() || !is_epoch_axis_dataset(def.shape)) continue;
      h5::grow(it->second, epoch_axis(def.shape), n);
    }
    epochs = n;
  }

  template <typename T>
  void put_run(const char* name, hid_t mem, std::uint32_t run, T value) {
    h5::write(d(name), mem, {run}, {1}, &value);
  }

  void write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc);
  void write_stats(const EnsembleAccumulator& acc);
};

void ResultsWriter::Impl::write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc) {
  open_cell(cell_index);
  const std::uint32_t r = run.run_index;
  const hsize_t n = run.records.size();
  // The record times are those of the cell; a diverged run stops early (a prefix).
  for (hsize_t k = 0; k < std::min<hsize_t>(n, times.size()); ++k)
    if (run.records[k].t != times[k])
      throw std::runtime_error(fmt::format("cell {} run {}: record time {} differs from the cell's {}",
                                           cell_index, r, run.records[k].t, times[k]));
  grow_epochs(std::max<hsize_t>(n, static_cast<hsize_t>(acc.epochs())));
  if (n > times.size()) {
    for (hsize_t k = times.size(); k < n; ++k) times.push_back(run.records[k].t);
    h5::write(d("time"), H5T_NATIVE_DOUBLE, {0}, {times.size()}, times.data());
  }

  // ---- step 1: the run's data and the accumulator ----
  const RunScalars sc = run_scalars(run);
  put_run("run_status", H5T_NATIVE_INT8, r, static_cast<std::int8_t>(run.status));
  {
    h5::Id t = h5::fixed_string_type(kReasonBytes);
    char buf[kReasonBytes] = {};
    std::memcpy(buf, run.reason.data(), std::min(run.reason.size(), kReasonBytes));
    h5::write(d("run_reason"), t.get(), {r}, {1}, buf);
  }
  put_run("run_index", H5T_NATIVE_UINT32, r, r);
  put_run("run_n_states", H5T_NATIVE_INT8, r, static_cast<std::int8_t>(run.n_states));
  put_run("run_wall_time_s", H5T_NATIVE_DOUBLE, r, run.wall_time_s);
  put_run("run_n_epochs", H5T_NATIVE_INT32, r, static_cast<std::int32_t>(n));
  put_run("run_gps_epochs", H5T_NATIVE_INT64, r, static_cast<std::int64_t>(run.gps_epochs));
  put_run("run_updates", H5T_NATIVE_INT64, r, static_cast<std::int64_t>(run.updates));
  put_run("run_measurements", H5T_NATIVE_INT64, r, static_cast<std::int64_t>(run.measurements));
  put_run("run_rejected", H5T_NATIVE_INT64, r, static_cast<std::int64_t>(run.rejected));
  put_run("run_min_satellites", H5T_NATIVE_INT16, r, static_cast<std::int16_t>(run.min_satellites));
  put_run("run_max_satellites", H5T_NATIVE_INT16, r, static_cast<std::int16_t>(run.max_satellites));
  put_run("run_mean_satellites", H5T_NATIVE_DOUBLE, r, run.mean_satellites);
  put_run("run_final_time_s", H5T_NATIVE_DOUBLE, r, sc.final_time);
  put_run("run_final_horizontal_error_m", H5T_NATIVE_DOUBLE, r, sc.final_horizontal_error);
  put_run("run_max_horizontal_error_m", H5T_NATIVE_DOUBLE, r, sc.max_horizontal_error);
  put_run("run_rms_horizontal_error_m", H5T_NATIVE_DOUBLE, r, sc.rms_horizontal_error);
  put_run("run_final_nees", H5T_NATIVE_DOUBLE, r, sc.final_nees);

  if (has("error") && n > 0) {
    std::vector<double> a(n * kNx), b(n * kNx), nees(n), blk(n * kNeesBlocks), nis(n);
    std::vector<double> pos(n * 3), vel(n * 3), att(n * 3);
    std::vector<std::int16_t> dof(n), nsat(n), nrej(n), icount(n);
    std::vector<std::uint32_t> ev(n);
    std::vector<std::int64_t> ioff(n);
    std::vector<InnovationRecord> innov;
    const std::int64_t innov_start = innovation_end;
    for (hsize_t k = 0; k < n; ++k) {
      const EpochRecord& e = run.records[k];
      for (int j = 0; j < kNx; ++j) {
        a[k * kNx + static_cast<hsize_t>(j)] = e.error(j);
        b[k * kNx + static_cast<hsize_t>(j)] = e.sigma(j);
      }
      nees[k] = e.nees;
      for (int j = 0; j < kNeesBlocks; ++j)
        blk[k * kNeesBlocks + static_cast<hsize_t>(j)] = e.block_nees[static_cast<std::size_t>(j)];
      nis[k] = e.nis;
      dof[k] = static_cast<std::int16_t>(e.nis_dof);
      nsat[k] = static_cast<std::int16_t>(e.n_satellites);
      nrej[k] = static_cast<std::int16_t>(e.n_rejected);
      ev[k] = e.events;
      for (int j = 0; j < 3; ++j) {
        pos[k * 3 + static_cast<hsize_t>(j)] = e.pos_error_ned(j);
        vel[k * 3 + static_cast<hsize_t>(j)] = e.vel_error_ned(j);
        att[k * 3 + static_cast<hsize_t>(j)] = e.att_error_rpy_deg(j);
      }
      ioff[k] = innov_start + static_cast<std::int64_t>(innov.size());
      icount[k] = static_cast<std::int16_t>(e.innovations.size());
      for (const SatelliteInnovation& s : e.innovations)
        innov.push_back({static_cast<std::int16_t>(s.prn),
                         static_cast<std::uint8_t>(s.kind),
                         static_cast<std::uint8_t>(s.accepted ? 1 : 0), s.normalized});
    }
    h5::write(d("error"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, kNx}, a.data());
    h5::write(d("sigma"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, kNx}, b.data());
    h5::write(d("nees"), H5T_NATIVE_DOUBLE, {r, 0}, {1, n}, nees.data());
    h5::write(d("nees_block"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, kNeesBlocks}, blk.data());
    h5::write(d("nis"), H5T_NATIVE_DOUBLE, {r, 0}, {1, n}, nis.data());
    h5::write(d("nis_dof"), H5T_NATIVE_INT16, {r, 0}, {1, n}, dof.data());
    h5::write(d("n_satellites"), H5T_NATIVE_INT16, {r, 0}, {1, n}, nsat.data());
    h5::write(d("n_rejected"), H5T_NATIVE_INT16, {r, 0}, {1, n}, nrej.data());
    h5::write(d("events"), H5T_NATIVE_UINT32, {r, 0}, {1, n}, ev.data());
    h5::write(d("pos_error_ned"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, 3}, pos.data());
    h5::write(d("vel_error_ned"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, 3}, vel.data());
    h5::write(d("att_error_rpy_deg"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, 3}, att.data());
    if (has("covariance") && run.covariances.size() == n) {
      std::vector<double> P(n * kNx * kNx);
      for (hsize_t k = 0; k < n; ++k)
        for (int i = 0; i < kNx; ++i)
          for (int j = 0; j < kNx; ++j)
            P[(k * kNx + static_cast<hsize_t>(i)) * kNx + static_cast<hsize_t>(j)] = run.covariances[k](i, j);
      h5::write(d("covariance"), H5T_NATIVE_DOUBLE, {r, 0, 0, 0}, {1, n, kNx, kNx}, P.data());
    }
    if (has("innovations")) {
      h5::write(d("innovation_offset"), H5T_NATIVE_INT64, {r, 0}, {1, n}, ioff.data());
      h5::write(d("innovation_count"), H5T_NATIVE_INT16, {r, 0}, {1, n}, icount.data());
      const hsize_t m = innov.size();
      h5::grow(d("innovations"), 0, static_cast<hsize_t>(innov_start) + m);
      h5::Id mt = innovation_mem_type();
      h5::write(d("innovations"), mt.get(), {static_cast<hsize_t>(innov_start)}, {m}, innov.data());
      innovation_end = innov_start + static_cast<std::int64_t>(m);
    }
  }
  {
    std::array<double, kWhitenessKinds * kWhitenessLags> lsum{};
    std::array<std::int64_t, kWhitenessKinds * kWhitenessLags> lcount{};
    std::array<double, kWhitenessKinds> qsum{};
    std::array<std::int64_t, kWhitenessKinds> qcount{};
    for (int m = 0; m < kWhitenessKinds; ++m) {
      const WhitenessSums& w = run.whiteness[static_cast<std::size_t>(m)];
      for (int l = 0; l < kWhitenessLags; ++l) {
        lsum[static_cast<std::size_t>(m * kWhitenessLags + l)] = w.lag_sum[static_cast<std::size_t>(l)];
        lcount[static_cast<std::size_t>(m * kWhitenessLags + l)] = w.lag_count[static_cast<std::size_t>(l)];
      }
      qsum[static_cast<std::size_t>(m)] = w.sq_sum;
      qcount[static_cast<std::size_t>(m)] = w.sq_count;
    }
    const hsize_t K = kWhitenessKinds, L = kWhitenessLags;
    h5::write(d("run_whiteness_lag_sum"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, K, L}, lsum.data());
    h5::write(d("run_whiteness_lag_count"), H5T_NATIVE_INT64, {r, 0, 0}, {1, K, L}, lcount.data());
    h5::write(d("run_whiteness_sq_sum"), H5T_NATIVE_DOUBLE, {r, 0}, {1, K}, qsum.data());
    h5::write(d("run_whiteness_sq_count"), H5T_NATIVE_INT64, {r, 0}, {1, K}, qcount.data());
  }
  if (has("truth_states") && r < showcase_runs() && n > 0) {
    const hsize_t w = kNavComponents;
    std::vector<double> tr(n * w), es(n * w);
    for (hsize_t k = 0; k < n; ++k)
      for (hsize_t j = 0; j < w; ++j) {
        tr[k * w + j] = run.records[k].truth_states[j];
        es[k * w + j] = run.records[k].estimate_states[j];
      }
    h5::write(d("truth_states"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, w}, tr.data());
    h5::write(d("estimate_states"), H5T_NATIVE_DOUBLE, {r, 0, 0}, {1, n, w}, es.data());
  }
  if (has("run_innovation_start")) {
    std::int64_t count = 0;
    for (const EpochRecord& e : run.records) count += static_cast<std::int64_t>(e.innovations.size());
    put_run("run_innovation_start", H5T_NATIVE_INT64, r, innovation_end - count);
    put_run("run_innovation_count", H5T_NATIVE_INT64, r, count);
  }
  // Accumulator slot r % 2 holds the state after run r; the other slot keeps the state after
  // run r-1 intact, so a crash while this one is written never loses a consistent state.
  const hsize_t slot = r % 2;
  const hsize_t rows = static_cast<hsize_t>(acc.epochs());
  h5::write(d("stats/accumulator"), H5T_NATIVE_DOUBLE, {slot, 0, 0}, {1, rows, kAccWidth}, acc.raw().data());
  put_run("stats/accumulator_last_run", H5T_NATIVE_INT64, static_cast<std::uint32_t>(slot),
          static_cast<std::int64_t>(r));
  h5::flush(file);
  // ---- step 2: the commit flag ----
  put_run("run_done", H5T_NATIVE_UINT8, r, static_cast<std::uint8_t>(1));
  h5::flush(file);
}

void ResultsWriter::Impl::write_stats(const EnsembleAccumulator& acc) {
  const hsize_t E = epochs;
  const hsize_t n_acc = static_cast<hsize_t>(acc.epochs());
  std::vector<std::int64_t> count(E, 0), dof_sum(E, 0);
  std::vector<double> emean(E * kNx, kNaN), erms(E * kNx, kNaN), estd(E * kNx, kNaN), vmean(E * kNx, kNaN);
  std::vector<double> nees(E, kNaN), blk(E * kNeesBlocks, kNaN), nism(E, kNaN), niss(E, 0.0);
  std::vector<double> nmean(E * 9, kNaN), nrms(E * 9, kNaN), nstd(E * 9, kNaN), hrms(E, kNaN);
  for (hsize_t k = 0; k < std::min(E, n_acc); ++k) {
    const int e = static_cast<int>(k);
    const double cnt = acc.at(e, kAccCount);
    count[k] = static_cast<std::int64_t>(cnt);
    niss[k] = acc.at(e, kAccNisSum);
    dof_sum[k] = static_cast<std::int64_t>(acc.at(e, kAccNisDofSum));
    if (cnt <= 0.0) continue;
    for (int j = 0; j < kNx; ++j) {
      const hsize_t i = k * kNx + static_cast<hsize_t>(j);
      emean[i] = acc.at(e, kAccErrMean + j);
      erms[i] = acc.rms(e, kAccErrMean, kAccErrM2, j);
      estd[i] = acc.std_dev(e, kAccErrM2, j);
      vmean[i] = acc.at(e, kAccVarMean + j);
    }
    nees[k] = acc.at(e, kAccNeesMean);
    for (int j = 0; j < kNeesBlocks; ++j) blk[k * kNeesBlocks + static_cast<hsize_t>(j)] = acc.at(e, kAccBlockMean + j);
    nism[k] = acc.at(e, kAccNisMean);
    for (int j = 0; j < 9; ++j) {
      const hsize_t i = k * 9 + static_cast<hsize_t>(j);
      nmean[i] = acc.at(e, kAccNedMean + j);
      nrms[i] = acc.rms(e, kAccNedMean, kAccNedM2, j);
      nstd[i] = acc.std_dev(e, kAccNedM2, j);
    }
    hrms[k] = std::hypot(nrms[k * 9 + 0], nrms[k * 9 + 1]);
  }
  h5::write(d("stats/count"), H5T_NATIVE_INT64, {0}, {E}, count.data());
  h5::write(d("stats/error_mean"), H5T_NATIVE_DOUBLE, {0, 0}, {E, kNx}, emean.data());
  h5::write(d("stats/error_rms"), H5T_NATIVE_DOUBLE, {0, 0}, {E, kNx}, erms.data());
  h5::write(d("stats/error_std"), H5T_NATIVE_DOUBLE, {0, 0}, {E, kNx}, estd.data());
  h5::write(d("stats/variance_mean"), H5T_NATIVE_DOUBLE, {0, 0}, {E, kNx}, vmean.data());
  h5::write(d("stats/nees_mean"), H5T_NATIVE_DOUBLE, {0}, {E}, nees.data());
  h5::write(d("stats/nees_block_mean"), H5T_NATIVE_DOUBLE, {0, 0}, {E, kNeesBlocks}, blk.data());
  h5::write(d("stats/nis_mean"), H5T_NATIVE_DOUBLE, {0}, {E}, nism.data());
  h5::write(d("stats/nis_sum"), H5T_NATIVE_DOUBLE, {0}, {E}, niss.data());
  h5::write(d("stats/nis_dof_sum"), H5T_NATIVE_INT64, {0}, {E}, dof_sum.data());
  h5::write(d("stats/ned_error_mean"), H5T_NATIVE_DOUBLE, {0, 0}, {E, 9}, nmean.data());
  h5::write(d("stats/ned_error_rms"), H5T_NATIVE_DOUBLE, {0, 0}, {E, 9}, nrms.data());
  h5::write(d("stats/ned_error_std"), H5T_NATIVE_DOUBLE, {0, 0}, {E, 9}, nstd.data());
  h5::write(d("stats/horizontal_error_rms"), H5T_NATIVE_DOUBLE, {0}, {E}, hrms.data());
  h5::flush(file);
}

namespace {

// HDF5 takes the file's lock while any process opens it (and keeps it while a file not in SWMR
// mode stays open): a reader opening the file at that moment must delay the writer's reopen,
// not fail the campaign at its last step.
constexpr auto kLockPoll = std::chrono::milliseconds(20);

h5::Id open_for_writing(const std::string& path, bool clear_status_flags,
                        std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  for (;;) {
    try {
      return h5::open_file(path, true, false, false, clear_status_flags);
    } catch (const h5::FileLockedError&) {
      if (std::chrono::steady_clock::now() >= deadline) throw;
    }
    std::this_thread::sleep_for(kLockPoll);
  }
}

}  // namespace

ResultsWriter::ResultsWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsWriter::~ResultsWriter() {
  if (impl_ && !impl_->closed) {
    impl_->close_cell();
    impl_->file.reset();  // best effort; a failed campaign leaves a file --resume can continue
  }
}

std::unique_ptr<ResultsWriter> ResultsWriter::create(const std::string& path, const Campaign& c,
                                                     const SessionInfo& session) {
  if (auto m = c.output.validate()) throw ConfigError(c.file_path + ": " + *m);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->campaign = &c;
  impl->deflate = c.output.compression_level;
  impl->file = h5::create_file(path);
  impl->create_layout(session);
  // On the same handle: a close and reopen would let a reader polling for the new file take
  // its lock in between and fail the campaign before its first run.
  h5::start_swmr_write(impl->file);
  std::unique_ptr<ResultsWriter> w(new ResultsWriter(std::move(impl)));
  w->initial_.resize(c.cells.size());
  return w;
}

std::unique_ptr<ResultsWriter> ResultsWriter::resume(const std::string& path, const Campaign& c,
                                                     const SessionInfo& session) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->campaign = &c;
  impl->deflate = c.output.compression_level;
  {
    // Validate read-only first, so a refused resume leaves the file untouched.
    h5::QuietErrors q;
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw ConfigError(path + ": cannot --resume: not an HDF5 file");
    h5::Id f;
    try {
      f = h5::open_file(path, false, false, /*swmr_read=*/true);
    } catch (const std::runtime_error&) {
      f = h5::open_file(path, false);
    }
    auto mismatch = [&](const std::string& what) {
      throw ConfigError(path + ": cannot --resume: " + what +
                        " differs from this campaign (use --force to start over)");
    };
    if (!h5::has_attr(f, "format") || h5::read_attr_string(f, "format") != kFormatName)
      throw ConfigError(path + ": cannot --resume: not a navmc campaign results file");
    {
      h5::Id a(H5Aopen(f.get(), "format_version", H5P_DEFAULT));
      std::int64_t v[2] = {0, 0};
      if (!a.valid() || H5Aread(a.get(), H5T_NATIVE_INT64, v) < 0 || v[0] != kFormatMajor)
        throw ConfigError(path + ": cannot --resume: file format version differs");
      // A file of an older minor version lacks datasets this writer fills for every run.
      if (v[1] != kFormatMinor)
        throw ConfigError(fmt::format("{}: cannot --resume: written in format {}.{}, this navmc writes {}.{} "
                                      "(use --force to start over)", path, v[0], v[1], kFormatMajor, kFormatMinor));
    }
    if (h5::read_attr_string(f, "campaign_text") != c.text) mismatch("the campaign file text");
    if (h5::read_attr_string(f, "scenario_text") != c.scenario_text) mismatch("the scenario file text");
    if (h5::read_attr_u64(f, "campaign_seed") != c.seed) mismatch("campaign_seed");
    if (h5::read_attr_int(f, "runs_per_cell") != static_cast<std::int64_t>(c.runs))
      mismatch(fmt::format("runs per cell ({} in the file)", h5::read_attr_int(f, "runs_per_cell")));
    if (h5::read_attr_string(f, "store") != to_string(c.store)) mismatch("store");
    if (h5::read_attr_int(f, "n_cells") != static_cast<std::int64_t>(c.cells.size()))
      mismatch("the number of cells");
  }
  // A killed writer leaves the superblock marked "open for SWMR writing"; clear it.
  impl->file = open_for_writing(path, /*clear_status_flags=*/true, kDefaultLockWait);
  const h5::Id& f = impl->file;
  // A killed SWMR writer can leave chunk-index entries that point past the end-of-allocation
  // recorded in the superblock (the metadata cache flushes them independently of the
  // superblock): rewriting such a chunk then fails with "addr overflow", and new allocations
  // could overlap the killed session's space. Moving the EOA to the end of the file (h5clear
  // --increment) makes every existing chunk addressable and new space disjoint from it.
  h5::check(H5Fincrement_filesize(f.get(), 0), "set the end of allocation to the end of " + path);

  std::vector<CellResumeState> states(c.cells.size());
  for (const Cell& cell : c.cells) {
    CellResumeState& st = states[static_cast<std::size_t>(cell.index)];
    impl->open_cell(cell.index);
    const std::vector<std::uint8_t> done = read_u8(impl->group, "run_done", c.runs);
    std::uint32_t k = 0;
    while (k < c.runs && done[k]) ++k;
    for (std::uint32_t r = k; r < c.runs; ++r)
      if (done[r])
        throw std::runtime_error(fmt::format("{}: cell {}: completed runs are not a prefix (run {} done, run {} not)",
                                             path, cell.index, r, k));
    st.runs_done = k;
    if (k == 0) {
      // Drop innovation rows appended by a first run that was in flight when the writer stopped.
      if (impl->has("innovations")) h5::set_extent(impl->d("innovations"), {0});
      continue;
    }
    // Accumulator after run k-1 is in slot (k-1) % 2.
    const hsize_t slot = (k - 1) % 2;
    std::int64_t last[2] = {-1, -1};
    h5::read(impl->d("stats/accumulator_last_run"), H5T_NATIVE_INT64, {0}, {2}, last);
    if (last[slot] != static_cast<std::int64_t>(k - 1))
      throw std::runtime_error(fmt::format("{}: cell {}: statistics accumulator does not match the "
                                           "completed runs (slot {} holds run {}, expected {})",
                                           path, cell.index, slot, last[slot], k - 1));
    const h5::Id& acc_ds = impl->d("stats/accumulator");
    const hsize_t rows = h5::dims(acc_ds)[1];
    std::vector<double> raw(rows * kAccWidth);
    h5::read(acc_ds, H5T_NATIVE_DOUBLE, {slot, 0, 0}, {1, rows, kAccWidth}, raw.data());
    // Rows never reached by an ok run are fill (count 0) and not part of the state.
    std::size_t used = rows;
    while (used > 0 && raw[(used - 1) * kAccWidth + kAccCount] == 0.0) --used;
    raw.resize(used * kAccWidth);
    std::int64_t ok_runs = 0;
    std::vector<std::int64_t> status(k);
    h5::read(impl->d("run_status"), H5T_NATIVE_INT64, {0}, {k}, status.data());
    std::vector<double> final_h(k), final_t(k);
    h5::read(impl->d("run_final_horizontal_error_m"), H5T_NATIVE_DOUBLE, {0}, {k}, final_h.data());
    h5::read(impl->d("run_final_time_s"), H5T_NATIVE_DOUBLE, {0}, {k}, final_t.data());
    std::vector<char> reasons(static_cast<std::size_t>(k) * kReasonBytes);
    {
      h5::Id t = h5::fixed_string_type(kReasonBytes);
      h5::read(impl->d("run_reason"), t.get(), {0}, {k}, reasons.data());
    }
    for (std::uint32_t r = 0; r < k; ++r) {
      const char* p = reasons.data() + static_cast<std::size_t>(r) * kReasonBytes;
      std::size_t len = 0;
      while (len < kReasonBytes && p[len]) ++len;
      const auto s = static_cast<RunStatus>(status[r]);
      if (s == RunStatus::kOk) ++ok_runs;
      st.tally.add(s, std::string(p, len), final_h[r], final_t[r]);
    }
    st.accumulator.restore(std::move(raw), ok_runs);
    if (impl->has("innovations")) {
      std::int64_t start = 0, count = 0;
      h5::read(impl->d("run_innovation_start"), H5T_NATIVE_INT64, {k - 1}, {1}, &start);
      h5::read(impl->d("run_innovation_count"), H5T_NATIVE_INT64, {k - 1}, {1}, &count);
      const std::int64_t end = std::max<std::int64_t>(0, start) + count;
      // Drop rows appended by a run that was in flight when the writer stopped.
      h5::set_extent(impl->d("innovations"), {static_cast<hsize_t>(end)});
    }
    // Complete cells: make their statistics datasets match the accumulator (a crash may have
    // come between the last run's commit and the statistics write).
    if (k == c.runs) {
      impl->write_stats(st.accumulator);
      // A complete cell is never added to again: keep only its last epoch row (all the final
      // summary needs), so resuming a campaign of many long cells does not hold every
      // accumulator in memory.
      const int last = st.accumulator.epochs() - 1;
      if (last > 0) {
        std::vector<double> row(st.accumulator.raw().end() - kAccWidth, st.accumulator.raw().end());
        st.accumulator.restore(std::move(row), st.accumulator.runs());
      }
    }
  }
  impl->close_cell();
  write_session_attrs(f, session);
  h5::write_attr(f, "sessions", h5::read_attr_int(f, "sessions") + 1);
  h5::start_swmr_write(impl->file);
  std::unique_ptr<ResultsWriter> w(new ResultsWriter(std::move(impl)));
  w->initial_ = std::move(states);
  return w;
}

void ResultsWriter::write_run(int cell, const RunResult& run, const EnsembleAccumulator& after) {
  impl_->write_run(cell, run, after);
}

void ResultsWriter::write_cell_stats(int cell, const EnsembleAccumulator& acc) {
  impl_->open_cell(cell);
  impl_->grow_epochs(static_cast<hsize_t>(acc.epochs()));
  impl_->write_stats(acc);
}

void ResultsWriter::close(const std::string& state, const std::string& end_time_utc,
                          std::uint64_t runs_completed) {
  if (impl_->closed) return;
  impl_->closed = true;
  impl_->close_cell();
  impl_->file.reset();
  // SWMR writing forbids attribute changes: record the end of the session in normal mode.
  h5::Id f;
  try {
    f = open_for_writing(impl_->path, false, lock_wait_);
  } catch (const h5::FileLockedError& e) {
    throw std::runtime_error(fmt::format(
        "{}: the end of the session could not be recorded: {} (another process holds the file's "
        "lock). The {} completed runs are in the file; once that process lets go, run again with "
        "--resume to record the end",
        impl_->path, e.what(), runs_completed));
  }
  h5::write_attr(f, "end_time", end_time_utc);
  h5::write_attr(f, "state", state);
  h5::write_attr(f, "runs_completed", static_cast<std::int64_t>(runs_completed));
  f.reset();
}

}  // namespace navmc::mc
