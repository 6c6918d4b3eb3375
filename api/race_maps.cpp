#include "api/race_maps.hpp"

#include <filesystem>

#include "api/car_io.hpp"
#include "api/content_hash.hpp"
#include "api/lap_json.hpp"
#include "api/race_setup.hpp"
#include "api/track_io.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using engine::LapKind;
using nlohmann::json;

const char* kind_label(LapKind kind) {
  switch (kind) {
    case LapKind::kInLap:
      return "in-lap";
    case LapKind::kOutLap:
      return "out-lap";
    case LapKind::kSafetyCar:
      return "safety-car";
    case LapKind::kOvertake:
      return "Overtake";
    case LapKind::kNormal:
      break;
  }
  return "normal";
}

const RaceMapRef& ref_of(const RaceMapRefs& refs, LapKind kind) {
  switch (kind) {
    case LapKind::kInLap:
      return refs.in_lap;
    case LapKind::kOutLap:
      return refs.out_lap;
    case LapKind::kSafetyCar:
      return refs.safety_car;
    case LapKind::kOvertake:
      return refs.overtake;
    case LapKind::kNormal:
      break;
  }
  return refs.normal;
}

// The hashes a map's provenance must carry for the request's documents. The track is sampled
// at the map's own step, as the map build sampled it.
struct Expected {
  std::string track_hash, car_hash, rules_hash;
};

std::string short_hash(const std::string& h) {
  return h.substr(0, 12);
}

std::string build_hint(const RaceBase& base, LapKind kind) {
  std::string cmd = "pitwall map build --track " + base.track;
  if (base.car != "f1-2021") cmd += " --car " + base.car;
  if (base.regulations != "f1-2014-2021") cmd += " --regulations " + base.regulations;
  if (!base.grid.empty()) cmd += " --grid " + base.grid;
  if (kind != LapKind::kNormal) cmd += std::string(" --variant ") + map_variant_of(kind);
  return cmd;
}

}  // namespace

const char* map_variant_of(LapKind kind) {
  switch (kind) {
    case LapKind::kInLap:
      return "in-lap";
    case LapKind::kOutLap:
      return "out-lap";
    case LapKind::kSafetyCar:
      return "safety-car";
    case LapKind::kOvertake:
      return "overtake";
    case LapKind::kNormal:
      break;
  }
  return "nominal";
}

const std::string& map_field_of(const RaceFields& f, LapKind kind) {
  switch (kind) {
    case LapKind::kInLap:
      return f.in_lap_map;
    case LapKind::kOutLap:
      return f.out_lap_map;
    case LapKind::kSafetyCar:
      return f.safety_car_map;
    case LapKind::kOvertake:
      return f.overtake_map;
    case LapKind::kNormal:
      break;
  }
  return f.map;
}

void check_provenance(const StoredMap& m, LapKind kind, const RaceBase& base,
                      const engine::Car& car, const engine::Regulations& rules,
                      std::map<double, std::string>& track_hashes, std::vector<FieldProblem>& out) {
  const std::string& field = map_field_of(base.fields, kind);
  const json& prov = m.document.provenance;
  const std::string where = m.path.empty() ? std::string("the map") : "map " + m.path.string();
  if (!prov.is_object() || prov.empty()) {
    out.push_back({field,
                   where + " records no provenance (track, car, rules, variant), so it cannot be "
                           "checked against the request",
                   "a map made by `pitwall map build`"});
    return;
  }
  double step_m = base.step_m;
  if (prov.contains("step_m") && prov["step_m"].is_number()) step_m = prov["step_m"].get<double>();
  if (!track_hashes.count(step_m)) {
    // The track as a map build records it (lap_setup_to_json: with the active-aero zones
    // exactly where they change the lap).
    engine::LapProblem setup;
    setup.track = resolve_track(base.track, step_m, base.fields.track);
    setup.car = car;
    setup.rules = rules;
    track_hashes[step_m] = content_hash(lap_setup_to_json(setup).at("track"));
  }
  const Expected want{track_hashes[step_m], content_hash(to_json(car)),
                      content_hash(to_json(rules))};
  auto check = [&](const char* key, const std::string& what, const std::string& requested,
                   const std::string& hash) {
    const json* block = prov.contains(key) && prov[key].is_object() ? &prov[key] : nullptr;
    if (block == nullptr || !block->contains("hash") || !(*block)["hash"].is_string()) {
      out.push_back(
          {field,
           where + " does not record which " + what +
               " it was built for, so it cannot be checked against the request",
           "a map made by `pitwall map build` (provenance " + std::string(key) + ".hash)"});
      return;
    }
    const std::string name = block->value("name", std::string("?"));
    const std::string got = (*block)["hash"].get<std::string>();
    if (got == hash) return;
    if (name == requested) {
      out.push_back({field,
                     where + " was built for " + what + " '" + name + "' as it was then (" +
                         short_hash(got) + "); the " + what + " has changed since (" +
                         short_hash(hash) + "): rebuild the map",
                     "a map of the current " + what + " '" + requested + "'"});
    } else {
      out.push_back({field,
                     where + " was built for " + what + " '" + name + "' (" + short_hash(got) +
                         "), not for the requested '" + requested + "' (" + short_hash(hash) + ")",
                     "a map of " + what + " '" + requested + "'"});
    }
  };
  check("track", "track", base.track, want.track_hash);
  check("car", "car", base.car, want.car_hash);
  check("regulations", "regulations", base.regulations, want.rules_hash);
  const std::string variant = prov.value("variant", std::string());
  if (variant != map_variant_of(kind)) {
    out.push_back({field,
                   where + " is a map of variant '" +
                       (variant.empty() ? std::string("?") : variant) + "', but it is used for " +
                       kind_label(kind) + " laps",
                   std::string("a map of variant ") + map_variant_of(kind)});
  }
}

