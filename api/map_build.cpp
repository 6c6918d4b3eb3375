#include "api/map_build.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include "api/car_io.hpp"
#include "api/content_hash.hpp"
#include "api/cpu_budget.hpp"
#include "api/data_dir.hpp"
#include "api/lap_json.hpp"
#include "api/map_chains.hpp"
#include "api/rising_branch_stop.hpp"
#include "api/service_requests.hpp"
#include "api/track_io.hpp"
#include "api/worker_pool.hpp"
#include "api/worker_protocol.hpp"
#include "engine/revision/lap_solver_revision.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

// The hashed inputs' "solver" entry: part of every map id since the first maps, and so fixed. It
// is not the solver's revision, which is engine::lap_solver_revision(), computed from the
// sources and recorded beside the inputs (build_record) and in a map's provenance, not in its
// id: any edit of those sources would change every id and orphan every stored build and map.
// Whether a stored map's lap times still hold is decided by re-solving its points
// (tests/engine/map/shipped_map_resolve_test.cpp, docs/maps.md "Shipped maps and staleness").
// Change this only with maps rebuilt, when a change of the lap problem's answers is to make every
// stored build and map unusable.
constexpr const char* kMapIdSolverKey = "lap-nlp-1";

engine::PitVariant pit_variant(const std::string& name, const std::string& field) {
  if (name == "nominal" || name == "overtake") return engine::PitVariant::kNone;
  if (name == "in-lap") return engine::PitVariant::kInLap;
  if (name == "out-lap") return engine::PitVariant::kOutLap;
  throw engine::InputError(field,
                           "must be nominal, in-lap, out-lap or overtake, not '" + name + "'",
                           "nominal | in-lap | out-lap | overtake");
}

}  // namespace

storage::MapPointRecord record_of(const GridPoint& p) {
  storage::MapPointRecord r;
  r.index = p.index;
  r.dataset = p.battery_bounds ? "battery" : "nominal";
  r.fuel_j = p.fuel_j;
  r.battery_delta_j = p.battery_delta_j;
  r.mass_kg = p.mass_kg;
  r.battery_init_j = p.battery_init_j;
  return r;
}

bool is_answered(const std::string& status) {
  return status == "optimal" || status == "acceptable" || status == kFarRisingBoundStatus;
}

Shard parse_shard(const std::string& text, const std::string& field) {
  const auto slash = text.find('/');
  Shard s;
  try {
    std::size_t used = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    s.k = std::stoul(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("k");
    s.n = std::stoul(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("n");
  } catch (const std::exception&) {
    throw engine::InputError(field, "must be k/n, e.g. 2/4, not '" + text + "'", "1 <= k <= n");
  }
  if (s.k < 1 || s.k > s.n || s.n > 10000) {
    throw engine::InputError(field, "shard " + text + " does not exist", "1 <= k <= n <= 10000");
  }
  return s;
}

Shard shard_of_job_index(std::size_t count, const char* index) {
  const std::string field = "JOB_COMPLETION_INDEX";
  const std::string limit = "0 <= JOB_COMPLETION_INDEX < " + std::to_string(count) +
                            " (--shard-count; the Job's completions)";
  if (index == nullptr || *index == '\0') {
    throw engine::InputError(field,
                             "is not set: --shard-count takes the shard from an Indexed Job's "
                             "JOB_COMPLETION_INDEX (else give --shard K/N)",
                             limit);
  }
  const std::string text(index);
  std::size_t value = 0;
  try {
    if (text.find_first_not_of("0123456789") != std::string::npos) throw std::invalid_argument("");
    value = std::stoul(text);
  } catch (const std::exception&) {
    throw engine::InputError(field, "must be a whole number, not '" + text + "'", limit);
  }
  if (value >= count) {
    throw engine::InputError(
        field, "is " + text + ", beyond the " + std::to_string(count) + " shards of --shard-count",
        limit);
  }
  return Shard{value + 1, count};
}

std::string default_grid_of(const std::string& variant, const std::string& regulations,
                            const std::string& regulations_field, const std::string& track) {
  const MapGridNames grids = map_grids_of(regulations, regulations_field);
  // In-laps and out-laps are one or two laps of a race: the range, not the density. An Overtake
  // lap differs from a normal one by tenths at most (only above the taper's 290 km/h and where
  // the recharge cap binds), less than a sparse grid's fit error: the normal laps' grid.
  const std::string grid = variant == "in-lap" || variant == "out-lap" ? grids.pit : grids.nominal;
  // A track whose laps burn other fuel than the grid's (race fuel over more or fewer laps) has
  // its own version of the grid, dense where its races lie: data/grids/<track>-<grid>.json.
  if (is_plain_name(track) && is_plain_name(track + "-" + grid)) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(data_dir() / "grids" / (track + "-" + grid + ".json"), ec))
      return track + "-" + grid;
  }
  return grid;
}

