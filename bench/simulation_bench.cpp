// Simulation benchmarks: normal-variate generation, IMU error synthesis per sample (all error
// terms on) and GPS measurement generation per epoch (nominal 24-slot constellation, ~10
// satellites tracked).

#include "bench_util.hpp"
#include "navmc/gnss/constellation.hpp"
#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/random/philox_stream.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace navmc::bench {
namespace {

// One normal at a time (scalar path: one Philox block and one Box-Muller pair per call).
void BM_NormalSingle(benchmark::State& state) {
  const PhiloxStream s(kSeed, 0, NoiseSource::kImuAccelWhite);
  std::uint64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.normal(k++));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_NormalSingle);

// Batched normals (PhiloxStream::normals), as the IMU simulator draws them; range(0) per call.
void BM_NormalBatch(benchmark::State& state) {
  const PhiloxStream s(kSeed, 0, NoiseSource::kImuAccelWhite);
  std::vector<double> buf(static_cast<std::size_t>(state.range(0)));
  std::uint64_t k = 0;
  for (auto _ : state) {
    s.normals(k, buf);
    k += buf.size();
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
  state.counters["ns_per_normal"] = benchmark::Counter(
      1e-9 * static_cast<double>(state.iterations() * state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_NormalBatch)->Arg(2)->Arg(768);

// Uniforms (raw Philox cost plus the 52-bit mapping).
void BM_Uniform(benchmark::State& state) {
  const PhiloxStream s(kSeed, 0, NoiseSource::kGnssDropout);
  std::uint64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.uniform(k++));
}
BENCHMARK(BM_Uniform);

// One IMU sample with every error term on (18 normals per sample in batches of 256 samples).
void BM_ImuSample(benchmark::State& state) {
  ImuSimulator sim(all_terms_imu(), kSeed, 0);
  double t = 0.0;
  ImuIncrement truth = imu_step(0.0);
  for (auto _ : state) {
    t += kImuDt;
    truth.t = t;
    benchmark::DoNotOptimize(sim.measure(truth));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_ImuSample);

// Tactical grade as the whole-trajectory benchmark uses it.
void BM_ImuSample_Tactical(benchmark::State& state) {
  ImuSimulator sim(imu_grade("tactical"), kSeed, 0);
  double t = 0.0;
  ImuIncrement truth = imu_step(0.0);
  for (auto _ : state) {
    t += kImuDt;
    truth.t = t;
    benchmark::DoNotOptimize(sim.measure(truth));
  }
}
BENCHMARK(BM_ImuSample_Tactical);

// One GPS epoch (all 24 satellites visibility-checked, ~10 tracked, all error terms on), for a
// stationary receiver at 52 N; each iteration is the next 10 Hz epoch.
void BM_GnssEpoch(benchmark::State& state) {
  const Scenario sc = trajectory_scenario(60.0);
  const Constellation constellation = make_constellation(sc.gnss);
  GnssSimulator sim(sc.gnss, constellation, kSeed, 0);
  const EarthModel& earth = EarthModel::wgs84();
  NavState truth;
  truth.r_eb_e = earth.geodetic_to_ecef({52.0 * units::kDeg, 4.4 * units::kDeg, 1000.0});
  GnssEpoch ep;
  GnssEpochTruth tr;
  std::int64_t k = 0;
  double sats = 0.0;
  for (auto _ : state) {
    truth.t = static_cast<double>(k++) / sc.gnss.rate_hz;
    sim.simulate_epoch(truth, ep, &tr);
    sats += static_cast<double>(ep.sats.size());
  }
  state.counters["sats"] = sats / static_cast<double>(state.iterations());
}
BENCHMARK(BM_GnssEpoch);

}  // namespace
}  // namespace navmc::bench
