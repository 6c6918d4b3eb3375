// pitwall map ...: lap-time maps (paper §V). Flag parsing only; the work is in api/map_*.cpp,
// which the server's map jobs call too.
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "api/map_adaptive_build.hpp"
#include "api/map_build.hpp"
#include "api/map_plots.hpp"
#include "api/map_use_cases.hpp"
#include "api/progress_pacer.hpp"
#include "api/worker_pool.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "cli/self_exe.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

api::MapInputs map_inputs(const Args& args) {
  api::MapInputs in;
  in.fields = {"--track", "--car", "--regulations", "--grid", "--variant", "--step-m"};
  in.track = args.get_or("track", in.track);
  in.car = args.get_or("car", in.car);
  in.regulations = args.get_or("regulations", in.regulations);
  in.grid = args.get_or("grid", in.grid);
  in.variant = args.get_or("variant", in.variant);
  in.step_m = args.number_or("step-m", in.step_m);
  return in;
}

// Whether the input flags name the build (else `map merge` reads it from the shards).
bool names_inputs(const Args& args) {
  for (const auto* flag : {"track", "car", "regulations", "grid", "variant", "step-m"}) {
    if (args.has(flag)) return true;
  }
  return false;
}

// --shard K/N, or --shard-count N with the shard from an Indexed Job's JOB_COMPLETION_INDEX.
api::Shard shard_of(const Args& args) {
  if (args.has("shard") && args.has("shard-count")) {
    throw engine::InputError("--shard-count",
                             "give either --shard K/N or --shard-count N (the shard from "
                             "JOB_COMPLETION_INDEX), not both",
                             "one of --shard, --shard-count");
  }
  if (const auto shard = args.get("shard")) return api::parse_shard(*shard, "--shard");
  if (const auto count = args.whole("shard-count", api::kShardCountLimit)) {
    return api::shard_of_job_index(static_cast<std::size_t>(*count),
                                   std::getenv("JOB_COMPLETION_INDEX"));
  }
  return {};
}

// `map build --adaptive`: the points the adaptive loop chooses instead of a grid's
// (api/map_adaptive_build.hpp), resumable like a grid build, then fitted and validated.
int run_map_build_adaptive(const Args& args, std::ostream& out) {
  api::AdaptiveBuildRequest req;
  req.inputs = map_inputs(args);
  const auto& limits = engine::adaptive_options_limit_table();
  if (const auto target = args.number("target-rmse")) {
    const auto& limit = engine::limit_named(limits, "target_rmse_s");
    const engine::FieldNamer flag = [](const std::string&) {
      return engine::FieldName{"--target-rmse", "--target-rmse", 1.0};
    };
    if (auto problem = engine::limit_problem(limit, *target, flag, "target_rmse_s"))
      throw engine::InputError({*problem});
    req.target_rmse_s = *target;
  }
  if (const auto n = args.whole("max-solves", engine::limit_named(limits, "max_solves")))
    req.max_solves = *n;
  if (const auto jobs = args.whole("jobs", api::kWorkerCountLimit))
    req.jobs = static_cast<std::size_t>(*jobs);
  const auto validation = args.get_or("validation-grid", api::kDefaultValidationGrid);
  req.validation_grid = validation == "none" ? "" : validation;
  req.db_path = args.get_or("db", "");
  req.out_dir = args.get_or("out-dir", "");
  req.name = args.get_or("name", "");
  req.worker_command = {self_exe(), "worker"};
  std::signal(SIGINT, [](int) { g_interrupted = 1; });
  std::signal(SIGTERM, [](int) { g_interrupted = 1; });
  const bool tty = ::isatty(STDERR_FILENO);
  api::ProgressPacer pacer(tty ? 1.0 : 10.0);
  auto progress = [&](const api::AdaptiveBuildProgress& p) {
    if (!pacer.due(p.round_done)) return;
    char estimate[48] = "not yet fitted";
    if (p.estimate_s >= 0)
      std::snprintf(estimate, sizeof estimate, "estimated rmse %.4f s", p.estimate_s);
    std::fprintf(stderr,
                 "%smap build (adaptive): round %d, %zu/%d solves (%zu resumed, %zu more points "
                 "not solved), %zu failed, %.2f points/s, %s%s",
                 tty ? "\r" : "", p.round, p.solves - p.unsolved, req.max_solves, p.resumed,
                 p.unsolved, p.failed, p.points_per_s, estimate,
                 tty && !p.round_done ? "   " : "\n");
    std::fflush(stderr);
  };
  api::ProgressPacer validation_pacer(tty ? 1.0 : 10.0);
  auto validation_progress = [&](const api::MapBuildProgress& p) {
    const bool finished = p.stored + p.done == p.total;
    if (!validation_pacer.due(finished)) return;
    std::fprintf(stderr, "%svalidation grid: %zu/%zu points (%zu resumed), %zu failed, ETA %s%s",
                 tty ? "\r" : "", p.stored + p.done, p.total, p.stored, p.failed,
                 clock_text(p.eta_s).c_str(), tty && !finished ? "   " : "\n");
    std::fflush(stderr);
  };
  auto report = api::build_adaptive_map(req, progress, validation_progress,
                                        [] { return g_interrupted != 0; });
  if (g_interrupted) {
    report.notes.push_back(
        "interrupted: the points solved so far are stored; run the same command again to "
        "resume");
    print_report(report, output_options(args), out);
    return 130;
  }
  report.notes.insert(report.notes.begin(),
                      "adaptive build: " + report.document["solves_used"].dump() + " solves in " +
                          std::to_string(report.document["rounds"].get<int>()) + " rounds, " +
                          clock_text(report.document["wall_time_s"].get<double>()));
  print_report(report, output_options(args), out);
  return 0;
}