std::string grid_of(const MapInputs& inputs) {
  return inputs.grid.empty() ? default_grid_of(inputs.variant, inputs.regulations,
                                               inputs.fields.regulations, inputs.track)
                             : inputs.grid;
}

ResolvedMapInputs resolve_map_inputs(const MapInputs& in) {
  ResolvedMapInputs r;
  const MapInputFields& f = in.fields;
  if (!(in.step_m >= 0.5 && in.step_m <= 50.0)) {
    throw engine::InputError(f.step_m, "is out of range", "0.5 <= step_m <= 50");
  }
  const auto pit = pit_variant(in.variant, f.variant);
  r.setup.track = resolve_track(in.track, in.step_m, f.track);
  r.setup.car = resolve_car(in.car, f.car);
  r.setup.rules = resolve_regulations(in.regulations, f.regulations);
  check_car_against_regulations(r.setup.car, in.car, r.setup.rules, in.regulations);
  r.setup.variant.pit = pit;
  // An Overtake lap (2026 C5.2.8(ii), C5.2.10): the Overtake curve and the recharge bonus.
  r.setup.overtake = in.variant == "overtake";
  if (r.setup.overtake && r.setup.rules.mgu_k_overtake_taper.empty()) {
    throw engine::InputError(
        f.variant,
        "an overtake map needs rules with an Overtake curve; " + in.regulations + " has none",
        "rules with mgu_k.overtake_taper (f1-2026)");
  }
  if (pit != engine::PitVariant::kNone && !r.setup.track.has_pit_lane()) {
    throw engine::InputError(f.variant, "track '" + in.track + "' has no pit lane",
                             "a track with pit_entry_m and pit_exit_m");
  }
  r.grid = resolve_grid(grid_of(in), f.grid);
  // A map point's budget: points converge in 20-60 iterations, those past the kink of Fig. 8 in
  // 80-250 (per run; a line stops once fuel costs more than full-power time,
  // api/rising_branch_stop.hpp). The iteration budget binds, not the clock, so that which points
  // converge does not depend on how busy the machine is; the clock is a safety net.
  r.options.max_iterations = 250;
  r.options.max_cpu_time_s = 60.0;
  r.inputs = {{"format", "pitwall-map-inputs/1"},
              {"setup", lap_setup_to_json(r.setup)},
              {"grid", r.grid.spec},
              {"variant", in.variant},
              {"step_m", in.step_m},
              {"options", to_json(r.options)},
              {"solver", kMapIdSolverKey}};
  r.id = content_hash(r.inputs);
  r.solver_revision = std::string(engine::lap_solver_revision());
  r.request = in;
  return r;
}

nlohmann::json build_record(const ResolvedMapInputs& inputs) {
  auto record = inputs.inputs;
  record["solver_revision"] = inputs.solver_revision;
  const auto& in = inputs.request;
  record["request"] = {
      {"track", in.track}, {"car", in.car},         {"regulations", in.regulations},
      {"grid", in.grid},   {"variant", in.variant}, {"step_m", in.step_m}};
  return record;
}

