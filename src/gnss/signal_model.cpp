#include "navmc/gnss/signal_model.hpp"

#include "navmc/units.hpp"

#include <algorithm>
#include <cmath>

namespace navmc {

namespace {
constexpr double kFllHighCn0Dbhz = 35.0;  // above: F = 1, below: F = 2 (Kaplan §5.6.2)
// 10^(db/10) as exp: about half the cost of std::pow(10, .), called 2-3 times per satellite and
// epoch; the two differ by an ulp or so.
constexpr double kLn10Over10 = 0.23025850929940456840;  // ln(10) / 10
double db_to_ratio(double db) { return std::exp(db * kLn10Over10); }
}  // namespace

double antenna_gain_db(double elevation, double rolloff_db) {
  const double el = std::clamp(elevation, 0.0, units::kPi / 2.0);
  return -rolloff_db * (1.0 - el / (units::kPi / 2.0));
}

double effective_cn0_dbhz(double cn0_dbhz, double js_db, double q_factor) {
  if (!std::isfinite(js_db)) return cn0_dbhz;
  const double inv = 1.0 / db_to_ratio(cn0_dbhz) + db_to_ratio(js_db) / (q_factor * kGpsCaChipRate);
  return -10.0 * std::log10(inv);
}

double dll_sigma_m(double cn0_dbhz, double bandwidth_hz, double spacing_chips, double integration_s) {
  const double c = db_to_ratio(cn0_dbhz);
  const double d = spacing_chips;
  const double chips = std::sqrt(d * bandwidth_hz / (2.0 * c) *
                                 (1.0 + 2.0 / ((2.0 - d) * integration_s * c)));
  return chips * kGpsCaChipLength;
}

double fll_sigma_mps(double cn0_dbhz, double bandwidth_hz, double integration_s) {
  const double c = db_to_ratio(cn0_dbhz);
  const double F = cn0_dbhz >= kFllHighCn0Dbhz ? 1.0 : 2.0;
  const double hz = 1.0 / (2.0 * units::kPi * integration_s) *
                    std::sqrt(4.0 * F * bandwidth_hz / c * (1.0 + 1.0 / (integration_s * c)));
  return hz * kGpsL1Wavelength;
}

}  // namespace navmc