int run_map_build(const Args& args, std::ostream& out) {
  if (args.has("adaptive")) return run_map_build_adaptive(args, out);
  for (const auto* flag : {"target-rmse", "max-solves", "validation-grid"})
    if (args.has(flag))
      throw engine::InputError(std::string("--") + flag, "applies to adaptive builds only",
                               "with --adaptive");
  api::MapBuildRequest req;
  req.inputs = map_inputs(args);
  req.shard = shard_of(args);  // refused even when the map exists
  // A map is identified by its inputs: one that exists is returned without a single solve.
  if (!args.has("force")) {
    if (auto existing = api::find_map(api::resolve_map_inputs(req.inputs).id)) {
      auto report = api::show_map(*existing);
      report.notes.push_back("map already built: no solve needed (use --force to rebuild)");
      print_report(report, output_options(args), out);
      return 0;
    }
  }
  if (const auto jobs = args.whole("jobs", api::kWorkerCountLimit))
    req.jobs = static_cast<std::size_t>(*jobs);
  req.db_path = args.get_or("db", "");
  req.worker_command = {self_exe(), "worker"};
  // Ctrl-C stops the workers; every point finished so far is stored and the next run resumes.
  std::signal(SIGINT, [](int) { g_interrupted = 1; });
  std::signal(SIGTERM, [](int) { g_interrupted = 1; });
  const bool tty = ::isatty(STDERR_FILENO);
  api::ProgressPacer pacer(tty ? 1.0 : 10.0);  // a log file gets a line every 10 s
  auto progress = [&](const api::MapBuildProgress& p) {
    const bool finished = p.stored + p.done == p.total;
    if (!pacer.due(finished)) return;
    std::fprintf(stderr,
                 "%smap build: %zu/%zu points (%zu resumed), %zu failed, %.2f points/s, ETA %s%s",
                 tty ? "\r" : "", p.stored + p.done, p.total, p.stored, p.failed, p.points_per_s,
                 clock_text(p.eta_s).c_str(), tty && !finished ? "   " : "\n");
    std::fflush(stderr);
  };
  auto report = api::build_map_points(req, progress, [] { return g_interrupted != 0; });
  if (g_interrupted) {
    report.notes.push_back(
        "interrupted: the points solved so far are stored; run the same "
        "command again to resume");
    print_report(report, output_options(args), out);
    return 130;
  }
  const bool complete = report.document.value("complete", false);
  if (!complete || args.has("no-fit") || req.shard.n > 1) {
    if (req.shard.n > 1)
      report.notes.push_back("shard done: merge shards with `pitwall map merge`");
    print_report(report, output_options(args), out);
    return 0;
  }
  api::MapFitRequest fit;
  fit.inputs = req.inputs;
  fit.db_path = report.document.value("database", "");
  fit.out_dir = args.get_or("out-dir", "");
  fit.name = args.get_or("name", "");
  auto fitted = api::fit_map(fit);
  fitted.document["build"] = report.document;
  fitted.notes.insert(fitted.notes.begin(),
                      "built " + report.document["points_solved"].dump() + " points in " +
                          clock_text(report.document["wall_time_s"].get<double>()));
  print_report(fitted, output_options(args), out);
  return 0;
}

int run_map_fit(const Args& args, std::ostream& out) {
  api::MapFitRequest req;
  req.inputs = map_inputs(args);
  req.db_path = args.get_or("db", "");
  req.out_dir = args.get_or("out-dir", "");
  req.name = args.get_or("name", "");
  print_report(api::fit_map(req), output_options(args), out);
  return 0;
}

