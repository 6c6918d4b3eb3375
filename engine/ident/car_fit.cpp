#include "engine/ident/car_fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <set>

#include "engine/ident/acceleration.hpp"
#include "engine/ident/alignment.hpp"
#include "engine/ident/envelope_fit.hpp"
#include "engine/ident/lap_comparison.hpp"
#include "engine/ident/model_lap.hpp"
#include "engine/ident/refine.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::engine::ident {
namespace {

using Clock = std::chrono::steady_clock;

// The timing feed's lap and the racing line may differ by their definitions of the line, not by
// more: beyond this the telemetry is of another track or not one lap.
constexpr double kMaxLengthMismatch = 0.03;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

struct Prepared {
  std::vector<AlignedLap> aligned;
  std::vector<AlignmentResult> alignment;
  std::vector<ForcePoints> points;
};

// Alignment of every lap against the start car's QSS lap, and the force points of step 1.
Prepared prepare(const CarFitProblem& problem, const CarFitOptions& options) {
  Prepared out;
  for (const auto& item : problem.laps) {
    QssOptions q;
    q.mass_kg = item.conditions.mass_kg;
    const QssResult reference = simulate_qss(problem.track, problem.start_car, problem.rules, q);
    const AlignmentResult a = align_to_reference(
        item.lap, problem.track.length_m, problem.track.s_m, reference.v_mps, options.max_shift_m);
    AlignedLap al;
    al.lap = &item.lap;
    al.conditions = item.conditions;
    al.s_on_line = positions_on_line(item.lap, a, problem.track.length_m);
    al.corners = measured_corners(item.lap, options.corner_prominence_mps);
    const SmoothedTrace smooth =
        smooth_speed_trace(item.lap.time_s, item.lap.speed_mps, options.smoothing_half_window_s);
    out.points.push_back(force_points(smooth.speed_mps, smooth.acceleration_mps2, al.s_on_line,
                                      problem.track, problem.start_car, item.conditions.mass_kg));
    out.alignment.push_back(a);
    out.aligned.push_back(std::move(al));
  }
  return out;
}

// The NLP lap of a car at every measured lap, compared, each lap's shift refined against that
// lap (best_shift_change; the fit refines it with the car): false (with reason) if a lap fails.
// `shift_changes` receives the change applied per lap.
bool compare_all(const CarFitProblem& problem, const Car& car, const std::vector<AlignedLap>& laps,
                 const CarFitOptions& options, std::vector<LapComparison>& out,
                 std::vector<double>& shift_changes, std::string& reason) {
  out.clear();
  shift_changes.clear();
  const ResidualWeights weights{options.corner_weight, options.top_speed_weight};
  for (std::size_t i = 0; i < laps.size(); ++i) {
    const ModelLap lap = drive_lap(LapModel::kNlp, problem.track, car, problem.rules,
                                   laps[i].conditions, options.lap_options);
    if (!lap.ok) {
      reason = "laps[" + std::to_string(i) + "]: " + lap.reason;
      return false;
    }
    const double change = best_shift_change(*laps[i].lap, laps[i].s_on_line, laps[i].corners,
                                            lap.trace, weights, kMaxShiftChangeM);
    std::vector<double> s(laps[i].s_on_line);
    for (double& v : s) v += change;
    out.push_back(compare_lap(*laps[i].lap, s, laps[i].corners, lap.trace));
    shift_changes.push_back(change);
  }
  return true;
}

// The problem's and the options' problems, and the reason a fit or a check gives for them:
// true when there are any (nothing is solved then).
// A check fits nothing: its problem's parameters are not looked at.
bool invalid_input(const CarFitProblem& problem, const CarFitOptions& options,
                   std::vector<FieldProblem>& problems, std::string& reason, bool fit = true) {
  problems = car_fit_problem_problems(problem);
  if (!fit) std::erase_if(problems, [](const FieldProblem& q) { return q.field == "parameters"; });
  for (auto& q : options.problems()) problems.push_back(std::move(q));
  if (problems.empty()) return false;
  reason = "invalid input";
  return true;
}

bool is_envelope(FitParameter p) {
  return p != FitParameter::kCd0 && p != FitParameter::kEngineEfficiency &&
         p != FitParameter::kBrakeBalance;
}

}  // namespace

