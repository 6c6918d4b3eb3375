// pitwall plan | sweep | mpc step | mpc simulate | race direct: race strategy (paper §VI). Flag
// parsing only; the work and the checks of the values are api/race_use_cases.hpp's, which the
// server calls too.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include <fmt/format.h>

#include "api/json_fields.hpp"
#include "api/progress_pacer.hpp"
#include "api/race_direct_use_case.hpp"
#include "api/race_use_cases.hpp"
#include "api/worker_pool.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/model/error.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::cli {
namespace {

std::string self_path() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the pitwall binary: " + ec.message());
  return p.string();
}

api::RaceBase race_base(const Args& args) {
  api::RaceBase b;
  auto& f = b.fields;
  f = {"--track",
       "--car",
       "--regulations",
       "--grid",
       "--step-m",
       "--laps",
       "--fuel-kg",
       "--battery-init-mj",
       "--final-battery-mj",
       "--fuel-reserve-kg",
       "--map",
       "--in-lap-map",
       "--out-lap-map",
       "--safety-car-map",
       "--overtake-map",
       "--pit-laps",
       {},  // events: bound when the --events file is read
       {},  // scenario: likewise, --scenario
       "--from-kg",
       "--to-kg",
       "--points",
       "--lap",
       "--fuel-used-mj",
       "--battery-mj",
       "--plot"};
  b.track = args.get_or("track", b.track);
  b.car = args.get_or("car", b.car);
  b.regulations = args.get_or("regulations", b.regulations);
  b.grid = args.get_or("grid", b.grid);
  // The step's and the laps' ranges are checked by the use case (api/race_setup.hpp's
  // race_laps), against the engine's limits.
  b.step_m = args.number_or("step-m", b.step_m);
  b.laps = args.whole("laps", engine::limit_named(engine::race_setup_limit_table(), "laps"));
  b.fuel_kg = args.number("fuel-kg");
  b.battery_init_mj = args.number("battery-init-mj");
  b.final_battery_min_mj = args.number_or("final-battery-mj", 0.0);
  b.final_fuel_min_kg = args.number_or("fuel-reserve-kg", 0.0);
  b.maps.normal.file_or_id = args.get_or("map", "");
  b.maps.in_lap.file_or_id = args.get_or("in-lap-map", "");
  b.maps.out_lap.file_or_id = args.get_or("out-lap-map", "");
  b.maps.safety_car.file_or_id = args.get_or("safety-car-map", "");
  b.maps.overtake.file_or_id = args.get_or("overtake-map", "");
  return b;
}

api::PostEvalOptions post_evaluation(const Args& args) {
  api::PostEvalOptions o;
  o.enabled = args.has("post-evaluate");
  if (o.enabled) o.worker_command = {self_path(), "worker"};
  if (const auto jobs = args.whole("jobs", api::kWorkerCountLimit))
    o.workers = static_cast<std::size_t>(*jobs);
  // Long work (a lap solve each, 57 laps per plan): a line every few seconds and at the end.
  o.progress = [pacer = std::make_shared<api::ProgressPacer>(3.0)](const api::PostEvalProgress& p) {
    if (!pacer->due(p.done == p.total)) return;
    std::cerr << "pitwall: post-evaluation: " << p.done << "/" << p.total << " laps re-solved, "
              << clock_text(p.wall_time_s) << ", ETA " << clock_text(p.eta_s) << "\n";
  };
  return o;
}

// Prints the report; a failed solve still prints what happened, then exits 1.
int finish(const char* command, const api::Report& report, const Args& args, std::ostream& out) {
  print_report(report, output_options(args), out);
  const std::string failure = api::race_failure(report);
  if (failure.empty()) return 0;
  std::cerr << "pitwall " << command << ": " << failure << "\n";
  return 1;
}

int run_plan(const Args& args, std::ostream& out) {
  api::PlanRequest req;
  req.race = race_base(args);
  if (const auto p = args.get("pit-laps")) req.pit_laps = api::parse_lap_list(*p, "--pit-laps");
  req.post_evaluation = post_evaluation(args);
  if (const auto h = args.get("heuristic"))
    req.heuristic = api::parse_heuristic_rule(*h, "--heuristic");
  req.plot_file = args.get_or("plot", "");
  return finish("plan", api::plan_race(req), args, out);
}

