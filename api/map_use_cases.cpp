#include "api/map_use_cases.hpp"
#include <algorithm>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "api/content_hash.hpp"
#include "api/data_dir.hpp"
#include "api/json_fields.hpp"
#include "api/lap_json.hpp"
#include "api/rising_branch_stop.hpp"
#include "api/version.hpp"
#include "engine/map/curvature.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/ripple.hpp"
#include "engine/revision/lap_solver_revision.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::vector<fs::path> map_dirs() {
  return {data_dir() / "maps", cache_dir() / "maps"};
}

fs::path points_path(const fs::path& map_path) {
  auto p = map_path;
  p.replace_extension(".points.csv");
  return p;
}

std::optional<StoredMap> load_if_map(const fs::path& path) {
  if (path.extension() != ".json" || !fs::is_regular_file(path)) return std::nullopt;
  const auto doc = read_json_file(path, path.string());
  if (!doc.is_object() || doc.value("format", "") != kMapFormat) return std::nullopt;
  StoredMap m;
  m.document = map_from_json(doc, path.string());
  m.path = path;
  m.id = m.document.provenance.value("map_id", "");
  return m;
}

json metrics_json(const engine::MapMetrics& m) {
  return {{"rmse_nominal_s", m.rmse_nominal_s},
          {"max_abs_nominal_s", m.max_abs_nominal_s},
          {"rmse_battery_s", m.rmse_battery_s},
          {"max_abs_battery_s", m.max_abs_battery_s},
          {"rmse_full_s", m.rmse_full_s},
          {"max_abs_full_s", m.max_abs_full_s},
          {"train_rmse_nominal_s", m.train_rmse_nominal_s},
          {"mean_lap_time_s", m.mean_lap_time_s},
          {"battery_conservative_fraction", m.battery_conservative_fraction},
          {"far_rising_min_margin_s", m.far_rising_min_margin_s}};
}

// The form of ζ_x the fit kept (BatteryFitOptions::zeta_form) and, when it chose, what each
// form scored on the battery-limit validation points.
json battery_correction_json(const engine::BatteryFitReport& r) {
  json out{{"zeta_form", engine::battery_zeta_form_name(r.zeta_form)}};
  if (!std::isnan(r.paper_validation_rmse_s)) {
    out["validation_rmse_s"] = {{"paper", r.paper_validation_rmse_s},
                                {"network", r.network_validation_rmse_s}};
  }
  return out;
}

// "paper" when every enabled correction has the paper's ζ_x(ΔE_b), "network" when one has the
// network form, "none" without an enabled correction.
std::string zeta_form_of(const engine::LapTimeMap& map) {
  std::string form = "none";
  for (const auto* c : {&map.lower, &map.upper}) {
    if (!c->enabled) continue;
    if (c->zeta.inputs() == engine::kZetaNetworkInputs) return "network";
    form = "paper";
  }
  return form;
}

json range_json(const engine::InputRange& r, double scale) {
  return json::array({r.min / scale, r.max / scale});
}

json piece_json(const engine::PieceEval& p, bool derivatives) {
  json out{{"value_s", p.value}};
  if (derivatives) {
    out["gradient"] = json::array();
    out["hessian"] = json::array();
    for (int i = 0; i < 4; ++i) {
      out["gradient"].push_back(p.gradient(i));
      json row = json::array();
      for (int j = 0; j < 4; ++j) row.push_back(p.hessian(i, j));
      out["hessian"].push_back(row);
    }
  }
  return out;
}

// The lap solver revision a map's points were solved by (provenance.solver) against this
// build's. A difference is information, not an error (engine/revision/lap_solver_revision.hpp).
std::string map_solver_revision(const json& prov) {
  return prov.contains("solver") && prov["solver"].is_string() ? prov["solver"].get<std::string>()
                                                               : kUnrecordedSolverRevision;
}

json solver_revision_json(const json& prov) {
  const auto built = map_solver_revision(prov);
  const std::string current(engine::lap_solver_revision());
  return {{"map", built}, {"this_build", current}, {"same", built == current}};
}

// "sha256:" and 16 hex digits, as map ids are shown; anything else (a name) in full.
std::string short_revision(const std::string& revision) {
  const std::string prefix = "sha256:";
  return revision.rfind(prefix, 0) == 0 ? revision.substr(0, prefix.size() + 16) : revision;
}

