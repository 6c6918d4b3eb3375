#pragma once
// A lap request resolved into what the engine solves: the car and the rules loaded, the
// request's limited members checked against the engine's tables (one check per input, named as
// the request names it: a flag, a JSON path), and for the nlp method the lap problems with each
// omitted parameter at its nominal value (the paper's §V nominal allocation,
// engine/model/nominal_lap.hpp, at the track's race laps from api/track_io.hpp).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_request.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/nominal_lap.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

using engine::nominal_lap;
using engine::NominalLap;

// The car and the rules a request names (or carries inline), and where they came from.
struct LapInputFiles {
  engine::Car car;
  std::string car_source;
  engine::Regulations rules;
  std::string rules_source;
};

// The request's members against their engine table rows (step_m: the track sampling's;
// laps: the race's; time_limit_s: a solve's budget) and the method's own rules (the QSS lap
// takes no energy parameters); throws engine::InputError naming every bad member. Then loads the
// car and the rules and checks them against each other.
LapInputFiles load_inputs(const LapRequest& request);

// A mass within the car: empty car to full tank (both inclusive); adds the problem at `field`.
void check_lap_mass(const engine::Car& car, double mass_kg, const std::string& field,
                    std::vector<engine::FieldProblem>& problems);

// "110 kg (race fuel allowance)": the race fuel of a nominal lap and where it comes from.
std::string race_fuel_text(const NominalLap& nominal);

// The request resolved into solver inputs (for the nlp method). Throws engine::InputError
// naming the request's fields for bad input.
struct ResolvedLap {
  engine::LapProblem problem;
  std::optional<engine::LapProblem> compare;
  engine::LapOptions options;
  NominalLap nominal;
  nlohmann::json parameters;  // {fuel_mj, battery_mj, mass_kg, battery_init_mj, sources}
  nlohmann::json compare_parameters;
  std::vector<std::string> notes;  // where the parameters came from
};
ResolvedLap resolve_lap(const LapRequest& request);

}  // namespace pitwall::api
