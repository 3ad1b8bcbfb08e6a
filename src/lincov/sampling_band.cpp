#include "navmc/lincov/sampling_band.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <stdexcept>

namespace navmc::lincov {

RmsBand rms_ratio_band(long long runs, double alpha) {
  if (runs < 1) throw std::invalid_argument("rms_band: runs must be >= 1");
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("rms_band: alpha must be in (0, 1)");
  const boost::math::chi_squared chi2(static_cast<double>(runs));
  const double n = static_cast<double>(runs);
  return {std::sqrt(boost::math::quantile(chi2, alpha / 2.0) / n),
          std::sqrt(boost::math::quantile(boost::math::complement(chi2, alpha / 2.0)) / n)};
}

RmsBand rms_band(double sigma, long long runs, double alpha) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) throw std::invalid_argument("rms_band: sigma must be finite and >= 0");
  const RmsBand r = rms_ratio_band(runs, alpha);
  return {sigma * r.lo, sigma * r.hi};
}

}  // namespace navmc::lincov
