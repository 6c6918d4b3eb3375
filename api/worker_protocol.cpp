#include "api/worker_protocol.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "api/car_fit_use_case.hpp"
#include "api/lap_json.hpp"
#include "api/lap_use_case.hpp"
#include "api/map_adaptive_build.hpp"
#include "api/map_use_cases.hpp"
#include "api/progress_pacer.hpp"
#include "api/race_direct_use_case.hpp"
#include "api/race_use_cases.hpp"
#include "api/rising_branch_stop.hpp"
#include "api/service_requests.hpp"
#include "engine/lap/battery_bounds.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

void write_line(std::ostream& out, const json& line) {
  out << line.dump() << '\n' << std::flush;
}

json problems_json(const std::vector<engine::FieldProblem>& problems) {
  json out = json::array();
  for (const auto& p : problems) {
    out.push_back({{"field", p.field}, {"message", p.message}, {"limit", p.limit}});
  }
  return out;
}

double number_at(const json& point, const char* key) {
  const auto it = point.find(key);
  if (it == point.end() || !it->is_number()) {
    throw engine::InputError(std::string("task: points/") + key, "must be a number", "");
  }
  return it->get<double>();
}

// A point message's sensitivities dT/dΔE_f, dT/dΔE_b, dT/dm (null where the solve gives none),
// which the build stores for a gradient-enhanced fit.
json with_sensitivities(json message, const engine::LapSolution* solution) {
  const auto* s = solution && solution->converged() && solution->sensitivities.valid
                      ? &solution->sensitivities
                      : nullptr;
  message["dt_dfuel_s_per_j"] = s && s->fuel_priced ? json(s->dt_dfuel_s_per_j) : json();
  message["dt_dbattery_s_per_j"] = s ? json(s->dt_dbattery_s_per_j) : json();
  message["dt_dmass_s_per_kg"] = s ? json(s->dt_dmass_s_per_kg) : json();
  return message;
}

// A battery-limit point's nominal counterpart (same Delta E_f, Delta E_b, m, no path bounds):
// one solve answers every E_b,init of the line for which the bounds stay inactive
// (engine/lap/battery_bounds.hpp).
struct NominalCounterpart {
  bool solved = false;
  double fuel_j = 0.0, battery_delta_j = 0.0, mass_kg = 0.0;
  engine::LapSolution solution;
  engine::BatteryInitRange inactive;
  bool reported = false;  // its iterations and time are counted with the first point it answers
  double seconds = 0.0;
};

std::string mj(double j) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f MJ", j / 1e6);
  return text;
}

