// Solves against accuracy of the lap-time map (§V) on solved laps: a grid build's points thinned
// to coarser sub-grids, each fitted as `map fit` fits (ripple check included) by lap time alone
// and with the lap solver's sensitivities, and every fit measured on an independent validation
// build (points no fit saw, data/grids/validation.json). Prints one markdown row per sub-grid.
//   map_sampling_bench --grid-db FILE --validation-db FILE [--strides F:B:M,...]
//                      [--gradient-weight W] [--battery-stride S] [--fuel-mj A,B,...]
//                      [--by-fuel]
// --strides: keep every F-th ΔE_f, B-th ΔE_b and M-th mass value of the grid's nominal set (both
// ends always kept); default 1:1:1,2:1:1,2:2:1,2:2:2,3:2:2,3:3:2,4:3:3.
// --battery-stride: every S-th E_b,init of the battery-limit set (default 1).
// --fuel-mj A,B,...: keep these ΔE_f of the grid (MJ) instead of every F-th.
// --by-fuel: also the validation RMSE of T_nom per ΔE_f of the validation grid.
// Solves are the stored points that ran the lap solver (iterations > 0): skipped, bounded,
// inadmissible points and battery points answered by their line's nominal lap cost none.
// docs/benchmarks.md ("Map sampling").
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "engine/map/branches.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/ripple.hpp"
#include "storage/map_build_store.hpp"

using namespace pitwall;

namespace {

struct Stride {
  int fuel = 1, battery = 1, mass = 1;
};

std::vector<Stride> parse_strides(const std::string& text) {
  std::vector<Stride> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    Stride s;
    if (std::sscanf(item.c_str(), "%d:%d:%d", &s.fuel, &s.battery, &s.mass) != 3 || s.fuel < 1 ||
        s.battery < 1 || s.mass < 1) {
      std::fprintf(stderr, "--strides: '%s' is not F:B:M with positive integers\n", item.c_str());
      std::exit(2);
    }
    out.push_back(s);
  }
  return out;
}

// The values of one axis kept by a stride: every stride-th in order, and the last.
std::set<double> kept_values(const std::set<double>& values, int stride) {
  std::set<double> out;
  int i = 0;
  for (const double v : values) {
    if (i % stride == 0) out.insert(v);
    ++i;
  }
  if (!values.empty()) out.insert(*values.rbegin());
  return out;
}

struct Build {
  api::ResolvedMapInputs inputs;
  std::vector<storage::MapPointRecord> records;
};

Build read_build(const std::string& db) {
  Build b;
  b.inputs = api::recorded_map_inputs(db, "db");
  storage::MapBuildStore store(db, b.inputs.id, api::build_record(b.inputs).dump());
  b.records = store.points();
  return b;
}

// The points a fit reads, and how many of them ran the lap solver.
std::vector<engine::MapPoint> fit_points(const std::vector<storage::MapPointRecord>& records,
                                         std::size_t* solves) {
  *solves = 0;
  for (const auto& r : records) *solves += r.iterations > 0 ? 1 : 0;
  return api::fit_points_of(records);
}

struct Result {
  engine::LapTimeMap map;
  engine::MapMetrics validation;
  engine::MapMetrics own;  // the fit's own 75/25 split
  double fit_s = 0.0;
};

