// Filter benchmarks: strapdown step, 17-state covariance propagation, TC and LC measurement
// updates and the filter alone per simulated second, each for the production filter and (when
// the test suite is built) the dense textbook reference of tests/filter in the same binary.
//
// Update benchmarks run on pre-made copies of a filter (refilled outside the timed region every
// kCopies iterations) so that every timed update starts from the same prior.

#include "bench_util.hpp"
#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/filter/loosely_coupled_ekf.hpp"
#include "navmc/filter/process_model.hpp"
#include "navmc/filter/tightly_coupled_ekf.hpp"
#include "navmc/ins/strapdown.hpp"

#ifdef NAVMC_BENCH_HAVE_DENSE_REFERENCE
#include "dense_reference_filter.hpp"
#endif

#include <benchmark/benchmark.h>

#include <vector>

namespace navmc::bench {
namespace {

using filter::ClockState;
using filter::InertialBiases;
using filter::TightlyCoupledEkf;

constexpr int kCopies = 64;
// Propagation-only benchmarks restart from the initial state every kRestart steps, outside the
// timed region, so the free-inertial covariance never reaches the divergence bound.
constexpr int kRestart = 4096;
const EarthModel& earth() { return EarthModel::wgs84(); }
const ClockState kClock0{2500.0, 30.0};

TightlyCoupledEkf make_tc(const filter::FilterConfig& cfg) {
  return TightlyCoupledEkf(cfg, earth(), nominal_nav(), InertialBiases{}, kClock0,
                           cfg.initial_covariance());
}

void BM_Strapdown(benchmark::State& state) {
  NavState nav = nominal_nav();
  double t = nav.t;
  for (auto _ : state) {
    t += kImuDt;
    nav = strapdown_update(earth(), nav, imu_step(t));
    benchmark::DoNotOptimize(nav);
  }
}
BENCHMARK(BM_Strapdown);

// Mechanization + covariance propagation of one IMU step (covariance_interval_steps = 1).
void BM_Propagate_Production(benchmark::State& state) {
  filter::FilterConfig cfg = bench_filter_config();
  cfg.covariance_interval_steps = static_cast<int>(state.range(0));
  const TightlyCoupledEkf base = make_tc(cfg);
  TightlyCoupledEkf ekf = base;
  double t = ekf.nav().t;
  int n = 0;
  bool ok = true;
  for (auto _ : state) {
    if (++n == kRestart) {
      state.PauseTiming();
      ok = ok && ekf.health().ok();
      ekf = base;
      t = ekf.nav().t;
      n = 0;
      state.ResumeTiming();
    }
    t += kImuDt;
    ekf.propagate(imu_step(t));
    benchmark::DoNotOptimize(ekf.P().data());
  }
  if (!ok || !ekf.health().ok()) state.SkipWithError("filter unhealthy during propagation");
  state.SetLabel("interval " + std::to_string(cfg.covariance_interval_steps));
}
BENCHMARK(BM_Propagate_Production)->Arg(1)->Arg(10);

// Strapdown mechanization alone inside the filter's propagate (P frozen by a huge interval):
// the mechanization share of BM_Propagate_Production.
void BM_Propagate_MechanizationOnly(benchmark::State& state) {
  filter::FilterConfig cfg = bench_filter_config();
  cfg.covariance_interval_steps = 1 << 30;
  TightlyCoupledEkf ekf = make_tc(cfg);
  double t = ekf.nav().t;
  for (auto _ : state) {
    t += kImuDt;
    ekf.propagate(imu_step(t));
    benchmark::DoNotOptimize(ekf.nav());
  }
}
BENCHMARK(BM_Propagate_MechanizationOnly);

// The covariance step alone: the block-structured Phi P Phi^T + Q_d of the production filter, and
// the same discretisation with dense fixed-size 17x17 products (the filter's previous form).
filter::LinearizationPoint bench_linearization() {
  filter::LinearizationPoint lp;
  const NavState nav = nominal_nav();
  lp.r_eb_e = nav.r_eb_e;
  lp.C_b_e = nav.C_b_e;
  lp.f_ib_e = nav.C_b_e * Eigen::Vector3d(0.5, 0.2, -9.81);
  lp.gravity_gradient = filter::gravity_gradient(earth(), nav.r_eb_e);
  return lp;
}

void BM_CovarianceStep_Structured(benchmark::State& state) {
  const filter::FilterConfig cfg = bench_filter_config();
  const filter::LinearizationPoint lp = bench_linearization();
  const state::StateCov P0 = cfg.initial_covariance();
  state::StateCov P = P0;
  int n = 0;
  for (auto _ : state) {
    if (++n == kRestart) {
      P = P0;
      n = 0;
    }
    filter::propagate_covariance<state::kNx>(cfg, earth(), lp, kImuDt, P);
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_CovarianceStep_Structured);

void BM_CovarianceStep_DenseFixed(benchmark::State& state) {
  const filter::FilterConfig cfg = bench_filter_config();
  const filter::LinearizationPoint lp = bench_linearization();
  const state::StateCov Qc = filter::continuous_process_noise(cfg);
  const state::StateCov P0 = cfg.initial_covariance();
  state::StateCov P = P0;
  int n = 0;
  for (auto _ : state) {
    if (++n == kRestart) {
      P = P0;
      n = 0;
    }
    const state::StateCov F = filter::error_dynamics(cfg, earth(), lp);
    const filter::Discretized<state::kNx> d = filter::discretize<state::kNx>(F, Qc, kImuDt);
    P = d.Phi * P * d.Phi.transpose() + d.Qd;
    P = 0.5 * (P + P.transpose()).eval();
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_CovarianceStep_DenseFixed);

template <int NSat>
void BM_TcUpdate_Production(benchmark::State& state) {
  const TightlyCoupledEkf base = make_tc(bench_filter_config());
  NavState truth = nominal_nav();
  const GnssEpoch ep = make_epoch(truth, NSat);
  std::vector<TightlyCoupledEkf> copies(kCopies, base);
  int i = 0;
  bool ok = true;
  for (auto _ : state) {
    if (i == kCopies) {
      state.PauseTiming();
      for (TightlyCoupledEkf& c : copies) c = base;
      i = 0;
      state.ResumeTiming();
    }
    const filter::UpdateResult r = copies[static_cast<std::size_t>(i++)].update(ep);
    ok = ok && r.health.ok();
    benchmark::DoNotOptimize(r.nis);
  }
  if (!ok) state.SkipWithError("filter unhealthy after update");
  state.counters["scalars"] = 2.0 * NSat;
}
BENCHMARK(BM_TcUpdate_Production<4>)->Name("BM_TcUpdate_Production/sats:4");
BENCHMARK(BM_TcUpdate_Production<8>)->Name("BM_TcUpdate_Production/sats:8");
BENCHMARK(BM_TcUpdate_Production<10>)->Name("BM_TcUpdate_Production/sats:10");
BENCHMARK(BM_TcUpdate_Production<12>)->Name("BM_TcUpdate_Production/sats:12");

void BM_LcUpdate_Production(benchmark::State& state) {
  const filter::FilterConfig cfg = bench_filter_config();
  const filter::LooselyCoupledEkf base(cfg, earth(), nominal_nav(), InertialBiases{},
                                       cfg.initial_covariance().topLeftCorner<15, 15>());
  filter::PositionVelocityFix fix;
  fix.valid = true;
  fix.n_satellites = 10;
  fix.r_eb_e = nominal_nav().r_eb_e + Eigen::Vector3d(1.0, -2.0, 0.5);
  fix.v_eb_e = nominal_nav().v_eb_e + Eigen::Vector3d(0.01, 0.02, -0.03);
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Identity();
  R.diagonal() << 9, 9, 25, 0.0025, 0.0025, 0.0064;
  R(0, 1) = R(1, 0) = 2.0;
  R(2, 5) = R(5, 2) = 0.05;
  fix.cov = R;
  std::vector<filter::LooselyCoupledEkf> copies(kCopies, base);
  int i = 0;
  for (auto _ : state) {
    if (i == kCopies) {
      state.PauseTiming();
      for (auto& c : copies) c = base;
      i = 0;
      state.ResumeTiming();
    }
    const filter::UpdateResult r = copies[static_cast<std::size_t>(i++)].update(fix);
    benchmark::DoNotOptimize(r.nis);
  }
}
BENCHMARK(BM_LcUpdate_Production);

// Filter alone over one simulated second: 100 IMU steps (mechanization + covariance propagation
// every step, /interval:1 — the issue-7 target configuration — or every 10th step, /interval:10,
// i.e. at the GPS rate) and 10 TC updates with 10 satellites (pseudorange + rate).
void BM_FilterPerSimSecond_Production(benchmark::State& state) {
  filter::FilterConfig cfg = bench_filter_config();
  cfg.covariance_interval_steps = static_cast<int>(state.range(0));
  TightlyCoupledEkf ekf = make_tc(cfg);
  NavState truth = nominal_nav();
  const GnssEpoch ep = make_epoch(truth, 10);
  double t = ekf.nav().t;
  for (auto _ : state) {
    for (int e = 0; e < 10; ++e) {
      for (int k = 0; k < kImuPerGps; ++k) {
        t += kImuDt;
        ekf.propagate(imu_step(t));
      }
      const filter::UpdateResult r = ekf.update(ep);
      benchmark::DoNotOptimize(r.nis);
    }
  }
  if (!ekf.health().ok()) state.SkipWithError(ekf.health().reason.c_str());
  state.counters["us_per_sim_s"] =
      benchmark::Counter(1e-6 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterPerSimSecond_Production)
    ->ArgName("interval")
    ->Arg(1)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);

// The same simulated second through the augmented filter: 17 + 6 scale-factor states in the dense
// core and 4 range-error states per satellite (10 satellites: 40) in the separate block;
// /states:35 adds the 12 misalignment states to the core (17 + 6 + 12); /states:17 is the
// generic class on the plain layout (no optional states).
void BM_FilterPerSimSecond_Augmented(benchmark::State& state) {
  filter::FilterConfig cfg = bench_filter_config();
  cfg.covariance_interval_steps = static_cast<int>(state.range(1));
  if (state.range(0) > 17) {
    cfg.accel_scale_factor.estimated = cfg.gyro_scale_factor.estimated = true;
    cfg.accel_scale_factor.initial_sigma = cfg.gyro_scale_factor.initial_sigma = 300e-6;
    cfg.range_errors.estimated = true;
    cfg.range_errors.sources = default_gps_errors();
  }
  if (state.range(0) > 23) {
    cfg.accel_misalignment.estimated = cfg.gyro_misalignment.estimated = true;
    cfg.accel_misalignment.initial_sigma = cfg.gyro_misalignment.initial_sigma = 0.2e-3;
  }
  filter::AugmentedTcEkf ekf(cfg, earth(), nominal_nav(), InertialBiases{}, kClock0, {},
                             filter::AugmentedTcEkf::initial_covariance(cfg));
  NavState truth = nominal_nav();
  const GnssEpoch ep = make_epoch(truth, 10);
  double t = ekf.nav().t;
  for (auto _ : state) {
    for (int e = 0; e < 10; ++e) {
      for (int k = 0; k < kImuPerGps; ++k) {
        t += kImuDt;
        ekf.propagate(imu_step(t));
      }
      const filter::UpdateResult r = ekf.update(ep);
      benchmark::DoNotOptimize(r.nis);
    }
  }
  if (!ekf.health().ok()) state.SkipWithError(ekf.health().reason.c_str());
  state.counters["us_per_sim_s"] =
      benchmark::Counter(1e-6 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterPerSimSecond_Augmented)
    ->ArgNames({"states", "interval"})
    ->Args({17, 1})
    ->Args({23, 1})
    ->Args({23, 10})
    ->Args({35, 1})
    ->Args({35, 10})
    ->Unit(benchmark::kMicrosecond);

#ifdef NAVMC_BENCH_HAVE_DENSE_REFERENCE
using filter::reference::DenseReferenceTc;

DenseReferenceTc make_dense() {
  const filter::FilterConfig cfg = bench_filter_config();
  return DenseReferenceTc(cfg, earth(), nominal_nav(), InertialBiases{}, kClock0,
                          Eigen::MatrixXd(cfg.initial_covariance()));
}

void BM_Propagate_DenseReference(benchmark::State& state) {
  const DenseReferenceTc base = make_dense();
  DenseReferenceTc ref = base;
  double t = ref.nav().t;
  int n = 0;
  for (auto _ : state) {
    if (++n == kRestart) {
      state.PauseTiming();
      ref = base;
      t = ref.nav().t;
      n = 0;
      state.ResumeTiming();
    }
    t += kImuDt;
    ref.propagate(imu_step(t));
    benchmark::DoNotOptimize(ref.P().data());
  }
}
BENCHMARK(BM_Propagate_DenseReference);

template <int NSat>
void BM_TcUpdate_DenseReference(benchmark::State& state) {
  const DenseReferenceTc base = make_dense();
  const GnssEpoch ep = make_epoch(nominal_nav(), NSat);
  std::vector<DenseReferenceTc> copies(kCopies, base);
  int i = 0;
  for (auto _ : state) {
    if (i == kCopies) {
      state.PauseTiming();
      for (auto& c : copies) c = base;
      i = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(copies[static_cast<std::size_t>(i++)].update(ep));
  }
  state.counters["scalars"] = 2.0 * NSat;
}
BENCHMARK(BM_TcUpdate_DenseReference<4>)->Name("BM_TcUpdate_DenseReference/sats:4");
BENCHMARK(BM_TcUpdate_DenseReference<8>)->Name("BM_TcUpdate_DenseReference/sats:8");
BENCHMARK(BM_TcUpdate_DenseReference<10>)->Name("BM_TcUpdate_DenseReference/sats:10");
BENCHMARK(BM_TcUpdate_DenseReference<12>)->Name("BM_TcUpdate_DenseReference/sats:12");

void BM_FilterPerSimSecond_DenseReference(benchmark::State& state) {
  DenseReferenceTc ref = make_dense();
  const GnssEpoch ep = make_epoch(nominal_nav(), 10);
  double t = ref.nav().t;
  for (auto _ : state) {
    for (int e = 0; e < 10; ++e) {
      for (int k = 0; k < kImuPerGps; ++k) {
        t += kImuDt;
        ref.propagate(imu_step(t));
      }
      benchmark::DoNotOptimize(ref.update(ep));
    }
  }
  state.counters["us_per_sim_s"] =
      benchmark::Counter(1e-6 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterPerSimSecond_DenseReference)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
}  // namespace navmc::bench
