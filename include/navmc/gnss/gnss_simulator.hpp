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
/// s_j, I_j, T_j, M_j: the correlated errors of kGpsErrorSources (gps_error_sources.hpp), each a
///   first-order Gauss-Markov process per satellite mapped to the line of sight: satellite
///   clock/ephemeris residual s_j (unmapped), residual ionosphere and troposphere (zenith delays
///   times the obliquity factors of Groves 2nd ed. eqs. 9.79-9.80), multipath
///   sigma_M / sin(max(el, 5 deg)) x_M; summed in kGpsErrorSumOrder;
/// n_j, m_j : white noise with the sigmas reported in sigma_pseudorange / sigma_pseudorange_rate.
///
/// Steps per epoch (simulate_epoch()): visibility and geometry (elevation mask) -> signal and
/// tracking state (C/N0 with jamming, loss of lock and reacquisition) -> error terms ->
/// scheduled full/partial outages -> random dropouts and observation assembly. Outages and
/// dropouts only hide measurements; they do not affect lock state. The clock and every
/// satellite's Gauss-Markov states take one step per epoch (a satellite's steps are deferred until
/// it is next above the mask, then taken in order: the same values), so every draw is a function
/// of (seed, run, source, PRN, epoch index) only.
///
/// Random streams: kClock (substream 0: initial state; 1: driving noise), kGnssCode/Rate/Dropout
/// and each error source's GpsErrorSourceSpec::stream (substream = PRN, sample = epoch index;
/// Gauss-Markov sample 0 is the initial state, k the step into epoch k), kGnssSelection
/// (substream = outage index). Physics and sources: docs/gnss-models.md.

#include "navmc/earth/earth_model.hpp"
#include "navmc/gnss/constellation.hpp"
#include "navmc/gnss/gnss_config.hpp"
#include "navmc/gnss/gps_error_sources.hpp"
#include "navmc/gnss/observation.hpp"
#include "navmc/gnss/orbit.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/random/philox_stream.hpp"

#include <Eigen/Core>

#include <array>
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
  /// Slant value of each correlated error (m), indexed by GpsErrorSource: s_j, I_j, T_j, M_j. It
  /// enters rho times its GpsErrorSourceSpec::pseudorange_sign (s_j with a minus sign).
  std::array<double, kGpsErrorSourceCount> errors{};
  /// The same errors in each source's configured units (the Gauss-Markov state: zenith delay for
  /// iono/tropo, the range error for the satellite clock, the value before 1/sin(el) for
  /// multipath), errors[e] = F_e(el) errors_configured[e]; what the filter's range-error states
  /// estimate (m).
  std::array<double, kGpsErrorSourceCount> errors_configured{};
  double code_noise = 0.0;          ///< n_j (m)
  double rate_noise = 0.0;          ///< m_j (m/s)
  double cn0_dbhz = 0.0;            ///< effective C/N0 (dB-Hz)
  double js_db = 0.0;               ///< J/S for this satellite (dB), -inf without jammer

  double error(GpsErrorSource e) const { return errors[static_cast<std::size_t>(e)]; }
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
    std::array<double, kGpsErrorSourceCount> gm{};  // Gauss-Markov states, SlantMap::state_scale() units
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
    std::array<NormalCursor, kGpsErrorSourceCount> gm;  // Gauss-Markov driving noise, sample = epoch index
    NormalChunk code_chunk, rate_chunk;  // code/rate white noise, sample = epoch index
  };
  // Receiver quantities shared by every satellite of one epoch.
  struct ReceiverFrame {
    Eigen::Matrix3d C_n_e;
    Eigen::Vector3d up_e;  // geodetic up, ECEF
    double prescreen = 0.0;      // pre-screen elevation threshold (rad)
    double sin_prescreen = 0.0;
    bool may_skip = false;       // receiver inside the pre-screen skip envelope
  };

  // simulate_epoch() steps, in order.
  std::int64_t epoch_index(double t) const;
  ReceiverFrame receiver_frame(const NavState& truth);
  bool below_prescreen(std::size_t i, std::int64_t k, const NavState& truth, const ReceiverFrame& f,
                       const SatelliteJet& jet);
  bool above_mask(std::size_t i, const NavState& truth, const ReceiverFrame& f, const SatelliteJet& jet,
                  SatelliteTruth& s, double& sin_el);
  void signal_and_lock(SatState& st, double t, double js_zenith_db, bool warm_start, SatelliteTruth& s) const;
  void error_terms(std::size_t i, std::int64_t k, double sin_el, SatelliteTruth& s);
  void apply_outages(double t, GnssEpochTruth& tr, GnssEpoch& out);
  std::vector<int> choose_partial_keep(std::size_t o, const GnssEpochTruth& tr) const;
  void assemble_observations(std::uint64_t uk, GnssEpochTruth& tr, GnssEpoch& out);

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
  // Visibility pre-screen skipping (below_prescreen()): per satellite a proven bound on the rate of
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
  std::array<SlantMap, kGpsErrorSourceCount> maps_;  // per error source
  std::array<double, kGpsErrorSourceCount> phi_{};    // Gauss-Markov transition per epoch
  std::array<double, kGpsErrorSourceCount> drive_{};  // driving-noise gain, state units
  std::int64_t next_k_ = 0;     // next epoch to be produced
  std::int64_t state_k_ = 0;    // epoch the clock state refers to
  bool started_ = false;        // false until the first epoch (warm start: visible sats locked)
  std::vector<std::vector<int>> partial_keep_;  // per outage: chosen PRNs (empty until chosen)
  std::vector<bool> partial_chosen_;
  GnssEpochTruth scratch_truth_;
  std::vector<double> sin_el_;  // per epoch, sin(elevation) of each entry of the truth's sats
};

}  // namespace navmc
