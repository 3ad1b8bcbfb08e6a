#pragma once
/// @file
/// GPS L1 C/A pseudorange and pseudorange-rate simulator for one Monte Carlo run.
///
/// What the receiver is given (SatelliteObservation): the satellite position and velocity at the
/// true transmission time, in ECEF at transmission time (Sagnac rotation not applied), computed
/// from the same orbit elements that drive the truth; the broadcast satellite clock (af0, af1 and
/// the relativistic term) is known and already removed from the pseudorange. What it is NOT given:
/// the residual satellite clock/ephemeris error, residual iono/tropo, multipath and noise.
///
/// Measurement model per tracked satellite j (all metres, m/s):
///   rho_j    = range_j + b_rx - s_j + I_j + T_j + M_j + n_j
///   rhodot_j = range_rate_j + d_rx + m_j
/// range_j, range_rate_j: line_of_sight() (Sagnac included, light time iterated);
/// b_rx = c dt_rx, d_rx = c ddt_rx: two-state clock (receiver_clock.hpp);
/// s_j : satellite clock/ephemeris residual, Gauss-Markov (sigma `sat_clock_sigma_m`);
/// I_j = F_I(el) x_I, F_I = 1/sqrt(1 - 0.899 cos^2 el); T_j = F_T(el) x_T,
///       F_T = 1/sqrt(1 - 0.998 cos^2 el) (Groves ch. 9 obliquity factors), x_I, x_T zenith
///       Gauss-Markov delays per satellite;
/// M_j = sigma_M / sin(max(el, 5 deg)) x_M, x_M unit-variance Gauss-Markov;
/// n_j, m_j : white noise with the sigmas reported in sigma_pseudorange / sigma_pseudorange_rate.
///
/// Processing order per epoch: elevation mask -> tracking (C/N0 with jamming, loss of lock and
/// reacquisition) -> scheduled full/partial outages -> random dropouts. Outages and dropouts only
/// hide measurements; they do not affect lock state. The clock and every satellite's Gauss-Markov
/// states take one step per epoch (a satellite's steps are deferred until it is next above the
/// mask, then taken in order: the same values), so every draw is a function of
/// (seed, run, source, PRN, epoch index) only.
///
/// Random streams: kClock (substream 0: initial state; 1: driving noise), kGnssCode/Rate/Iono/
/// Tropo/Satellite/Multipath/Dropout (substream = PRN, sample = epoch index; Gauss-Markov sample 0
/// is the initial state, k the step into epoch k), kGnssSelection (substream = outage index).

#include "navmc/earth/earth_model.hpp"
#include "navmc/gnss/constellation.hpp"
#include "navmc/gnss/gnss_config.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/gnss/orbit.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/random/philox_stream.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

namespace navmc {

/// Why a satellite above the mask does or does not deliver a measurement.
enum class SatelliteStatus : std::uint8_t {
  kTracked = 0,
  kLossOfLock = 1,     ///< C/N0 below threshold, or not yet reacquired
  kFullOutage = 2,
  kPartialOutage = 3,
  kRandomDropout = 4,
};

/// Truth of one satellite above the mask (all error terms, for tests, HDF5 and plots).
struct SatelliteTruth {
  int prn = 0;
  SatelliteStatus status = SatelliteStatus::kTracked;
  double elevation = 0.0;           ///< (rad)
  double azimuth = 0.0;             ///< (rad)
  Eigen::Vector3d r_ej_e = Eigen::Vector3d::Zero();  ///< at t_tx, ECEF at t_tx (m)
  Eigen::Vector3d v_ej_e = Eigen::Vector3d::Zero();  ///< (m/s)
  double light_time = 0.0;          ///< t_rx - t_tx (s)
  double range = 0.0;               ///< geometric range incl. Sagnac (m)
  double sagnac = 0.0;              ///< range - |r_ej_e - r_eb_e| (m)
  double range_rate = 0.0;          ///< (m/s)
  double sat_clock_broadcast = 0.0; ///< c * broadcast satellite clock, known to the receiver (m)
  double sat_clock_residual = 0.0;  ///< s_j (m), enters rho with a minus sign
  double iono = 0.0;                ///< I_j (m)
  double tropo = 0.0;               ///< T_j (m)
  double multipath = 0.0;           ///< M_j (m)
  double code_noise = 0.0;          ///< n_j (m)
  double rate_noise = 0.0;          ///< m_j (m/s)
  double cn0_dbhz = 0.0;            ///< effective C/N0 (dB-Hz)
  double js_db = 0.0;               ///< J/S for this satellite (dB), -inf without jammer
};

struct GnssEpochTruth {
  double t = 0.0;             ///< (s)
  std::int64_t epoch_index = 0;
  double clock_bias = 0.0;    ///< c dt_rx (m)
  double clock_drift = 0.0;   ///< c ddt_rx (m/s)
  double js_db = 0.0;         ///< profile J/S referred to zenith (dB), -inf without jammer
  std::vector<SatelliteTruth> sats;  ///< every satellite above the mask, sorted by PRN
};

class GnssSimulator {
 public:
  /// @param config        validated configuration (validate() is called; throws
  ///                      std::invalid_argument with its message)
  /// @param constellation satellites (make_constellation(config), built once per campaign)
  /// @param earth         must outlive the simulator
  GnssSimulator(const GnssConfig& config, Constellation constellation, std::uint64_t campaign_seed,
                std::uint32_t run_index, const EarthModel& earth = EarthModel::wgs84());