int run_map_merge(const Args& args, std::ostream& out) {
  api::MapMergeRequest req;
  req.shards = args.positionals();
  if (names_inputs(args)) req.inputs = map_inputs(args);
  req.db_path = args.get_or("db", "");
  req.require_complete = !args.has("no-fit");
  auto merged = api::merge_map_shards(req);
  if (args.has("no-fit")) {
    print_report(merged.report, output_options(args), out);
    return 0;
  }
  api::MapFitRequest fit;
  fit.db_path = merged.db_path;
  fit.out_dir = args.get_or("out-dir", "");
  fit.name = args.get_or("name", "");
  auto fitted = api::fit_map(merged.inputs, fit);
  fitted.document["merge"] = merged.report.document;
  fitted.notes.insert(fitted.notes.begin(), "merged " + merged.report.document["shards"].dump() +
                                                " shards (" +
                                                merged.report.document["points_added"].dump() +
                                                " points added) into " + merged.db_path);
  print_report(fitted, output_options(args), out);
  return 0;
}

api::StoredMap selected_map(const Args& args) {
  if (const auto m = args.get("map")) return api::resolve_map(*m, "--map");
  return api::map_for_inputs(map_inputs(args));
}

int run_map_show(const Args& args, std::ostream& out) {
  print_report(api::show_map(selected_map(args)), output_options(args), out);
  return 0;
}

int run_map_eval(const Args& args, std::ostream& out) {
  const auto map = selected_map(args);
  api::MapEvalRequest req;
  const auto& ranges = map.document.map.ranges;
  engine::MapInput p;
  // Defaults: the middle of the map's data range, so `map eval` alone shows a typical lap.
  p.fuel_j = args.number_or("fuel-mj", (ranges.fuel_j.min + ranges.fuel_j.max) / 2e6) * 1e6;
  p.battery_delta_j = args.number_or("battery-mj", 0.0) * 1e6;
  p.mass_kg = args.number_or("mass-kg", (ranges.mass_kg.min + ranges.mass_kg.max) / 2);
  p.battery_init_j = args.number_or("battery-init-mj", 2.0) * 1e6;
  req.points.push_back(p);
  req.derivatives = args.has("derivatives");
  print_report(api::evaluate_map_points(map, req), output_options(args), out);
  return 0;
}

int run_map_plot(const Args& args, std::ostream& out) {
  const auto map = selected_map(args);
  api::MapPlotRequest req;
  if (const auto m = args.number("mass-kg")) req.options.mass_kg = *m;
  if (const auto b = args.number("battery-mj")) req.options.battery_delta_j = *b * 1e6;
  if (const auto n = args.whole("samples", api::kMapPlotSamplesLimit)) req.options.samples = *n;
  req.out_dir = args.get_or("out-dir", "");
  print_report(api::plot_map(map, req), output_options(args), out);
  return 0;
}

std::vector<FlagSpec> input_flags() {
  return {
      {"track", "NAME|FILE", "built-in track or track / racing-line file", "bahrain"},
      {"car", "NAME|FILE", "built-in car or car JSON file", "f1-2021"},
      {"regulations", "NAME|FILE", "built-in regulation set or JSON file", "f1-2014-2021"},
      {"grid", "NAME|FILE",
       "built-in grid (data/grids: default, paper, pit, f1-2026, f1-2026-pit, validation) or grid "
       "file",
       "the regulations' map_grids: default and pit (in-/out-laps) for f1-2014-2021, f1-2026 and "
       "f1-2026-pit for f1-2026"},
      {"variant", "nominal|in-lap|out-lap|overtake",
       "lap variant (overtake: a lap with Overtake, 2026)", "nominal"},
      {"step-m", "DS", "discretisation step along the line, m", "5"},
  };
}

}  // namespace