std::string solver_revision_text(const json& prov) {
  const auto built = map_solver_revision(prov);
  const std::string current(engine::lap_solver_revision());
  if (built == current)
    return "built by solver revision " + short_revision(built) + " (this build)";
  return "built by solver revision " + short_revision(built) +
         " (this build: " + short_revision(current) + ")";
}

}  // namespace

engine::MapPoint to_map_point(const storage::MapPointRecord& r) {
  engine::MapPoint p;
  p.fuel_j = r.fuel_j;
  p.battery_delta_j = r.battery_delta_j;
  p.mass_kg = r.mass_kg;
  p.battery_init_j = r.battery_init_j;
  p.nominal = r.dataset == "nominal";
  p.ok = is_answered(r.status) && r.lap_time_s.has_value();
  p.lower_bound = p.ok && r.status == kFarRisingBoundStatus;
  p.skipped = r.status == "skipped";
  p.lap_time_s = p.ok ? *r.lap_time_s : 0.0;
  p.has_gradient = p.is_lap() && r.dt_dfuel_s_per_j && r.dt_dbattery_s_per_j && r.dt_dmass_s_per_kg;
  if (p.has_gradient)
    p.gradient = {*r.dt_dfuel_s_per_j, *r.dt_dbattery_s_per_j, *r.dt_dmass_s_per_kg};
  return p;
}

std::optional<StoredMap> find_map(const std::string& id) {
  for (const auto& dir : map_dirs()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      // Cheap filter first: artifacts are named by id prefix or carry the id in provenance.
      auto m = load_if_map(e.path());
      if (m && m->id == id) return m;
    }
  }
  return std::nullopt;
}

std::vector<StoredMap> shipped_maps() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(map_dirs().front(), ec)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<StoredMap> out;
  for (const auto& f : files) {
    if (auto m = load_if_map(f)) out.push_back(std::move(*m));
  }
  return out;
}

StoredMap resolve_map(const std::string& file_or_id, const std::string& field) {
  if (file_or_id.find('/') != std::string::npos || fs::path(file_or_id).extension() == ".json") {
    auto m = load_if_map(file_or_id);
    if (!m) throw engine::InputError(field, "'" + file_or_id + "' is not a lap-time map file");
    return *m;
  }
  if (file_or_id.size() < 8) {
    throw engine::InputError(field, "a map id prefix needs at least 8 characters", ">= 8");
  }
  std::vector<StoredMap> found;
  for (const auto& dir : map_dirs()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      auto m = load_if_map(e.path());
      if (m && m->id.rfind(file_or_id, 0) == 0) found.push_back(std::move(*m));
    }
  }
  if (found.empty()) throw engine::InputError(field, "no stored map with id " + file_or_id);
  if (found.size() > 1 && found[0].id != found[1].id) {
    throw engine::InputError(field, "id prefix " + file_or_id + " matches several maps",
                             "a longer prefix");
  }
  return std::move(found.front());
}

StoredMap map_for_inputs(const MapInputs& inputs) {
  const auto resolved = resolve_map_inputs(inputs);
  if (auto m = find_map(resolved.id)) return *m;
  throw engine::InputError("map",
                           "no map is stored for track " + inputs.track + ", car " + inputs.car +
                               ", rules " + inputs.regulations + ", grid " + grid_of(inputs) +
                               ", variant " + inputs.variant + " (id " + resolved.id.substr(0, 16) +
                               "): build it with `pitwall map build`",
                           "");
}

std::vector<engine::MapPoint> read_map_points(const StoredMap& map) {
  const auto path = points_path(map.path);
  std::ifstream in(path);
  if (!in) throw engine::InputError("map", "cannot read the map's points file " + path.string());
  std::vector<engine::MapPoint> out;
  std::string line;
  std::getline(in, line);  // header
  std::size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();  // a last empty cell
    engine::MapPoint p;
    try {
      // 7 columns, or 10 with the sensitivities (empty where a point has none).
      if (cells.size() != 7 && cells.size() != 10) throw std::invalid_argument("columns");
      p.nominal = cells[0] == "nominal";
      p.fuel_j = std::stod(cells[1]);
      p.battery_delta_j = std::stod(cells[2]);
      p.mass_kg = std::stod(cells[3]);
      p.battery_init_j = std::stod(cells[4]);
      p.lap_time_s = std::stod(cells[5]);
      p.ok = cells[6] == "1" || cells[6] == "bound";
      p.lower_bound = cells[6] == "bound";
      if (cells.size() == 10 && !cells[7].empty() && !cells[8].empty() && !cells[9].empty()) {
        p.has_gradient = true;
        p.gradient = {std::stod(cells[7]), std::stod(cells[8]), std::stod(cells[9])};
      }
    } catch (const std::exception&) {
      throw engine::InputError(path.string() + ":" + std::to_string(number),
                               "malformed row (7 columns, or 10 with the sensitivities)");
    }
    out.push_back(p);
  }
  return out;
}

