#include "api/lap_resolve.hpp"

#include <fmt/format.h>
#include <cmath>
#include <utility>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "api/request_limits.hpp"
#include "api/track_io.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/track_sampling.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kMjPerJ = 1e-6;
constexpr double kKwPerW = 1e-3;

void append(std::vector<FieldProblem> from, std::vector<FieldProblem>& to) {
  for (auto& p : from) to.push_back(std::move(p));
}

engine::LapVariant parse_variant(const std::string& name, const std::string& field) {
  engine::LapVariant v;
  if (name == "nominal") return v;
  if (name == "bounds") {
    v.battery_path_bounds = true;
    return v;
  }
  std::string base = name;
  const std::string suffix = "-bounds";
  if (base.size() > suffix.size() &&
      base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    v.battery_path_bounds = true;
    base.resize(base.size() - suffix.size());
  }
  if (base == "in-lap") {
    v.pit = engine::PitVariant::kInLap;
  } else if (base == "out-lap") {
    v.pit = engine::PitVariant::kOutLap;
  } else {
    throw InputError(field, "unknown variant '" + name + "'",
                     "nominal | bounds | in-lap | out-lap | in-lap-bounds | out-lap-bounds");
  }
  return v;
}

json parameters_json(const engine::LapProblem& p, const json& sources) {
  return {{"fuel_mj", p.model.fuel_energy ? json(p.fuel_j * kMjPerJ) : json(kFreeFuel)},
          {"battery_mj", p.battery_delta_j * kMjPerJ},
          {"mass_kg", p.mass_kg},
          {"battery_init_mj", p.battery_init_j * kMjPerJ},
          {"overtake", p.overtake},
          {"sources", sources}};
}

}  // namespace

