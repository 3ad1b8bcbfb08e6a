#pragma once
/// @file
/// Streaming octave-spaced overlapping Allan variance and the identification of the standard
/// noise terms from it (IEEE Std 952-1997 Annex C; El-Sheimy et al., IEEE TIM 57(1) 2008).
///
/// Streaming estimator. With theta_i = sum_{l<i} y_l (y = rate samples, unit U, theta in U*samples)
/// and cluster size m (tau = m dt), the overlapping Allan variance is
///   AVAR(m) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2 / (2 m^2 K_m),
/// the sum running over the K_m start indices k. The fully overlapping estimator uses every k and
/// needs theta over a window of 2m samples, i.e. O(N) memory for the largest octaves. Here k runs
/// over multiples of a stride s = max(1, m / substeps) (substeps a power of two, default 8): each
/// octave then keeps only the last 4 * substeps + 1 values of theta at its stride (a ring buffer
/// that also seeds the next octave when it starts), so memory is O(substeps * log N) whatever the
/// record length, and the time per sample is O(1) amortised. For m <= substeps the result equals
/// the fully overlapping estimator exactly; for larger m, estimates spaced m/8 apart are so highly
/// correlated (their second differences share >= 7/8 of their samples) that the variance of the
/// estimate is within a few percent of the fully overlapping one.
///
/// Confidence: relative standard deviation of ADEV ~ 1 / sqrt(2 (K - 1)), K = floor(N / m) the
/// number of independent clusters (IEEE 952 C.2, El-Sheimy (9)); conservative for the overlapping
/// estimator.
///
/// Noise terms (AVAR in U^2, tau in s; IEEE 952 Table C.2):
///   quantization  3 Q^2 / tau^2       Q in U*s (angle / velocity quantization noise;
///                                      LSB = sqrt(12) Q for uniform rounding error)
///   white         N^2 / tau           N = white-noise density, U/sqrt(Hz) (ARW / VRW)
///   flicker       (2 ln2 / pi) B^2    B = bias instability (floor ADEV / 0.664)
///   rate RW       K^2 tau / 3         K = bias random walk, U/sqrt(s)
///   Gauss-Markov  (2 s^2 Tc / tau) [1 - (Tc / (2 tau)) (3 - 4 e^{-tau/Tc} + e^{-2 tau/Tc})]
///                 for stationary sigma s and correlation time Tc (derived from the exponential
///                 autocorrelation s^2 e^{-|t|/Tc}: Var(mean over tau) - Cov(adjacent means)).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace navmc {

/// One octave point of an Allan deviation curve.
struct AllanPoint {
  std::size_t m = 0;          ///< cluster size (samples)
  double tau = 0.0;           ///< averaging time m * dt (s)
  double adev = 0.0;          ///< Allan deviation (U, the rate unit of the input)
  std::uint64_t clusters = 0; ///< K = floor(N / m)
  double rel_sigma = 0.0;     ///< 1-sigma relative uncertainty of adev, 1 / sqrt(2 (K - 1))
};

/// Streaming octave Allan variance of one channel (see the file comment).
class StreamingOctaveAllan {
 public:
  /// @param[in] substeps start indices per cluster length for m > substeps; a power of two >= 1.
  /// @throws std::invalid_argument otherwise.
  explicit StreamingOctaveAllan(std::size_t substeps = 8);

  /// Add the next rate sample (unit U, any finite value; subtract a rough offset first to keep
  /// theta small: the estimator is offset-invariant but theta's rounding grows with it).
  void add(double y);

  /// Number of samples added.
  std::uint64_t samples() const { return n_; }

  /// Octave points m = 1, 2, 4, ... with at least one term, for sample period dt (s) > 0.
  std::vector<AllanPoint> result(double dt) const;

