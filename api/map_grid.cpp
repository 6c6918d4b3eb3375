#include "api/map_grid.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "api/data_dir.hpp"
#include "api/json_fields.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/map/grid_limits.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using nlohmann::json;

constexpr std::size_t kMaxPoints = 200'000;
constexpr std::size_t kMaxAxisValues = engine::kGridAxisValuesMax;

// One axis: numbers and {"from", "to", "count"} ranges, merged, sorted, de-duplicated. Values
// are in the axis's display unit (MJ, kg); `scale` converts to SI.
std::vector<double> read_axis(JsonFields& set, const std::string& key, const Range& range,
                              double scale) {
  std::vector<double> out;
  const json* axis = set.member(key);
  if (axis == nullptr) {
    set.problem(key, "is missing", "");
    return out;
  }
  if (!axis->is_array() || axis->empty()) {
    set.problem(key, "must be a non-empty array of numbers and {from, to, count} ranges", "");
    return out;
  }
  for (std::size_t i = 0; i < axis->size(); ++i) {
    const json& item = (*axis)[i];
    const std::string where = key + "/" + std::to_string(i);
    if (item.is_number()) {
      const double v = item.get<double>();
      if (!std::isfinite(v) || !range.contains(v)) {
        set.problem(where, "is out of range", range.text(key));
        continue;
      }
      out.push_back(v);
      continue;
    }
    if (!item.is_object()) {
      set.problem(where, "must be a number or an object {from, to, count}", "");
      continue;
    }
    const std::size_t problems_before = set.problems().size();
    JsonFields r(&item, set.field(where), "", set.problems());
    const double from = r.number("from", range);
    const double to = r.number("to", range);
    // The count is the range's row of the engine's table (engine/map/grid_limits.hpp).
    FieldPaths paths;
    engine::GridAxisRange count;
    count.count =
        r.engine_whole("count", engine::limit_named(engine::grid_axis_range_limit_table(), "count"),
                       "count", paths);
    for (auto& p : count.problems(paths.bound_namer())) set.problems().push_back(std::move(p));
    r.finish();
    if (set.problems().size() != problems_before) continue;
    if (!(to > from)) {
      set.problem(where + "/to", "must be greater than from", "to > " + std::to_string(from));
      continue;
    }
    const int n = count.count;
    for (int k = 0; k < n; ++k) out.push_back(from + (to - from) * k / (n - 1));
  }
  for (auto& v : out) v *= scale;
  std::sort(out.begin(), out.end());
  // Values closer than a part in 10^9 of the axis span are the same grid line.
  const double span = out.empty() ? 0.0 : out.back() - out.front();
  out.erase(std::unique(out.begin(), out.end(),
                        [&](double a, double b) { return std::abs(a - b) <= 1e-9 * span; }),
            out.end());
  if (out.size() > kMaxAxisValues) {
    set.problem(key, "has too many values", "<= " + std::to_string(kMaxAxisValues));
  }
  return out;
}

// A grid point is a lap's inputs, so each axis takes its values' range from the row of the
// lap-inputs table (engine/lap/lap_limits.hpp) of the field it sets, in the axis's unit.
Range axis_range(const char* lap_input, double si_per_unit) {
  const engine::FieldLimit& l = engine::limit_named(engine::lap_inputs_limit_table(), lap_input);
  return {l.min / si_per_unit, l.max / si_per_unit, !l.min_inclusive, !l.max_inclusive};
}
const Range kFuelMj = axis_range("fuel_j", 1e6);
const Range kBatteryDeltaMj = axis_range("battery_delta_j", 1e6);
const Range kBatteryInitMj = axis_range("battery_init_j", 1e6);
const Range kMassKg = axis_range("mass_kg", 1.0);

}  // namespace

MapGrid grid_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&doc, source, "", problems);
  if (!top.valid()) throw engine::InputError(source, "a grid must be a JSON object", "");
  MapGrid grid;
  grid.spec = doc;
  grid.name = top.text("name");
  top.optional_text("description");
  grid.nominal_fuel_j = top.optional_number("nominal_fuel_mj", kFuelMj).value_or(0.0) * 1e6;
  struct Set {
    bool bounds;
    std::vector<double> fuel, delta, mass, init;
  };
  std::vector<Set> sets;
  for (const bool bounds : {false, true}) {
    const std::string key = bounds ? "battery" : "nominal";
    JsonFields s = top.object(key);
    if (!s.valid()) continue;
    Set set{bounds,
            read_axis(s, "fuel_mj", kFuelMj, 1e6),
            read_axis(s, "battery_delta_mj", kBatteryDeltaMj, 1e6),
            read_axis(s, "mass_kg", kMassKg, 1.0),
            {}};
    if (bounds) {
      set.init = read_axis(s, "battery_init_mj", kBatteryInitMj, 1e6);
    } else {
      set.init = {grid.nominal_battery_init_j};
    }
    s.finish();
    sets.push_back(std::move(set));
  }
  top.finish();
  if (!problems.empty()) throw engine::InputError(problems);

  std::size_t total = 0;
  for (const auto& s : sets)
    total += s.fuel.size() * s.delta.size() * s.mass.size() * s.init.size();
  if (total == 0) throw engine::InputError(source, "the grid has no points", ">= 1 point");
  if (total > kMaxPoints) {
    throw engine::InputError(source, "the grid has " + std::to_string(total) + " points",
                             "<= " + std::to_string(kMaxPoints));
  }
  // Point indices (what a build database stores) follow one fixed order; the chains a worker
  // solves in sequence, each point warm-started from the last, are lines through them: along
  // Delta E_f for the nominal set, and along E_b,init for the battery-limit set, where one
  // nominal solve of the line answers every point whose bounds stay inactive
  // (engine/lap/battery_bounds.hpp) and the solver is needed only towards the window's edges.
  grid.points.reserve(total);
  for (const auto& s : sets) {
    const std::size_t first_chain = grid.chains.size();
    auto chain_of = [&](std::size_t d, std::size_t m, std::size_t i, std::size_t f) {
      const std::size_t line = s.bounds ? (d * s.mass.size() + m) * s.fuel.size() + f
                                        : (d * s.mass.size() + m) * s.init.size() + i;
      return first_chain + line;
    };
    grid.chains.resize(first_chain +
                       s.delta.size() * s.mass.size() * (s.bounds ? s.fuel.size() : s.init.size()));
    for (std::size_t c = first_chain; c < grid.chains.size(); ++c) grid.chains[c].index = c;
    for (std::size_t d = 0; d < s.delta.size(); ++d) {
      for (std::size_t m = 0; m < s.mass.size(); ++m) {
        for (std::size_t i = 0; i < s.init.size(); ++i) {
          for (std::size_t f = 0; f < s.fuel.size(); ++f) {
            grid.chains[chain_of(d, m, i, f)].points.push_back(grid.points.size());
            grid.points.push_back(GridPoint{static_cast<std::int64_t>(grid.points.size()), s.bounds,
                                            s.fuel[f], s.delta[d], s.mass[m], s.init[i]});
          }
        }
      }
    }
  }
  return grid;
}

MapGrid resolve_grid(const std::string& name_or_path, const std::string& field) {
  const bool is_path =
      name_or_path.find('/') != std::string::npos ||
      (name_or_path.size() > 5 && name_or_path.compare(name_or_path.size() - 5, 5, ".json") == 0);
  const auto path =
      is_path ? std::filesystem::path(name_or_path) : builtin_file("grids", name_or_path, field);
  return grid_from_json(read_json_file(path, field), path.string());
}

}  // namespace pitwall::api