void run_lap_chain(const json& task, std::ostream& out) {
  auto problem = lap_setup_from_json(task.at("setup"), "task: setup");
  const auto options = lap_options_from_json(task.at("options"), "task: options");
  const auto& points = task.at("points");
  const double window_j = problem.rules.battery_window_j;
  const bool use_nominal = task.value("nominal_answers_inactive_bounds", false);
  const bool stop_after_rising_failure = task.value("stop_after_rising_failure", false);
  // Warm starts per layout: the bounded and the nominal NLPs have different variables.
  engine::WarmStart warm, warm_nominal;
  NominalCounterpart nominal;
  // Nominal points only (a chain's nominal points are one line).
  RisingBranchStop rising(engine::fuel_power_max_w(problem.rules, problem.car.h_lhv_j_per_kg));
  std::size_t done = 0;
  for (const auto& point : points) {
    problem.fuel_j = number_at(point, "fuel_j");
    problem.battery_delta_j = number_at(point, "battery_delta_j");
    problem.mass_kg = number_at(point, "mass_kg");
    problem.battery_init_j = number_at(point, "battery_init_j");
    problem.variant.battery_path_bounds = point.at("battery_bounds").get<bool>();
    const auto started = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    };
    if (use_nominal && problem.variant.battery_path_bounds &&
        !(nominal.solved && nominal.fuel_j == problem.fuel_j &&
          nominal.battery_delta_j == problem.battery_delta_j &&
          nominal.mass_kg == problem.mass_kg)) {
      auto free = problem;
      free.variant.battery_path_bounds = false;
      nominal = NominalCounterpart{};
      nominal.solved = true;
      nominal.fuel_j = problem.fuel_j;
      nominal.battery_delta_j = problem.battery_delta_j;
      nominal.mass_kg = problem.mass_kg;
      nominal.solution = engine::solve_lap(free, line_nominal_options(options),
                                           warm_nominal.empty() ? nullptr : &warm_nominal);
      nominal.seconds = elapsed();
      if (nominal.solution.converged()) {
        warm_nominal = nominal.solution.warm_start;
        nominal.inactive = engine::inactive_battery_bounds_range(nominal.solution, window_j);
      }
    }
    if (use_nominal && problem.variant.battery_path_bounds && nominal.solution.converged() &&
        nominal.inactive.contains(problem.battery_init_j)) {
      const auto& sol = nominal.solution;
      const bool first = !nominal.reported;
      nominal.reported = true;
      write_line(out,
                 with_sensitivities(
                     {{"type", "point"},
                      {"index", point.at("index")},
                      {"status", engine::to_string(sol.status)},
                      {"reason",
                       "battery bounds (40)-(41) inactive: the nominal lap keeps E_b "
                       "within [0, " +
                           mj(window_j) + "] from any E_b,init in [" + mj(nominal.inactive.lo_j) +
                           ", " + mj(nominal.inactive.hi_j) + "], so it is this point's solution"},
                      {"lap_time_s", sol.lap_time_s},
                      {"iterations", first ? sol.diagnostics.iterations : 0},
                      {"solve_time_s", first ? nominal.seconds : elapsed()}},
                     &sol));
      ++done;
      continue;
    }
    const bool nominal_point = !problem.variant.battery_path_bounds;
    if (stop_after_rising_failure && nominal_point && !rising.skip_reason().empty()) {
      write_line(out, {{"type", "point"},
                       {"index", point.at("index")},
                       {"status", "skipped"},
                       {"reason", rising.skip_reason()},
                       {"lap_time_s", json()},
                       {"iterations", 0},
                       {"solve_time_s", 0.0}});
      ++done;
      continue;
    }
    if (stop_after_rising_failure && nominal_point) {
      if (const auto bound = rising.far_bound_s(problem.fuel_j)) {
        write_line(out, {{"type", "point"},
                         {"index", point.at("index")},
                         {"status", kFarRisingBoundStatus},
                         {"reason", rising.bound_reason()},
                         {"lap_time_s", *bound},
                         {"iterations", 0},
                         {"solve_time_s", elapsed()}});
        ++done;
        continue;
      }
    }
    const auto solution = engine::solve_lap(problem, options, warm.empty() ? nullptr : &warm);
    const double seconds = elapsed();
    if (nominal_point) rising.observe(problem.fuel_j, solution);
    // Warm-start the next point from the last converged one only: a failed solve's iterate
    // is a worse start than an older good one.
    if (solution.converged()) warm = solution.warm_start;
    write_line(out, with_sensitivities(
                        {{"type", "point"},
                         {"index", point.at("index")},
                         {"status", engine::to_string(solution.status)},
                         {"reason", solution.reason},
                         {"lap_time_s", solution.converged() ? json(solution.lap_time_s) : json()},
                         {"iterations", solution.diagnostics.iterations},
                         {"solve_time_s", seconds}},
                        &solution));
    ++done;
  }
  write_line(out, {{"type", "result"}, {"points", done}});
}

// This binary, for the post-evaluation workers a plan task starts.
std::string self_binary() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the pitwall binary: " + ec.message());
  return p.string();
}

