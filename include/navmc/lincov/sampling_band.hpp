#pragma once
/// @file
/// The Monte Carlo sampling band of an ensemble RMS around a LinCov prediction: for N runs of a
/// zero-mean Gaussian error with second moment sigma^2, N RMS^2 / sigma^2 ~ chi-square(N), so
/// the two-sided (1 - alpha) band of the RMS is
///   sigma sqrt(chi2_N(alpha/2) / N)  ..  sigma sqrt(chi2_N(1 - alpha/2) / N).
/// A deterministic mean makes the statistic non-central: the four-argument rms_band().
/// Tests over M epochs and states at family-wise level alpha use alpha / M per test (Bonferroni).

namespace navmc::lincov {

struct RmsBand {
  double lo = 0.0;  ///< lower bound on the ensemble RMS (same unit as sigma)
  double hi = 0.0;  ///< upper bound
};

/// Band of the RMS of `runs` >= 1 runs around the predicted RMS `sigma` >= 0 at two-sided level
/// alpha in (0, 1). @throws std::invalid_argument for arguments out of range
RmsBand rms_band(double sigma, long long runs, double alpha);

/// Ratio factors of rms_band(1, runs, alpha) (the band of RMS / sigma).
RmsBand rms_ratio_band(long long runs, double alpha);

/// Band of the RMS of `runs` runs of a Gaussian error with mean `mean` and standard deviation
/// `sd` >= 0 (same unit): N RMS^2 / sd^2 is non-central chi-square(N, N mean^2 / sd^2). Equals
/// rms_band(sd, runs, alpha) for mean = 0; [|mean|, |mean|] for sd = 0 (deterministic).
/// @throws std::invalid_argument for arguments out of range
RmsBand rms_band(double mean, double sd, long long runs, double alpha);

}  // namespace navmc::lincov