 private:
  struct Level {
    std::size_t m = 1;
    std::size_t stride = 1;
    std::vector<double> ring;  // theta at the last ring.size() multiples of stride
    std::size_t head = 0;      // index of the newest entry
    std::size_t filled = 0;
    double sum_sq = 0.0;
    std::uint64_t terms = 0;
    double back(std::size_t steps) const {  // theta `steps` strides ago
      return ring[(head + ring.size() - steps) % ring.size()];
    }
    void push(double theta) {
      head = (head + 1) % ring.size();
      ring[head] = theta;
      if (filled < ring.size()) ++filled;
    }
  };
  Level make_level(std::size_t m) const;
  void update_level(Level& level);

  std::size_t substeps_;
  std::vector<Level> levels_;
  double theta_ = 0.0;
  std::uint64_t n_ = 0;
};

/// Weighted non-negative least-squares fit of the AVAR noise terms to octave points.
struct AllanTermFit {
  double quantization = 0.0;     ///< Q (U*s)
  double white = 0.0;            ///< N (U/sqrt(Hz))
  double rate_random_walk = 0.0; ///< K (U/sqrt(s))
  double gm_sigma = 0.0;         ///< Gauss-Markov sigma (U) at the given Tc; 0 if not fitted
  /// 1-sigma of the fitted squared coefficients Q^2, N^2, K^2, sigma^2 from the weighted
  /// normal equations (0 for a term fixed at zero).
  double quantization_sq_sigma = 0.0, white_sq_sigma = 0.0, rrw_sq_sigma = 0.0, gm_sq_sigma = 0.0;
  double chi2 = 0.0;             ///< weighted residual sum of squares
  std::size_t points = 0;        ///< octave points used
};

/// AVAR of a Gauss-Markov process with stationary sigma 1 and correlation time tc (s), at tau (s).
double gauss_markov_avar_unit(double tau, double tc);

/// Fit AVAR = 3 Q^2/tau^2 + N^2/tau + K^2 tau/3 [+ s^2 g(tau; tc)] to the points with at least
/// `min_clusters` clusters, coefficients >= 0 (best of all subsets of active terms), weights
/// 1 / (2 rel_sigma * model)^2 iterated from the data (AVAR relative sigma = 2 x ADEV's).
/// Only clusters of at least `min_m` samples are fitted: rounding with carry-over (as in real
/// units and ImuSimulator) makes the quantization error correlated over a few samples when the
/// noise per sample is below one LSB, so 3 Q^2 / tau^2 holds only once the cluster boundaries
/// are several samples apart (measured: the tactical grade's gyro white density is 24 % off
/// with min_m = 1 and within 1 % with min_m = 16).
/// @param[in] gm_tc Gauss-Markov correlation time (s) to include that term, or nullopt.
AllanTermFit fit_allan_terms(const std::vector<AllanPoint>& points, std::optional<double> gm_tc,
                             std::uint64_t min_clusters = 4, std::size_t min_m = 1);

/// Classic slope-line reading of the curve.
struct AllanSlopeReading {
  /// White density from the -1/2 line through the points whose local slope is in
  /// [-0.65, -0.35], read at tau = 1 s (U/sqrt(Hz)); NaN if no such region.
  double white = 0.0;
  double white_rel_sigma = 0.0;  ///< relative 1-sigma from the clusters at the point nearest 1 s
  std::size_t white_points = 0;
  double floor_adev = 0.0;       ///< minimum ADEV (U)
  double floor_tau = 0.0;        ///< tau of the minimum (s)
  double bias_instability = 0.0; ///< B = floor / 0.664 (U)
  double floor_rel_sigma = 0.0;
  /// K from the +1/2 line through the long-tau points with slope in [0.35, 0.65], read at
  /// tau = 3 s (U/sqrt(s)); NaN if no such region.
  double rate_random_walk = 0.0;
  double rrw_rel_sigma = 0.0;
  std::size_t rrw_points = 0;
};

/// Slope-line reading of octave points with at least `min_clusters` clusters.
AllanSlopeReading read_allan_slopes(const std::vector<AllanPoint>& points,
                                    std::uint64_t min_clusters = 4);

}  // namespace navmc
