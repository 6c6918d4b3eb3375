#include "engine/race_direct/race_direct.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "engine/lap/lap_solver.hpp"
#include "engine/track/repeat_laps.hpp"

namespace pitwall::engine {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<FieldProblem> problems_of(const DirectRaceProblem& p) {
  std::vector<FieldProblem> out;
  auto add = [&](const char* field, const std::string& message, const std::string& limit) {
    out.push_back({field, message, limit});
  };
  if (p.laps < 1 || p.laps > kLapsPerRunMax)
    add("laps", "is " + std::to_string(p.laps), "1.." + std::to_string(kLapsPerRunMax));
  if (!(std::isfinite(p.car_mass_kg) && p.car_mass_kg > 0.0))
    add("car_mass_kg", "must be positive", "> 0");
  if (!(std::isfinite(p.fuel_load_kg) && p.fuel_load_kg > 0.0))
    add("fuel_load_kg", "must be positive", "> 0");
  if (!(std::isfinite(p.final_fuel_min_kg) && p.final_fuel_min_kg >= 0.0 &&
        p.final_fuel_min_kg < p.fuel_load_kg))
    add("final_fuel_min_kg", "is not below the fuel load", "[0, fuel_load_kg)");
  const double window = p.rules.battery_window_j;
  const double init = p.initial_battery_or_full_j();
  if (!(std::isfinite(init) && init >= 0.0 && init <= window))
    add("initial_battery_j", "is outside the store's window", "[0, rules.battery_window_j]");
  if (!(std::isfinite(p.final_battery_min_j) && p.final_battery_min_j >= 0.0 &&
        p.final_battery_min_j <= window))
    add("final_battery_min_j", "is outside the store's window", "[0, rules.battery_window_j]");
  for (std::size_t k = 0; k < p.pit_in_laps.size(); ++k) {
    const int l = p.pit_in_laps[k];
    const std::string field = "pit_in_laps[" + std::to_string(k) + "]";
    if (l < 1 || l >= p.laps)
      out.push_back({field, "is lap " + std::to_string(l), "1.." + std::to_string(p.laps - 1)});
    else if (k > 0 && l <= p.pit_in_laps[k - 1] + 1)
      out.push_back({field, "is lap " + std::to_string(l) + ", not after the last stop's out-lap",
                     "ascending, one lap at least between stops"});
  }
  if (!p.pit_in_laps.empty() && !p.track.has_pit_lane())
    out.push_back({"pit_in_laps", "the track has no pit lane", "a track with a pit lane"});
  if (!(p.car.h_lhv_j_per_kg > 0.0)) add("car.h_lhv_j_per_kg", "must be positive", "> 0");
  return out;
}

using MassModel = DirectRaceOptions::MassModel;

// Fuel energy burned before each interval's mass is taken, from the run's cumulative fuel at
// the nodes (e_f[N] is the total): before its midpoint (continuous), or before its lap's start.
std::vector<double> fuel_before_j(const LapSolution& s, MassModel model, std::size_t per_lap) {
  const std::vector<double>& e = s.trajectory.e_f_j;
  const std::size_t n = e.size();
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = model == MassModel::kLapStart
                 ? e[i / per_lap * per_lap]
                 : 0.5 * (e[i] + (i + 1 < n ? e[i + 1] : s.energy.fuel_j));
  return out;
}

// The price of each interval's fuel, s per J: burning ΔE there lightens every interval whose
// mass is taken after it by ΔE / H (continuous: every later interval, and its own by half), so
// to first order the race time changes by -ΔE / H (0.5 μ_j + Σ_{i>j} μ_i), μ_i = dT/dm_i;
// with lap-start masses, by -ΔE / H times the μ of the later laps.
std::vector<double> fuel_prices_s_per_j(const std::vector<double>& dt_dm, double h_lhv,
                                        MassModel model, std::size_t per_lap) {
  std::vector<double> price(dt_dm.size());
  double later = 0.0;  // Σ μ over the intervals after k (continuous) or the laps after k's
  double lap = 0.0;    // Σ μ over k's lap from k on (lap-start masses)
  for (std::size_t k = dt_dm.size(); k-- > 0;) {
    if (model == MassModel::kLapStart) {
      if ((k + 1) % per_lap == 0) {  // the last interval of a lap: the laps after it are done
        later += lap;
        lap = 0.0;
      }
      price[k] = -later / h_lhv;
      lap += dt_dm[k];
    } else {
      price[k] = -(later + 0.5 * dt_dm[k]) / h_lhv;
      later += dt_dm[k];
    }
  }
  return price;
}

}  // namespace

