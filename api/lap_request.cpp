#include <cmath>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "api/lap_use_case.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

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
  if (auto s = top.optional_number("step_m", Range::closed(kStepMinM, kStepMaxM))) req.step_m = *s;
  // Optional numbers; null means "the default".
  auto nullable = [](JsonFields& f, const std::string& key,
                     const Range& range) -> std::optional<double> {
    const json* m = f.member(key);
    if (m == nullptr || m->is_null()) return std::nullopt;
    return f.optional_number(key, range);
  };
  req.mass_kg = nullable(top, "mass_kg", Range::positive(5000.0));
  // A fuel allocation in MJ, or "free" for the free-fuel lap (only the flow limit (27) binds).
  const Range fuel_range{0.0, kFuelMaxMj, true, false};
  auto fuel = [&](JsonFields& f, std::optional<double>& mj, bool& free) {
    const json* m = f.member("fuel_mj");
    if (m != nullptr && m->is_string()) {
      if (m->get<std::string>() == kFreeFuel)
        free = true;
      else
        f.problem("fuel_mj", "is \"" + m->get<std::string>() + "\"",
                  fuel_range.text("fuel_mj") + ", or \"free\"");
      return;
    }
    if (m != nullptr && !m->is_null() && !m->is_number()) {
      f.problem("fuel_mj", "must be a number or \"free\", not " + std::string(m->type_name()),
                fuel_range.text("fuel_mj") + ", or \"free\"");
      return;
    }
    mj = nullable(f, "fuel_mj", fuel_range);
  };
  fuel(top, req.fuel_mj, req.fuel_free);
  req.battery_mj = nullable(top, "battery_mj", Range::closed(-100.0, 100.0));
  req.battery_init_mj = nullable(top, "battery_init_mj", Range::closed(0.0, 100.0));
  if (auto v = top.optional_text("variant")) req.variant = *v;
  if (auto l = nullable(top, "laps", Range::closed(1.0, kLapsMax))) {
    if (std::floor(*l) != *l) {
      top.problem("laps", "must be a whole number", "1 <= laps <= " + std::to_string(kLapsMax));
    } else {
      req.laps = static_cast<int>(*l);
    }
  }
  req.time_limit_s = nullable(top, "time_limit_s", {0.0, kTimeLimitMaxS, true, false});
  if (const json* c = top.member("compare"); c != nullptr && !c->is_null()) {
    JsonFields cf = top.object("compare");
    if (cf.valid()) {
      LapParameters cp;
      fuel(cf, cp.fuel_mj, cp.fuel_free);
      cp.battery_mj = nullable(cf, "battery_mj", Range::closed(-100.0, 100.0));
      cp.mass_kg = nullable(cf, "mass_kg", Range::positive(5000.0));
      cf.finish();
      req.compare = cp;
    }
  }
  if (auto t = top.optional_boolean("trajectory_table")) req.trajectory_table = *t;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return req;
}

}  // namespace pitwall::api