std::vector<Command> map_commands() {
  auto build_flags = input_flags();
  build_flags.push_back({"jobs", "N", "worker processes", "one per CPU the process may use"});
  build_flags.push_back(
      {"shard", "K/N", "solve only every N-th chain of the grid, from the K-th", "1/1"});
  build_flags.push_back({"shard-count", "N",
                         "N shards, this one JOB_COMPLETION_INDEX + 1 (a Kubernetes Indexed "
                         "Job's pod; not with --shard)",
                         ""});
  build_flags.push_back({"db", "FILE", "build database (resumed if it exists)",
                         "$PITWALL_CACHE_DIR/builds/<map id>.db"});
  build_flags.push_back({"no-fit", "", "only solve the points; fit later with `map fit`", ""});
  build_flags.push_back({"force", "", "rebuild even if the map exists", ""});
  build_flags.push_back(
      {"out-dir", "DIR", "where to write the fitted map", "$PITWALL_CACHE_DIR/maps"});
  build_flags.push_back({"name", "STEM", "file name of the fitted map", "the map id"});
  build_flags.push_back({"adaptive", "",
                         "solve the points an adaptive loop chooses (where fits disagree) in "
                         "the grid's box, not the grid's",
                         ""});
  build_flags.push_back({"target-rmse", "S",
                         "adaptive: stop once the estimated held-out rmse is at most S seconds",
                         "0.03"});
  build_flags.push_back({"max-solves", "N", "adaptive: solve at most N points", "420"});
  build_flags.push_back({"validation-grid", "NAME|FILE|none",
                         "adaptive: grid both the adaptive and the grid map are measured on",
                         "validation"});
  auto fit_flags = input_flags();
  fit_flags.push_back({"db", "FILE", "build database", "$PITWALL_CACHE_DIR/builds/<map id>.db"});
  fit_flags.push_back(
      {"out-dir", "DIR", "where to write the fitted map", "$PITWALL_CACHE_DIR/maps"});
  fit_flags.push_back({"name", "STEM", "file name of the fitted map", "the map id"});
  auto merge_flags = input_flags();
  for (auto& f : merge_flags) f.default_value = "the shards' recorded inputs";
  merge_flags.push_back(
      {"db", "FILE", "database to merge into", "$PITWALL_CACHE_DIR/builds/<map id>.db"});
  merge_flags.push_back({"no-fit", "", "only merge; fit later with `map fit` or `map merge`", ""});
  merge_flags.push_back(
      {"out-dir", "DIR", "where to write the fitted map", "$PITWALL_CACHE_DIR/maps"});
  merge_flags.push_back({"name", "STEM", "file name of the fitted map", "the map id"});
  auto show_flags = input_flags();
  show_flags.push_back({"map", "FILE|ID", "a map file or id (instead of the inputs)", ""});
  auto eval_flags = show_flags;
  eval_flags.push_back({"fuel-mj", "E", "fuel allocation ΔE_f, MJ", "middle of the map's range"});
  eval_flags.push_back({"battery-mj", "E", "battery allocation ΔE_b, MJ (+ charges)", "0"});
  eval_flags.push_back({"mass-kg", "M", "car mass, kg", "middle of the map's range"});
  eval_flags.push_back({"battery-init-mj", "E", "battery energy at the lap's start, MJ", "2"});
  eval_flags.push_back({"derivatives", "", "also report gradient and Hessian of every piece", ""});
  auto plot_flags = show_flags;
  plot_flags.push_back({"out-dir", "DIR", "where to write the SVG files", "."});
  plot_flags.push_back(
      {"mass-kg", "M", "car mass of Figs. 7-8, kg", "the data's mass nearest the middle"});
  plot_flags.push_back({"battery-mj", "E", "ΔE_b of Figs. 8-9, MJ (+ charges)", "0"});
  plot_flags.push_back({"samples", "N", "points per fitted line", "161"});
  return {
      Command{{"map build",
               "solve the lap problem over a grid in worker processes (resumable), then fit",
               "pitwall map build [--track T] [--car C] [--grid G] [--variant V] [--jobs N] "
               "[--shard K/N | --shard-count N] [--db FILE] | [--adaptive --target-rmse S "
               "--max-solves N [--validation-grid G|none]]",
               build_flags, 0},
              run_map_build},
      Command{{"map fit", "fit the map (eqs. 56-62) to a finished build's points",
               "pitwall map fit [--track T] [--car C] [--grid G] [--variant V] [--db FILE]",
               fit_flags, 0},
              run_map_fit},
      Command{{"map merge",
               "merge the shard databases of one build (their inputs from their records), then fit",
               "pitwall map merge SHARD.db|DIR... [--db FILE] [--no-fit] [--out-dir DIR] "
               "[--name STEM]",
               merge_flags, 1000},
              run_map_merge},
      Command{{"map show", "a map's metrics, ranges and provenance",
               "pitwall map show [--track T] [--car C] [--grid G] [--variant V] | --map FILE|ID",
               show_flags, 0},
              run_map_show},
      Command{{"map eval", "evaluate a map: lap time, pieces, optionally derivatives",
               "pitwall map eval [--map FILE|ID | inputs] [--fuel-mj E] [--battery-mj E] "
               "[--mass-kg M] [--battery-init-mj E] [--derivatives]",
               eval_flags, 0},
              run_map_eval},
      Command{{"map plot", "SVG cross-sections of a map with its data (the paper's Figs. 7-10)",
               "pitwall map plot [--map FILE|ID | inputs] [--out-dir DIR] [--mass-kg M] "
               "[--battery-mj E]",
               plot_flags, 0},
              run_map_plot},
  };
}

}  // namespace pitwall::cli
