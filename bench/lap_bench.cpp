// Lap-solver benchmark (docs/benchmarks.md, docs/lap-solver.md): Bahrain racing line at
// Delta s = 5 m, nominal allocation (Delta E_f = 110 kg * 43.44 MJ/kg / 57 = 83.83 MJ,
// Delta E_b = 0, m = 807 kg, E_b,init = 2 MJ). Cold solve from the QSS-style guess and warm
// re-solve after Delta E_f + 1 MJ from the cold solution; median of N runs of each; iterations,
// wall time and the share of it spent in our function evaluations, as a markdown table.
//
//   OPENBLAS_NUM_THREADS=1 build/<dir>/bench/lap_bench [--shared DIR] [--runs N] [--step-m S]
//                                                      [--print-level L] [--timing]
//                                                      [--car NAME|FILE] (default: the public car)
//                                                      [--regulations NAME|FILE] [--track
//                                                      NAME|FILE] (defaults: 2014-21 rules, the
//                                                      public line)
//     warm step: [--fuel-delta-mj D] [--battery-delta-mj D] [--mass-delta-kg D]
//     [--max-time-s S] (raise it under valgrind) [--no-reuse-analysis] (Ipopt's own MUMPS
//     interface, which orders and analyses the KKT matrix at every solve)
//                                                      [--chain F1,F2,...] (a warm-started line)
//                                                      [--plain-rising] (the fixed-regime
//                                                      Hessian of the energy rows exact)
//     with --chain: [--trajectory-csv PREFIX] (each point's lap to PREFIX<fuel>.csv);
//     [--polish-reg W] solves each point with the controls' squares weighted by W and then
//     without ([--polish-stages W1,W2,...] in between;
//     [--polish-ipopt "name value"]): the experiment of docs/lap-solver.md, "Rising branch"
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "api/car_io.hpp"
#include "api/data_dir.hpp"
#include "api/track_io.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/cached_mumps.hpp"
// The fixtures' default shared folder: the one every binary finds at run time, not a path
// compiled in (benchmarks, like the pitwall binary, run from any build or install tree).
#define PITWALL_SHARED_DIR pitwall::api::shared_dir().string()
#include "tests/engine/lap/lap_fixtures.hpp"

