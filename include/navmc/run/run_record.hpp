#pragma once
/// @file
/// What one seeded run produces: a per-epoch record and a status.

#include "navmc/filter/filter_types.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/run/innovation_whiteness.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace navmc {

/// Sub-blocks of the error state whose NEES is recorded, in this order: the blocks of
/// state::kStateBlocks (names, offsets, dof come from that table).
enum NeesBlock : int { kNeesPos = 0, kNeesVel, kNeesAtt, kNeesBa, kNeesBg, kNeesClk, kNeesBlocks };
static_assert(kNeesBlocks == state::kBlockCount);
static_assert(state::kStateBlocks[kNeesClk].offset == state::kClkBias);
inline constexpr std::array<const char*, kNeesBlocks> kNeesBlockNames = state::kBlockNames;

/// Most recorded states of any filter layout (state::Layout: the 17 base states and the optional
/// blocks of the augmented filter; per-satellite range errors are nuisance states, never
/// recorded) and most recorded NEES blocks. Storage of EpochRecord is sized by these, so
/// recording allocates nothing.
inline constexpr int kMaxRecordedStates = 35;
inline constexpr int kMaxRecordedBlocks = 12;
/// Columns of the recorded state vectors, and of the results file's state datasets, for a
/// layout of `n_states` states in `n_blocks` blocks: at least the 17 base states and 6 base
/// blocks (a 15-state filter keeps NaN clock columns, as 1.0-1.2 files do), else the layout's.
constexpr int recorded_width(int n_states) { return std::max(state::kNx, n_states); }
constexpr int recorded_block_width(int n_blocks) { return std::max(static_cast<int>(kNeesBlocks), n_blocks); }
/// A recorded state vector (recorded_width entries) and its block NEES (recorded_block_width).
/// Unaligned storage: the record's layout (and the MPI codec's size guard) is then the same for
/// every instruction set the build targets.
using RecordVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::DontAlign, kMaxRecordedStates, 1>;
using BlockNeesVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::DontAlign, kMaxRecordedBlocks, 1>;
/// The covariance of the recorded states (recorded_width square; stored only with
/// full_covariance, so a heap matrix rather than a 35 x 35 inline one per record).
using RecordCov = Eigen::MatrixXd;

/// Components of the recorded NED errors (EpochRecord pos_error_ned, vel_error_ned,
/// att_error_rpy_deg, in that order), as results files name them (`ned_names`, `ned_units`).
enum NedComponent : int {
  kNedPosNorth = 0, kNedPosEast, kNedPosDown,  ///< (m)
  kNedVelNorth, kNedVelEast, kNedVelDown,      ///< (m/s)
  kNedRoll, kNedPitch, kNedYaw,                ///< (deg)
  kNedComponents
};
inline constexpr std::array<const char*, kNedComponents> kNedComponentNames = {
    "pos_north", "pos_east", "pos_down", "vel_north", "vel_east", "vel_down", "roll", "pitch", "yaw"};
inline constexpr std::array<const char*, kNedComponents> kNedComponentUnits = {
    "m", "m", "m", "m/s", "m/s", "m/s", "deg", "deg", "deg"};

/// Components of the navigation state in human units, stored (truth and estimate) for the
/// showcase runs of a campaign (`[output] trajectory_runs`) to draw "estimated vs true" figures.
/// Velocity is resolved in the local NED frame at the state's own position; attitude is Euler
/// z-y-x of body w.r.t. that NED frame; biases are total biases in body axes.
enum NavComponent : int {
  kNavLat = 0, kNavLon, kNavHeight,   ///< geodetic latitude, longitude (deg), ellipsoidal height (m)
  kNavVelN, kNavVelE, kNavVelD,       ///< v_eb_n (m/s)
  kNavRoll, kNavPitch, kNavYaw,       ///< (deg); roll and yaw in (-180, 180]
  kNavAccelBiasX, kNavAccelBiasY, kNavAccelBiasZ,  ///< b_a, body (m/s^2)
  kNavGyroBiasX, kNavGyroBiasY, kNavGyroBiasZ,     ///< b_g, body (deg/h)
  kNavClockBias, kNavClockDrift,      ///< c dt (m), c d(dt)/dt (m/s); NaN where the filter has no clock
  kNavComponents
};
inline constexpr std::array<const char*, kNavComponents> kNavComponentNames = {
    "latitude", "longitude", "height", "vel_north", "vel_east", "vel_down", "roll", "pitch", "yaw",
    "accel_bias_x", "accel_bias_y", "accel_bias_z", "gyro_bias_x", "gyro_bias_y", "gyro_bias_z",
    "clock_bias", "clock_drift"};