  /// Simulate the epoch at truth.t, which must be k / rate_hz (within 1 us) for an epoch index k
  /// not earlier than next_epoch_index(); skipped epochs are propagated. Reuses `out`'s storage.
  /// @param truth  true receiver (antenna) state at the receive time, ECEF
  void simulate_epoch(const NavState& truth, GnssEpoch& out, GnssEpochTruth* truth_out = nullptr);
  GnssEpoch simulate_epoch(const NavState& truth, GnssEpochTruth* truth_out = nullptr);

  /// All epochs of a run from truth states sampled at the GPS epochs (t = 0, 1/rate, ...).
  std::vector<GnssEpoch> simulate_run(std::span<const NavState> truth_at_epochs,
                                      std::vector<GnssEpochTruth>* truth_out = nullptr);

  std::int64_t next_epoch_index() const { return next_k_; }
  const Constellation& constellation() const { return constellation_; }
  const GnssConfig& config() const { return config_; }

  /// Satellite state from the orbit elements at simulation time t (s) (no light time).
  SatelliteState satellite_state(std::size_t index, double t) const;

 private:
  struct SatState {
    double iono = 0.0, tropo = 0.0, sat = 0.0, mp = 0.0;  // Gauss-Markov states
    std::int64_t k = 0;  // epoch the Gauss-Markov states refer to (propagate_satellite())
    bool locked = false;
    double above_since = -1.0;  // time C/N0 rose above the reacquisition level (s), <0 if not
  };
  // Random access to normal(k) of one stream with one kernel call per chunk of
  // 2 PhiloxStream::kBlocksPerKernel samples: a satellite tracked over consecutive epochs reads
  // consecutive samples. normal_blocks() values equal normal()'s bitwise.
  struct NormalChunk {
    static constexpr std::uint64_t kSize = 2 * PhiloxStream::kBlocksPerKernel;
    std::uint64_t chunk = ~std::uint64_t{0};
    double z[kSize] = {};
    double normal(const PhiloxStream& s, std::uint64_t k);
  };
  struct SatStreams {
    PhiloxStream code, rate, dropout;
    NormalCursor iono, tropo, sat, mp;  // Gauss-Markov driving noise, sample = epoch index
    NormalChunk code_chunk, rate_chunk;  // code/rate white noise, sample = epoch index
  };

  void propagate_to(std::int64_t k);  // receiver clock
  void propagate_satellite(std::size_t i, std::int64_t k);  // Gauss-Markov states of satellite i
  double profile_js(double t) const;

  GnssConfig config_;
  Constellation constellation_;
  const EarthModel* earth_;
  std::uint64_t seed_;
  std::uint32_t run_;
  double dt_;
  std::vector<double> tk0_;  // (GPS time at t = 0 + epoch offset) - t_ref per satellite (s)
  std::vector<OrbitModel> orbits_;  // per satellite, from constellation_.satellites
  // Visibility pre-screen skipping (simulate_epoch()): per satellite a proven bound on the rate of
  // its pre-screen elevation (rad/s, +inf: never skip) and the first epoch it must be screened at.
  std::vector<double> elevation_rate_bound_;
  std::vector<std::int64_t> next_screen_;
  bool have_previous_ = false;  // r_previous_, t_previous_ hold the last epoch's receiver
  Eigen::Vector3d r_previous_ = Eigen::Vector3d::Zero();
  double t_previous_ = 0.0;
  std::vector<SatState> state_;
  std::vector<SatStreams> streams_;
  PhiloxStream clock_stream_;
  Eigen::Vector2d clock_ = Eigen::Vector2d::Zero();  // [c dt_rx (m), c ddt_rx (m/s)]
  Eigen::Matrix2d clock_chol_ = Eigen::Matrix2d::Zero();
  double phi_iono_ = 0.0, phi_tropo_ = 0.0, phi_sat_ = 0.0, phi_mp_ = 0.0;
  double d_iono_ = 0.0, d_tropo_ = 0.0, d_sat_ = 0.0, d_mp_ = 0.0;  // driving-noise gains
  std::int64_t next_k_ = 0;     // next epoch to be produced
  std::int64_t state_k_ = 0;    // epoch the clock state refers to
  bool started_ = false;        // false until the first epoch (warm start: visible sats locked)
  std::vector<std::vector<int>> partial_keep_;  // per outage: chosen PRNs (empty until chosen)
  std::vector<bool> partial_chosen_;
  GnssEpochTruth scratch_truth_;
  std::vector<double> sin_el_;  // per epoch, sin(elevation) of each entry of the truth's sats
};

}  // namespace navmc
