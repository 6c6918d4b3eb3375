#pragma once
// pitwall race direct: the whole race as one minimum-time problem (engine/race_direct), against
// Problem 1 on the maps: the plan's race time on the maps, the same plan re-solved lap by lap
// with the lap NLP (post-evaluation), and the direct optimum, with the per-lap differences and
// the paper's Fig. 11 (docs/race-direct.md).
#include <functional>
#include <optional>
#include <string>

#include "api/race_setup.hpp"
#include "api/race_use_cases.hpp"
#include "api/report.hpp"
#include "engine/race_direct/race_direct.hpp"

namespace pitwall::api {

struct DirectRaceRequest {
  RaceBase race;              // track, car, rules, laps, fuel, battery, maps of the comparison
  std::vector<int> pit_laps;  // in-laps: a stop at the end of each (in-lap / out-lap maps)
  // The full-race NLP's grid; default: the map's, on which Problem 1's laps are re-solved (a
  // coarser grid is faster and its laps are not the map's laps).
  std::optional<double> direct_step_m;
  double time_limit_s = 3600.0;  // each of the direct NLP's solves
  // Continuous (the default), or each lap at its start mass, as the maps take it: the two
  // measure what that approximation of Problem 1 costs.
  engine::DirectRaceOptions::MassModel mass_model =
      engine::DirectRaceOptions::MassModel::kContinuous;
  // Problem 1 on the maps, re-solved lap by lap (needs the worker command).
  PostEvalOptions post_evaluation;
  std::string plot_file;  // Fig. 11 (SVG); empty: none (never from a request body)
  // How the front end names the two members above ("--direct-step-m" in the CLI).
  std::string direct_step_field = "direct_step_m";
  std::string time_limit_field = "time_limit_s";
};

// Throws InputError naming the request's fields (the race's, "direct_step_m", "time_limit_s").
Report race_direct(const DirectRaceRequest& request,
                   const std::function<void(const engine::DirectRaceProgress&)>& progress = {});
// A progress report as JSON (the job's detail, the worker's progress line): the outer iteration,
// and either the Ipopt iterate (nlp_iteration, objective_s, inf_pr, inf_du, mu) or the outer
// iteration's end (race_time_s, mass_change_kg); nlp_iterations and wall_time_s in both.
nlohmann::json direct_race_progress_json(const engine::DirectRaceProgress& progress);
// The fields a request's JSON body names (service): "track", "laps", ..., "step_m" for the
// direct grid, "time_limit_s".
DirectRaceRequest direct_race_request_from_json(const nlohmann::json& body,
                                                const std::string& where);
// "continuous" or "lap-start"; InputError naming `field` otherwise.
engine::DirectRaceOptions::MassModel parse_mass_model(const std::string& text,
                                                      const std::string& field);
const char* mass_model_name(engine::DirectRaceOptions::MassModel model);
// Why the report is not a result ("" when it is one): the direct solve failed.
std::string race_direct_failure(const Report& report);

}  // namespace pitwall::api