inline constexpr std::array<const char*, kNavComponents> kNavComponentUnits = {
    "deg", "deg", "m", "m/s", "m/s", "m/s", "deg", "deg", "deg", "m/s^2", "m/s^2", "m/s^2",
    "deg/h", "deg/h", "deg/h", "m", "m/s"};
using NavComponents = std::array<double, kNavComponents>;
/// All components NaN (the default of the record fields: "not computed").
inline constexpr NavComponents nan_nav_components() {
  NavComponents c{};
  for (double& x : c) x = std::numeric_limits<double>::quiet_NaN();
  return c;
}

/// One normalised innovation (nu / sqrt(S)) of one satellite.
struct SatelliteInnovation {
  int prn = 0;
  filter::MeasurementKind kind = filter::MeasurementKind::kPseudorange;
  float normalized = 0.0f;  ///< (-)
  bool accepted = true;     ///< passed the innovation gate
};

/// State of one run at one recorded GPS epoch, after that epoch's update.
struct EpochRecord {
  double t = 0.0;  ///< time since run start (s)
  /// Estimation error x_hat - x in the coordinates of the run's recorded layout (state::Layout:
  /// the 17 base states of state_layout.hpp, then the optional blocks), recorded_width entries.
  /// For 15-state filters the clock entries are NaN.
  RecordVec error = RecordVec::Zero(state::kNx);
  RecordVec sigma = RecordVec::Zero(state::kNx);  ///< sqrt(diag P), same units (NaN clock for 15 states)
  /// e^T P^-1 e over the recorded states with their joint (marginal) P: chi-square(nees_dof)
  /// under a consistent filter, nuisance states (range errors) marginalised out.
  double nees = 0.0;
  int nees_dof = 0;                                 ///< recorded states: 17 (TC), 15 (LC, INS-only), 23, ...
  /// Per layout block, in layout order (the 6 NeesBlocks first; clock NaN for 15 states).
  BlockNeesVec block_nees = BlockNeesVec::Zero(kNeesBlocks);
  double nis = 0.0;                                 ///< sum of accepted normalised innovations^2
  int nis_dof = 0;                                  ///< accepted scalar measurements this epoch
  int n_satellites = 0;                             ///< satellites delivered by the receiver
  int n_rejected = 0;                               ///< scalars rejected by the gate
  std::uint32_t events = 0;                         ///< GnssEventFlags of the epoch
  Eigen::Vector3d pos_error_ned = Eigen::Vector3d::Zero();  ///< position error, north/east/down (m)
  Eigen::Vector3d vel_error_ned = Eigen::Vector3d::Zero();  ///< velocity error, NED (m/s)
  /// Attitude error as roll/pitch/yaw of the estimate minus truth (deg), wrapped to (-180, 180].
  Eigen::Vector3d att_error_rpy_deg = Eigen::Vector3d::Zero();
  /// Attitude error as small angles about north, east, down (deg): Groves' delta psi_nb^n with
  /// C_hat_b_n = (I - [delta psi x]) C_b_n, i.e. the error state psi (state_layout.hpp) resolved in
  /// the NED frame at the true position, C_e_n psi. Unlike the Euler differences it does not
  /// depend on the attitude (no gimbal lock, no heading/roll mixing at large pitch).
  Eigen::Vector3d att_error_ned_deg = Eigen::Vector3d::Zero();
  std::vector<SatelliteInnovation> innovations;  ///< every scalar processed at this epoch
  /// Truth and filter estimate in human units (NavComponent order); NaN when not computed.
  NavComponents truth_states = nan_nav_components();
  NavComponents estimate_states = nan_nav_components();
};