Result fit_and_validate(const std::vector<engine::MapPoint>& points,
                        const engine::MapFitOptions& options, double nominal_fuel_j,
                        const std::vector<engine::MapPoint>& validation) {
  Result r;
  const auto started = std::chrono::steady_clock::now();
  engine::RippleCheckOptions ripple;
  ripple.nominal_fuel_j = nominal_fuel_j;
  const auto fit = engine::fit_lap_time_map(points, options, ripple, api::kNominalFitAttempts);
  r.fit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  r.own = fit.map.metrics;
  r.map = fit.map;
  r.validation =
      engine::map_metrics(fit.map, validation, std::vector<bool>(validation.size(), true));
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string grid_db, validation_db;
  std::string strides_text = "1:1:1,2:1:1,2:2:1,2:2:2,3:2:2,3:3:2,4:3:3";
  double gradient_weight = -1.0;  // < 0: the fit's default
  int battery_stride = 1;
  bool by_fuel = false;
  std::set<double> fuel_only;  // --fuel-mj: these ΔE_f instead of a stride (J)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--grid-db")
      grid_db = next();
    else if (a == "--validation-db")
      validation_db = next();
    else if (a == "--strides")
      strides_text = next();
    else if (a == "--gradient-weight")
      gradient_weight = std::stod(next());
    else if (a == "--fuel-mj") {
      std::stringstream list(next());
      for (std::string v; std::getline(list, v, ',');) fuel_only.insert(std::stod(v) * 1e6);
    } else if (a == "--by-fuel")
      by_fuel = true;
    else if (a == "--battery-stride")
      battery_stride = std::max(1, std::stoi(next()));
    else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      return 2;
    }
  }
  if (grid_db.empty() || validation_db.empty()) {
    std::fprintf(stderr, "usage: map_sampling_bench --grid-db FILE --validation-db FILE\n");
    return 2;
  }
  try {
    const Build grid = read_build(grid_db);
    const Build check = read_build(validation_db);
    std::size_t unused = 0;
    const auto validation = fit_points(check.records, &unused);

    std::set<double> fuel, battery, mass, battery_init;
    for (const auto& r : grid.records) {
      if (r.dataset == "nominal") {
        fuel.insert(r.fuel_j);
        battery.insert(r.battery_delta_j);
        mass.insert(r.mass_kg);
      } else {
        battery_init.insert(r.battery_init_j);
      }
    }
    const auto init_kept = kept_values(battery_init, battery_stride);

    engine::MapFitOptions value_only = api::build_fit_options();
    value_only.nominal.gradient.weight = 0.0;
    engine::MapFitOptions with_gradient = api::build_fit_options();
    if (gradient_weight >= 0.0) {
      with_gradient.nominal.gradient.weight = gradient_weight;
    }
    std::printf(
        "| sub-grid F:B:M | points | solves | value only: validation rmse_nominal / rmse_full / "
        "max (s) | fit s | with sensitivities: validation rmse_nominal / rmse_full / max (s) | "
        "fit s |\n|---|---:|---:|---|---:|---|---:|\n");
    for (const auto& s : parse_strides(strides_text)) {
      auto f = kept_values(fuel, s.fuel);
      if (!fuel_only.empty()) {
        f.clear();
        for (const double v : fuel)
          for (const double want : fuel_only)
            if (std::abs(v - want) < 1.0) f.insert(v);
      }
      const auto b = kept_values(battery, s.battery);
      const auto m = kept_values(mass, s.mass);
      std::vector<storage::MapPointRecord> kept;
      for (const auto& r : grid.records) {
        const bool keep =
            r.dataset == "nominal"
                ? f.count(r.fuel_j) && b.count(r.battery_delta_j) && m.count(r.mass_kg)
                : init_kept.count(r.battery_init_j) > 0;
        if (keep) kept.push_back(r);
      }
      std::size_t solves = 0;
      const auto points = fit_points(kept, &solves);
      const auto a =
          fit_and_validate(points, value_only, grid.inputs.grid.nominal_fuel_j, validation);
      const auto g =
          fit_and_validate(points, with_gradient, grid.inputs.grid.nominal_fuel_j, validation);
      std::printf(
          "| %d:%d:%d | %zu | %zu | %.4f / %.4f / %.3f | %.1f | %.4f / %.4f / %.3f | %.1f |\n",
          s.fuel, s.battery, s.mass, points.size(), solves, a.validation.rmse_nominal_s,
          a.validation.rmse_full_s, a.validation.max_abs_full_s, a.fit_s,
          g.validation.rmse_nominal_s, g.validation.rmse_full_s, g.validation.max_abs_full_s,
          g.fit_s);
      if (by_fuel) {
        // Where the error lies: the validation RMSE of T_nom per ΔE_f (nominal points that are
        // not far rising), value only | with sensitivities.
        std::vector<engine::MapPoint> nominal_validation;
        for (const auto& p : validation)
          if (p.nominal && p.ok) nominal_validation.push_back(p);
        const auto assignment =
            engine::assign_branches(nominal_validation, value_only.nominal.branches);
        std::map<double, std::array<double, 3>> sq;
        for (std::size_t i = 0; i < nominal_validation.size(); ++i) {
          const auto& p = nominal_validation[i];
          if (!p.is_lap() || engine::is_far(assignment, i)) continue;
          const double ea =
              engine::nominal_lap_time_s(a.map, p.fuel_j, p.battery_delta_j, p.mass_kg) -
              p.lap_time_s;
          const double eg =
              engine::nominal_lap_time_s(g.map, p.fuel_j, p.battery_delta_j, p.mass_kg) -
              p.lap_time_s;
          auto& row = sq[p.fuel_j];
          row[0] += ea * ea;
          row[1] += eg * eg;
          row[2] += 1.0;
        }
        for (const auto& [fuel_j, row] : sq)
          std::printf("|   ΔE_f %.1f MJ | %g points | | %.4f | | %.4f | |\n", fuel_j / 1e6, row[2],
                      std::sqrt(row[0] / row[2]), std::sqrt(row[1] / row[2]));
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map_sampling_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
