// Race strategy timings (docs/benchmarks.md): Problem 1 for 57 laps cold and warm, one MPC
// update, a 21-point fuel-load sweep, each with the race NLP's KKT systems factorised by the
// frontal LDLᵀ (argument 0, the default) and by Ipopt's own MUMPS interface (argument 1). The
// map is fitted once on the synthetic lap-time surface of engine/map (shaped like the paper's
// Bahrain data), so the figures do not depend on a lap-solver run. Report the median:
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include "engine/map/map_fit.hpp"
#include "engine/map/synthetic.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/mpc.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::engine {
namespace {

const LapTimeModelPtr& synthetic_model() {
  static const LapTimeModelPtr model = [] {
    const MapFit fit =
        fit_lap_time_map(synthetic_points(SyntheticSurface{}, compact_grid()), MapFitOptions{});
    return make_map_model(fit.map);
  }();
  return model;
}

// The benchmark's first argument: 0 the frontal LDLᵀ, 1 Ipopt's MUMPS.
RaceOptions options_of(const benchmark::State& state) {
  RaceOptions o;
  o.linear_solver = state.range(0) == 0 ? RaceLinearSolver::kFrontal : RaceLinearSolver::kMumps;
  return o;
}

RaceProblem bahrain_like(double fuel_load_kg = 100.0) {
  RaceProblem p;
  p.laps.assign(57, RaceLap{synthetic_model(), LapKind::kNormal, {}, {}});
  p.fuel_load_kg = fuel_load_kg;
  p.car_mass_kg = 700.0;
  p.h_lhv_j_per_kg = 43.5e6;  // 57 x 75 MJ ≈ 98 kg
  p.battery_window_j = 4e6;
  return p;
}

void BM_RaceCold(benchmark::State& state) {
  const RaceProblem p = bahrain_like();
  const RaceOptions o = options_of(state);
  int iterations = 0;
  for (auto _ : state) {
    const RaceSolution s = solve_race(p, o);
    if (!s.ok()) state.SkipWithError(s.reason.c_str());
    iterations = s.diagnostics.iterations;
  }
  state.counters["ipopt_iterations"] = iterations;
}
BENCHMARK(BM_RaceCold)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RaceWarm(benchmark::State& state) {
  const RaceProblem p = bahrain_like();
  const RaceOptions o = options_of(state);
  const RaceSolution cold = solve_race(p, o);
  // Warm from a neighbouring problem (0.5 kg less fuel), as in a sweep.
  const RaceSolution neighbour = solve_race(bahrain_like(99.5), o);
  int iterations = 0;
  for (auto _ : state) {
    const RaceSolution s = solve_race(p, o, &neighbour.warm);
    if (!s.ok()) state.SkipWithError(s.reason.c_str());
    iterations = s.diagnostics.iterations;
  }
  state.counters["ipopt_iterations"] = iterations;
  state.counters["cold_iterations"] = cold.diagnostics.iterations;
}
BENCHMARK(BM_RaceWarm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_MpcUpdate(benchmark::State& state) {
  // One update of the shrinking horizon at lap 20 on the undisturbed plan, warm-started from
  // the update at lap 19 (as the simulator does).
  RaceSetup setup;
  setup.laps = 57;
  setup.maps.normal = synthetic_model();
  setup.fuel_load_kg = 100.0;
  setup.car_mass_kg = 700.0;
  setup.h_lhv_j_per_kg = 43.5e6;
  const RaceOptions o = options_of(state);
  const RaceSolution plan = solve_race(race_problem(setup, {}), o);
  const PlanLap& at19 = plan.plan.laps[18];
  const MpcUpdate previous = mpc_update(setup, {}, {19, at19.fuel_used_j, at19.battery_j}, o);
  const PlanLap& at20 = plan.plan.laps[19];
  int iterations = 0;
  for (auto _ : state) {
    const MpcUpdate u = mpc_update(setup, {}, {20, at20.fuel_used_j, at20.battery_j}, o, &previous);
    if (!u.solution.ok()) state.SkipWithError(u.solution.reason.c_str());
    iterations = u.solution.diagnostics.iterations;
  }
  state.counters["ipopt_iterations"] = iterations;
}
BENCHMARK(BM_MpcUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_FuelSweep21(benchmark::State& state) {
  // 21 fuel loads over 90..100 kg (the map's mass range ends at 100 kg), warm-started in turn;
  // range(1) = 1 adds the golden-section refinement to 0.1 kg.
  const RaceProblem p = bahrain_like();
  const FuelSweepOptions o{90.0, 100.0, 21, state.range(1) == 1, 0.1};
  const RaceOptions race_options = options_of(state);
  double optimum = 0.0;
  int solves = 0;
  for (auto _ : state) {
    const FuelSweepResult r = sweep_fuel_load(p, o, race_options);
    optimum = r.optimal_fuel_load_kg;
    solves = static_cast<int>(r.points.size() + r.refinement.size()) + 1;
  }
  state.counters["optimal_fuel_kg"] = optimum;
  state.counters["solves"] = solves;
}
BENCHMARK(BM_FuelSweep21)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_Heuristic(benchmark::State& state) {
  const RaceProblem p = bahrain_like();
  for (auto _ : state) benchmark::DoNotOptimize(heuristic_plan(p).race_time_s);
}
BENCHMARK(BM_Heuristic)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace pitwall::engine

BENCHMARK_MAIN();