/// Fewest satellites from which a receiver forms a position and clock fix (four unknowns).
inline constexpr int kMinSatellitesForFix = 4;

/// Whether a GPS epoch is denied or degraded by a scheduled event, for the GPS-denial window
/// (montecarlo/SCHEMA.md): a full or partial outage is active, or a jammer is on (J/S > 0) and
/// the receiver has lost lock on a satellite or delivers fewer than kMinSatellitesForFix
/// satellites. Loss of lock or few satellites without a jammer (a satellite rising and being
/// acquired, poor geometry) and random dropouts are not scheduled events and do not count.
/// `events`: GnssEventFlags of the epoch; `n_satellites`: satellites the receiver delivered.
constexpr bool gps_epoch_denied(std::uint32_t events, int n_satellites) {
  if (events & (kEventFullOutage | kEventPartialOutage)) return true;
  return (events & kEventJamming) &&
         ((events & kEventLossOfLock) || n_satellites < kMinSatellitesForFix);
}

/// GPS-denial window of one run, fed every GPS epoch in time order: [t of the first denied epoch,
/// t of the first epoch after the last denied one) (s since run start); NaN, NaN when no epoch is
/// denied. Epochs between two denied ones are inside (the window is their hull), so a jammed
/// receiver that briefly regains a satellite has one window, not many. When the last epoch fed
/// is denied (the run ended or stopped inside the window), finish() puts the end one GPS
/// interval after it.
class GpsDenialWindow {
 public:
  void observe(double t, bool denied) {
    if (denied) {
      if (std::isnan(start_)) start_ = t;
      last_denied_ = t;
      open_ = true;
    } else if (open_) {
      end_ = t;
      open_ = false;
    }
  }
  /// `gps_interval`: 1 / GPS rate (s).
  void finish(double gps_interval) {
    if (open_) end_ = last_denied_ + gps_interval;
    open_ = false;
  }
  double start() const { return start_; }  ///< (s), NaN if none
  double end() const { return end_; }      ///< (s), NaN if none

 private:
  double start_ = std::numeric_limits<double>::quiet_NaN();
  double end_ = std::numeric_limits<double>::quiet_NaN();
  double last_denied_ = 0.0;
  bool open_ = false;
};

enum class RunStatus { kOk, kDiverged, kFailed };
const char* to_string(RunStatus s);

struct RunResult {
  std::uint64_t seed = 0;
  std::uint32_t run_index = 0;
  RunStatus status = RunStatus::kOk;
  std::string reason;             ///< why a run diverged or failed (empty when ok)
  /// The true position error exceeded record.large_error_position at some GPS epoch (the run went
  /// on: a large error is a result); large_error_time is the first such epoch (s), NaN if none.
  bool large_error = false;
  double large_error_time = std::numeric_limits<double>::quiet_NaN();
  int n_states = state::kNx;      ///< recorded states (the layout's size): 17 (TC), 15 (LC, INS-only), 23, ...
  std::vector<EpochRecord> records;
  std::vector<RecordCov> covariances;  ///< one per record when full_covariance is set
  // Counters over the whole run (every GPS epoch, not only recorded ones).
  long long gps_epochs = 0;
  long long updates = 0;             ///< epochs with a measurement update
  long long measurements = 0;        ///< scalar measurements processed
  long long rejected = 0;            ///< scalar measurements rejected by the gate
  int min_satellites = 0, max_satellites = 0;
  double mean_satellites = 0.0;
  double wall_time_s = 0.0;          ///< (s)
  /// Innovation autocorrelation sums at lags 1..kWhitenessLags GPS epochs, per
  /// filter::MeasurementKind (innovation_whiteness.hpp), over every GPS epoch of the run.
  std::array<WhitenessSums, kWhitenessKinds> whiteness{};
  /// GPS-denial window of the run (GpsDenialWindow, over every GPS epoch it simulated), s since
  /// run start; NaN when the receiver was never denied. A diverged run holds the part of the
  /// window it reached; a failed run (an exception) NaN.
  double denial_start = std::numeric_limits<double>::quiet_NaN();
  double denial_end = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace navmc