ResolvedMapInputs recorded_map_inputs(const std::string& db_path, const std::string& field) {
  const auto record = storage::MapBuildStore::read_record(db_path);
  if (!record) {
    throw engine::InputError(field, db_path + " is not a map build database",
                             "a database written by `pitwall map build`");
  }
  auto doc = json::parse(record->inputs_json, nullptr, false);
  if (!doc.is_object() || !doc.contains("request")) {
    throw engine::InputError(
        field,
        db_path +
            " records no request (written before build databases recorded theirs): name "
            "its build with the flags it was built with (--track, --car, --regulations, "
            "--grid, --variant, --step-m)",
        "a build database with a recorded request");
  }
  ResolvedMapInputs r;
  try {
    r.request = map_inputs_from_json(doc.at("request"), db_path + ": request");
    r.solver_revision = recorded_solver_revision(record->inputs_json);
    doc.erase("request");
    doc.erase("solver_revision");
    r.inputs = std::move(doc);
    r.id = content_hash(r.inputs);
    if (r.id != record->inputs_hash) throw std::invalid_argument("hash");
    r.setup = lap_setup_from_json(r.inputs.at("setup"), db_path + ": setup");
    r.grid = grid_from_json(r.inputs.at("grid"), db_path + ": grid");
    r.options = lap_options_from_json(r.inputs.at("options"), db_path + ": options");
  } catch (const engine::InputError&) {
    throw;
  } catch (const std::exception&) {
    throw engine::InputError(field,
                             db_path + " records inputs that do not hash to its build's id " +
                                 record->inputs_hash + ": the file is damaged",
                             "a database written by `pitwall map build`");
  }
  return r;
}

std::string recorded_solver_revision(const std::string& build_record_json) {
  const auto record = json::parse(build_record_json, nullptr, false);
  if (record.is_object() && record.contains("solver_revision") &&
      record["solver_revision"].is_string()) {
    return record["solver_revision"].get<std::string>();
  }
  return kUnrecordedSolverRevision;
}

engine::MapFitOptions build_fit_options() {
  return {};  // the engine's defaults (engine/map/map_fit_options.hpp, docs/maps.md)
}

std::string default_build_db(const std::string& id, const Shard& shard) {
  auto dir = cache_dir() / "builds";
  std::filesystem::create_directories(dir);
  std::string name = id.substr(0, 16);
  if (shard.n > 1) name += ".shard-" + std::to_string(shard.k) + "-of-" + std::to_string(shard.n);
  return (dir / (name + ".db")).string();
}

std::size_t merge_build_shard(const ResolvedMapInputs& inputs, const std::string& into,
                              const std::string& shard_path) {
  storage::MapBuildStore store(into, inputs.id, build_record(inputs).dump());
  try {
    return store.merge_from(shard_path);
  } catch (const storage::StorageError& e) {
    throw engine::InputError(shard_path, e.what());
  }
}