std::vector<engine::MapPoint> fit_points_of(const std::vector<storage::MapPointRecord>& records,
                                            std::size_t* inadmissible) {
  std::vector<engine::MapPoint> out;
  for (const auto& r : records) {
    if (r.status == "inadmissible") {
      if (inadmissible) ++*inadmissible;
      continue;
    }
    out.push_back(to_map_point(r));
  }
  return out;
}

Report fit_map(const MapFitRequest& request) {
  return fit_map(resolve_map_inputs(request.inputs), request);
}

Report fit_map(const ResolvedMapInputs& in, const MapFitRequest& request) {
  const auto started = std::chrono::steady_clock::now();
  const auto db_path = request.db_path.empty() ? default_build_db(in.id, Shard{}) : request.db_path;
  if (!fs::exists(db_path)) {
    throw engine::InputError("db", "no build database " + db_path + ": run `pitwall map build`");
  }
  storage::MapBuildStore store(db_path, in.id, in.inputs.dump());
  MapFitData data;
  data.points = fit_points_of(store.points(), &data.inadmissible);
  if (store.count() < in.grid.points.size()) {
    throw engine::InputError("db",
                             "the build is incomplete: " + std::to_string(store.count()) + " of " +
                                 std::to_string(in.grid.points.size()) +
                                 " points stored; run `pitwall map build` again to finish it",
                             "all grid points");
  }
  // The revision of the binary that started the build, which solved its points; not the
  // fitting binary's (docs/maps.md, "Shipped maps and staleness").
  data.solver_revision = recorded_solver_revision(store.inputs_json());
  data.started = started;
  return fit_map_points(in, data, request);
}

