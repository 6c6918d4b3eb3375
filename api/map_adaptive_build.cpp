#include "api/map_adaptive_build.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "api/content_hash.hpp"
#include "api/cpu_budget.hpp"
#include "api/lap_json.hpp"
#include "api/map_chains.hpp"
#include "api/map_use_cases.hpp"
#include "api/rising_branch_stop.hpp"
#include "engine/map/map_fit.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

// Raised from the solve callback to leave the engine's loop when the build is cancelled.
struct Cancelled {};

json range_json(const engine::InputRange& r) {
  return json::array({r.min, r.max});
}

// What of the design identifies the build (every member the loop's choices depend on).
json design_json(const engine::AdaptiveDesign& d) {
  return {{"fuel_j", range_json(d.fuel_j)},
          {"battery_delta_j", range_json(d.battery_delta_j)},
          {"mass_kg", range_json(d.mass_kg)},
          {"nominal_battery_init_j", d.nominal_battery_init_j},
          {"battery_fuel_j", d.battery_fuel_j},
          {"battery_mass_kg", d.battery_mass_kg},
          {"battery_set_delta_j", range_json(d.battery_set_delta_j)},
          {"battery_init_j", range_json(d.battery_init_j)},
          {"battery_window_j", d.battery_window_j},
          {"line_points", d.line_points},
          {"initial_nominal", d.initial_nominal},
          {"initial_battery", d.initial_battery},
          {"batch_nominal", d.batch_nominal},
          {"batch_battery", d.batch_battery},
          {"committee", d.committee},
          {"candidates", d.candidates},
          {"min_distance", d.min_distance},
          {"seed", d.seed}};
}

GridPoint grid_point_of(const engine::SamplePoint& s) {
  GridPoint p;
  p.index = s.index;
  p.battery_bounds = !s.nominal;
  p.fuel_j = s.input.fuel_j;
  p.battery_delta_j = s.input.battery_delta_j;
  p.mass_kg = s.input.mass_kg;
  p.battery_init_j = s.input.battery_init_j;
  return p;
}

// Whether a stored row is the point the loop chose (a database of another design would not be:
// its id differs, so this guards against a damaged file only).
bool same_point(const storage::MapPointRecord& r, const engine::SamplePoint& s) {
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b) + 1e-9; };
  return r.dataset == (s.nominal ? "nominal" : "battery") && near(r.fuel_j, s.input.fuel_j) &&
         near(r.battery_delta_j, s.input.battery_delta_j) && near(r.mass_kg, s.input.mass_kg) &&
         near(r.battery_init_j, s.input.battery_init_j);
}