const char* to_string(CarFitStatus status) {
  switch (status) {
    case CarFitStatus::kConverged:
      return "converged";
    case CarFitStatus::kNotConverged:
      return "not_converged";
    case CarFitStatus::kLapFailed:
      return "lap_failed";
    case CarFitStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

std::vector<FieldProblem> CarFitOptions::problems() const {
  std::vector<FieldProblem> p;
  auto range = [&](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      p.push_back({field, "is " + num(v) + ", outside its range", num(lo) + " .. " + num(hi)});
  };
  range("smoothing_half_window_s", smoothing_half_window_s, 0.05, 5.0);
  range("speed_band_mps", speed_band_mps, 0.5, 50.0);
  range("envelope_rank", envelope_rank, 1, 20);
  range("max_shift_m", max_shift_m, 0.0, 2000.0);
  range("max_iterations", max_iterations, 1, 500);
  range("polish_iterations", polish_iterations, 0, 100);
  range("corner_weight", corner_weight, 0.0, 100.0);
  range("top_speed_weight", top_speed_weight, 0.0, 100.0);
  range("corner_prominence_mps", corner_prominence_mps, 0.1, 50.0);
  for (auto& q : lap_options.problems())
    p.push_back({"lap_options." + q.field, q.message, q.limit});
  return p;
}

std::vector<FieldProblem> car_fit_problem_problems(const CarFitProblem& problem) {
  std::vector<FieldProblem> p;
  if (problem.track.size() < 10 || !(problem.track.length_m > 0.0))
    p.push_back({"track", "has no samples", ">= 10 samples"});
  if (problem.refine_track.size() > 0 &&
      std::abs(problem.refine_track.length_m - problem.track.length_m) >
          1e-6 * problem.track.length_m)
    p.push_back(
        {"refine_track", "is not the same line as track (lengths differ)", "the same line"});
  if (problem.laps.empty()) p.push_back({"laps", "is empty", ">= 1 measured lap"});
  if (problem.parameters.empty()) p.push_back({"parameters", "is empty", ">= 1 parameter"});
  std::set<FitParameter> seen;
  for (const auto parameter : problem.parameters)
    if (!seen.insert(parameter).second)
      p.push_back(
          {"parameters", std::string("names ") + to_string(parameter) + " twice", "once each"});
  const Car& car = problem.start_car;
  const double window = problem.rules.battery_window_j;
  for (std::size_t i = 0; i < problem.laps.size(); ++i) {
    const auto& item = problem.laps[i];
    const auto& lap = item.lap;
    const std::string f = "laps[" + std::to_string(i) + "]";
    const std::size_t n = lap.speed_mps.size();
    if (lap.time_s.size() != n || lap.distance_m.size() != n) {
      p.push_back({f, "time, distance and speed differ in length", "one value each per sample"});
      continue;
    }
    if (n < 3) {
      p.push_back({f, "has " + std::to_string(n) + " samples", ">= 3"});
      continue;
    }
    for (std::size_t j = 1; j < n; ++j) {
      if (!(lap.time_s[j] > lap.time_s[j - 1])) {
        p.push_back(
            {f + ".time_s[" + std::to_string(j) + "]", "does not increase", "strictly increasing"});
        break;
      }
      if (!(lap.distance_m[j] > lap.distance_m[j - 1])) {
        p.push_back({f + ".distance_m[" + std::to_string(j) + "]", "does not increase",
                     "strictly increasing"});
        break;
      }
    }
    for (std::size_t j = 0; j < n; ++j)
      if (!(lap.speed_mps[j] >= 0.0 && lap.speed_mps[j] <= 400.0 / 3.6)) {
        p.push_back({f + ".speed_mps[" + std::to_string(j) + "]",
                     "is " + num(lap.speed_mps[j] * 3.6) + " km/h", "0 .. 400 km/h"});
        break;
      }
    if (!(lap.lap_time_s > 0.0)) p.push_back({f + ".lap_time_s", "must be positive", "> 0"});
    if (!(lap.measured_length_m > 0.0)) {
      p.push_back({f + ".measured_length_m", "must be positive", "> 0"});
    } else if (problem.track.length_m > 0.0 &&
               std::abs(lap.measured_length_m / problem.track.length_m - 1.0) >
                   kMaxLengthMismatch) {
      p.push_back({f + ".measured_length_m",
                   "is " + num(lap.measured_length_m) + " m against the line's " +
                       num(problem.track.length_m) + " m",
                   "within 3 % of the line's length"});
    }
    const auto& c = item.conditions;
    const double m_max = car.mass_car_kg + car.fuel_tank_capacity_kg;
    if (!(c.mass_kg >= car.mass_car_kg && c.mass_kg <= m_max))
      p.push_back({f + ".conditions.mass_kg", "is " + num(c.mass_kg) + " kg",
                   num(car.mass_car_kg) + " .. " + num(m_max) + " kg (car, car + tank)"});
    if (!(std::abs(c.battery_delta_j) <= window))
      p.push_back({f + ".conditions.battery_delta_j", "is " + num(c.battery_delta_j / 1e6) + " MJ",
                   "|Delta E_b| <= the " + num(window / 1e6) + " MJ window"});
    if (!(c.battery_init_j >= 0.0 && c.battery_init_j <= window))
      p.push_back({f + ".conditions.battery_init_j", "is " + num(c.battery_init_j / 1e6) + " MJ",
                   "0 .. " + num(window / 1e6) + " MJ (the window)"});
    else if (!(c.battery_init_j + c.battery_delta_j >= 0.0 &&
               c.battery_init_j + c.battery_delta_j <= window))
      p.push_back({f + ".conditions.battery_delta_j",
                   "ends the lap at " + num((c.battery_init_j + c.battery_delta_j) / 1e6) + " MJ",
                   "E_b,init + Delta E_b in 0 .. " + num(window / 1e6) + " MJ"});
    if (c.overtake && problem.rules.mgu_k_overtake_taper.empty())
      p.push_back({f + ".conditions.overtake", "asks for Overtake under rules without it",
                   "rules with an Overtake curve (C5.2.8(ii)), or overtake off"});
  }
  return p;
}

void validate_car_fit_problem(const CarFitProblem& problem) {
  auto p = car_fit_problem_problems(problem);
  if (!p.empty()) throw InputError(std::move(p));
}

CarCheckResult check_car(const CarFitProblem& problem, const CarFitOptions& options) {
  CarCheckResult out;
  if (invalid_input(problem, options, out.input_problems, out.reason, false)) return out;
  try {
    const Prepared prep = prepare(problem, options);
    out.alignment = prep.alignment;
    std::vector<double> changes;
    if (!compare_all(problem, problem.start_car, prep.aligned, options, out.comparison, changes,
                     out.reason)) {
      out.status = CarFitStatus::kLapFailed;
      return out;
    }
    for (std::size_t i = 0; i < changes.size(); ++i) out.alignment[i].shift_m += changes[i];
    out.status = CarFitStatus::kConverged;
  } catch (const InputError& e) {
    out.input_problems = e.problems();
    out.reason = e.what();
  }
  return out;
}

CarFitResult fit_car(const CarFitProblem& problem, const CarFitOptions& options) {
  const auto t0 = Clock::now();
  CarFitResult out;
  out.car = problem.start_car;
  if (invalid_input(problem, options, out.input_problems, out.reason)) return out;
  try {
    Prepared prep = prepare(problem, options);
    out.alignment = prep.alignment;
    out.force_points = prep.points;

    // Step 1: the envelope from the force points.
    const auto t1 = Clock::now();
    std::vector<double> masses;
    for (const auto& item : problem.laps) masses.push_back(item.conditions.mass_kg);
    const EnvelopeFit envelope =
        fit_envelope(prep.points, masses, problem.start_car, problem.rules, problem.parameters,
                     options.speed_band_mps, options.envelope_rank);
    for (const auto& w : envelope.warnings) out.warnings.push_back(w);
    Car car = envelope.car;
    CarFitStage step1;
    step1.name = "envelope";
    step1.wall_time_s = std::chrono::duration<double>(Clock::now() - t1).count();
    for (const auto& axis : envelope.axes)
      step1.message += (step1.message.empty() ? "" : "; ") + axis.axis + ": " +
                       std::to_string(axis.bands.size()) + " bands" +
                       (axis.fitted ? ", rms " + num(axis.rms_n) + " N" : ", not fitted");
    out.stages.push_back(step1);
    for (const auto parameter : problem.parameters)
      out.parameters.push_back({parameter, parameter_value(problem.start_car, parameter),
                                parameter_value(car, parameter), parameter_value(car, parameter),
                                std::numeric_limits<double>::quiet_NaN()});

    // Step 2: QSS (the envelope only: the QSS lap's unlimited energy says nothing true about
    // drag and engine), then the lap NLP with every parameter.
    bool converged = true;
    if (options.refine) {
      RefineSettings settings;
      settings.max_iterations = options.max_iterations;
      settings.weights = {options.corner_weight, options.top_speed_weight};
      settings.lap_options = options.lap_options;
      settings.on_progress = options.on_progress;
      std::vector<FitParameter> envelope_parameters;
      for (const auto parameter : problem.parameters)
        if (is_envelope(parameter)) envelope_parameters.push_back(parameter);
      const bool coarse = problem.refine_track.size() > 0;
      const Track& refine_track = coarse ? problem.refine_track : problem.track;
      struct Stage {
        LapModel model;
        const std::vector<FitParameter>* parameters;
        const Track* track;
        int max_iterations;
        const char* name;
      };
      std::vector<Stage> stages;
      if (!envelope_parameters.empty())
        stages.push_back(
            {LapModel::kQss, &envelope_parameters, &refine_track, options.max_iterations, "qss"});
      if (options.refine_nlp) {
        stages.push_back(
            {LapModel::kNlp, &problem.parameters, &refine_track, options.max_iterations, "nlp"});
        if (coarse && options.polish_iterations > 0)
          stages.push_back({LapModel::kNlp, &problem.parameters, &problem.track,
                            options.polish_iterations, "nlp-fine"});
      }
      for (const auto& stage : stages) {
        const auto& parameters = *stage.parameters;
        settings.model = stage.model;
        settings.max_iterations = stage.max_iterations;
        settings.stage_name = stage.name;
        settings.difference_step = stage.model == LapModel::kNlp ? 1e-2 : 2e-2;
        const RefineResult r =
            refine_car(car, parameters, *stage.track, problem.rules, prep.aligned, settings);
        out.stages.push_back(r.stage);
        if (r.lap_failed) {
          out.status = CarFitStatus::kLapFailed;
          out.reason = r.stage.name + " refinement: " + r.reason;
          out.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
          return out;
        }
        car = r.car;
        for (std::size_t i = 0; i < prep.aligned.size(); ++i) {
          for (double& sl : prep.aligned[i].s_on_line) sl += r.shift_change_m[i];
          out.alignment[i].shift_m += r.shift_change_m[i];
        }
        // The polish stage stops at its iteration budget by design: the coarse stage's
        // convergence decides.
        if (std::string(stage.name) != "nlp-fine") converged = r.stage.converged;
        for (std::size_t i = 0; i < parameters.size(); ++i)
          for (auto& fp : out.parameters)
            if (fp.parameter == parameters[i]) fp.std_error = r.std_error[i];
      }
    }
    for (auto& fp : out.parameters) fp.value = parameter_value(car, fp.parameter);
    out.car = car;

    std::string reason;
    std::vector<double> changes;
    if (!compare_all(problem, problem.start_car, prep.aligned, options, out.start_comparison,
                     changes, reason))
      out.warnings.push_back("the start car's lap does not solve: " + reason);
    // The fitted car's comparison at the shift that fits it best, as `car check` aligns a car.
    if (!compare_all(problem, car, prep.aligned, options, out.comparison, changes, reason)) {
      out.status = CarFitStatus::kLapFailed;
      out.reason = "the fitted car's lap: " + reason;
    } else {
      for (std::size_t i = 0; i < changes.size(); ++i) out.alignment[i].shift_m += changes[i];
      out.status = converged ? CarFitStatus::kConverged : CarFitStatus::kNotConverged;
      if (!converged)
        out.reason = "the " + out.stages.back().name +
                     " refinement did not converge: " + out.stages.back().message;
    }
  } catch (const InputError& e) {
    out.status = CarFitStatus::kInvalidInput;
    out.input_problems = e.problems();
    out.reason = e.what();
  }
  out.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace pitwall::engine::ident