int run_sweep(const Args& args, std::ostream& out) {
  api::SweepRequest req;
  req.race = race_base(args);
  if (args.has("fuel-kg"))
    throw engine::InputError("--fuel-kg", "a sweep varies the fuel load: give --from-kg / --to-kg",
                             "not with sweep");
  if (const auto p = args.get("pit-laps")) req.pit_laps = api::parse_lap_list(*p, "--pit-laps");
  req.from_kg = args.number("from-kg");
  req.to_kg = args.number("to-kg");
  req.points = args.whole("points", engine::limit_named(engine::fuel_sweep_limit_table(), "points"))
                   .value_or(req.points);
  req.refine = !args.has("no-refine");
  req.plot_file = args.get_or("plot", "");
  return finish("sweep", api::sweep_fuel(req), args, out);
}

int run_race_direct(const Args& args, std::ostream& out) {
  api::DirectRaceRequest req;
  req.race = race_base(args);
  req.direct_step_m = args.number("direct-step-m");
  req.time_limit_s = args.number_or("time-limit-s", req.time_limit_s);
  req.direct_step_field = "--direct-step-m";
  req.time_limit_field = "--time-limit-s";
  if (const auto p = args.get("pit-laps")) req.pit_laps = api::parse_lap_list(*p, "--pit-laps");
  req.post_evaluation = post_evaluation(args);
  if (const auto m = args.get("mass-model"))
    req.mass_model = api::parse_mass_model(*m, "--mass-model");
  req.plot_file = args.get_or("plot", "");
  // Long work, on stderr: a line per outer iteration of the mass profile, and one every few
  // seconds for the Ipopt iterations within it (the barrier parameter mu falls towards the
  // tolerance as a solve nears its end).
  api::ProgressPacer pacer(5.0);
  const auto progress = [&pacer](const engine::DirectRaceProgress& p) {
    if (!pacer.due(p.iteration_done)) return;
    if (p.iteration_done) {
      std::cerr << "pitwall race direct: mass iteration " << p.iteration << ": race "
                << fmt::format("{:.3f}", p.race_time_s) << " s, profile moved "
                << fmt::format("{:.2g}", p.mass_change_kg) << " kg, " << p.nlp_iterations
                << " Ipopt iterations, " << fmt::format("{:.1f}", p.wall_time_s) << " s\n";
    } else {
      std::cerr << fmt::format(
          "pitwall race direct: mass iteration {}, Ipopt iteration {}: objective {:.3f} s, "
          "inf_pr {:.1e}, inf_du {:.1e}, mu {:.1e}, {:.1f} s\n",
          p.iteration, p.nlp_iteration, p.objective_s, p.inf_pr, p.inf_du, p.mu, p.wall_time_s);
    }
  };
  return finish("race direct", api::race_direct(req, progress), args, out);
}

int run_mpc_step(const Args& args, std::ostream& out) {
  api::MpcStepRequest req;
  req.race = race_base(args);
  const auto lap =
      args.whole("lap", engine::limit_named(engine::mpc_measurement_limit_table(), "lap"));
  const auto fuel = args.number("fuel-used-mj");
  const auto battery = args.number("battery-mj");
  std::vector<engine::FieldProblem> missing;
  if (!lap) missing.push_back({"--lap", "is required", "the lap about to start, 1..N"});
  if (!fuel)
    missing.push_back({"--fuel-used-mj", "is required", "fuel energy used since the start, MJ"});
  if (!battery) missing.push_back({"--battery-mj", "is required", "battery energy now, MJ"});
  if (!missing.empty()) throw engine::InputError(missing);
  req.lap = *lap;
  req.fuel_used_mj = *fuel;
  req.battery_mj = *battery;
  if (const auto file = args.get("events")) {
    req.events = api::race_events_from_json(api::read_json_file(*file, "--events"), *file,
                                            &req.race.fields.events);
  }
  return finish("mpc step", api::mpc_step(req), args, out);
}