// The progress lines of an adaptive map build: its sampling rounds, then the validation grid's
// build (server/job_runner.cpp shows them as the job's progress and detail).
json adaptive_sampling_progress_json(const AdaptiveBuildProgress& p, int max_solves) {
  return {{"type", "progress"},
          {"phase", "sampling"},
          {"round", p.round},
          {"solves", p.solves},
          {"max_solves", max_solves},
          {"resumed", p.resumed},
          {"solved", p.solved},
          {"failed", p.failed},
          {"points_per_s", p.points_per_s},
          {"estimated_rmse_s", p.estimate_s >= 0 ? json(p.estimate_s) : json()},
          {"round_done", p.round_done}};
}

json adaptive_validation_progress_json(const MapBuildProgress& p, const std::string& grid) {
  return {{"type", "progress"},
          {"phase", "validation"},
          {"grid", grid},
          {"points", p.stored + p.done},
          {"total", p.total},
          {"resumed", p.stored},
          {"failed", p.failed},
          {"points_per_s", p.points_per_s},
          {"eta_s", p.points_per_s > 0 ? json(p.eta_s) : json()}};
}

void run_use_case(const json& task, std::ostream& out) {
  const auto name = task.at("use_case").get<std::string>();
  const json& body = task.at("body");
  const std::string source = "request body";
  Report report;
  if (name == "lap") {
    report = run_lap(lap_request_from_json(body, source));
  } else if (name == "plan") {
    auto req = plan_request_from_json(body, source);
    if (req.post_evaluation.enabled) {
      req.post_evaluation.worker_command = {self_binary(), "worker"};
      req.post_evaluation.workers = task.value("workers", std::size_t{1});
    }
    report = plan_race(req);
  } else if (name == "sweep") {
    report = sweep_fuel(sweep_request_from_json(body, source));
  } else if (name == "mpc_step") {
    report = mpc_step(mpc_step_request_from_json(body, source));
  } else if (name == "mpc_lap") {
    report = mpc_step(mpc_lap_request_from_json(body.value("definition", json()),
                                                body.value("measurement", json()), source));
  } else if (name == "car_fit") {
    // Long work: each refinement step is a progress line, so the job can show where it is.
    auto req = car_fit_request_from_json(body, source, false);
    req.on_progress = [&out](const std::string& stage, int iteration, double cost) {
      write_line(out, {{"type", "progress"},
                       {"stage", stage},
                       {"iteration", iteration},
                       {"cost", std::isfinite(cost) ? json(cost) : json()}});
    };
    report = run_car_fit(req);
  } else if (name == "race_direct") {
    // Long work: a progress line at the end of each outer iteration of the mass profile, and
    // for the Ipopt iterations within it, a few a second at most.
    auto req = direct_race_request_from_json(body, source);
    if (req.post_evaluation.enabled) {
      req.post_evaluation.worker_command = {self_binary(), "worker"};
      req.post_evaluation.workers = task.value("workers", std::size_t{1});
    }
    ProgressPacer pacer(0.25);
    report = race_direct(req, [&out, &pacer](const engine::DirectRaceProgress& p) {
      if (!pacer.due(p.iteration_done)) return;
      json line = direct_race_progress_json(p);
      line["type"] = "progress";
      write_line(out, line);
    });
  } else if (name == "map_build_adaptive") {
    // A map request with "adaptive" (POST /v1/maps): the CLI's `map build --adaptive`, its
    // lap solves in worker processes of this one, its database where the server keeps builds
    // (the task's db_path; the body never names a file). Cancelled by ending this process:
    // every point stored so far stays, and the same request resumes from them.
    auto parsed = map_request_from_json(body, source);
    if (!parsed.adaptive)
      throw engine::InputError(source + ": adaptive", "is missing", "an adaptive build's options");
    auto req = std::move(*parsed.adaptive);
    req.jobs = task.value("workers", std::size_t{1});
    req.db_path = task.value("db_path", std::string());
    req.worker_command = {self_binary(), "worker"};
    ProgressPacer pacer(0.25);
    ProgressPacer validation_pacer(0.25);
    report = build_adaptive_map(
        req,
        [&](const AdaptiveBuildProgress& p) {
          if (pacer.due(p.round_done))
            write_line(out, adaptive_sampling_progress_json(p, req.max_solves));
        },
        [&](const MapBuildProgress& p) {
          if (validation_pacer.due(p.stored + p.done == p.total))
            write_line(out, adaptive_validation_progress_json(p, req.validation_grid));
        });
  } else if (name == "map_eval") {
    json points = body;
    const auto id = points.value("map_id", std::string());
    points.erase("map_id");
    const auto map = resolve_map(id, source + ": map_id");
    report = evaluate_map_points(map, map_eval_request_from_json(points, source));
  } else {
    throw engine::InputError(
        "task: use_case", "unknown use case '" + name + "'",
        "lap | plan | sweep | mpc_step | mpc_lap | map_eval | map_build_adaptive | car_fit | "
        "race_direct");
  }
  write_line(out, {{"type", "result"}, {"document", report.document}});
}