Report fit_map_points(const ResolvedMapInputs& in, const MapFitData& data,
                      const MapFitRequest& request) {
  const auto& names = in.request;
  const auto& points = data.points;
  std::size_t failed = 0, bounds = 0;
  for (const auto& p : points) {
    if (!p.ok) ++failed;
    if (p.lower_bound) ++bounds;
  }
  const std::size_t inadmissible = data.inadmissible;
  const engine::MapFitOptions options = build_fit_options();
  engine::RippleCheckOptions ro;
  ro.nominal_fuel_j = in.grid.nominal_fuel_j;
  const auto fit = in.grid.nominal_fuel_j > 0
                       ? engine::fit_lap_time_map(points, options, ro, kNominalFitAttempts)
                       : engine::fit_lap_time_map(points, options);

  json ripple = nullptr;
  if (fit.report.ripple) {
    const auto& rr = *fit.report.ripple;
    ripple = {{"lines_checked", rr.lines_checked},
              {"unexplained_minima", rr.unexplained},
              {"max_unexplained_depth_s", rr.max_unexplained_depth_s},
              {"ok", rr.ok()},
              {"nominal_fits", fit.report.nominal_attempts}};
  }
  // How T_nom bends in ΔE_b where races live (the ripple check's window), which the race
  // plan follows (engine/map/curvature.hpp).
  json curvature = nullptr;
  if (in.grid.nominal_fuel_j > 0) {
    engine::BatteryCurvatureOptions co;
    co.fuel_lo_j = ro.lo_fraction * in.grid.nominal_fuel_j;
    co.fuel_hi_j = ro.hi_fraction * in.grid.nominal_fuel_j;
    const auto c = engine::battery_curvature(fit.map, points, co);
    curvature = {{"lines", c.lines},
                 {"samples", c.samples},
                 {"negative", c.negative},
                 {"min_s_per_mj2", c.min_s_per_j2 * 1e12},
                 {"at",
                  {{"fuel_mj", c.fuel_j / 1e6},
                   {"battery_delta_mj", c.battery_delta_j / 1e6},
                   {"mass_kg", c.mass_kg}}}};
  }
  const auto& setup = in.inputs.at("setup");
  json provenance{
      {"map_id", in.id},
      {"inputs_hash", in.id},
      {"track", {{"name", names.track}, {"hash", content_hash(setup.at("track"))}}},
      {"car", {{"name", names.car}, {"hash", content_hash(setup.at("car"))}}},
      {"regulations",
       {{"name", names.regulations}, {"hash", content_hash(setup.at("regulations"))}}},
      {"grid", {{"name", in.grid.name}, {"hash", content_hash(in.grid.spec)}}},
      {"variant", names.variant},
      {"step_m", names.step_m},
      {"solver", data.solver_revision},
      {"solver_options_hash", content_hash(in.inputs.at("options"))},
      {"software", "pitwall " + std::string(kVersion)},
      {"data_points",
       {{"total", points.size()},
        {"failed", failed},
        {"lower_bounds", bounds},
        {"inadmissible", inadmissible},
        {"file", "points.csv beside this file"}}},
      {"ripple_check", ripple},
      {"battery_curvature", curvature},
      {"battery_correction", battery_correction_json(fit.report.battery)},
      // The map id names the build inputs (the data); the fit's options change the map as well.
      {"fit_options_hash", content_hash(fit_options_to_json(fit.map.fit_options))},
      {"fit_warnings", fit.report.warnings}};
  for (const auto& [key, value] : data.provenance.items()) provenance[key] = value;

  const fs::path dir = request.out_dir.empty() ? cache_dir() / "maps" : fs::path(request.out_dir);
  fs::create_directories(dir);
  const auto stem = request.name.empty() ? in.id.substr(0, 16) : request.name;
  const auto map_path = dir / (stem + ".json");
  {
    std::ofstream csv(points_path(map_path));
    // ok: 1 a solved lap, 0 a failed solve, "bound" a lower bound only (MapPoint::lower_bound).
    // dt_*: the lap solver's sensitivities (MapPoint::gradient), empty where a point has none.
    csv << "dataset,fuel_j,battery_delta_j,mass_kg,battery_init_j,lap_time_s,ok,"
           "dt_dfuel_s_per_j,dt_dbattery_s_per_j,dt_dmass_s_per_kg\n";
    char buf[320];
    for (const auto& p : points) {
      std::snprintf(buf, sizeof buf, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%s",
                    p.nominal ? "nominal" : "battery", p.fuel_j, p.battery_delta_j, p.mass_kg,
                    p.battery_init_j, p.lap_time_s, p.lower_bound ? "bound" : (p.ok ? "1" : "0"));
      csv << buf;
      if (p.has_gradient) {
        std::snprintf(buf, sizeof buf, ",%.17g,%.17g,%.17g\n", p.gradient(0), p.gradient(1),
                      p.gradient(2));
        csv << buf;
      } else {
        csv << ",,,\n";
      }
    }
    if (!csv) throw engine::InputError("out", "cannot write " + points_path(map_path).string());
  }
  {
    std::ofstream out(map_path);
    out << map_to_json(fit.map, provenance).dump(1) << "\n";
    if (!out) throw engine::InputError("out", "cannot write " + map_path.string());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - data.started).count();
  StoredMap stored;
  stored.document = MapDocument{fit.map, provenance};
  stored.path = map_path;
  stored.id = in.id;
  Report report = show_map(stored);
  report.document["fit_time_s"] = seconds;
  report.notes.push_back("wrote " + map_path.string() + " and " + points_path(map_path).string());
  for (const auto& w : fit.report.warnings) report.notes.push_back("fit warning: " + w);
  return report;
}