int run_mpc_simulate(const Args& args, std::ostream& out) {
  api::SimulateRequest req;
  req.race = race_base(args);
  if (const auto file = args.get("scenario")) {
    req.scenario = api::scenario_from_json(api::read_json_file(*file, "--scenario"), *file,
                                           &req.race.fields.scenario);
  }
  req.post_evaluation = post_evaluation(args);
  req.plot_file = args.get_or("plot", "");
  return finish("mpc simulate", api::simulate_mpc(req), args, out);
}

std::vector<FlagSpec> race_flags() {
  return {
      {"track", "NAME|FILE", "built-in track or track / racing-line file", "bahrain"},
      {"laps", "N", "race laps", "the track's race distance (57 bahrain, 44 spa)"},
      {"car", "NAME|FILE", "built-in car or car JSON file", "f1-2021"},
      {"regulations", "NAME|FILE", "built-in regulation set or JSON file", "f1-2014-2021"},
      {"fuel-kg", "M", "fuel load at the start, kg", "the race fuel allowance (or the tank)"},
      {"battery-init-mj", "E", "battery energy at the start, MJ", "full window (4 MJ)"},
      {"final-battery-mj", "E", "least battery energy at the flag, MJ", "0"},
      {"fuel-reserve-kg", "M", "fuel left at the flag, kg", "0"},
      {"map", "FILE|ID", "lap-time map of normal laps", "the stored map of the inputs"},
      {"in-lap-map", "FILE|ID", "map of in-laps (pit stops)", "the stored in-lap map"},
      {"out-lap-map", "FILE|ID", "map of out-laps (pit stops)", "the stored out-lap map"},
      {"safety-car-map", "FILE|ID", "map of safety-car laps", "none"},
      {"overtake-map", "FILE|ID", "map of laps with Overtake (2026)", "the stored overtake map"},
      {"grid", "NAME|FILE", "map grid, for finding stored maps by their inputs",
       "the regulations' map_grids: default and pit (in-/out-laps) for f1-2014-2021, f1-2026 and "
       "f1-2026-pit for f1-2026"},
      {"step-m", "DS", "map discretisation step, for finding stored maps", "5"},
  };
}

}  // namespace

