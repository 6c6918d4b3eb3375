// `pitwall track import|show|derive`: flags -> api track use cases -> print_report.
#include "api/track_use_cases.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

const FlagSpec kStep{"step-m", "M", "sample step along the line (metres)", "5"};
const FlagSpec kPitEntry{"pit-entry-m", "M",
                         "s where the pit lane leaves the line (with --pit-exit-m)", ""};
const FlagSpec kPitExit{"pit-exit-m", "M", "s where the pit lane rejoins the line", ""};
const FlagSpec kName{"name", "NAME", "track name", "the file's stem"};
const FlagSpec kMedian{"median-m", "M", "curvature median filter half-width (metres, 0: off)", "0"};
const FlagSpec kSigma{"sigma-m", "M", "curvature Gaussian filter sigma (metres, 0: off)", "7.5"};

std::string positional(const Args& args, const std::string& what) {
  if (args.positionals().empty()) {
    throw engine::InputError(what, "is missing", "see --help");
  }
  return args.positionals().front();
}

double non_negative(const Args& args, const std::string& flag, double fallback) {
  const double v = args.number_or(flag, fallback);
  if (v < 0.0) throw engine::InputError("--" + flag, "must not be negative", ">= 0");
  return v;
}

void read_pits(const Args& args, double& entry, double& exit) {
  if (args.has("pit-entry-m") != args.has("pit-exit-m")) {
    throw engine::InputError(args.has("pit-entry-m") ? "--pit-exit-m" : "--pit-entry-m",
                             "is missing", "--pit-entry-m and --pit-exit-m together");
  }
  if (args.has("pit-entry-m")) {
    entry = non_negative(args, "pit-entry-m", -1.0);
    exit = non_negative(args, "pit-exit-m", -1.0);
  }
}

engine::track::CurvatureOptions read_curvature(const Args& args) {
  engine::track::CurvatureOptions c;
  c.median_half_width_m = non_negative(args, "median-m", c.median_half_width_m);
  c.gaussian_sigma_m = non_negative(args, "sigma-m", c.gaussian_sigma_m);
  return c;
}

int run_import(const Args& args, std::ostream& out) {
  api::TrackImportRequest q;
  q.path = positional(args, "FILE");
  q.name = args.get_or("name", "");
  q.step_m = args.number_or("step-m", q.step_m);
  read_pits(args, q.pit_entry_m, q.pit_exit_m);
  q.curvature = read_curvature(args);
  q.out_csv = args.get_or("out", "");
  print_report(api::import_track(q), output_options(args), out);
  return 0;
}

int run_show(const Args& args, std::ostream& out) {
  api::TrackShowRequest q;
  q.track = positional(args, "TRACK");
  q.step_m = args.number_or("step-m", q.step_m);
  print_report(api::show_track(q), output_options(args), out);
  return 0;
}

int run_derive(const Args& args, std::ostream& out) {
  api::TrackDeriveRequest q;
  q.path = positional(args, "FILE");
  q.name = args.get_or("name", "");
  q.step_m = args.number_or("step-m", q.step_m);
  read_pits(args, q.pit_entry_m, q.pit_exit_m);
  q.curvature = read_curvature(args);
  q.fit.segment_cost_m = non_negative(args, "segment-cost-m", q.fit.segment_cost_m);
  q.fit.apex_weight = non_negative(args, "apex-weight", q.fit.apex_weight);
  q.out_json = args.get_or("out", "");
  q.line_file_label = args.get_or("source", "");
  print_report(api::derive_track(q), output_options(args), out);
  return 0;
}

}  // namespace

std::vector<Command> track_commands() {
  std::vector<Command> commands;
  commands.push_back(
      {{"track import",
        "import a racing-line CSV (x_m,y_m[,w_tr_right_m,w_tr_left_m][,slope_rad]) and summarise "
        "it",
        "pitwall track import FILE.csv [--step-m M] [--pit-entry-m M --pit-exit-m M] "
        "[--out SAMPLES.csv]",
        {kStep,
         kPitEntry,
         kPitExit,
         kName,
         kMedian,
         kSigma,
         {"out", "FILE", "write the sampled track as CSV (s_m,curvature_per_m,slope_rad)", ""}},
        1},
       run_import});
  commands.push_back({{"track show",
                       "summarise a track: built-in name, segment JSON or line CSV",
                       "pitwall track show NAME|FILE.json|FILE.csv [--step-m M]",
                       {kStep},
                       1},
                      run_show});
  commands.push_back(
      {{"track derive",
        "derive a compact segment description (JSON) from a racing-line CSV",
        "pitwall track derive FILE.csv --out TRACK.json [--name NAME] "
        "[--pit-entry-m M --pit-exit-m M]",
        {{"step-m", "M", "fitting grid step (metres)", "2"},
         kPitEntry,
         kPitExit,
         kName,
         kMedian,
         kSigma,
         {"segment-cost-m", "C", "price of one more segment in the fit (larger: fewer segments)",
          "0.1"},
         {"apex-weight", "W", "extra fitting weight near each corner's peak curvature", "30"},
         {"source", "LABEL", "line file name recorded in derived_from", "FILE as given"},
         {"out", "FILE", "write the segment description JSON here", ""}},
        1},
       run_derive});
  return commands;
}

}  // namespace pitwall::cli
