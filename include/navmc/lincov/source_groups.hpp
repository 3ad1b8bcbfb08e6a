#pragma once
/// @file
/// The error-source groups of linear covariance analysis (LinCov) and its error budget: every
/// initial second moment, process-noise term and measurement-noise variance of the truth belongs
/// to exactly one group, so the per-group passes of the budget add up to the total (lincov.hpp).
///
/// The deterministic IMU errors (fixed bias, fixed scale factor, fixed misalignment and
/// g-sensitivity) are one group because their second moment m m^T has cross terms between them;
/// the per-run random parts of the same terms are separate groups (zero-mean, independent).
/// The fixed initial errors (`[filter.initial_error]`) are the other deterministic group; the
/// budget splits the mean square m^T m of the two as m_g^T m (budget.hpp), which sums exactly.
/// IMU quantization is not a group: with residual carry-over its velocity and angle errors stay
/// below one LSB and do not grow (imu_simulator.hpp), so LinCov leaves it out.

#include <array>
#include <bitset>
#include <cstddef>

namespace navmc::lincov {

enum class SourceGroup : int {
  kInitialPosition = 0,  ///< filter P0 position block (init = truth + error drawn from P0)
  kInitialVelocity,      ///< P0 velocity block
  kInitialAttitude,      ///< P0 attitude block
  kInitialClock,         ///< P0 receiver clock bias/drift block (tightly coupled only)
  kInitialFixed,         ///< `[filter.initial_error]`: the fixed initial errors (deterministic)
  kAccelWhite,           ///< accelerometer velocity random walk (truth white noise)
  kGyroWhite,            ///< gyro angle random walk
  kAccelTurnOn,          ///< accelerometer run-to-run (turn-on) bias
  kAccelGaussMarkov,     ///< accelerometer in-run Gauss-Markov bias (initial value and driving noise)
  kAccelRandomWalk,      ///< accelerometer bias random walk
  kGyroTurnOn,           ///< gyro turn-on bias
  kGyroGaussMarkov,      ///< gyro Gauss-Markov bias
  kGyroRandomWalk,       ///< gyro bias random walk
  kAccelScaleFactor,     ///< per-run random accelerometer scale factor
  kAccelMisalignment,    ///< per-run random accelerometer cross-coupling
  kGyroScaleFactor,      ///< per-run random gyro scale factor
  kGyroMisalignment,     ///< per-run random gyro cross-coupling
  kGyroGSensitivity,     ///< per-run random gyro g-sensitivity
  kDeterministicImu,     ///< fixed bias, scale factor, misalignment, g-sensitivity (both triads)
  kReceiverClock,        ///< receiver oscillator noise (truth PSDs)
  kIono,                 ///< residual ionosphere (kGpsErrorSources)
  kTropo,                ///< residual troposphere
  kSatClock,             ///< satellite clock / ephemeris residual
  kMultipath,            ///< multipath
  kTracking,             ///< white code and rate tracking noise
  kCount
};

inline constexpr int kSourceGroupCount = static_cast<int>(SourceGroup::kCount);
using SourceMask = std::bitset<kSourceGroupCount>;

/// Every group on.
inline SourceMask all_sources() { return SourceMask().set(); }
/// Only group g on.
inline SourceMask only(SourceGroup g) { return SourceMask().set(static_cast<std::size_t>(g)); }
inline bool has(const SourceMask& m, SourceGroup g) { return m.test(static_cast<std::size_t>(g)); }

struct SourceGroupInfo {
  SourceGroup id;
  const char* key;    ///< machine name (summary.json, figure legend)
  const char* label;  ///< human description (report.md)
};

inline constexpr std::array<SourceGroupInfo, kSourceGroupCount> kSourceGroups = {{
    {SourceGroup::kInitialPosition, "initial_position", "initial position error"},
    {SourceGroup::kInitialVelocity, "initial_velocity", "initial velocity error"},
    {SourceGroup::kInitialAttitude, "initial_attitude", "initial attitude error"},
    {SourceGroup::kInitialClock, "initial_clock", "initial receiver clock error"},
    {SourceGroup::kInitialFixed, "initial_error_fixed", "initial error (fixed)"},
    {SourceGroup::kAccelWhite, "accel_vrw", "accelerometer white noise (VRW)"},
    {SourceGroup::kGyroWhite, "gyro_arw", "gyro white noise (ARW)"},
    {SourceGroup::kAccelTurnOn, "accel_bias_turn_on", "accelerometer turn-on bias"},
    {SourceGroup::kAccelGaussMarkov, "accel_bias_instability", "accelerometer bias instability (Gauss-Markov)"},
    {SourceGroup::kAccelRandomWalk, "accel_bias_random_walk", "accelerometer bias random walk"},
    {SourceGroup::kGyroTurnOn, "gyro_bias_turn_on", "gyro turn-on bias"},
    {SourceGroup::kGyroGaussMarkov, "gyro_bias_instability", "gyro bias instability (Gauss-Markov)"},
    {SourceGroup::kGyroRandomWalk, "gyro_bias_random_walk", "gyro bias random walk"},
    {SourceGroup::kAccelScaleFactor, "accel_scale_factor", "accelerometer scale factor (per run)"},
    {SourceGroup::kAccelMisalignment, "accel_misalignment", "accelerometer misalignment (per run)"},
    {SourceGroup::kGyroScaleFactor, "gyro_scale_factor", "gyro scale factor (per run)"},
    {SourceGroup::kGyroMisalignment, "gyro_misalignment", "gyro misalignment (per run)"},
    {SourceGroup::kGyroGSensitivity, "gyro_g_sensitivity", "gyro g-sensitivity (per run)"},
    {SourceGroup::kDeterministicImu, "imu_fixed_errors", "fixed IMU bias / scale factor / misalignment / g-sensitivity"},
    {SourceGroup::kReceiverClock, "receiver_clock", "receiver clock noise"},
    {SourceGroup::kIono, "iono", "residual ionosphere"},
    {SourceGroup::kTropo, "tropo", "residual troposphere"},
    {SourceGroup::kSatClock, "sat_clock", "satellite clock / ephemeris"},
    {SourceGroup::kMultipath, "multipath", "multipath"},
    {SourceGroup::kTracking, "tracking_noise", "code / rate tracking noise"},
}};

/// Groups whose terms belong to one body axis each (IMU noise, biases, scale factors; misalignment
/// and g-sensitivity by the row they corrupt), which `navmc budget --split-axes` splits into x, y, z.
constexpr bool splits_by_axis(SourceGroup g) {
  return static_cast<int>(g) >= static_cast<int>(SourceGroup::kAccelWhite) &&
         static_cast<int>(g) <= static_cast<int>(SourceGroup::kGyroGSensitivity);
}

constexpr const SourceGroupInfo& source_info(SourceGroup g) {
  return kSourceGroups[static_cast<std::size_t>(g)];
}

namespace detail {
constexpr bool source_table_indexed() {
  for (int i = 0; i < kSourceGroupCount; ++i)
    if (static_cast<int>(kSourceGroups[static_cast<std::size_t>(i)].id) != i) return false;
  return true;
}
}  // namespace detail
static_assert(detail::source_table_indexed(), "kSourceGroups[i].id must be i");

}  // namespace navmc::lincov