Report show_map(const StoredMap& m) {
  const auto& map = m.document.map;
  const auto& prov = m.document.provenance;
  Report r;
  r.document = {{"map_id", m.id},
                {"file", m.path.string()},
                {"metrics", metrics_json(map.metrics)},
                {"battery_correction", zeta_form_of(map)},
                {"ranges",
                 {{"fuel_mj", range_json(map.ranges.fuel_j, 1e6)},
                  {"battery_delta_mj", range_json(map.ranges.battery_delta_j, 1e6)},
                  {"mass_kg", range_json(map.ranges.mass_kg, 1.0)},
                  {"battery_init_mj", range_json(map.ranges.battery_init_j, 1e6)}}},
                {"points",
                 {{"nominal", map.counts.nominal_total},
                  {"battery", map.counts.battery_total},
                  {"excluded", map.counts.excluded},
                  {"far_rising", map.counts.nominal_far_rising}}},
                {"provenance", prov},
                {"solver_revision", solver_revision_json(prov)}};
  Table t{"map " + m.id.substr(0, 16), {"quantity", "value"}, {}};
  auto row = [&](const std::string& k, const json& v) { t.rows.push_back({k, v}); };
  row("track", prov.contains("track") ? prov["track"].value("name", "") : "");
  row("car", prov.contains("car") ? prov["car"].value("name", "") : "");
  row("regulations", prov.contains("regulations") ? prov["regulations"].value("name", "") : "");
  row("variant", prov.value("variant", ""));
  row("solver", solver_revision_text(prov));
  row("rmse_nominal_s", map.metrics.rmse_nominal_s);
  row("rmse_full_s", map.metrics.rmse_full_s);
  row("max_abs_nominal_s", map.metrics.max_abs_nominal_s);
  row("rmse_battery_s", map.metrics.rmse_battery_s);
  row("battery_correction", zeta_form_of(map));
  row("points_nominal", map.counts.nominal_total);
  row("points_battery", map.counts.battery_total);
  row("points_excluded", map.counts.excluded);
  // Held above their line's kink + cap, not fitted (docs/maps.md, "How far up the rising branch").
  row("points_far_rising", map.counts.nominal_far_rising);
  row("fuel_mj", fmt::format("{:.2f}", map.ranges.fuel_j.min / 1e6) + " .. " +
                     fmt::format("{:.2f}", map.ranges.fuel_j.max / 1e6));
  row("battery_delta_mj", fmt::format("{:.2f}", map.ranges.battery_delta_j.min / 1e6) + " .. " +
                              fmt::format("{:.2f}", map.ranges.battery_delta_j.max / 1e6));
  row("mass_kg", fmt::format("{:.1f}", map.ranges.mass_kg.min) + " .. " +
                     fmt::format("{:.1f}", map.ranges.mass_kg.max));
  row("battery_init_mj", fmt::format("{:.2f}", map.ranges.battery_init_j.min / 1e6) + " .. " +
                             fmt::format("{:.2f}", map.ranges.battery_init_j.max / 1e6));
  t.name = "map";
  r.tables.push_back(std::move(t));
  if (!r.document["solver_revision"]["same"].get<bool>()) {
    r.notes.push_back(
        "the map's points were solved by another lap solver revision than this build's: not an "
        "error (any edit of the solver's sources changes it); re-solving a sample of its points "
        "tells whether its lap times still hold (docs/maps.md, \"Shipped maps and staleness\")");
  }
  return r;
}

Report evaluate_map_points(const StoredMap& m, const MapEvalRequest& request) {
  Report r;
  json list = json::array();
  Table t{"map evaluation",
          {"fuel_mj", "battery_delta_mj", "mass_kg", "battery_init_mj", "lap_time_s", "nominal_s",
           "battery_correction_s", "in_range"},
          {}};
  for (const auto& p : request.points) {
    const auto e = engine::evaluate_map(m.document.map, p);
    json item{{"fuel_mj", p.fuel_j / 1e6},
              {"battery_delta_mj", p.battery_delta_j / 1e6},
              {"mass_kg", p.mass_kg},
              {"battery_init_mj", p.battery_init_j / 1e6},
              {"lap_time_s", e.lap_time_s},
              {"nominal_s", e.nominal.value},
              {"battery_correction_s", e.battery_correction_s},
              {"in_range", e.in_range},
              {"out_of_range", e.out_of_range}};
    if (request.derivatives) {
      item["inputs"] = {"fuel_j", "battery_delta_j", "mass_kg", "battery_init_j"};
      item["pieces"] = {{"total", piece_json(e.total, true)},
                        {"n1", piece_json(e.n1, true)},
                        {"n2", piece_json(e.n2, true)},
                        {"lower", piece_json(e.lower, true)},
                        {"upper", piece_json(e.upper, true)}};
    }
    list.push_back(item);
    t.rows.push_back({p.fuel_j / 1e6, p.battery_delta_j / 1e6, p.mass_kg, p.battery_init_j / 1e6,
                      e.lap_time_s, e.nominal.value, e.battery_correction_s, e.in_range});
  }
  r.document = {{"map_id", m.id}, {"points", list}};
  t.name = "evaluation";
  r.tables.push_back(std::move(t));
  for (const auto& item : list) {
    if (!item["in_range"].get<bool>()) {
      r.notes.push_back(
          "warning: some points are outside the map's data range (the map does "
          "not extrapolate reliably)");
      break;
    }
  }
  return r;
}

}  // namespace pitwall::api
