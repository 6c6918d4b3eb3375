// The car fit on measured telemetry, timed: `car_fit_bench [--telemetry FILE] [--track FILE]
// [--car NAME] [--mass-kg M] [--battery-mj B] [--battery-init-mj E] [--fit c1,c2,...] [--no-nlp]
// [--out car.json]`. Defaults: the 2021 Bahrain race's fastest lap on the public Sakhir line, the
// default car's documented fit conditions (docs/car-fit.md). Prints each stage's iterations, lap
// solves and wall time, the fitted parameters and the fit's metrics. docs/benchmarks.md.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "api/car_io.hpp"
#include "api/data_dir.hpp"
#include "api/telemetry_io.hpp"
#include "api/track_io.hpp"
#include "engine/ident/car_fit.hpp"

using namespace pitwall;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

void print_comparison(const char* label, const engine::ident::LapComparison& c) {
  std::printf(
      "%s: lap %.3f s (measured %.3f), rms %.2f km/h, bias %+.2f km/h, top %.1f (%.1f) km/h\n",
      label, c.lap_time_model_s, c.lap_time_measured_s, c.speed_rms_mps * 3.6,
      c.speed_bias_mps * 3.6, c.top_speed_model_mps * 3.6, c.top_speed_measured_mps * 3.6);
  for (const auto& k : c.corners)
    std::printf("   corner s=%7.1f m  measured %6.1f  model %6.1f km/h (%+.1f)\n", k.s_m,
                k.measured_mps * 3.6, k.model_mps * 3.6, (k.model_mps - k.measured_mps) * 3.6);
}

}  // namespace

int main(int argc, char** argv) {
  const auto shared = pitwall::api::shared_dir();
  std::string telemetry = (shared / "telemetry" / "bahrain-2021-race-lap56.csv").string();
  std::string track = (shared / "tracks" / "racelines" / "Sakhir.csv").string();
  std::string car_name = "f1-2021-public";
  std::string fit, out_file, points_file;
  double mass = 754.0, battery = -3.5, battery_init = 4.0;
  bool nlp = true;
  double refine_step = 10.0;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() { return std::string(i + 1 < argc ? argv[++i] : ""); };
    const std::string a = argv[i];
    if (a == "--telemetry")
      telemetry = next();
    else if (a == "--track")
      track = next();
    else if (a == "--car")
      car_name = next();
    else if (a == "--mass-kg")
      mass = std::atof(next().c_str());
    else if (a == "--battery-mj")
      battery = std::atof(next().c_str());
    else if (a == "--battery-init-mj")
      battery_init = std::atof(next().c_str());
    else if (a == "--fit")
      fit = next();
    else if (a == "--no-nlp")
      nlp = false;
    else if (a == "--out")
      out_file = next();
    else if (a == "--points-csv")
      points_file = next();
    else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      return 2;
    }
  }
  engine::ident::CarFitProblem problem;
  problem.track = api::resolve_track(track, 5.0, "--track");
  if (refine_step > 0) problem.refine_track = api::resolve_track(track, refine_step, "--track");
  problem.start_car = api::resolve_car(car_name, "--car");
  problem.rules = api::resolve_regulations("f1-2014-2021", "--regulations");
  const api::Telemetry t = api::read_telemetry_file(telemetry, "--telemetry");
  problem.laps.push_back({t.lap, {mass, battery * 1e6, battery_init * 1e6}});
  if (!fit.empty()) {
    problem.parameters.clear();
    for (const auto& name : split(fit))
      problem.parameters.push_back(*engine::ident::fit_parameter_from_string(name));
  }
  engine::ident::CarFitOptions options;
  options.refine_nlp = nlp;
  options.on_progress = [](const std::string& stage, int it, double cost) {
    std::fprintf(stderr, "  %s iteration %d cost %.3f\n", stage.c_str(), it, cost);
  };
  const auto r = engine::ident::fit_car(problem, options);
  std::printf("status %s %s\n", engine::ident::to_string(r.status), r.reason.c_str());
  for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  for (const auto& q : r.input_problems)
    std::printf("problem: %s: %s (%s)\n", q.field.c_str(), q.message.c_str(), q.limit.c_str());
  for (const auto& a : r.alignment)
    std::printf("alignment: scale %.5f shift %.1f m correlation %.4f\n", a.distance_scale,
                a.shift_m, a.correlation);
  for (const auto& s : r.stages)
    std::printf("stage %-8s it %3d solves %4d cost %.2f -> %.2f  %.2f s  %s\n", s.name.c_str(),
                s.iterations, s.lap_solves, s.cost_start, s.cost_end, s.wall_time_s,
                s.message.c_str());
  for (const auto& p : r.parameters)
    std::printf("  %-12s start %10.4f  step1 %10.4f  fitted %10.4f  +- %.4f\n",
                engine::ident::to_string(p.parameter), p.start_value, p.step1_value, p.value,
                p.std_error);
  for (const auto& c : r.start_comparison) print_comparison("start car", c);
  for (const auto& c : r.comparison) print_comparison("fitted car", c);
  std::printf("wall time %.1f s\n", r.wall_time_s);
  if (!points_file.empty() && !r.force_points.empty()) {
    std::ofstream f(points_file);
    f << "v_mps,longitudinal_n,lateral_n,s_m,measured_mps,model_mps\n";
    const auto& fp = r.force_points[0];
    for (std::size_t j = 0; j < fp.v_mps.size(); ++j) {
      f << fp.v_mps[j] << "," << fp.longitudinal_n[j] << "," << fp.lateral_n[j];
      if (!r.comparison.empty())
        f << "," << r.comparison[0].s_m[j] << "," << r.comparison[0].measured_mps[j] << ","
          << r.comparison[0].model_mps[j];
      f << "\n";
    }
  }
  if (!out_file.empty()) {
    std::ofstream(out_file) << api::to_json(r.car).dump(2) << "\n";
  }
  return r.converged() ? 0 : 1;
}