namespace {

// The shard databases a merge names: files as given, a folder's <id>.shard-K-of-N.db files in
// name order. `shards` maps each to its K/N when its name tells.
std::vector<std::string> shard_files(const std::vector<std::string>& given,
                                     std::map<std::string, Shard>& shards) {
  static const std::regex shard_name(R"(.*\.shard-([0-9]+)-of-([0-9]+)\.db)");
  std::vector<std::string> files;
  for (const auto& g : given) {
    std::error_code ec;
    if (!std::filesystem::is_directory(g, ec)) {
      files.push_back(g);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::directory_iterator(g, ec)) {
      if (e.is_regular_file() && std::regex_match(e.path().filename().string(), shard_name))
        found.push_back(e.path().string());
    }
    if (found.empty()) {
      throw engine::InputError("shards", "folder " + g + " holds no shard database",
                               "files named <map id>.shard-K-of-N.db");
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  for (const auto& f : files) {
    std::smatch m;
    const auto name = std::filesystem::path(f).filename().string();
    if (std::regex_match(name, m, shard_name)) {
      try {
        shards[f] = parse_shard(m[1].str() + "/" + m[2].str(), f);
      } catch (const engine::InputError&) {
        // A name that only looks like a shard's: its points still merge.
      }
    }
  }
  return files;
}

}  // namespace

MapMerge merge_map_shards(const MapMergeRequest& request) {
  if (request.shards.empty()) {
    throw engine::InputError("shards", "no shard database given",
                             "shard databases or folders of them");
  }
  std::map<std::string, Shard> names;
  const auto files = shard_files(request.shards, names);
  MapMerge out;
  out.inputs = request.inputs ? resolve_map_inputs(*request.inputs)
                              : recorded_map_inputs(files.front(), "shards");
  // The revision that solved the points, not this binary's, is the merged build's.
  if (const auto first = storage::MapBuildStore::read_record(files.front())) {
    if (const auto solved_by = recorded_solver_revision(first->inputs_json);
        solved_by != kUnrecordedSolverRevision)
      out.inputs.solver_revision = solved_by;
  }
  // Every shard of this build, checked before anything is written.
  for (const auto& f : files) {
    const auto record = storage::MapBuildStore::read_record(f);
    if (!record) {
      throw engine::InputError("shards", f + " is not a map build database",
                               "databases written by `pitwall map build --shard`");
    }
    if (record->inputs_hash != out.inputs.id) {
      throw engine::InputError(
          "shards",
          f + " is a shard of map build " + record->inputs_hash.substr(0, 16) + ", not of " +
              out.inputs.id.substr(0, 16) +
              (request.inputs ? std::string(" (the build the input flags name)")
                              : " (the build of " + files.front() + ")") +
              ": merge the shards of one build at a time",
          "shards of one build");
    }
  }
  out.db_path =
      request.db_path.empty() ? default_build_db(out.inputs.id, Shard{}) : request.db_path;
  Report& report = out.report;
  report.tables.push_back({"merge", {"shard", "points_added"}, {}});
  std::size_t added = 0;
  for (const auto& f : files) {
    std::error_code ec;
    if (std::filesystem::equivalent(f, out.db_path, ec)) continue;  // merging into itself
    const auto n = merge_build_shard(out.inputs, out.db_path, f);
    added += n;
    report.tables.back().rows.push_back({f, n});
  }
  storage::MapBuildStore store(out.db_path, out.inputs.id, build_record(out.inputs).dump());
  const auto stored = store.stored_indices();
  const auto total = out.inputs.grid.points.size();
  out.complete = stored.size() >= total;
  // The shards that lack points, when the files' names tell how many shards the build has.
  std::set<std::size_t> counts;
  for (const auto& [file, shard] : names) counts.insert(shard.n);
  json lacking = json::array();
  if (!out.complete && counts.size() == 1) {
    const auto n = *counts.begin();
    std::set<std::size_t> ks;
    for (const auto& chain : out.inputs.grid.chains) {
      for (const auto i : chain.points) {
        if (!stored.count(out.inputs.grid.points[i].index)) {
          ks.insert(chain.index % n + 1);
          break;
        }
      }
    }
    for (const auto k : ks) lacking.push_back(std::to_string(k) + "/" + std::to_string(n));
  }
  report.document = {{"map_id", out.inputs.id},        {"database", out.db_path},
                     {"shards", files.size()},         {"points_added", added},
                     {"points_stored", stored.size()}, {"points_total", total},
                     {"complete", out.complete},       {"shards_lacking_points", lacking}};
  if (!out.complete && request.require_complete) {
    std::string which;
    for (const auto& k : lacking) which += (which.empty() ? "" : ", ") + k.get<std::string>();
    throw engine::InputError(
        "shards",
        "the merged build has " + std::to_string(stored.size()) + " of " + std::to_string(total) +
            " points" +
            (which.empty() ? std::string() : ": shards " + which + " are missing or unfinished") +
            "; run their `pitwall map build` to the end and merge again",
        "all grid points");
  }
  return out;
}

void solve_point_chains(std::vector<std::vector<GridPoint>> pending, const PointChainRun& run,
                        storage::MapBuildStore& store,
                        const std::function<void(const storage::MapPointRecord&)>& on_stored,
                        const std::function<bool()>& cancelled) {
  WorkerPoolOptions pool_options;
  pool_options.argv = run.worker_command;
  pool_options.task_timeout = run.chain_timeout;
  // Rounds: a chain whose worker died or failed is resumed after the point it was on, which is
  // stored as failed with the reason, so one point that crashes the solver cannot stall a build.
  while (!pending.empty() && !cancelled()) {
    pool_options.workers =
        std::min<std::size_t>(std::max<std::size_t>(run.jobs, 1), pending.size());
    WorkerPool pool(pool_options);
    std::vector<std::string> tasks;
    for (const auto& chain : pending)
      tasks.push_back(lap_chain_task(run.setup, run.options, chain, run.policy).dump());
    std::vector<std::size_t> finished(pending.size(), 0);  // points answered per chain
    std::map<std::size_t, std::string> broken;             // chain -> why it ended early
    pool.run(
        tasks,
        [&](const WorkerLine& line) {
          const auto msg = json::parse(line.json);
          const auto type = msg.at("type").get<std::string>();
          if (type == "point") {
            auto r = record_of(pending[line.task][finished[line.task]]);
            if (msg.at("index").get<std::int64_t>() != r.index) {
              broken[line.task] = "worker answered point " + msg.at("index").dump() +
                                  " instead of " + std::to_string(r.index);
              return;
            }
            r.status = msg.at("status").get<std::string>();
            r.reason = msg.at("reason").get<std::string>();
            if (!msg.at("lap_time_s").is_null()) r.lap_time_s = msg.at("lap_time_s").get<double>();
            for (auto [key, field] :
                 {std::pair{"dt_dfuel_s_per_j", &storage::MapPointRecord::dt_dfuel_s_per_j},
                  std::pair{"dt_dbattery_s_per_j", &storage::MapPointRecord::dt_dbattery_s_per_j},
                  std::pair{"dt_dmass_s_per_kg", &storage::MapPointRecord::dt_dmass_s_per_kg}}) {
              if (const auto it = msg.find(key); it != msg.end() && it->is_number())
                r.*field = it->get<double>();
            }
            r.iterations = msg.at("iterations").get<std::int64_t>();
            r.solve_time_s = msg.at("solve_time_s").get<double>();
            store.put(r);
            ++finished[line.task];
            on_stored(r);
          } else if (type == "error") {
            broken[line.task] = msg.value("message", std::string("worker error"));
          }
        },
        [&](const WorkerFailure& f) { broken[f.task] = f.reason; }, cancelled);
    std::vector<std::vector<GridPoint>> next;
    for (const auto& [chain, reason] : broken) {
      auto& points = pending[chain];
      if (finished[chain] >= points.size()) continue;
      auto r = record_of(points[finished[chain]]);
      r.status = "worker_failure";
      r.reason = reason;
      store.put(r);
      on_stored(r);
      std::vector<GridPoint> rest(points.begin() + static_cast<long>(finished[chain]) + 1,
                                  points.end());
      if (!rest.empty()) next.push_back(std::move(rest));
    }
    pending = std::move(next);
  }
}

Report build_map_points(const MapBuildRequest& request,
                        const std::function<void(const MapBuildProgress&)>& progress,
                        const std::function<bool()>& cancelled) {
  if (request.worker_command.empty()) {
    throw std::invalid_argument("build_map_points: no worker command");
  }
  const auto started = std::chrono::steady_clock::now();
  const auto in = resolve_map_inputs(request.inputs);
  const auto db_path =
      request.db_path.empty() ? default_build_db(in.id, request.shard) : request.db_path;
  storage::MapBuildStore store(db_path, in.id, build_record(in).dump());
  const auto setup_json = lap_setup_to_json(in.setup);
  const double window_j = in.setup.rules.battery_window_j;

  // This shard's chains, and within them the points not stored yet.
  const auto stored = store.stored_indices();
  MapBuildProgress prog;
  std::vector<std::vector<GridPoint>> pending;  // per chain, in line order
  std::size_t inadmissible = 0;
  for (const auto& chain : in.grid.chains) {
    if (chain.index % request.shard.n != request.shard.k - 1) continue;
    std::vector<GridPoint> unsolved;
    for (const auto i : chain.points) {
      const auto& p = in.grid.points[i];
      ++prog.total;
      if (stored.count(p.index)) {
        ++prog.stored;
        continue;
      }
      // With path bounds, a lap must start and end inside the window (10)-(11): such points
      // are inadmissible by definition and stored as such without a solve.
      if (inadmissible_battery_point(p, window_j)) {
        auto r = record_of(p);
        r.status = "inadmissible";
        r.reason = "E_b,init + ΔE_b outside the battery window [0, " +
                   std::to_string(window_j / 1e6) + " MJ] (eqs. 10-11)";
        store.put(r);
        ++prog.stored;
        ++inadmissible;
        continue;
      }
      unsolved.push_back(p);
    }
    if (!unsolved.empty()) pending.push_back(std::move(unsolved));
  }
  for (const auto& r : store.points()) {
    if (!is_answered(r.status) && r.status != "inadmissible") ++prog.failed;
  }

  const auto run_started = std::chrono::steady_clock::now();
  auto report_progress = [&] {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run_started).count();
    prog.points_per_s = elapsed > 0 ? static_cast<double>(prog.done) / elapsed : 0.0;
    const auto left = prog.total - prog.stored - prog.done;
    prog.eta_s = prog.points_per_s > 0 ? static_cast<double>(left) / prog.points_per_s : 0.0;
    progress(prog);
  };
  report_progress();

  PointChainRun run;
  run.setup = setup_json;
  run.options = in.options;
  run.policy = {.nominal_answers_inactive_bounds = true, .stop_after_rising_failure = true};
  run.jobs = request.jobs ? request.jobs : available_cpus();
  run.worker_command = request.worker_command;
  run.chain_timeout = request.chain_timeout;
  solve_point_chains(
      std::move(pending), run, store,
      [&](const storage::MapPointRecord& r) {
        ++prog.done;
        if (!is_answered(r.status)) ++prog.failed;
        report_progress();
      },
      cancelled);
  report_progress();

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  Report report;
  report.document = {
      {"map_id", in.id},
      {"database", db_path},
      {"grid", in.grid.name},
      {"variant", request.inputs.variant},
      {"shard", std::to_string(request.shard.k) + "/" + std::to_string(request.shard.n)},
      {"points_total", prog.total},
      {"points_stored_before", prog.stored - inadmissible},
      {"points_inadmissible", inadmissible},
      {"points_solved", prog.done},
      {"points_failed", prog.failed},
      {"complete", prog.stored + prog.done == prog.total},
      {"cancelled", cancelled()},
      {"wall_time_s", wall_s},
      {"points_per_s", prog.points_per_s}};
  Table t{"map build", {"quantity", "value"}, {}};
  for (const auto& key : {"map_id", "database", "grid", "variant", "shard", "points_total",
                          "points_stored_before", "points_inadmissible", "points_solved",
                          "points_failed", "complete", "wall_time_s", "points_per_s"}) {
    t.rows.push_back({key, report.document[key]});
  }
  t.name = "build";
  report.tables.push_back(std::move(t));
  return report;
}

}  // namespace pitwall::api
