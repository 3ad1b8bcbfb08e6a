#pragma once
/// @file
/// Segment-based truth generator for a flying body: straight-and-level legs, coordinated turns,
/// climbs/descents and longitudinal accelerations, joined by smooth transitions.
///
/// Kinematic model (no wind, zero angle of attack and sideslip): the body flies along its
/// velocity. With path speed V, heading psi and climb rate c,
///   v_eb_n = (V cos(gamma) cos(psi), V cos(gamma) sin(psi), -c),  gamma = asin(c / V)
///   lat' = v_N / (R_N + h),  lon' = v_E / ((R_E + h) cos(lat)),  h' = c      Groves (2.111)
///   V' = a(t),  psi' = omega_turn(t)
///   roll = atan(V omega_turn / g0) (coordinated turn), pitch = gamma, yaw = psi.
/// The commands (omega_turn, c, a) of each segment are reached from the previous segment's values
/// by a smoothstep ramp 3 s^2 - 2 s^3 over `transition` seconds at the start of the segment, so
/// bank, pitch and their rates are continuous and the body rates stay finite. Because the ramp is
/// antisymmetric about its midpoint, a turn of rate r and duration T changes heading by exactly
/// r T (half the ramp-in is lost, the same is gained on ramp-out).
/// The ODE is integrated by RK4 with `substeps` steps per IMU interval; states are taken at
/// t_k = k / imu_rate and the increments come from inverse strapdown (make_trajectory).

#include <optional>
#include <string>
#include <vector>

#include "navmc/earth/earth_model.hpp"
#include "navmc/trajectory/trajectory.hpp"

namespace navmc {

enum class SegmentKind { kStraight, kTurn, kClimb, kAccelerate };

/// Name used in config files: "straight", "turn", "climb", "accelerate".
const char* segment_kind_name(SegmentKind kind);

/// One flight segment. Only the command that belongs to `kind` may be non-zero.
struct FlightSegment {
  SegmentKind kind = SegmentKind::kStraight;
  double duration = 0.0;    ///< length of the segment, including its entry ramp (s), >= transition
  double turn_rate = 0.0;   ///< kTurn: heading rate (rad/s), > 0 turns right (clockwise from above)
  double climb_rate = 0.0;  ///< kClimb: rate of climb (m/s), < 0 descends; |c| < V
  double accel = 0.0;       ///< kAccelerate: along-path acceleration (m/s^2)

  bool operator==(const FlightSegment&) const = default;  ///< field-wise (scenario equality tests)
};

/// What is wrong with a segment configuration, and which TOML key of which table says so, so the
/// loader can point at the line to fix.
struct SegmentConfigIssue {
  int segment = -1;     ///< index of the [[segment]] table, -1 for a key of the trajectory table
  std::string key;      ///< TOML key (e.g. "duration_s", "start_height_m")
  std::string message;  ///< what is wrong, with units
};

/// Segment trajectory configuration (SI; the TOML loader converts from the keyed units).
struct SegmentTrajectoryConfig {
  double start_lat = 0.0;       ///< geodetic latitude at t = 0 (rad), |lat| <= 85 deg
  double start_lon = 0.0;       ///< longitude at t = 0 (rad)
  double start_height = 0.0;    ///< ellipsoidal height at t = 0 (m), [-500, 50000]
  double speed = 100.0;         ///< initial path speed (m/s), > 0
  double heading = 0.0;         ///< initial heading (rad), from north towards east
  double imu_rate = 100.0;      ///< IMU sampling rate (Hz), [1, 2000]
  double transition = 2.0;      ///< command ramp at each segment start (s), > 0
  int substeps = 2;             ///< RK4 steps per IMU interval, [1, 100]
  double max_bank = 1.0471975511965976;  ///< largest bank angle allowed in turns (rad), 60 deg
  std::vector<FlightSegment> segments;   ///< flown in order; at least one

  /// Checks ranges, segment consistency, the size of the truth trajectory
  /// (trajectory_size_error) and the speed/height/bank reached along the plan, in
  /// O(number of segments) whatever their durations.
  /// @return the first problem with its key, or nothing if valid
  std::optional<SegmentConfigIssue> check() const;
  /// check() as one message: "segment[i] (kind).key: message" or "key: message".
  std::optional<std::string> validate() const;

  /// The part of check() that flies the plan (speed, flight-path angle, bank, height).
  std::optional<SegmentConfigIssue> check_flight_envelope() const;

  /// Sum of the segment durations (s).
  double total_duration() const;

  bool operator==(const SegmentTrajectoryConfig&) const = default;  ///< field-wise (scenario equality tests)
};

/// Built-in flight of about six minutes at 1 km height near 52 N: straight, right and left turns,
/// climb, descent, acceleration, 100 Hz.
SegmentTrajectoryConfig default_flight();

/// Generate the truth trajectory.
/// @param[in] earth   Earth model (geodesy and the inverse strapdown)
/// @param[in] config  validated configuration
/// @throws std::invalid_argument with the validate() message if the config is invalid, or if the
///         path comes within 1 deg of a pole
Trajectory generate_segment_trajectory(const EarthModel& earth,
                                       const SegmentTrajectoryConfig& config);

}  // namespace navmc