// Physically impossible requests (422) as opposed to malformed ones (400): the race use cases
// report a fuel load or a measurement that cannot finish the race as an InputError whose limit
// is the least fuel that does.
bool is_infeasible(const engine::InputError& e) {
  for (const auto& p : e.problems()) {
    if (p.message.find("too small to finish") != std::string::npos ||
        p.message.find("MJ used leaves") != std::string::npos ||
        p.message.find("cannot finish") != std::string::npos) {
      return true;
    }
  }
  return false;
}

}  // namespace

engine::LapOptions line_nominal_options(const engine::LapOptions& point_options) {
  engine::LapOptions o = point_options;
  o.max_iterations *= 3;
  o.max_cpu_time_s *= 3.0;
  return o;
}

json lap_chain_task(const json& setup, const engine::LapOptions& options,
                    const std::vector<GridPoint>& points, ChainPolicy policy) {
  json list = json::array();
  for (const auto& p : points) {
    list.push_back({{"index", p.index},
                    {"fuel_j", p.fuel_j},
                    {"battery_delta_j", p.battery_delta_j},
                    {"mass_kg", p.mass_kg},
                    {"battery_init_j", p.battery_init_j},
                    {"battery_bounds", p.battery_bounds}});
  }
  return {{"kind", "lap_chain"},
          {"setup", setup},
          {"options", to_json(options)},
          {"points", list},
          {"nominal_answers_inactive_bounds", policy.nominal_answers_inactive_bounds},
          {"stop_after_rising_failure", policy.stop_after_rising_failure}};
}

void handle_worker_task(const std::string& line, std::ostream& out) {
  try {
    const auto task = json::parse(line);
    const auto kind = task.at("kind").get<std::string>();
    if (kind == "lap_chain") {
      run_lap_chain(task, out);
    } else if (kind == "use_case") {
      run_use_case(task, out);
    } else if (kind == "sleep") {
      const double s = task.at("seconds").get<double>();
      if (!(s >= 0.0 && s <= 600.0)) {
        throw engine::InputError("task: seconds", "is out of range", "0 <= seconds <= 600");
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(s));
      write_line(out, {{"type", "result"}});
    } else {
      write_line(out, {{"type", "error"}, {"message", "unknown task kind '" + kind + "'"}});
    }
  } catch (const engine::InputError& e) {
    write_line(out, {{"type", "error"},
                     {"class", is_infeasible(e) ? "infeasible" : "invalid"},
                     {"message", e.what()},
                     {"problems", problems_json(e.problems())}});
  } catch (const std::exception& e) {
    write_line(out, {{"type", "error"}, {"class", "internal"}, {"message", e.what()}});
  }
}

int run_worker(std::istream& in, std::ostream& out) {
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) handle_worker_task(line, out);
  }
  return 0;
}

}  // namespace pitwall::api
