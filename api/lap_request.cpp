#include "api/lap_request.hpp"

#include <cmath>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/error.hpp"
#include "engine/model/track_sampling.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

namespace {
constexpr double kMjPerJ = 1e-6;
}  // namespace

LapRequest lap_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a lap request)");
  LapRequest req;
  req.fields.track = top.field("track");
  req.fields.car = top.field("car");
  req.fields.regulations = top.field("regulations");
  req.fields.method = top.field("method");
  req.fields.step_m = top.field("step_m");
  req.fields.mass_kg = top.field("mass_kg");
  req.fields.fuel_mj = top.field("fuel_mj");
  req.fields.battery_mj = top.field("battery_mj");
  req.fields.battery_init_mj = top.field("battery_init_mj");
  req.fields.variant = top.field("variant");
  req.fields.laps = top.field("laps");
  req.fields.time_limit_s = top.field("time_limit_s");
  req.fields.compare_fuel_mj = top.field("compare/fuel_mj");
  req.fields.compare_battery_mj = top.field("compare/battery_mj");
  req.fields.compare_mass_kg = top.field("compare/mass_kg");
  req.fields.overtake = top.field("overtake");
  req.track = top.text("track");
  // A name, a file, or the whole document inline.
  auto named_or_inline = [&](const std::string& key, std::string& name, auto parse) {
    const json* m = top.member(key);
    if (m == nullptr) return;
    if (m->is_string() && !m->get<std::string>().empty()) {
      name = m->get<std::string>();
    } else if (m->is_object()) {
      try {
        parse(*m, top.field(key));
      } catch (const InputError& e) {
        problems.insert(problems.end(), e.problems().begin(), e.problems().end());
      }
    } else {
      top.problem(key, "must be a name or a JSON object", "a non-empty string or an object");
    }
  };
  named_or_inline("car", req.car, [&](const json& doc, const std::string& where) {
    req.car_inline = car_from_json(doc, where);
  });
  named_or_inline("regulations", req.regulations, [&](const json& doc, const std::string& where) {
    req.regulations_inline = regulations_from_json(doc, where);
  });
  if (auto m = top.optional_text("method")) req.method = *m;
  // The ranges are the engine's: the track sampling's, a lap's inputs' (engine/lap/lap_limits.hpp),
  // the race's laps and a solve's budget. Null means "the default", as absent.
  FieldPaths paths;
  if (auto s = top.optional_engine_number(
          "step_m", engine::limit_named(engine::track_sampling_limit_table(), "step_m"), "step_m",
          paths))
    req.step_m = *s;
  const auto& inputs = engine::lap_inputs_limit_table();
  // A lap's parameters from `f`, its engine fields named `prefix` + the lap input's name.
  auto parameters = [&](JsonFields& f, const std::string& prefix, LapParameters& lp,
                        bool with_init) {
    auto read = [&](const char* key, const char* field, double scale) {
      return f.optional_engine_number(key, engine::limit_named(inputs, field), prefix + field,
                                      paths, scale, true);
    };
    // A fuel allocation in MJ, or "free" for the free-fuel lap (only the flow limit (27)).
    const engine::FieldLimit& fuel = engine::limit_named(inputs, "fuel_j");
    const json* m = f.member("fuel_mj");
    if (m != nullptr && m->is_string()) {
      if (m->get<std::string>() == kFreeFuel)
        lp.fuel_free = true;
      else
        f.problem("fuel_mj", "is \"" + m->get<std::string>() + "\"",
                  engine::limit_text(fuel, "fuel_mj", kMjPerJ) + ", or \"free\"");
    } else if (m != nullptr && !m->is_null() && !m->is_number()) {
      f.problem("fuel_mj", "must be a number or \"free\", not " + std::string(m->type_name()),
                engine::limit_text(fuel, "fuel_mj", kMjPerJ) + ", or \"free\"");
    } else {
      lp.fuel_mj = read("fuel_mj", "fuel_j", kMjPerJ);
    }
    lp.battery_mj = read("battery_mj", "battery_delta_j", kMjPerJ);
    lp.mass_kg = read("mass_kg", "mass_kg", 1.0);
    if (with_init) lp.battery_init_mj = read("battery_init_mj", "battery_init_j", kMjPerJ);
  };
  LapParameters main;
  parameters(top, "", main, true);
  req.fuel_mj = main.fuel_mj;
  req.fuel_free = main.fuel_free;
  req.battery_mj = main.battery_mj;
  req.mass_kg = main.mass_kg;
  req.battery_init_mj = main.battery_init_mj;
  if (auto v = top.optional_text("variant")) req.variant = *v;
  if (auto l = top.optional_engine_whole(
          "laps", engine::limit_named(engine::race_setup_limit_table(), "laps"), "laps", paths,
          true))
    req.laps = *l;
  req.time_limit_s = top.optional_engine_number(
      "time_limit_s", engine::limit_named(engine::solve_budget_limit_table(), "time_limit_s"),
      "time_limit_s", paths, 1.0, true);
  if (const json* c = top.member("compare"); c != nullptr && !c->is_null()) {
    JsonFields cf = top.object("compare");
    if (cf.valid()) {
      LapParameters cp;
      parameters(cf, "compare.", cp, false);
      cf.finish();
      req.compare = cp;
    }
  }
  // Only the members given are checked.
  const engine::FieldNamer namer = paths.bound_namer();
  const auto si = [](const std::optional<double>& mj) -> std::optional<double> {
    if (mj) return *mj * 1e6;
    return std::nullopt;
  };
  for (auto& p : engine::TrackSampling{req.step_m}.problems(namer)) problems.push_back(p);
  for (auto& p :
       engine::LapInputs{si(req.fuel_mj), si(req.battery_mj), req.mass_kg, si(req.battery_init_mj)}
           .problems(namer))
    problems.push_back(p);
  if (req.compare) {
    const engine::FieldNamer compare = [&](const std::string& field) {
      return namer("compare." + field);
    };
    const auto& c = *req.compare;
    for (auto& p :
         engine::LapInputs{si(c.fuel_mj), si(c.battery_mj), c.mass_kg, std::nullopt}.problems(
             compare))
      problems.push_back(p);
  }
  engine::RaceSetup race;
  race.laps = req.laps.value_or(0);
  for (auto& p : race.problems(namer)) problems.push_back(p);
  if (req.time_limit_s) {
    for (auto& p : engine::SolveBudget{*req.time_limit_s}.problems(namer)) problems.push_back(p);
  }
  if (auto t = top.optional_boolean("trajectory_table")) req.trajectory_table = *t;
  if (auto o = top.optional_boolean("overtake")) req.overtake = *o;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return req;
}

}  // namespace pitwall::api
