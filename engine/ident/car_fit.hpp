#pragma once
// Car identification from measured laps (`pitwall car fit`): the performance envelope
// (Duhr et al. 2023, eqs. 48-50) and drag (17) of a car, fitted so that the car drives like the
// measured laps. Two steps (docs/car-fit.md):
//   1. The paper's method (§IV-C): the measured speed trace gives the longitudinal acceleration
//      (a local-quadratic smoother, acceleration.hpp), the racing line's curvature the lateral
//      acceleration v^2 gamma (42); Newton's second law turns both into force points, and each
//      half-axis is fitted as the upper envelope of its points by speed band (envelope_fit.hpp).
//   2. Refinement: Levenberg-Marquardt (Ceres) on the speed trace of the minimum-time lap at the
//      measured lap's conditions, first on the QSS lap, then on the lap NLP with fuel free
//      (equality (36) dropped, only the flow limit).
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/lap/lap_problem.hpp"
#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/track.hpp"

namespace pitwall::engine::ident {

// A measured lap as the fit reads it: raw samples in time order (FastF1 `Source == car` rows,
// or every row where the export has no Source column). Distances are as measured; the fit
// rescales them to the line's length (measured_length_m: the lap's full measured distance,
// from the start line to the finish line).
struct MeasuredLap {
  std::string name;  // for errors and reports, e.g. the file name
  std::vector<double> time_s;
  std::vector<double> distance_m;
  std::vector<double> speed_mps;
  double measured_length_m = 0.0;
  double lap_time_s = 0.0;  // the measured lap time
};

// The conditions the measured lap was driven at. Fuel is free: only the flow limit binds.
struct LapConditions {
  double mass_kg = 0.0;
  double battery_delta_j = 0.0;  // Delta E_b (39), < 0 discharges the store
  double battery_init_j = 0.0;   // E_b,init (38)
  bool overtake = false;         // a lap with Overtake (2026 C5.2.8(ii), C5.2.10)
};

struct MeasuredLapWithConditions {
  MeasuredLap lap;
  LapConditions conditions;
};

// What the fit may change. The envelope coefficients of (48)-(50), the drag cd0 of (17), the
// engine's efficiency (both waste-gate ends of (28) scaled by one factor) and k_bb_tot (51).
enum class FitParameter {
  kC1,
  kC2,
  kC3,
  kTractionD1,
  kTractionD2,
  kTractionD3,
  kBrakingD1,
  kBrakingD2,
  kBrakingD3,
  kCd0,
  kEngineEfficiency,
  kBrakeBalance,
};

// "c1", "c2", "c3", "d1_traction", "d2_traction", "d3_traction", "d1_braking", "d2_braking",
// "d3_braking", "cd0", "eta_e", "k_bb_tot".
const char* to_string(FitParameter parameter);
std::optional<FitParameter> fit_parameter_from_string(std::string_view name);
// The default set: the three half-ellipse bounds (48)-(50) and cd0.
std::vector<FitParameter> default_fit_parameters();
// The value of a parameter in a car (eta_e: the closed-waste-gate efficiency).
double parameter_value(const Car& car, FitParameter parameter);
// The car with one parameter set (eta_e scales both waste-gate ends by the same factor).
void set_parameter_value(Car& car, FitParameter parameter, double value);

struct CarFitOptions {
  // Step 1.
  double smoothing_half_window_s = 0.75;  // local-quadratic smoother of the speed trace
  double speed_band_mps = 5.0;            // width of a speed band of the envelope fit
  int envelope_rank = 3;                  // a band's envelope: its k-th largest force point
  double max_shift_m = 400.0;             // alignment: |shift| of the measured start
  // Step 2.
  bool refine = true;          // false: step 1 only
  bool refine_nlp = true;      // after the QSS refinement, the lap NLP
  int max_iterations = 30;     // Levenberg-Marquardt iterations per stage
  int polish_iterations = 10;  // on the fine track, after a refinement on refine_track
  double corner_weight = 3.0;  // weight of a corner minimum relative to one speed sample
  double top_speed_weight = 3.0;
  // Corner minima: local minima of the measured speed that rise by this on both sides.
  double corner_prominence_mps = 5.0;
  // The lap NLP of the refinement and of the final report.
  LapOptions lap_options;
  // Called after each Levenberg-Marquardt iteration (stage "qss" or "nlp") and at each stage's
  // start; long fits report progress through it. May be empty.
  std::function<void(const std::string& stage, int iteration, double cost)> on_progress;