// Chains for warm starts. Nominal points: one chain per line (the points of one ΔE_b and m,
// ascending in ΔE_f), which the worker stops up the rising branch as a grid build's lines
// (api/rising_branch_stop.hpp). Battery-limit points: a nearest-neighbour path through them
// (inputs normalised to the design's box), from the lowest-ΔE_b point, cut into one piece per
// worker; scattered points have no line to run along, a near neighbour is the best warm start.
std::vector<std::vector<GridPoint>> warm_start_chains(const std::vector<GridPoint>& points,
                                                      const engine::AdaptiveDesign& d,
                                                      std::size_t workers) {
  std::vector<std::vector<GridPoint>> out;
  std::map<std::pair<double, double>, std::vector<GridPoint>> lines;
  std::vector<std::pair<double, double>> line_order;  // first appearance, for a stable order
  std::vector<GridPoint> left;
  for (const auto& p : points) {
    if (p.battery_bounds) {
      left.push_back(p);
      continue;
    }
    const std::pair key{p.battery_delta_j, p.mass_kg};
    if (!lines.count(key)) line_order.push_back(key);
    lines[key].push_back(p);
  }
  for (const auto& key : line_order) {
    auto& line = lines[key];
    std::stable_sort(line.begin(), line.end(),
                     [](const auto& a, const auto& b) { return a.fuel_j < b.fuel_j; });
    out.push_back(std::move(line));
  }
  if (left.empty()) return out;
  const auto scaled = [&](const GridPoint& p) {
    const auto w = [](const engine::InputRange& r) { return r.max > r.min ? r.max - r.min : 1.0; };
    return std::array<double, 4>{
        (p.fuel_j - d.fuel_j.min) / w(d.fuel_j),
        (p.battery_delta_j - d.battery_set_delta_j.min) / w(d.battery_set_delta_j),
        (p.mass_kg - d.mass_kg.min) / w(d.mass_kg),
        (p.battery_init_j - d.battery_init_j.min) / w(d.battery_init_j)};
  };
  std::vector<GridPoint> path;
  auto start = std::min_element(left.begin(), left.end(), [](const auto& a, const auto& b) {
    return a.battery_delta_j != b.battery_delta_j ? a.battery_delta_j < b.battery_delta_j
                                                  : a.index < b.index;
  });
  path.push_back(*start);
  left.erase(start);
  while (!left.empty()) {
    const auto x = scaled(path.back());
    std::size_t best = 0;
    double best_d = INFINITY;
    for (std::size_t i = 0; i < left.size(); ++i) {
      const auto y = scaled(left[i]);
      double dist = 0.0;
      for (int k = 0; k < 4; ++k) dist += (x[k] - y[k]) * (x[k] - y[k]);
      if (dist < best_d) {
        best_d = dist;
        best = i;
      }
    }
    path.push_back(left[best]);
    left.erase(left.begin() + static_cast<long>(best));
  }
  const std::size_t pieces = std::clamp<std::size_t>(workers, 1, path.size());
  for (std::size_t k = 0; k < pieces; ++k) {
    const std::size_t lo = path.size() * k / pieces, hi = path.size() * (k + 1) / pieces;
    out.emplace_back(path.begin() + static_cast<long>(lo), path.begin() + static_cast<long>(hi));
  }
  return out;
}

json metrics_row_json(const engine::MapMetrics& m) {
  return {{"rmse_nominal_s", m.rmse_nominal_s}, {"max_abs_nominal_s", m.max_abs_nominal_s},
          {"rmse_battery_s", m.rmse_battery_s}, {"max_abs_battery_s", m.max_abs_battery_s},
          {"rmse_full_s", m.rmse_full_s},       {"max_abs_full_s", m.max_abs_full_s}};
}

// The validation grid's points (built like any grid build, so cached), and the metrics of each
// map on all of them.
json validate_maps(const AdaptiveBuildRequest& request, const engine::LapTimeMap& adaptive,
                   const std::string& adaptive_id, Report& report,
                   const std::function<void(const MapBuildProgress&)>& progress,
                   const std::function<bool()>& cancelled) {
  MapBuildRequest v;
  v.inputs = request.inputs;
  v.inputs.grid = request.validation_grid;
  v.inputs.fields.grid = "validation_grid";
  v.jobs = request.jobs;
  v.worker_command = request.worker_command;
  v.chain_timeout = request.chain_timeout;
  const auto built = build_map_points(
      v, progress ? progress : [](const MapBuildProgress&) {}, cancelled);
  if (!built.document.value("complete", false)) return nullptr;
  const auto vin = resolve_map_inputs(v.inputs);
  storage::MapBuildStore store(built.document.value("database", ""), vin.id,
                               build_record(vin).dump());
  const std::vector<engine::MapPoint> points = fit_points_of(store.points());
  const std::vector<bool> all(points.size(), true);
  std::size_t ok = 0;
  for (const auto& p : points) ok += p.is_lap() ? 1 : 0;

  Table t{"validation on grid " + vin.grid.name + " (" + std::to_string(ok) + " solved laps)",
          {"map", "map_id", "rmse_nominal_s", "max_abs_nominal_s", "rmse_battery_s", "rmse_full_s"},
          {}};
  t.name = "validation";
  json out{{"grid", vin.grid.name}, {"points", points.size()}, {"solved_laps", ok}};
  const auto add = [&](const std::string& which, const std::string& id,
                       const engine::LapTimeMap& map) {
    const auto m = engine::map_metrics(map, points, all);
    out[which] = metrics_row_json(m);
    out[which]["map_id"] = id;
    t.rows.push_back({which, id.substr(0, 16), m.rmse_nominal_s, m.max_abs_nominal_s,
                      m.rmse_battery_s, m.rmse_full_s});
  };
  add("adaptive", adaptive_id, adaptive);
  // The grid map of the same inputs: the variant's default grid, as `map build` without
  // --adaptive builds it (the shipped map for the defaults).
  MapInputs grid_inputs = request.inputs;
  grid_inputs.grid.clear();
  if (const auto grid_map = find_map(resolve_map_inputs(grid_inputs).id)) {
    add("grid", grid_map->id, grid_map->document.map);
  } else {
    out["grid"] = nullptr;
    report.notes.push_back("no grid map of these inputs is stored: `pitwall map build` builds it");
  }
  report.tables.push_back(std::move(t));
  return out;
}

}  // namespace

