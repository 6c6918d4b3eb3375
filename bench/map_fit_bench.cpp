// Fit time of the lap-time map (§V) at the paper's data size: ~12 000 nominal and ~6 000
// battery-limit points on the synthetic surface of engine/map/synthetic.hpp (goal: <= 20 s).
//   build/<dir>/bench/map_fit_bench
// Counters: points, validation RMSEs (nominal and full map), ripple-check result.
#include <benchmark/benchmark.h>

#include "engine/map/map_fit.hpp"
#include "engine/map/ripple.hpp"
#include "engine/map/synthetic.hpp"

namespace {

using namespace pitwall::engine;

SyntheticGrid paper_size_grid() {
  SyntheticGrid g;
  g.fuel = 24;  // 0.80 .. 1.10 of the nominal fuel energy
  g.fuel_hi_fraction = 1.10;
  g.fuel_dense = 16;  // and dense where races live
  g.fuel_dense_lo_fraction = 0.955;
  g.fuel_dense_hi_fraction = 1.045;
  g.battery_delta = 15;
  g.mass = 20;
  g.battery_init = 21;
  g.battery_fuel = 5;
  g.battery_mass = 5;
  g.noise_s = 0.01;
  return g;
}

void BM_MapFitPaperSize(benchmark::State& state) {
  const SyntheticSurface surface;
  const std::vector<MapPoint> points = synthetic_points(surface, paper_size_grid());
  MapFit fit;
  for (auto _ : state) {
    fit = fit_lap_time_map(points, MapFitOptions{});
    benchmark::ClobberMemory();
  }
  RippleCheckOptions ripple;
  ripple.nominal_fuel_j = surface.nominal_fuel_j;
  const RippleReport r = check_ripples(fit.map, points, ripple);
  const MapPointCounts& c = fit.map.counts;
  state.counters["nominal_points"] = static_cast<double>(c.nominal_total);
  state.counters["battery_points"] = static_cast<double>(c.battery_total);
  state.counters["rmse_nominal_s"] = fit.map.metrics.rmse_nominal_s;
  state.counters["rmse_battery_s"] = fit.map.metrics.rmse_battery_s;
  state.counters["rmse_full_s"] = fit.map.metrics.rmse_full_s;
  state.counters["max_abs_full_s"] = fit.map.metrics.max_abs_full_s;
  state.counters["ripple_lines"] = static_cast<double>(r.lines_checked);
  state.counters["ripple_false_minima"] = static_cast<double>(r.unexplained);
  state.counters["ripple_max_depth_s"] = r.max_unexplained_depth_s;
  state.counters["n1_epochs"] = fit.report.nominal.n1.epochs;
  state.counters["n2_epochs"] = fit.report.nominal.n2.epochs;
}
BENCHMARK(BM_MapFitPaperSize)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