  std::vector<FieldProblem> problems() const;  // empty when valid
  bool IsValid() const { return problems().empty(); }
};

struct CarFitProblem {
  Track track;  // the line the laps were driven on, sampled at the NLP's step
  // The same line sampled coarser (e.g. 10 m), for the refinement's many lap solves: half the
  // samples, half the work per solve, and laps within about 1 km/h of the fine ones. The fine
  // track then only polishes the result (CarFitOptions::polish_iterations) and gives the
  // report. Empty (no samples): the refinement runs on `track`.
  Track refine_track;
  Car start_car;
  Regulations rules;
  std::vector<MeasuredLapWithConditions> laps;  // one or more
  std::vector<FitParameter> parameters = default_fit_parameters();
};

// Throws InputError naming each problem (laps: "laps[i]" + sample index; conditions against
// the car's and the rules' limits; parameters: duplicates, none).
void validate_car_fit_problem(const CarFitProblem& problem);
std::vector<FieldProblem> car_fit_problem_problems(const CarFitProblem& problem);

// One corner: the measured speed minimum and the model's minimum near it.
struct CornerComparison {
  double s_m = 0.0;  // on the line, after alignment
  double measured_mps = 0.0;
  double model_mps = 0.0;
};

// How a lap of the fitted car compares with a measured lap.
struct LapComparison {
  double speed_rms_mps = 0.0;   // model - measured at the measured samples
  double speed_bias_mps = 0.0;  // mean of model - measured
  double top_speed_measured_mps = 0.0;
  double top_speed_model_mps = 0.0;
  double lap_time_measured_s = 0.0;
  double lap_time_model_s = 0.0;
  std::vector<CornerComparison> corners;
  // The traces, at the measured samples on the line (s after rescaling and shift).
  std::vector<double> s_m;
  std::vector<double> measured_mps;
  std::vector<double> model_mps;
};

// The force points of step 1 (Newton's second law), for the g-g diagram.
struct ForcePoints {
  std::vector<double> v_mps;
  std::vector<double> longitudinal_n;  // F_p = m a + F_d, > 0 traction
  std::vector<double> lateral_n;       // |m v^2 gamma|
};

struct FittedParameter {
  FitParameter parameter = FitParameter::kC1;
  double start_value = 0.0;  // the start car's
  double step1_value = 0.0;  // after the envelope fit (drag and efficiency: the start value)
  double value = 0.0;        // fitted
  double std_error = 0.0;    // from the final Jacobian (NaN when not estimable)
};

enum class CarFitStatus {
  kConverged,
  kNotConverged,  // the refinement stopped without convergence; `reason` says why
  kLapFailed,     // a lap solve of the fitted car failed; `reason` names it
  kInvalidInput,
};
const char* to_string(CarFitStatus status);

struct AlignmentResult {
  double distance_scale = 1.0;  // line length / measured length
  double shift_m = 0.0;         // s_line = scale * d_measured + shift (mod S)
  double correlation = 0.0;     // of measured and reference speed at the shift
};

struct CarFitStage {
  std::string name;  // "envelope", "qss", "nlp"
  int iterations = 0;
  int lap_solves = 0;
  double cost_start = 0.0, cost_end = 0.0;  // 1/2 sum of squared weighted residuals
  double wall_time_s = 0.0;
  bool converged = true;
  std::string message;  // the optimiser's own word
};

struct CarFitResult {
  CarFitStatus status = CarFitStatus::kInvalidInput;
  std::string reason;
  std::vector<FieldProblem> input_problems;
  std::vector<std::string> warnings;
  Car car;  // the fitted car (valid when converged)
  std::vector<FittedParameter> parameters;
  std::vector<AlignmentResult> alignment;       // per lap
  std::vector<ForcePoints> force_points;        // per lap
  std::vector<LapComparison> comparison;        // per lap, fitted car, lap NLP with fuel free
  std::vector<LapComparison> start_comparison;  // the same for the start car
  std::vector<CarFitStage> stages;
  double wall_time_s = 0.0;
  bool converged() const { return status == CarFitStatus::kConverged; }
};

// How a car drives the measured laps without fitting anything: alignment against the car's QSS
// lap, the lap NLP at each lap's conditions with fuel free, and the comparison (the report of
// `car fit`, for a car from elsewhere, e.g. a shipped car against the telemetry it came from).
struct CarCheckResult {
  CarFitStatus status = CarFitStatus::kInvalidInput;  // kConverged when every lap solved
  std::string reason;
  std::vector<FieldProblem> input_problems;
  std::vector<AlignmentResult> alignment;
  std::vector<LapComparison> comparison;
};
CarCheckResult check_car(const CarFitProblem& problem, const CarFitOptions& options = {});

// Never throws for bad input: an invalid problem gives kInvalidInput with the problems listed.
// Runs lap solves (Ipopt): one fit per process at a time, never on an HTTP thread.
CarFitResult fit_car(const CarFitProblem& problem, const CarFitOptions& options = {});

}  // namespace pitwall::engine::ident