engine::AdaptiveDesign adaptive_design_for(const ResolvedMapInputs& in,
                                           const engine::AdaptiveDesign& sizes) {
  engine::AdaptiveDesign d = sizes;
  const auto widen = [](engine::InputRange& r, double v, bool first) {
    r.min = first ? v : std::min(r.min, v);
    r.max = first ? v : std::max(r.max, v);
  };
  bool first_nominal = true, first_battery = true;
  std::set<double> fuel, mass;
  for (const auto& p : in.grid.points) {
    if (!p.battery_bounds) {
      widen(d.fuel_j, p.fuel_j, first_nominal);
      widen(d.battery_delta_j, p.battery_delta_j, first_nominal);
      widen(d.mass_kg, p.mass_kg, first_nominal);
      first_nominal = false;
    } else {
      widen(d.battery_set_delta_j, p.battery_delta_j, first_battery);
      widen(d.battery_init_j, p.battery_init_j, first_battery);
      fuel.insert(p.fuel_j);
      mass.insert(p.mass_kg);
      first_battery = false;
    }
  }
  d.battery_fuel_j.assign(fuel.begin(), fuel.end());
  d.battery_mass_kg.assign(mass.begin(), mass.end());
  if (first_battery) d.initial_battery = d.batch_battery = 0;  // a grid without a battery set
  d.nominal_battery_init_j = in.grid.nominal_battery_init_j;
  d.battery_window_j = in.setup.rules.battery_window_j;
  return d;
}

ResolvedMapInputs resolve_adaptive_inputs(const MapInputs& inputs,
                                          const engine::AdaptiveDesign& sizes) {
  ResolvedMapInputs r = resolve_map_inputs(inputs);
  const auto design = adaptive_design_for(r, sizes);
  // A smaller iteration budget than a grid point's 250: a line's points converge in 20-60
  // iterations from its warm starts and in 80-150 past the kink; what does not converge in 150
  // is a line's last point, up the rising branch, and costs a third less this way.
  r.options.max_iterations = kAdaptiveMaxIterations;
  r.inputs["options"] = to_json(r.options);
  r.inputs.erase("grid");
  r.inputs["format"] = "pitwall-adaptive-map-inputs/1";
  r.inputs["adaptive"] = design_json(design);
  r.id = content_hash(r.inputs);
  return r;
}