namespace {

using pitwall::engine::LapOptions;
using pitwall::engine::LapProblem;
using pitwall::engine::LapSolution;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Runs {
  std::vector<double> wall, ipopt, eval, iterations, lap, cpu;
  std::string status;
  void add(const LapSolution& s) {
    wall.push_back(s.diagnostics.wall_time_s);
    cpu.push_back(s.diagnostics.cpu_time_s);
    ipopt.push_back(s.diagnostics.ipopt_time_s);
    eval.push_back(s.diagnostics.evaluation_time_s);
    iterations.push_back(s.diagnostics.iterations);
    lap.push_back(s.lap_time_s);
    status = pitwall::engine::to_string(s.status);
  }
};

void row(const char* name, const Runs& r) {
  const double wall = median(r.wall);
  std::printf("| %s | %s | %.0f | %.3f | %.3f | %.3f | %.0f %% | %.4f |\n", name, r.status.c_str(),
              median(r.iterations), wall, median(r.cpu), median(r.ipopt),
              100.0 * median(r.eval) / wall, median(r.lap));
}

// s, v and the PU and brake powers per node, for looking at a chain's laps.
void write_trajectory(const LapSolution& x, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return;
  const auto& t = x.trajectory;
  std::fprintf(f, "s_m,t_s,v_mps,p_f_w,p_e_w,p_k_w,p_h_w,p_brake_front_w,p_brake_rear_w,r_wg\n");
  for (std::size_t i = 0; i < t.s_m.size(); ++i)
    std::fprintf(f, "%g,%g,%g,%g,%g,%g,%g,%g,%g,%g\n", t.s_m[i], t.t_s[i], t.v_mps[i], t.p_f_w[i],
                 t.p_e_w[i], t.p_k_w[i], t.p_h_w[i], t.p_brake_front_w[i], t.p_brake_rear_w[i],
                 t.r_wg[i]);
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  std::string shared = pitwall::api::shared_dir().string();
  int runs = 5;
  double step = 5.0;
  LapOptions options;
  std::string warm_extra;
  double fuel_delta_j = 1e6;
  double mass_delta_kg = 0.0;
  double battery_step_j = 0.0;
  double fuel_mj = -1.0, battery_mj = 0.0, mass_kg = -1.0;
  std::string car_name;    // empty: the public car of tests/engine/lap/lap_fixtures.hpp
  std::string rules_name;  // empty: the 2014-21 rules of the fixtures
  std::string track_name;  // empty: the public Sakhir line of the fixtures
  pitwall::engine::LapModelSwitches model;
  bool warm_runs_on = true;
  bool battery_bounds = false;
  bool convergence = false;
  double battery_init_mj = -1.0;
  std::string polish_ipopt;
  std::vector<double> polish_stages;
  std::string trajectory_prefix;  // --chain: each point's trajectory to PREFIX<fuel>.csv
  double polish_reg_s = 0.0;      // experiment: chain on a regularised path, each point polished
  std::string chain;  // "94,96,98": fuel levels in MJ, each warm-started from the one before
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--shared")
      shared = next();
    else if (a == "--regulations")
      rules_name = next();
    else if (a == "--track")
      track_name = next();
    else if (a == "--car")
      car_name = next();
    else if (a == "--runs")
      runs = std::atoi(next().c_str());
    else if (a == "--step-m")
      step = std::atof(next().c_str());
    else if (a == "--print-level")
      options.print_level = std::atoi(next().c_str());
    else if (a == "--timing")
      options.print_timing_statistics = true;
    else if (a == "--pivot-order")
      options.mumps_pivot_order = std::atoi(next().c_str());
    else if (a == "--fuel-delta-mj")
      fuel_delta_j = 1e6 * std::atof(next().c_str());
    else if (a == "--no-reuse-analysis")
      options.reuse_mumps_analysis = false;
    else if (a == "--mumps")
      options.frontal_factorisation = false;
    else if (a == "--no-slack-elimination")
      options.eliminate_slack_rows = false;
    else if (a == "--mass-delta-kg")
      mass_delta_kg = std::atof(next().c_str());
    else if (a == "--battery-delta-mj")
      battery_step_j = 1e6 * std::atof(next().c_str());
    else if (a == "--fuel-mj")
      fuel_mj = std::atof(next().c_str());
    else if (a == "--battery-mj")
      battery_mj = std::atof(next().c_str());
    else if (a == "--mass-kg")
      mass_kg = std::atof(next().c_str());
    else if (a == "--tol")
      options.tolerance = std::atof(next().c_str());
    else if (a == "--reg")
      options.relaxation.control_regularization_s = std::atof(next().c_str());
    else if (a == "--bb-tol")
      options.relaxation.brake_balance_tolerance_w = std::atof(next().c_str());
    else if (a == "--split-weight")
      options.relaxation.mgu_k_split_weight_s = std::atof(next().c_str());
    else if (a == "--plain-rising") {
      // The rising-branch conditioning off (LapRelaxation, docs/lap-solver.md "Rising branch").
      options.relaxation.fixed_regime_convex_hessian = false;
    } else if (a == "--max-time-s")
      options.max_cpu_time_s = std::atof(next().c_str());
    else if (a == "--max-iter")
      options.max_iterations = std::atoi(next().c_str());
    else if (a == "--no-fuel")
      model.fuel_energy = false;
    else if (a == "--no-battery")
      model.battery_energy = false;
    else if (a == "--no-per-lap")
      model.per_lap_mgu_k_limits = false;
    else if (a == "--no-brake-balance")
      model.brake_balance = false;
    else if (a == "--cold-only")
      warm_runs_on = false;
    else if (a == "--battery-bounds")
      battery_bounds = true;
    else if (a == "--convergence")
      convergence = true;
    else if (a == "--battery-init-mj")
      battery_init_mj = std::atof(next().c_str());
    else if (a == "--ipopt")
      options.ipopt_options += next() + "\n";
    else if (a == "--warm-ipopt")
      warm_extra += next() + "\n";
    else if (a == "--chain")
      chain = next();
    else if (a == "--polish-reg")
      polish_reg_s = std::atof(next().c_str());
    else if (a == "--polish-stages") {
      const std::string list = next();
      for (std::size_t at = 0; at < list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        polish_stages.push_back(std::atof(list.substr(at, comma - at).c_str()));
        at = comma + 1;
      }
    } else if (a == "--trajectory-csv")
      trajectory_prefix = next();
    else if (a == "--polish-ipopt")
      polish_ipopt += next() + "\n";
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  LapProblem cold =
      pitwall::lap_fixtures::nominal_problem(pitwall::lap_fixtures::sakhir_track(step, shared));
  if (!car_name.empty()) cold.car = pitwall::api::resolve_car(car_name, "--car");
  if (!rules_name.empty())
    cold.rules = pitwall::api::resolve_regulations(rules_name, "--regulations");
  // A built-in track (e.g. bahrain) brings its active-aero zones, as `pitwall lap` uses it.
  if (!track_name.empty()) cold.track = pitwall::api::resolve_track(track_name, step, "--track");
  if (fuel_mj >= 0.0) cold.fuel_j = fuel_mj * 1e6;
  if (mass_kg > 0.0) cold.mass_kg = mass_kg;
  cold.battery_delta_j = battery_mj * 1e6;
  cold.model = model;
  cold.variant.battery_path_bounds = battery_bounds;
  if (battery_init_mj >= 0.0) cold.battery_init_j = battery_init_mj * 1e6;
  if (!chain.empty()) {
    // A map line: the first level cold, each next one warm-started from the previous solution.
    std::printf(
        "| fuel MJ | start | status | iterations | phases | wall s | lap time s | dT/dE_f s/MJ "
        "|\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    LapSolution prev;
    bool have_prev = false;
    std::size_t at = 0;
    while (at < chain.size()) {
      const std::size_t comma = chain.find(',', at);
      const std::string item = chain.substr(at, comma == std::string::npos ? comma : comma - at);
      at = comma == std::string::npos ? chain.size() : comma + 1;
      LapProblem p = cold;
      p.fuel_j = std::atof(item.c_str()) * 1e6;
      LapOptions o = options;
      if (have_prev) o.ipopt_options += warm_extra;
      if (polish_reg_s > 0.0) o.relaxation.control_regularization_s = polish_reg_s;
      LapSolution s = pitwall::engine::solve_lap(p, o, have_prev ? &prev.warm_start : nullptr);
      if (polish_reg_s > 0.0 && s.converged()) {
        LapOptions exact = options;
        exact.ipopt_options += polish_ipopt;
        LapSolution pol = s;
        int stage_iterations = 0;
        for (const double w : polish_stages) {  // a continuation in the weight, then 0
          LapOptions stage = exact;
          stage.relaxation.control_regularization_s = w;
          pol = pitwall::engine::solve_lap(p, stage, &pol.warm_start);
          stage_iterations += pol.diagnostics.iterations;
          std::printf("|     stage %g | %s | %d | %.4f |\n", w,
                      pitwall::engine::to_string(pol.status), pol.diagnostics.iterations,
                      pol.lap_time_s);
        }
        pol = pitwall::engine::solve_lap(p, exact, &pol.warm_start);
        pol.diagnostics.iterations += stage_iterations;
        if (!trajectory_prefix.empty())
          write_trajectory(pol, trajectory_prefix + item + "-polished.csv");
        std::printf("|   polish of %s | %.4f (reg) | %s | %d | %d | %.2f | %.4f | %.3f |\n",
                    item.c_str(), s.lap_time_s, pitwall::engine::to_string(pol.status),
                    pol.diagnostics.iterations, pol.diagnostics.brake_phases,
                    pol.diagnostics.wall_time_s, pol.lap_time_s,
                    pol.sensitivities.dt_dfuel_s_per_j * 1e6);
      }
      if (!trajectory_prefix.empty()) write_trajectory(s, trajectory_prefix + item + ".csv");
      std::printf("| %s | %s | %s | %d | %d | %.2f | %.4f | %.3f |\n", item.c_str(),
                  have_prev ? "warm" : "cold", pitwall::engine::to_string(s.status),
                  s.diagnostics.iterations, s.diagnostics.brake_phases, s.diagnostics.wall_time_s,
                  s.lap_time_s, s.sensitivities.dt_dfuel_s_per_j * 1e6);
      std::fflush(stdout);
      have_prev = s.status == pitwall::engine::LapStatus::kOptimal ||
                  s.status == pitwall::engine::LapStatus::kAcceptable;
      if (have_prev) prev = s;
    }
    return 0;
  }
  LapProblem warm = cold;
  warm.fuel_j += fuel_delta_j;
  warm.mass_kg += mass_delta_kg;
  warm.battery_delta_j += battery_step_j;

  Runs cold_runs, warm_runs;
  LapSolution last;
  for (int k = 0; k < runs; ++k) {
    LapSolution c = pitwall::engine::solve_lap(cold, options);
    cold_runs.add(c);
    if (warm_runs_on) {
      LapOptions warm_options = options;
      warm_options.ipopt_options += warm_extra;
      LapSolution w = pitwall::engine::solve_lap(warm, warm_options, &c.warm_start);
      warm_runs.add(w);
    }
    last = c;
  }
  std::printf("Bahrain (Sakhir raceline), step %.3f m, %zu nodes, %d variables, %d constraints\n",
              cold.track.step_m, cold.track.size(), last.diagnostics.variables,
              last.diagnostics.constraints);
  std::printf("Delta E_f = %.2f MJ (warm: +%.2f MJ), Delta E_b = 0, m = %.0f kg; median of %d\n\n",
              cold.fuel_j / 1e6, fuel_delta_j / 1e6, cold.mass_kg, runs);
  std::printf(
      "| solve | status | iterations | wall s | CPU s | Ipopt wall s | in evaluations | lap time s "
      "|\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  row("cold", cold_runs);
  if (warm_runs_on) row("warm (+fuel)", warm_runs);
  const auto& s = last.sensitivities;
  std::printf("\ndT/dE_f = %.4f s/MJ, dT/dE_b = %.4f s/MJ, dT/dm = %.4f s/kg\n",
              s.dt_dfuel_s_per_j * 1e6, s.dt_dbattery_s_per_j * 1e6, s.dt_dmass_s_per_kg);
  std::printf("fuel %.3f MJ, deploy %.3f MJ, harvest %.3f MJ, MGU-H %.3f MJ, battery %.4f MJ\n",
              last.energy.fuel_j / 1e6, last.energy.es_to_k_j / 1e6, last.energy.k_to_es_j / 1e6,
              last.energy.mgu_h_j / 1e6, last.energy.battery_delta_j / 1e6);
  std::printf("complementarity max %.3g W, split max %.3g W, penalty %.3g s, max grip %.6f\n",
              last.diagnostics.complementarity_max_w, last.diagnostics.mgu_k_split_max_w,
              last.diagnostics.penalty_s, last.diagnostics.max_grip_usage);
  std::printf("reason: %s\n", last.reason.c_str());
  const auto linear = pitwall::engine::cached_mumps::counters();
  std::printf(
      "linear solver (all runs): %ld analyses, %ld reused, %ld factorisations (%ld with the "
      "slack rows eliminated, %ld by the frontal LDLT), %ld solves\n",
      linear.analyses, linear.reused_analyses, linear.factorizations, linear.reduced_factorizations,
      linear.frontal_factorizations, linear.solves);
  if (convergence) {
    // Discretisation: the same lap at half the step.
    LapProblem fine = cold;
    fine.track = pitwall::lap_fixtures::sakhir_track(0.5 * step, shared);
    const LapSolution f = pitwall::engine::solve_lap(fine, options);
    std::printf("\n| step m | status | iterations | lap time s |\n|---|---|---|---|\n");
    std::printf("| %.3f | %s | %d | %.4f |\n", cold.track.step_m,
                pitwall::engine::to_string(last.status), last.diagnostics.iterations,
                last.lap_time_s);
    std::printf("| %.3f | %s | %d | %.4f |\n", fine.track.step_m,
                pitwall::engine::to_string(f.status), f.diagnostics.iterations, f.lap_time_s);
    std::printf("\nrelative difference %.4f %%\n",
                100.0 * (last.lap_time_s - f.lap_time_s) / f.lap_time_s);
  }
  return 0;
}
