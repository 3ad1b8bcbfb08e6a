#pragma once
/// @file
/// Two-state receiver clock driven by the oscillator's power-law (Allan) coefficients
/// (Van Dierendonck, McGraw & Brown 1984; Brown & Hwang 4th ed. §9.3; docs/gnss-models.md#receiver-clock).
/// States in metres:
///   x = [b, d] = [c dt_rx (m), c ddt_rx (m/s)],   b_{k+1} = b_k + d_k dt + w_b,  d_{k+1} = d_k + w_d
///   S_f = h0/2 (s^2/s -> white FM),  S_g = 2 pi^2 h_-2 (1/s -> random-walk FM); flicker h_-1 neglected
///   Q = c^2 [[S_f dt + S_g dt^3/3, S_g dt^2/2], [S_g dt^2/2, S_g dt]]
/// The same functions serve the truth simulator and the filter (for matched runs).

#include <Eigen/Core>

#include <optional>
#include <string>

namespace navmc {

/// Power-law coefficients of the oscillator's fractional-frequency PSD.
struct OscillatorModel {
  double h0 = 2e-19;    ///< white frequency noise coefficient (s)
  double h_m2 = 2e-20;  ///< random-walk frequency noise coefficient h_-2 (1/s)

  std::optional<std::string> validate() const;

  bool operator==(const OscillatorModel&) const = default;  ///< field-wise (scenario equality tests)
};

enum class OscillatorPreset { kTcxo, kOcxo, kRubidium };

/// Presets: Brown & Hwang's (4th ed. §9.3) typical coefficients, docs/gnss-models.md#receiver-clock:
/// TCXO (low quality) h0 = 2e-19, h-2 = 2e-20; OCXO h0 = 2e-25, h-2 = 6e-25;
/// rubidium h0 = 2e-22, h-2 = 1e-30.
OscillatorModel oscillator_preset(OscillatorPreset preset);

/// Continuous-time white-noise PSDs of the two clock states, in metres.
struct ClockPsd {
  double S_bias = 0.0;   ///< PSD driving c*dt: c^2 h0 / 2 (m^2/s)
  double S_drift = 0.0;  ///< PSD driving c*ddt: c^2 2 pi^2 h_-2 (m^2/s^3)
};

ClockPsd clock_psd(const OscillatorModel& osc);

/// State transition [[1, dt], [0, 1]] over dt (s).
Eigen::Matrix2d clock_transition(double dt);

/// Discrete process noise over dt (s), in m^2, m^2/s, m^2/s^2 (matrix above).
Eigen::Matrix2d clock_process_noise(const OscillatorModel& osc, double dt);

/// Allan variance sigma_y^2(tau) = h0/(2 tau) + (2 pi^2/3) h_-2 tau (flicker neglected) (-).
double allan_variance(const OscillatorModel& osc, double tau);

}  // namespace navmc