Report build_adaptive_map(const AdaptiveBuildRequest& request,
                          const std::function<void(const AdaptiveBuildProgress&)>& progress,
                          const std::function<void(const MapBuildProgress&)>& validation_progress,
                          const std::function<bool()>& cancelled) {
  if (request.worker_command.empty())
    throw std::invalid_argument("build_adaptive_map: no worker command");
  const auto started = std::chrono::steady_clock::now();
  const auto in = resolve_adaptive_inputs(request.inputs, request.design);
  engine::AdaptiveOptions options;
  options.design = adaptive_design_for(in, request.design);
  options.target_rmse_s = request.target_rmse_s;
  options.max_solves = request.max_solves;
  options.validate();
  const auto db_path = request.db_path.empty() ? default_build_db(in.id, Shard{}) : request.db_path;
  storage::MapBuildStore store(db_path, in.id, build_record(in).dump());
  std::map<std::int64_t, storage::MapPointRecord> stored;
  for (auto& r : store.points()) stored.emplace(r.index, std::move(r));

  PointChainRun run;
  run.setup = lap_setup_to_json(in.setup);
  run.options = in.options;
  // Nominal chains are lines up ΔE_f and stop up the rising branch as a grid build's do. The
  // nominal-lap lookup answers battery-limit points that share ΔE_f, ΔE_b and m, which the
  // scattered battery-limit points do not (it would add a nominal solve to nearly every one).
  run.policy = {.nominal_answers_inactive_bounds = false, .stop_after_rising_failure = true};
  run.jobs = request.jobs ? request.jobs : available_cpus();
  run.worker_command = request.worker_command;
  run.chain_timeout = request.chain_timeout;

  AdaptiveBuildProgress prog;
  const auto run_started = std::chrono::steady_clock::now();
  const auto report_progress = [&](bool round_done) {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run_started).count();
    prog.points_per_s = s > 0 ? static_cast<double>(prog.solved) / s : 0.0;
    prog.round_done = round_done;
    if (progress) progress(prog);
  };
  const auto count_outcome = [&](const storage::MapPointRecord& r) {
    if (r.status == "skipped" || r.status == kFarRisingBoundStatus)
      ++prog.unsolved;
    else if (!is_answered(r.status))
      ++prog.failed;
  };
  const auto solve = [&](const std::vector<engine::SamplePoint>& batch) {
    std::vector<GridPoint> to_solve;
    for (const auto& s : batch) {
      const auto it = stored.find(s.index);
      if (it == stored.end()) {
        to_solve.push_back(grid_point_of(s));
        continue;
      }
      if (!same_point(it->second, s))
        throw engine::InputError("db",
                                 db_path + ": stored point " + std::to_string(s.index) +
                                     " is not the point this build chose there: the "
                                     "file is damaged",
                                 "a database written by `pitwall map build --adaptive`");
      ++prog.resumed;
      count_outcome(it->second);
    }
    prog.solves += batch.size() - to_solve.size();
    report_progress(false);
    if (!to_solve.empty())
      solve_point_chains(
          warm_start_chains(to_solve, options.design, run.jobs), run, store,
          [&](const storage::MapPointRecord& r) {
            stored[r.index] = r;
            ++prog.solved;
            ++prog.solves;
            count_outcome(r);
            report_progress(false);
          },
          cancelled);
    if (cancelled()) throw Cancelled{};
    std::vector<engine::MapPoint> out;
    for (const auto& s : batch) out.push_back(to_map_point(stored.at(s.index)));
    return out;
  };
  // The rounds as they complete: a build cancelled mid-batch leaves the loop by an exception,
  // without its result, and reports the rounds fitted before.
  std::vector<engine::AdaptiveRound> rounds_done;
  const auto on_round = [&](const engine::AdaptiveRound& r) {
    rounds_done.push_back(r);
    prog.round = r.round;
    prog.estimate_s = r.estimate_s;
    report_progress(true);
    return cancelled();
  };

  engine::AdaptiveResult result;
  bool was_cancelled = false;
  try {
    result = engine::run_adaptive_sampling(options, solve, on_round);
    was_cancelled = result.stop == engine::AdaptiveStop::kCancelled;
  } catch (const Cancelled&) {
    was_cancelled = true;
  }
  const double sampling_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  Report report;
  json rounds = json::array();
  Table rt{"rounds",
           {"round", "solves", "chosen", "new", "ok", "est_rmse_nominal_s", "est_rmse_full_s",
            "fit_time_s", "select_time_s"},
           {}};
  rt.name = "rounds";
  double fit_time_s = 0.0;
  for (const auto& r : rounds_done) {
    fit_time_s += r.fit_time_s;
    rounds.push_back({{"round", r.round},
                      {"solves", r.solves},
                      {"chosen", r.chosen},
                      {"new_points", r.new_points},
                      {"ok_points", r.ok_points},
                      {"rmse_nominal_s", r.rmse_nominal_s},
                      {"rmse_full_s", r.rmse_full_s},
                      {"estimate_s", r.estimate_s},
                      {"fit_time_s", r.fit_time_s},
                      {"select_time_s", r.select_time_s}});
    rt.rows.push_back({r.round, r.solves, r.chosen, r.new_points, r.ok_points, r.rmse_nominal_s,
                       r.rmse_full_s, r.fit_time_s, r.select_time_s});
  }
  report.document = {
      {"map_id", in.id},
      {"database", db_path},
      {"adaptive", true},
      {"box_grid", in.grid.name},
      {"variant", request.inputs.variant},
      {"target_rmse_s", request.target_rmse_s},
      {"max_solves", request.max_solves},
      {"points_chosen", prog.solves},
      {"solves_used", prog.solves - prog.unsolved},
      {"points_unsolved", prog.unsolved},
      {"solves_resumed", prog.resumed},
      {"solves_this_run", prog.solved},
      {"solves_failed", prog.failed},
      {"rounds", rounds_done.size()},
      {"stop", was_cancelled ? "cancelled" : engine::adaptive_stop_name(result.stop)},
      {"stop_reason", was_cancelled ? "cancelled" : result.stop_reason},
      {"estimated_rmse_s", rounds_done.empty() ? -1.0 : rounds_done.back().estimate_s},
      {"fit_time_s", fit_time_s},
      {"sampling_wall_time_s", sampling_s},
      {"complete", !was_cancelled},
      {"cancelled", was_cancelled},
      {"per_round", rounds}};
  Table t{"adaptive map build", {"quantity", "value"}, {}};
  t.name = "build";
  for (const auto* key :
       {"map_id", "database", "box_grid", "variant", "target_rmse_s", "max_solves", "points_chosen",
        "solves_used", "points_unsolved", "solves_resumed", "solves_this_run", "solves_failed",
        "rounds", "stop", "stop_reason", "estimated_rmse_s", "fit_time_s", "sampling_wall_time_s"})
    t.rows.push_back({key, report.document[key]});
  report.tables.push_back(std::move(t));
  report.tables.push_back(std::move(rt));
  if (was_cancelled) {
    report.document["wall_time_s"] = sampling_s;
    return report;
  }

  // The final map: the fit of `map fit` (ripple-checked) on every chosen point, in index order.
  MapFitData data;
  data.points = result.points;
  data.solver_revision = recorded_solver_revision(store.inputs_json());
  data.provenance = {{"grid", {{"name", "adaptive"}, {"box_from", in.grid.name}}},
                     {"build",
                      {{"kind", "adaptive"},
                       {"solves", prog.solves - prog.unsolved},
                       {"points", prog.solves},
                       {"rounds", result.rounds.size()},
                       {"stop", engine::adaptive_stop_name(result.stop)},
                       {"estimated_rmse_s", result.estimate_s},
                       {"target_rmse_s", request.target_rmse_s},
                       {"max_solves", request.max_solves},
                       {"design", in.inputs.at("adaptive")}}}};
  MapFitRequest fit_request;
  fit_request.out_dir = request.out_dir;
  fit_request.name = request.name;
  auto fitted = fit_map_points(in, data, fit_request);
  report.document["map"] = fitted.document;
  for (auto& table : fitted.tables) report.tables.push_back(std::move(table));
  report.notes = fitted.notes;

  if (!request.validation_grid.empty()) {
    const auto written = resolve_map(fitted.document.value("file", ""), "map");
    report.document["validation"] =
        validate_maps(request, written.document.map, in.id, report, validation_progress, cancelled);
  }
  report.document["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace pitwall::api
