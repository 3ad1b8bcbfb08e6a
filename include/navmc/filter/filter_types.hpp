#pragma once
/// @file
/// Small value types shared by the navigation filters: bias and clock estimates, per-measurement
/// innovation records and the filter health status.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace navmc::filter {

/// Inertial sensor biases (estimate or truth). Sign: measured = true + bias.
struct InertialBiases {
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();  ///< accelerometer bias, body frame (m/s^2)
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();  ///< gyro bias, body frame (rad/s)
};

/// Receiver clock in range units (estimate or truth).
struct ClockState {
  double bias = 0.0;   ///< c * dt_rx (m); pseudorange = range + bias
  double drift = 0.0;  ///< c * d(dt_rx)/dt (m/s)
};

/// Kind of a scalar measurement.
enum class MeasurementKind {
  kPseudorange,      ///< rho (m)
  kPseudorangeRate,  ///< rhodot (m/s)
  kPosition,         ///< one whitened component of a loosely coupled position/velocity fix (-)
};

/// Outcome of one scalar (sequential) measurement update.
/// innovation = h(x_hat) - y - H dx_prior, i.e. PREDICTED minus MEASURED (sign of dx = x_hat - x),
/// evaluated against the state already updated by the earlier scalars of the same epoch, so the
/// sum of normalized^2 equals the batch NIS for linear H and diagonal R.
struct ScalarInnovation {
  int prn = 0;                      ///< satellite PRN (0 for loosely coupled components)
  MeasurementKind kind = MeasurementKind::kPseudorange;
  double innovation = 0.0;          ///< nu (m, m/s, or - for whitened LC components)
  double variance = 0.0;            ///< S = H P H^T + R (unit^2)
  double normalized = 0.0;          ///< nu / sqrt(S) (-)
  bool accepted = false;            ///< passed the chi-square gate (always true with gating off)
};

/// Filter health: numerical failure only (a large error or a large uncertainty is a result, not a
/// failure). Once not kOk the filter stops processing (propagate/update become no-ops) so one
/// diverged Monte Carlo run never aborts the others.
enum class FilterStatus {
  kOk,
  kNonFinite,             ///< NaN/Inf in the state or covariance
  kNotPositiveDefinite,   ///< P not positive (semi-)definite within its rounding
};

/// Status with a human-readable reason (empty when kOk).
struct FilterHealth {
  FilterStatus status = FilterStatus::kOk;
  std::string reason;
  bool ok() const { return status == FilterStatus::kOk; }
};

/// Result of one measurement epoch.
struct UpdateResult {
  bool performed = false;   ///< false: nothing to process (0 satellites / invalid fix / diverged)
  int n_satellites = 0;     ///< satellites offered
  int n_accepted = 0;       ///< accepted scalar measurements (= NIS degrees of freedom)
  int n_rejected = 0;       ///< scalars rejected by the gate (never silently dropped)
  double nis = 0.0;         ///< sum of accepted normalized^2 (-)
  std::vector<ScalarInnovation> scalars;  ///< every scalar processed, in processing order
  FilterHealth health;      ///< status after the update

  /// Append one processed scalar (tagged with its satellite and kind) and count it.
  void add(ScalarInnovation s, int prn, MeasurementKind kind) {
    s.prn = prn;
    s.kind = kind;
    if (s.accepted) {
      ++n_accepted;
      nis += s.normalized * s.normalized;
    } else {
      ++n_rejected;
    }
    scalars.push_back(s);
  }
};

/// Name of a status for printing ("ok", "non_finite", ...).
const char* to_string(FilterStatus s);

}  // namespace navmc::filter
