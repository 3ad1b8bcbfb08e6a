// The GPS-denial window of a cell (denial_window.hpp).
#include "denial_window.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace navmc::analysis::detail {
namespace {

namespace h5 = mc::h5;
namespace schema = mc::schema;
namespace ds = schema::ds;
using schema::CellExtent;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// [first, last) where the piecewise-linear J/S profile is above 0 dB (its hull); none outside
// the profile.
bool jammer_interval(const std::vector<double>& t, const std::vector<double>& js, double& start, double& end) {
  const std::size_t n = std::min(t.size(), js.size());
  start = end = kNaN;
  for (std::size_t i = 0; i < n; ++i) {
    const bool on = js[i] > 0.0 || (i + 1 < n && js[i + 1] > 0.0) || (i > 0 && js[i - 1] > 0.0);
    if (!on) continue;
    if (std::isnan(start)) start = t[i];
    end = t[i];
  }
  return !std::isnan(start) && end > start;
}

void widen(double& start, double& end, double s, double e) {
  start = std::isnan(start) ? s : std::min(start, s);
  end = std::isnan(end) ? e : std::max(end, e);
}

}  // namespace

void window_from_schedule(CellInfo& c) {
  double start = kNaN, end = kNaN;
  for (std::size_t i = 0; i < c.outage_start.size() && i < c.outage_length.size(); ++i)
    if (c.outage_length[i] > 0.0) widen(start, end, c.outage_start[i], c.outage_start[i] + c.outage_length[i]);
  double js, je;
  if (jammer_interval(c.jamming_time, c.jamming_js_db, js, je)) widen(start, end, js, je);
  c.denial_start = start;
  c.denial_end = end;
  c.denial_source = std::isnan(start) ? DenialSource::kNone : DenialSource::kSchedule;
}

bool window_from_runs(const h5::Id& g, const CellExtent& e, const std::string& where, CellInfo& c) {
  const h5::Id done = schema::open_checked(g, schema::dataset(ds::kRunDone), e, where);
  const h5::Id ws = schema::open_checked(g, schema::dataset(ds::kRunDenialStartS), e, where);
  const h5::Id we = schema::open_checked(g, schema::dataset(ds::kRunDenialEndS), e, where);
  constexpr hsize_t kBlock = 4096;
  std::vector<std::uint8_t> d(kBlock);
  std::vector<double> s(kBlock), t(kBlock);
  double start = kNaN, end = kNaN;
  bool any_done = false;
  for (hsize_t first = 0; first < e.runs; first += kBlock) {
    const hsize_t n = std::min(kBlock, e.runs - first);
    h5::read(done, {first}, {n}, d.data());
    h5::read(ws, {first}, {n}, s.data());
    h5::read(we, {first}, {n}, t.data());
    for (hsize_t i = 0; i < n; ++i) {
      if (!d[i]) continue;
      any_done = true;
      if (std::isfinite(s[i]) && std::isfinite(t[i])) widen(start, end, s[i], t[i]);
    }
  }
  if (!any_done) return false;
  c.denial_start = start;
  c.denial_end = end;
  c.denial_source = std::isnan(start) ? DenialSource::kNone : DenialSource::kRuns;
  return true;
}

}  // namespace navmc::analysis::detail
