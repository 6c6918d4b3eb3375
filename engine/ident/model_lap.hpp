#pragma once
// The minimum-time lap a car drives at a measured lap's conditions, as a speed trace: the QSS
// lap (full power, unlimited energy; milliseconds) or the lap NLP with fuel free (equality (36)
// dropped, only the flow limit (27); the battery allocation (39) and its path bounds (40)-(41)
// from the conditions).
#include <string>

#include "engine/ident/car_fit.hpp"
#include "engine/ident/lap_comparison.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine::ident {

enum class LapModel { kQss, kNlp };

struct ModelLap {
  bool ok = false;
  std::string reason;  // why the lap failed
  ModelTrace trace;
  WarmStart warm_start;  // NLP only
  int iterations = 0;
};

// The lap NLP's problem at the conditions, fuel free.
LapProblem free_fuel_problem(const Track& track, const Car& car, const Regulations& rules,
                             const LapConditions& conditions);

ModelLap drive_lap(LapModel model, const Track& track, const Car& car, const Regulations& rules,
                   const LapConditions& conditions, const LapOptions& options,
                   const WarmStart* warm = nullptr);

}  // namespace pitwall::engine::ident
