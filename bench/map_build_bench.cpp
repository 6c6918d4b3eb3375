// Map-build benchmark (docs/benchmarks.md "Map build"): points per core-second with and
// without warm start on one line of constant (ΔE_b, m) of the default Bahrain grid, solved by the
// code a `pitwall map build` worker runs (api::handle_worker_task on a lap_chain task, in this
// process): "warm" is one chain of N fuel values, each solve warm-started from the last
// converged one, as map build does; "cold" is the same N points as N one-point chains. Then the
// wall time of the default and paper grids on J cores, extrapolated from the measured means
// (per chain: the first point cold, the rest warm).
//
//   OPENBLAS_NUM_THREADS=1 build/<dir>/bench/map_build_bench [--points N] [--from-mj F]
//       [--battery-mj B] [--mass-kg M] [--cores J] [--cold-only | --warm-only]
//       [--worker PATH_TO_PITWALL [--jobs J]] [--battery-lines]
//
// --battery-lines solves the nominal lap of every battery-limit line of both grids (201 solves)
// to count exactly which points need a bounded solve; without it the extrapolation counts every
// admissible battery point as one (an upper bound).
// --worker also runs the same line through api::build_map_points with J worker processes
// (J copies of the line, one chain each), the whole `map build` path including process start,
// JSON and SQLite, and prints its points per second.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_json.hpp"
#include "api/map_build.hpp"
#include "api/map_grid.hpp"
#include "api/worker_protocol.hpp"
#include "engine/lap/battery_bounds.hpp"
#include "engine/lap/lap_solver.hpp"