std::vector<Command> race_commands() {
  auto plan_flags = race_flags();
  plan_flags.push_back(
      {"pit-laps", "L1,L2", "in-laps of pit stops (a stop at the end of each lap)", "none"});
  plan_flags.push_back({"post-evaluate", "",
                        "re-solve every lap of both plans with the lap solver (worker processes)",
                        ""});
  plan_flags.push_back(
      {"jobs", "N", "worker processes for --post-evaluate", "one per available CPU"});
  plan_flags.push_back({"heuristic", "equal-split|hold-mid-window",
                        "the heuristic's battery rule: eq. (69)'s equal split, or the store held "
                        "mid-window",
                        "the rules': equal-split for f1-2014-2021, hold-mid-window for f1-2026"});
  plan_flags.push_back(
      {"plot", "FILE.svg", "write the paper's Fig. 12 (optimal vs heuristic)", ""});

  auto sweep_flags = race_flags();
  sweep_flags.erase(sweep_flags.begin() + 4);  // --fuel-kg: the sweep varies it
  sweep_flags.push_back({"from-kg", "M", "smallest fuel load, kg", "the least that finishes"});
  sweep_flags.push_back({"to-kg", "M", "largest fuel load, kg", "the allowance (or the tank)"});
  sweep_flags.push_back({"points", "N", "fuel loads, evenly spaced, ends included", "21"});
  sweep_flags.push_back({"no-refine", "", "skip the golden-section refinement to 0.1 kg", ""});
  sweep_flags.push_back({"pit-laps", "L1,L2", "in-laps of pit stops", "none"});
  sweep_flags.push_back({"plot", "FILE.svg", "write the paper's Fig. 13 (race time vs fuel)", ""});

  auto step_flags = race_flags();
  step_flags.push_back({"lap", "K", "the lap about to start (required)", ""});
  step_flags.push_back(
      {"fuel-used-mj", "E", "measured fuel energy used since the start, MJ (required)", ""});
  step_flags.push_back({"battery-mj", "E", "measured battery energy now, MJ (required)", ""});
  step_flags.push_back({"events", "FILE.json",
                        "known events: {pit_stops: [{in_lap}], safety_cars: [{first_lap, "
                        "last_lap}], overtakes: [{first_lap, last_lap}], forced: [{lap, fuel_mj, "
                        "battery_mj}]}",
                        "none"});

  auto sim_flags = race_flags();
  sim_flags.push_back({"scenario", "FILE.json",
                       "events unknown in advance: {pit_stops, safety_cars, overtakes, "
                       "overrides: [{lap, fuel_mj, battery_mj}]}",
                       "Fig. 14: stops after laps 10 and 35, overtake in laps 45-46"});
  sim_flags.push_back({"post-evaluate", "",
                       "re-solve every lap of both races with the lap solver (worker processes)",
                       ""});
  sim_flags.push_back(
      {"jobs", "N", "worker processes for --post-evaluate", "one per available CPU"});
  sim_flags.push_back({"plot", "FILE.svg", "write the paper's Fig. 14 (MPC vs non-causal)", ""});

  auto direct_flags = race_flags();
  direct_flags.push_back(
      {"pit-laps", "L1,L2", "in-laps of pit stops (a stop at the end of each lap)", "none"});
  direct_flags.push_back(
      {"direct-step-m", "DS", "the full-race NLP's grid step, m", "the map's (5)"});
  direct_flags.push_back(
      {"time-limit-s", "S", "wall-clock limit of each of the full-race NLP's solves", "3600"});
  direct_flags.push_back({"post-evaluate", "",
                          "re-solve Problem 1's plan lap by lap with the lap solver (worker "
                          "processes): the comparison the full race is for",
                          ""});
  direct_flags.push_back({"mass-model", "continuous|lap-start",
                          "the car's mass burning off as it goes, or held at each lap's start "
                          "mass as the maps take it",
                          "continuous"});
  direct_flags.push_back(
      {"jobs", "N", "worker processes for --post-evaluate", "one per available CPU"});
  direct_flags.push_back(
      {"plot", "FILE.svg", "write the paper's Fig. 11 (Problem 1 against the full race)", ""});

  return {
      Command{
          {"race direct",
           "the whole race as one minimum-time problem, against Problem 1 on the maps",
           "pitwall race direct --track bahrain --laps 57 [--pit-laps 18,38] [--direct-step-m 5] "
           "[--post-evaluate] [--plot fig11.svg] [--format table|json|csv]",
           direct_flags, 0},
          run_race_direct},
      Command{{"plan", "optimal race plan (Problem 1) against the heuristic (69), per lap",
               "pitwall plan --track bahrain --laps 57 [--fuel-kg M] [--battery-init-mj E] "
               "[--pit-laps 10,35] [--post-evaluate] [--plot plan.svg] [--format table|json|csv]",
               plan_flags, 0},
              run_plan},
      Command{{"sweep", "race time against the fuel load (Problem 1 per fuel load, Fig. 13)",
               "pitwall sweep --track bahrain --laps 57 --from-kg 95 --to-kg 110 --points 21 "
               "[--plot sweep.svg] [--format table|json|csv]",
               sweep_flags, 0},
              run_sweep},
      Command{{"mpc step", "one MPC update (Problem 3): lap K's targets and the plan for K..N",
               "pitwall mpc step --track bahrain --laps 57 --lap K --fuel-used-mj X "
               "--battery-mj Y [--events FILE.json] [--format table|json|csv]",
               step_flags, 0},
              run_mpc_step},
      Command{{"mpc simulate", "MPC through a race scenario against the non-causal optimum",
               "pitwall mpc simulate --track bahrain --laps 57 [--scenario FILE.json] "
               "[--post-evaluate] [--plot mpc.svg] [--format table|json|csv]",
               sim_flags, 0},
              run_mpc_simulate},
  };
}

}  // namespace pitwall::cli