DirectRaceSolution solve_race_direct(
    const DirectRaceProblem& problem, const DirectRaceOptions& options,
    const std::function<void(const DirectRaceProgress&)>& progress) {
  const auto t0 = Clock::now();
  DirectRaceSolution out;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  out.input_problems = problems_of(problem);
  if (!out.input_problems.empty()) {
    out.status = LapStatus::kInvalidInput;
    out.reason = InputError(out.input_problems).what();
    return out;
  }

  const double h = problem.car.h_lhv_j_per_kg;
  const double m0 = problem.car_mass_kg + problem.fuel_load_kg;
  LapProblem run;
  run.track = track::repeat_laps(problem.track, problem.laps);
  run.car = problem.car;
  run.rules = problem.rules;
  run.laps = problem.laps;
  run.fuel_j = (problem.fuel_load_kg - problem.final_fuel_min_kg) * h;
  run.battery_init_j = problem.initial_battery_or_full_j();
  run.battery_delta_j = problem.final_battery_min_j - run.battery_init_j;
  run.mass_kg = m0;
  run.variant.battery_path_bounds = true;
  run.budgets_as_bounds = true;  // (6): at most the fuel load; (9): at least the final energy
  if (!problem.pit_in_laps.empty()) {
    run.lap_pit.assign(static_cast<std::size_t>(problem.laps), PitVariant::kNone);
    for (int l : problem.pit_in_laps) {
      run.lap_pit[static_cast<std::size_t>(l - 1)] = PitVariant::kInLap;
      run.lap_pit[static_cast<std::size_t>(l)] = PitVariant::kOutLap;
    }
  }
  const std::size_t n = run.track.size();
  out.nodes = static_cast<int>(n);

  // First profile: the fuel burned evenly along the run.
  const std::size_t per_lap = n / static_cast<std::size_t>(problem.laps);
  const MassModel model = options.mass_model;
  run.interval_mass_kg.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double at = model == MassModel::kLapStart ? static_cast<double>(i / per_lap * per_lap)
                                                    : static_cast<double>(i) + 0.5;
    run.interval_mass_kg[i] = m0 - run.fuel_j / h * at / static_cast<double>(n);
  }

  WarmStart warm;
  LapOptions lap_options = options.lap;
  // The outer iteration running and its Ipopt iterations so far, over the runs of its solve
  // (each run counts from 0 again), for the reports of the Ipopt iterations.
  int outer = 0, outer_nlp_iterations = 0;
  if (progress) {
    lap_options.iteration_callback = [&](const NlpIteration& it) {
      if (options.lap.iteration_callback) options.lap.iteration_callback(it);
      if (it.iteration > 0) ++outer_nlp_iterations;
      DirectRaceProgress p;
      p.iteration = outer;
      p.nlp_iteration = outer_nlp_iterations;
      p.objective_s = it.objective;
      p.inf_pr = it.inf_pr;
      p.inf_du = it.inf_du;
      p.mu = it.mu;
      p.nlp_iterations = out.nlp_iterations + outer_nlp_iterations;
      p.wall_time_s = elapsed();
      progress(p);
    };
  }
  for (int k = 1; k <= options.max_mass_iterations; ++k) {
    outer = k;
    outer_nlp_iterations = 0;
    LapSolution s = solve_lap(run, lap_options, warm.empty() ? nullptr : &warm);
    out.nlp_iterations += s.diagnostics.iterations;
    out.mass_iterations = k;
    if (!s.converged()) {
      out.status = s.status;
      out.reason =
          "the run's NLP did not converge at mass iteration " + std::to_string(k) + ": " + s.reason;
      out.input_problems = s.input_problems;
      out.run = std::move(s);
      out.wall_time_s = elapsed();
      return out;
    }
    // The mass the solution's own fuel gives each interval.
    const std::vector<double> burned = fuel_before_j(s, model, per_lap);
    double change = 0.0;
    std::vector<double> mass(n);
    for (std::size_t i = 0; i < n; ++i) {
      mass[i] = m0 - burned[i] / h;
      change = std::max(change, std::abs(mass[i] - run.interval_mass_kg[i]));
    }
    std::vector<double> price;
    if (options.mass_coupling)
      price = fuel_prices_s_per_j(s.sensitivities.dt_dinterval_mass_s_per_kg, h, model, per_lap);
    double price_change_s = 0.0;  // the new prices against the old, on this solution's fuel
    if (options.mass_coupling) {
      const std::vector<double>& old = run.fuel_price_s_per_j;
      const std::vector<double>& e = s.trajectory.e_f_j;
      for (std::size_t i = 0; i < n; ++i) {
        const double fuel_i = (i + 1 < n ? e[i + 1] : s.energy.fuel_j) - e[i];
        price_change_s += std::abs(price[i] - (old.empty() ? 0.0 : old[i])) * fuel_i;
      }
    }
    out.mass_residual_kg = change;
    out.race_time_s = s.lap_time_s;
    out.status = s.status;
    out.variables = s.diagnostics.variables;
    out.constraints = s.diagnostics.constraints;
    warm = s.warm_start;
    out.run = std::move(s);
    if (progress) {
      DirectRaceProgress p;
      p.iteration = k;
      p.iteration_done = true;
      p.race_time_s = out.race_time_s;
      p.mass_change_kg = change;
      p.nlp_iterations = out.nlp_iterations;
      p.wall_time_s = elapsed();
      progress(p);
    }
    if (change <= options.mass_tolerance_kg && price_change_s <= options.price_tolerance_s) break;
    run.interval_mass_kg = std::move(mass);
    run.fuel_price_s_per_j = std::move(price);
    if (k == options.max_mass_iterations)
      out.warnings.push_back("the mass profile moved " + std::to_string(change) +
                             " kg in the last of " + std::to_string(k) + " iterations (tolerance " +
                             std::to_string(options.mass_tolerance_kg) + " kg)");
  }

  // Lap by lap, from the run's trajectory.
  const LapSolution& s = out.run;
  auto at = [&](const std::vector<double>& v, std::size_t node, double end) {
    return node < n ? v[node] : end;
  };
  const double e_b_end = run.battery_init_j + run.battery_delta_j;
  for (int l = 0; l < problem.laps; ++l) {
    const std::size_t a = static_cast<std::size_t>(l) * per_lap, b = a + per_lap;
    DirectRaceLap lap;
    lap.lap = l + 1;
    if (!run.lap_pit.empty()) lap.pit = run.lap_pit[static_cast<std::size_t>(l)];
    lap.lap_time_s = at(s.trajectory.t_s, b, s.lap_time_s) - s.trajectory.t_s[a];
    lap.fuel_j = at(s.trajectory.e_f_j, b, s.energy.fuel_j) - s.trajectory.e_f_j[a];
    lap.battery_init_j = s.trajectory.e_b_j[a];
    lap.battery_delta_j = at(s.trajectory.e_b_j, b, e_b_end) - lap.battery_init_j;
    lap.mass_kg = m0 - s.trajectory.e_f_j[a] / h;
    if (static_cast<std::size_t>(l) < s.lap_energy.size()) {
      lap.es_to_k_j = s.lap_energy[static_cast<std::size_t>(l)].es_to_k_j;
      lap.k_to_es_j = s.lap_energy[static_cast<std::size_t>(l)].k_to_es_j;
    } else {
      lap.es_to_k_j = s.energy.es_to_k_j;
      lap.k_to_es_j = s.energy.k_to_es_j;
    }
    out.laps.push_back(lap);
  }
  out.wall_time_s = elapsed();
  return out;
}

}  // namespace pitwall::engine
