#include "engine/ident/model_lap.hpp"

#include <exception>

#include "engine/lap/lap_solver.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::engine::ident {

LapProblem free_fuel_problem(const Track& track, const Car& car, const Regulations& rules,
                             const LapConditions& conditions) {
  LapProblem p;
  p.track = track;
  p.car = car;
  p.rules = rules;
  p.model.fuel_energy = false;
  p.fuel_j = 0.0;  // unused: (36) is off
  p.battery_delta_j = conditions.battery_delta_j;
  p.battery_init_j = conditions.battery_init_j;
  p.mass_kg = conditions.mass_kg;
  p.variant.battery_path_bounds = true;
  p.overtake = conditions.overtake;
  return p;
}

ModelLap drive_lap(LapModel model, const Track& track, const Car& car, const Regulations& rules,
                   const LapConditions& conditions, const LapOptions& options,
                   const WarmStart* warm) {
  ModelLap out;
  out.trace.length_m = track.length_m;
  if (model == LapModel::kQss) {
    try {
      QssOptions q;
      q.mass_kg = conditions.mass_kg;
      const QssResult r = simulate_qss(track, car, rules, q);
      out.trace.s_m = track.s_m;
      out.trace.v_mps = r.v_mps;
      out.trace.lap_time_s = r.lap_time_s;
      out.ok = true;
    } catch (const std::exception& e) {
      out.reason = e.what();
    }
    return out;
  }
  const LapSolution s = solve_lap(free_fuel_problem(track, car, rules, conditions), options, warm);
  out.iterations = s.diagnostics.iterations;
  if (!s.converged()) {
    out.reason = std::string("lap NLP ") + to_string(s.status) + ": " + s.reason;
    return out;
  }
  out.ok = true;
  out.trace.s_m = s.trajectory.s_m;
  out.trace.v_mps = s.trajectory.v_mps;
  out.trace.lap_time_s = s.lap_time_s;
  out.warm_start = s.warm_start;
  return out;
}

}  // namespace pitwall::engine::ident