namespace {

using nlohmann::json;
using pitwall::api::GridPoint;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct PointResult {
  double fuel_mj = 0.0;
  std::string status;
  int iterations = 0;
  double solve_s = 0.0;
  double lap_s = NAN;
};

struct RunResult {
  std::vector<PointResult> points;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  std::size_t failures() const {
    return static_cast<std::size_t>(std::count_if(points.begin(), points.end(), [](const auto& p) {
      return p.status != "optimal" && p.status != "acceptable";
    }));
  }
};

// Runs lap_chain tasks through the worker's task handler, as `pitwall worker` does.
RunResult run_tasks(const json& setup, const pitwall::engine::LapOptions& options,
                    const std::vector<std::vector<GridPoint>>& chains) {
  RunResult r;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds();
  for (const auto& chain : chains) {
    std::ostringstream out;
    pitwall::api::handle_worker_task(pitwall::api::lap_chain_task(setup, options, chain).dump(),
                                     out);
    std::istringstream lines(out.str());
    std::size_t k = 0;
    for (std::string line; std::getline(lines, line);) {
      const auto msg = json::parse(line);
      if (msg.at("type") == "error") {
        std::fprintf(stderr, "worker error: %s\n", msg.value("message", "").c_str());
        std::exit(1);
      }
      if (msg.at("type") != "point") continue;
      PointResult p;
      p.fuel_mj = chain.at(k++).fuel_j / 1e6;
      p.status = msg.at("status").get<std::string>();
      p.iterations = msg.at("iterations").get<int>();
      p.solve_s = msg.at("solve_time_s").get<double>();
      if (!msg.at("lap_time_s").is_null()) p.lap_s = msg.at("lap_time_s").get<double>();
      r.points.push_back(p);
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.cpu_s = cpu_seconds() - cpu0;
  return r;
}

void print_points(const char* name, const RunResult& r) {
  std::printf(
      "\n%s: per point\n\n| ΔE_f MJ | status | iterations | solve s | lap time s |\n"
      "|---:|---|---:|---:|---:|\n",
      name);
  for (const auto& p : r.points) {
    std::printf("| %.2f | %s | %d | %.3f | %.4f |\n", p.fuel_mj, p.status.c_str(), p.iterations,
                p.solve_s, p.lap_s);
  }
}

struct Summary {
  double points_per_cpu_s = NAN, points_per_wall_s = NAN, median_s = NAN, mean_s = NAN;
  double median_iterations = NAN;
};

Summary summarise(const RunResult& r, std::size_t skip_first) {
  std::vector<double> t, it;
  for (std::size_t i = skip_first; i < r.points.size(); ++i) {
    t.push_back(r.points[i].solve_s);
    it.push_back(r.points[i].iterations);
  }
  Summary s;
  const double n = static_cast<double>(r.points.size());
  s.points_per_cpu_s = n / r.cpu_s;
  s.points_per_wall_s = n / r.wall_s;
  s.median_s = median(t);
  s.mean_s = mean(t);
  s.median_iterations = median(it);
  return s;
}

void row(const char* name, const RunResult& r, const Summary& s) {
  std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.3f | %.0f | %zu |\n", name, r.points.size(),
              s.points_per_cpu_s, s.points_per_wall_s, s.median_s, s.mean_s, s.median_iterations,
              r.failures());
}

// What a grid costs in solves. Nominal lines: every point, the first cold. Battery-limit lines
// (api/map_grid.cpp): inadmissible points (E_b,init + ΔE_b outside the window) are never solved;
// one nominal solve per line answers the points whose bounds stay inactive
// (engine/lap/battery_bounds.hpp), and the rest are bounded solves, the first of a line cold.
// Without `lines` solved (see --battery-lines) every admissible battery point counts as a
// bounded solve: an upper bound.
struct GridCost {
  std::size_t points = 0, battery = 0, inadmissible = 0, inactive = 0;
  std::size_t cold = 0, warm = 0;
  bool exact = false;
};

GridCost grid_cost(const char* grid_name, bool solve_lines) {
  const auto grid = pitwall::api::resolve_grid(grid_name, "grid");
  pitwall::api::MapInputs mi;
  mi.grid = grid_name;
  const auto in = pitwall::api::resolve_map_inputs(mi);
  auto problem = in.setup;
  const double window_j = problem.rules.battery_window_j;
  GridCost c;
  c.points = grid.points.size();
  c.exact = solve_lines;
  pitwall::engine::WarmStart warm;
  for (const auto& chain : grid.chains) {
    const auto& first = grid.points[chain.points.front()];
    if (!first.battery_bounds) {
      c.cold += 1;
      c.warm += chain.points.size() - 1;
      continue;
    }
    c.battery += chain.points.size();
    pitwall::engine::BatteryInitRange inactive;  // empty
    if (solve_lines) {
      problem.fuel_j = first.fuel_j;
      problem.battery_delta_j = first.battery_delta_j;
      problem.mass_kg = first.mass_kg;
      problem.variant.battery_path_bounds = false;
      const auto sol = pitwall::engine::solve_lap(
          problem, pitwall::api::line_nominal_options(in.options), warm.empty() ? nullptr : &warm);
      if (sol.converged()) {
        warm = sol.warm_start;
        inactive = pitwall::engine::inactive_battery_bounds_range(sol, window_j);
      }
      c.cold += 1;  // the line's nominal solve (counted cold, though warm-started here)
    }
    std::size_t bounded = 0;
    for (const auto i : chain.points) {
      const auto& p = grid.points[i];
      if (pitwall::api::inadmissible_battery_point(p, window_j)) {
        ++c.inadmissible;
      } else if (inactive.contains(p.battery_init_j)) {
        ++c.inactive;
      } else {
        ++bounded;
      }
    }
    if (bounded > 0) {
      c.cold += 1;
      c.warm += bounded - 1;
    }
  }
  return c;
}

void extrapolate(const char* grid_name, const GridCost& c, const char* basis, double cold_s,
                 double warm_s, int cores) {
  const double busy_s = static_cast<double>(c.cold) * cold_s + static_cast<double>(c.warm) * warm_s;
  std::printf("| %s | %s | %zu | %zu | %zu | %zu%s | %zu | %zu | %.0f | %.1f |\n", grid_name, basis,
              c.points, c.battery, c.inadmissible, c.inactive, c.exact ? "" : " (not counted)",
              c.cold, c.warm, busy_s / 60.0, busy_s / cores / 60.0);
}

}  // namespace

int run(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::size_t count = 12;
  double from_mj = 78.0, battery_mj = 0.0, mass_kg = 810.0;
  int cores = 2;
  bool cold_on = true, warm_on = true;
  std::string worker;
  std::size_t jobs = 2;
  bool battery_lines = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--points")
      count = static_cast<std::size_t>(std::atoi(next().c_str()));
    else if (a == "--from-mj")
      from_mj = std::atof(next().c_str());
    else if (a == "--battery-mj")
      battery_mj = std::atof(next().c_str());
    else if (a == "--mass-kg")
      mass_kg = std::atof(next().c_str());
    else if (a == "--cores")
      cores = std::atoi(next().c_str());
    else if (a == "--cold-only")
      warm_on = false;
    else if (a == "--warm-only")
      cold_on = false;
    else if (a == "--worker")
      worker = next();
    else if (a == "--battery-lines")
      battery_lines = true;
    else if (a == "--jobs")
      jobs = static_cast<std::size_t>(std::atoi(next().c_str()));
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  // Exactly what `pitwall map build --track bahrain --grid default` solves.
  const auto in = pitwall::api::resolve_map_inputs(pitwall::api::MapInputs{});
  const auto setup = pitwall::api::lap_setup_to_json(in.setup);
  std::vector<GridPoint> line;
  for (const auto& chain : in.grid.chains) {
    const auto& first = in.grid.points[chain.points.front()];
    if (first.battery_bounds || std::abs(first.battery_delta_j - battery_mj * 1e6) > 1.0 ||
        std::abs(first.mass_kg - mass_kg) > 1e-6)
      continue;
    for (const auto i : chain.points) {
      const auto& p = in.grid.points[i];
      if (p.fuel_j >= from_mj * 1e6 - 1.0 && line.size() < count) line.push_back(p);
    }
  }
  if (line.empty()) {
    std::fprintf(stderr, "no nominal chain of the default grid at ΔE_b = %g MJ, m = %g kg\n",
                 battery_mj, mass_kg);
    return 2;
  }
  std::printf(
      "Bahrain, default grid (map id %.16s), %zu nodes; line ΔE_b = %g MJ, m = %g kg, "
      "ΔE_f = %.2f .. %.2f MJ (%zu points)\nload average before: %s\n",
      in.id.c_str(), in.setup.track.size(), battery_mj, mass_kg, line.front().fuel_j / 1e6,
      line.back().fuel_j / 1e6, line.size(), load_average().c_str());

  RunResult warm, cold;
  if (warm_on) warm = run_tasks(setup, in.options, {line});
  if (cold_on) {
    std::vector<std::vector<GridPoint>> singles;
    for (const auto& p : line) singles.push_back({p});
    cold = run_tasks(setup, in.options, singles);
  }
  if (warm_on) print_points("warm (one chain)", warm);
  if (cold_on) print_points("cold (one-point chains)", cold);

  std::printf(
      "\n| solve | points | points / CPU s | points / wall s | median solve s | mean solve s "
      "| median iterations | failures |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
  Summary ws, cs;
  if (warm_on) {
    row("warm chain (all points)", warm, summarise(warm, 0));
    ws = summarise(warm, 1);
    std::printf("| warm chain, warm-started points only | %zu | | | %.3f | %.3f | %.0f | |\n",
                warm.points.size() - 1, ws.median_s, ws.mean_s, ws.median_iterations);
  }
  if (cold_on) {
    cs = summarise(cold, 0);
    row("cold", cold, cs);
  }
  std::printf("load average after: %s\n", load_average().c_str());

  if (warm_on && cold_on) {
    // CPU per point: the cold run's mean, and the warm chain's CPU less one cold start over its
    // warm-started points (the worker reports wall time per point only).
    const double cold_cpu = cold.cpu_s / static_cast<double>(cold.points.size());
    const double warm_cpu = warm.points.size() > 1 ? (warm.cpu_s - cold_cpu) /
                                                         static_cast<double>(warm.points.size() - 1)
                                                   : cold_cpu;
    std::vector<std::pair<const char*, GridCost>> grids;
    for (const char* grid : {"default", "paper"}) {
      if (battery_lines)
        std::printf("solving the nominal lap of every battery line of '%s'\n", grid);
      grids.emplace_back(grid, grid_cost(grid, battery_lines));
    }
    std::printf(
        "\nExtrapolation on %d cores (perfect scaling; a bounded solve assumed as costly as a "
        "nominal one). Per point: wall (at this load) cold %.3f s, warm %.3f s; CPU cold %.3f s, "
        "warm %.3f s\n\n"
        "| grid | basis | points | of which battery | inadmissible | answered by a line's nominal "
        "lap | cold solves | warm solves | core-minutes | wall minutes |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        cores, cs.mean_s, ws.mean_s, cold_cpu, warm_cpu);
    for (const auto& [grid, cost] : grids) {
      extrapolate(grid, cost, "wall per point", cs.mean_s, ws.mean_s, cores);
      extrapolate(grid, cost, "CPU per point", cold_cpu, warm_cpu, cores);
    }
  }

  if (!worker.empty()) {
    // The whole map-build path on a temporary grid: `jobs` lines like the one above (masses
    // 1 kg apart), one chain per worker process.
    namespace fs = std::filesystem;
    const auto dir =
        fs::temp_directory_path() / ("pitwall-map-build-bench-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    ::setenv("PITWALL_CACHE_DIR", (dir / "cache").c_str(), 1);
    json fuel = json::array(), masses = json::array();
    for (const auto& p : line) fuel.push_back(p.fuel_j / 1e6);
    for (std::size_t j = 0; j < jobs; ++j) masses.push_back(mass_kg + static_cast<double>(j));
    std::ofstream(dir / "grid.json") << json{
        {"name", "bench"},
        {"nominal", {{"fuel_mj", fuel}, {"battery_delta_mj", {battery_mj}}, {"mass_kg", masses}}},
        // A grid needs both data sets: one inadmissible point (4 MJ + 1 MJ leaves the
        // window), stored without a solve.
        {"battery",
         {{"fuel_mj", {80}},
          {"battery_delta_mj", {1}},
          {"mass_kg", {mass_kg}},
          {"battery_init_mj", {4}}}}}.dump();
    pitwall::api::MapBuildRequest req;
    req.inputs.grid = (dir / "grid.json").string();
    req.jobs = jobs;
    req.db_path = (dir / "bench.db").string();
    req.worker_command = {worker, "worker"};
    const double cpu0 = cpu_seconds();
    const auto report = pitwall::api::build_map_points(req, [](const auto&) {});
    const double wall = report.document["wall_time_s"].get<double>();
    const auto solved = report.document["points_solved"].get<std::size_t>();
    std::printf(
        "\nmap build path (%zu worker processes, %zu chains of %zu): %zu points in %.2f s wall, "
        "%.3f points/s, %.3f points/s/core, %zu failed (coordinator CPU %.2f s); load after: %s\n",
        jobs, jobs, line.size(), solved, wall, static_cast<double>(solved) / wall,
        static_cast<double>(solved) / wall / static_cast<double>(jobs),
        report.document["points_failed"].get<std::size_t>(), cpu_seconds() - cpu0,
        load_average().c_str());
    fs::remove_all(dir);
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map_build_bench: %s\n", e.what());
    return 1;
  }
}