LapInputFiles load_inputs(const LapRequest& req) {
  std::vector<FieldProblem> problems;
  if (req.track.empty())
    problems.push_back({req.fields.track, "is required", "a track name or file"});
  if (req.method != "qss" && req.method != "nlp") {
    problems.push_back({req.fields.method, "unknown method '" + req.method + "'", "nlp | qss"});
  }
  append(engine::TrackSampling{req.step_m}.problems(member_namer(req.fields.step_m, "step_m")),
         problems);
  if (req.laps) {
    const auto& laps = engine::limit_named(engine::race_setup_limit_table(), "laps");
    if (auto p =
            engine::limit_problem(laps, *req.laps, member_namer(req.fields.laps, "laps"), "laps"))
      problems.push_back(std::move(*p));
  }
  if (req.time_limit_s) {
    append(engine::SolveBudget{*req.time_limit_s}.problems(
               member_namer(req.fields.time_limit_s, "time_limit_s")),
           problems);
  }
  if (req.method == "qss") {
    // The QSS lap has full power and unlimited energy: energy parameters do not apply.
    auto nlp_only = [&](bool given, const std::string& field) {
      if (given) problems.push_back({field, "applies to the nlp method only", "--method nlp"});
    };
    nlp_only(req.fuel_mj.has_value() || req.fuel_free, req.fields.fuel_mj);
    nlp_only(req.battery_mj.has_value(), req.fields.battery_mj);
    nlp_only(req.battery_init_mj.has_value(), req.fields.battery_init_mj);
    nlp_only(req.variant != "nominal", req.fields.variant);
    nlp_only(req.compare.has_value(), req.fields.compare_fuel_mj);
    nlp_only(!req.plot_file.empty(), req.fields.plot);
    nlp_only(req.time_limit_s.has_value(), req.fields.time_limit_s);
    nlp_only(req.overtake, req.fields.overtake);
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  LapInputFiles in;
  if (req.car_inline) {
    in.car = *req.car_inline;
    in.car_source = req.fields.car;
  } else {
    const auto path = car_file(req.car, req.fields.car);
    in.car_source = path.string();
    in.car = car_from_json(read_json_file(path, req.fields.car), in.car_source);
  }
  if (req.regulations_inline) {
    in.rules = *req.regulations_inline;
    in.rules_source = req.fields.regulations;
  } else {
    const auto path = regulations_file(req.regulations, req.fields.regulations);
    in.rules_source = path.string();
    in.rules = regulations_from_json(read_json_file(path, req.fields.regulations), in.rules_source);
  }
  check_car_against_regulations(in.car, in.car_source, in.rules, in.rules_source);
  if (req.overtake && in.rules.mgu_k_overtake_taper.empty()) {
    // The engine refuses it too, naming the rules' field; here it is the request's member.
    throw InputError(req.fields.overtake,
                     "asks for a lap with Overtake, but regulations '" + in.rules.name + "' (" +
                         in.rules_source +
                         ") have no Overtake curve (mgu_k.overtake_taper, "
                         "2026 C5.2.8(ii))",
                     "regulations with mgu_k.overtake_taper (f1-2026), or no Overtake");
  }
  return in;
}

void check_lap_mass(const engine::Car& car, double mass_kg, const std::string& field,
                    std::vector<FieldProblem>& problems) {
  const Range mass{car.mass_car_kg, car.mass_car_kg + car.fuel_tank_capacity_kg, false, false};
  if (!(std::isfinite(mass_kg) && mass.contains(mass_kg))) {
    problems.push_back({field,
                        "is " + fmt::format("{:.6g}", mass_kg) + " kg; car '" + car.name +
                            "' weighs " + fmt::format("{:.6g}", car.mass_car_kg) +
                            " kg empty and holds " +
                            fmt::format("{:.6g}", car.fuel_tank_capacity_kg) + " kg of fuel",
                        mass.text("mass_kg")});
  }
}

std::string race_fuel_text(const NominalLap& nom) {
  return fmt::format("{:.6g}", nom.race_fuel_kg) + " kg (" +
         engine::race_fuel_source_name(nom.race_fuel_source) + ")";
}

ResolvedLap resolve_lap(const LapRequest& req) {
  const LapInputFiles in = load_inputs(req);
  if (req.method != "nlp")
    throw InputError(req.fields.method, "resolve_lap needs the nlp method", "nlp");
  const engine::LapVariant variant = parse_variant(req.variant, req.fields.variant);
  engine::Track track = resolve_track(req.track, req.step_m, req.fields.track);
  if (variant.pit != engine::PitVariant::kNone && !track.has_pit_lane()) {
    throw InputError(req.fields.variant,
                     "track '" + track.name + "' has no pit lane for the " + req.variant,
                     "nominal | bounds on this track");
  }

  // The race laps: requested, else the track's (track data, api/track_io.hpp).
  std::optional<int> laps = req.laps;
  if (!laps && track.race_laps > 0) laps = track.race_laps;
  ResolvedLap out;
  out.nominal = nominal_lap(in.car, in.rules, laps.value_or(0));
  const NominalLap& nom = out.nominal;
  const bool fuel_needed = !req.fuel_mj && !req.fuel_free;
  if (fuel_needed && !laps) {
    throw InputError(
        req.fields.laps,
        "track '" + track.name +
            "' has no known race laps, so the nominal fuel "
            "allocation is unknown: give the race laps or the fuel allocation (" +
            req.fields.fuel_mj + ")",
        engine::limit_text(engine::limit_named(engine::race_setup_limit_table(), "laps"), "laps"));
  }

  // One lap's parameters: requested, else `base` (nominal, or the main lap for a compare lap).
  // The fuel allocation is a lap input (engine/lap/lap_limits.hpp); the battery energies and
  // the mass are bounded by this car and these rules, within the lap inputs' wider rows.
  std::vector<FieldProblem> problems;
  const double window_mj = in.rules.battery_window_j * kMjPerJ;
  auto set_parameters = [&](engine::LapProblem& p, const LapParameters& given,
                            const engine::LapProblem* base, const std::string& base_name,
                            const std::string& f_fuel, const std::string& f_batt,
                            const std::string& f_mass, const std::string& f_init) {
    json sources;
    auto pick = [&](const std::optional<double>& v, double fallback, double scale,
                    const char* key) {
      sources[key] = v ? "requested" : base_name;
      return v ? *v * scale : fallback;
    };
    p.fuel_j = pick(given.fuel_mj, base ? base->fuel_j : nom.fuel_j, 1e6, "fuel_mj");
    // The free-fuel lap drops (36); a lap given no fuel takes its base's mode (a compare lap
    // the main lap's, free or fixed), a lap given a number has (36).
    p.model.fuel_energy =
        given.fuel_mj || (!given.fuel_free && (base == nullptr || base->model.fuel_energy));
    if (given.fuel_free) sources["fuel_mj"] = "requested";
    if (!p.model.fuel_energy) p.fuel_j = 0.0;
    p.battery_delta_j = pick(given.battery_mj, base ? base->battery_delta_j : nom.battery_delta_j,
                             1e6, "battery_mj");
    p.mass_kg = pick(given.mass_kg, base ? base->mass_kg : nom.mass_kg, 1.0, "mass_kg");
    p.battery_init_j = pick(given.battery_init_mj, base ? base->battery_init_j : nom.battery_init_j,
                            1e6, "battery_init_mj");
    if (p.model.fuel_energy) {
      engine::LapInputs fuel;
      fuel.fuel_j = p.fuel_j;
      append(fuel.problems(member_namer(f_fuel, "fuel_mj", kMjPerJ)), problems);
    }
    const Range batt{-window_mj, window_mj, false, false};
    if (!(std::isfinite(p.battery_delta_j) && batt.contains(p.battery_delta_j * kMjPerJ)))
      problems.push_back({f_batt,
                          "is " + fmt::format("{:.6g}", p.battery_delta_j * kMjPerJ) +
                              " MJ; the store's window is " + fmt::format("{:.6g}", window_mj) +
                              " MJ",
                          batt.text("battery_mj")});
    check_lap_mass(in.car, p.mass_kg, f_mass, problems);
    const Range init{0.0, window_mj, false, false};
    if (!f_init.empty() &&
        !(std::isfinite(p.battery_init_j) && init.contains(p.battery_init_j * kMjPerJ)))
      problems.push_back({f_init, "is " + fmt::format("{:.6g}", p.battery_init_j * kMjPerJ) + " MJ",
                          init.text("battery_init_mj")});
    return sources;
  };

  engine::LapProblem& p = out.problem;
  p.track = std::move(track);
  p.car = in.car;
  p.rules = in.rules;
  p.variant = variant;
  p.overtake = req.overtake;
  const json sources = set_parameters(
      p,
      LapParameters{req.fuel_mj, req.battery_mj, req.mass_kg, req.battery_init_mj, req.fuel_free},
      nullptr, "nominal", req.fields.fuel_mj, req.fields.battery_mj, req.fields.mass_kg,
      req.fields.battery_init_mj);
  out.parameters = parameters_json(p, sources);
  if (req.compare) {
    engine::LapProblem c = p;
    LapParameters given = *req.compare;
    given.battery_init_mj.reset();  // the compare lap starts where the main lap does
    const json cs = set_parameters(c, given, &p, "lap", req.fields.compare_fuel_mj,
                                   req.fields.compare_battery_mj, req.fields.compare_mass_kg, "");
    out.compare_parameters = parameters_json(c, cs);
    out.compare = std::move(c);
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  if (req.time_limit_s) out.options.max_cpu_time_s = *req.time_limit_s;
  if (fuel_needed) {
    out.notes.push_back("fuel allocation " + fmt::format("{:.3f}", p.fuel_j * kMjPerJ) +
                        " MJ = " + race_fuel_text(nom) + " x " +
                        fmt::format("{:.6g}", in.car.h_lhv_j_per_kg * kMjPerJ) + " MJ/kg / " +
                        std::to_string(nom.race_laps) + " laps");
  }
  if (!p.model.fuel_energy || (out.compare && !out.compare->model.fuel_energy)) {
    // The free-fuel lap (docs/lap-solver.md, "The free-fuel lap").
    const double p_f_max_w = engine::fuel_power_max_w(in.rules, in.car.h_lhv_j_per_kg);
    out.notes.push_back(
        std::string(p.model.fuel_energy ? "compare lap: " : "") +
        "fuel free: the fuel allocation (36) E_f(S) = Delta E_f is dropped and only the fuel-flow "
        "limit (27) P_f <= " +
        fmt::format("{:.1f}", p_f_max_w * kKwPerW) +
        " kW binds; energy.fuel_mj is the fuel the lap burns, and dT/dDelta E_f does not apply "
        "(null: there is no allocation to change)");
  }
  if (!req.mass_kg) {
    out.notes.push_back("mass " + fmt::format("{:.6g}", p.mass_kg) + " kg = car " +
                        fmt::format("{:.6g}", in.car.mass_car_kg) + " kg + half of " +
                        race_fuel_text(nom));
  }
  if (!req.battery_mj || !req.battery_init_mj) {
    out.notes.push_back(
        "battery allocation " + fmt::format("{:.6g}", p.battery_delta_j * kMjPerJ) +
        " MJ, initial battery energy " + fmt::format("{:.6g}", p.battery_init_j * kMjPerJ) + " MJ" +
        (req.battery_mj && !req.battery_init_mj ? " (nominal)" : "") +
        (variant.battery_path_bounds ? "" : " (bounds off: E_b,init only shifts E_b)"));
  }
  return out;
}

}  // namespace pitwall::api