StoredMap find_race_map(const RaceBase& base, LapKind kind, const std::string& why,
                        std::string& how) {
  const RaceMapRef& ref = ref_of(base.maps, kind);
  const std::string& field = map_field_of(base.fields, kind);
  if (ref.loaded) {
    how = "loaded";
    return *ref.loaded;
  }
  if (!ref.file_or_id.empty()) {
    how = ref.file_or_id.find('/') != std::string::npos ||
                  std::filesystem::path(ref.file_or_id).extension() == ".json"
              ? "file"
              : "id";
    return resolve_map(ref.file_or_id, field);
  }
  const std::string needed = why.empty() ? std::string() : " (needed for " + why + ")";
  if (kind == LapKind::kSafetyCar) {
    throw InputError(field,
                     "no safety-car map was given" + needed +
                         "; the map build has no safety-car variant, so name a map file or id",
                     "a map for every lap kind used");
  }
  if (kind == LapKind::kOvertake &&
      resolve_regulations(base.regulations, base.fields.regulations).mgu_k_overtake_taper.empty()) {
    throw InputError(field,
                     "Overtake laps" + needed + " need rules with an Overtake curve; " +
                         base.regulations + " has none",
                     "rules with mgu_k.overtake_taper (f1-2026)");
  }
  MapInputs in;
  in.track = base.track;
  in.car = base.car;
  in.regulations = base.regulations;
  in.grid = base.grid;
  in.variant = map_variant_of(kind);
  in.step_m = base.step_m;
  // The race's own fields: a track, car or grid that is not found is the request's, not a map's.
  in.fields = {base.fields.track, base.fields.car,    base.fields.regulations,
               base.fields.grid,  std::string(field), base.fields.step_m};
  const auto resolved = resolve_map_inputs(in);
  if (auto m = find_map(resolved.id)) {
    how = "inputs";
    return *m;
  }
  throw InputError(field,
                   std::string("no ") + kind_label(kind) + " map is stored for track " +
                       base.track + ", car " + base.car + ", rules " + base.regulations +
                       ", grid " + grid_of(in) + " (map id " + resolved.id.substr(0, 16) + ")" +
                       needed + ": build it with `" + build_hint(base, kind) +
                       "`, or name a map file or id",
                   "a map for every lap kind used");
}

json race_map_provenance(const MapInputs& inputs) {
  const auto in = resolve_map_inputs(inputs);
  const auto& setup = in.inputs.at("setup");
  return {{"map_id", in.id},
          {"inputs_hash", in.id},
          {"track", {{"name", inputs.track}, {"hash", content_hash(setup.at("track"))}}},
          {"car", {{"name", inputs.car}, {"hash", content_hash(setup.at("car"))}}},
          {"regulations",
           {{"name", inputs.regulations}, {"hash", content_hash(setup.at("regulations"))}}},
          {"grid", {{"name", in.grid.name}, {"hash", content_hash(in.grid.spec)}}},
          {"variant", inputs.variant},
          {"step_m", inputs.step_m}};
}

}  // namespace pitwall::api
