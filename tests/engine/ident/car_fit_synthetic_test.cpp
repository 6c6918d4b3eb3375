// The car fit end to end on synthetic telemetry (car_fit.hpp): a known car drives the lap NLP
// with fuel free at known conditions on the Sakhir line at 5 m; the lap is degraded like the
// public timing feed (4 Hz in time with jitter, 1 km/h rounding, a 0.3 % distance drift, the lap
// starting 61.5 m into the line's loop); fit_car from a start car 12-15 % off in every fitted
// parameter must recover the known car.
//
// Fitted: c1 c2 c3 (lateral), d1 d3 braking and cd0; traction, engine and brake balance are held
// at the known values (the full ten-parameter fit takes minutes on two cores; this one ~15 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/ident/alignment.hpp"
#include "engine/ident/car_fit.hpp"
#include "engine/ident/lap_comparison.hpp"
#include "engine/ident/model_lap.hpp"
#include "engine/ident/refine.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/ident/ident_fixtures.hpp"

namespace pitwall::car_fit_synthetic_test {
namespace {

using engine::Car;
using engine::EnvelopeAxis;
using engine::ident::AlignedLap;
using engine::ident::AlignmentResult;
using engine::ident::CarFitOptions;
using engine::ident::CarFitProblem;
using engine::ident::CarFitResult;
using engine::ident::FitParameter;
using engine::ident::LapConditions;
using engine::ident::MeasuredLap;

constexpr double kStepM = 5.0;
constexpr double kFeedScale = 1.003;
constexpr double kStartOnLineM = 61.5;  // the measured lap's start on the line: the shift
const LapConditions kConditions{754.0, -3.5e6, 4e6};

// The car that drove the lap: the public car with its envelope and drag changed.
Car known_car() {
  Car c = ident_fixtures::public_car();
  c.lateral.quadratic_n_s2_per_m2 = 2.90;  // 2.68
  c.lateral.constant_n = 13500.0;          // 14126 (c2 stays 50.4)
  c.braking.quadratic_n_s2_per_m2 = 2.10;  // 2.32
  c.braking.constant_n = 15000.0;          // 14126
  c.cd0_kg_per_m = 0.98;                   // 0.92
  return c;
}

const std::vector<FitParameter> kFitted{FitParameter::kC1,        FitParameter::kC2,
                                        FitParameter::kC3,        FitParameter::kBrakingD1,
                                        FitParameter::kBrakingD3, FitParameter::kCd0};

// The start car: each fitted parameter 12-15 % off the known value.
Car start_car() {
  Car c = known_car();
  c.lateral.quadratic_n_s2_per_m2 *= 0.85;
  c.lateral.linear_n_s_per_m *= 0.85;
  c.lateral.constant_n *= 1.12;
  c.braking.quadratic_n_s2_per_m2 *= 1.15;
  c.braking.constant_n *= 0.88;
  c.cd0_kg_per_m *= 1.15;
  return c;
}

struct Synthetic {
  CarFitProblem problem;
  engine::LapSolution known_lap;  // the known car's NLP lap the measurement came from
};

void print(const CarFitResult& r) {
  const Car truth = known_car();
  std::printf("status %s %s\n", engine::ident::to_string(r.status), r.reason.c_str());
  for (const auto& a : r.alignment)
    std::printf("alignment: scale %.6f shift %.2f m correlation %.4f\n", a.distance_scale,
                a.shift_m, a.correlation);
  for (const auto& st : r.stages)
    std::printf("stage %-8s it %3d solves %4d cost %.3f -> %.3f  %s\n", st.name.c_str(),
                st.iterations, st.lap_solves, st.cost_start, st.cost_end, st.message.c_str());
  for (const auto& fp : r.parameters)
    std::printf("  %-12s known %10.4f start %10.4f step1 %10.4f fitted %10.4f +- %.4f\n",
                engine::ident::to_string(fp.parameter),
                engine::ident::parameter_value(truth, fp.parameter), fp.start_value, fp.step1_value,
                fp.value, fp.std_error);
  for (const auto& c : r.comparison)
    std::printf("fitted car: rms %.3f km/h bias %.3f km/h lap %.3f s (measured %.3f s)\n",
                c.speed_rms_mps * 3.6, c.speed_bias_mps * 3.6, c.lap_time_model_s,
                c.lap_time_measured_s);
  for (const auto& c : r.start_comparison)
    std::printf("start car: rms %.3f km/h lap %.3f s\n", c.speed_rms_mps * 3.6, c.lap_time_model_s);
}

const Synthetic& synthetic() {
  static const Synthetic s = [] {
    Synthetic out;
    CarFitProblem& p = out.problem;
    p.track = ident_fixtures::sakhir(kStepM);
    p.rules = ident_fixtures::rules_2014_2021();
    out.known_lap = engine::solve_lap(
        engine::ident::free_fuel_problem(p.track, known_car(), p.rules, kConditions), {});
    if (!out.known_lap.converged()) {
      ADD_FAILURE() << "the known car's lap does not solve: " << out.known_lap.reason;
      return out;
    }
    const auto& tr = out.known_lap.trajectory;
    const ident_fixtures::LapProfile profile{p.track.length_m, out.known_lap.lap_time_s, tr.s_m,
                                             tr.t_s, tr.v_mps};
    ident_fixtures::FeedDegradation d;
    d.start_on_line_m = kStartOnLineM;
    d.distance_scale = kFeedScale;
    d.sample_period_s = 0.25;
    d.time_jitter_s = 0.04;
    d.seed = 17;
    p.laps.push_back({ident_fixtures::feed_lap(profile, d, "synthetic.csv"), kConditions});
    p.start_car = start_car();
    p.parameters = kFitted;
    return out;
  }();
  return s;
}

// fit_car on the synthetic measurement: the expensive part (about 20 s), made once per process,
// so the checks of its result share one test (ctest runs each test in its own process).
const CarFitResult& fitted() {
  static const CarFitResult r = [] {
    CarFitResult out = engine::ident::fit_car(synthetic().problem, CarFitOptions{});
    print(out);
    return out;
  }();
  return r;
}

const MeasuredLap& measured() {
  return synthetic().problem.laps.at(0).lap;
}

// The measured samples at their true places on the line.
AlignedLap exactly_aligned() {
  AlignedLap al;
  al.lap = &measured();
  al.conditions = kConditions;
  al.s_on_line = engine::ident::positions_on_line(
      measured(), AlignmentResult{1.0 / kFeedScale, kStartOnLineM, 1.0},
      synthetic().problem.track.length_m);
  al.corners = engine::ident::measured_corners(measured(), CarFitOptions{}.corner_prominence_mps);
  return al;
}

engine::ident::ModelTrace known_trace() {
  const auto& lap = synthetic().known_lap;
  return {synthetic().problem.track.length_m, lap.trajectory.s_m, lap.trajectory.v_mps,
          lap.lap_time_s};
}

double value_in(const std::vector<engine::ident::FittedParameter>& parameters, FitParameter p) {
  for (const auto& fp : parameters)
    if (fp.parameter == p) return fp.value;
  ADD_FAILURE() << "no fitted " << engine::ident::to_string(p);
  return 0.0;
}

double half_axis(const Car& car, const EnvelopeAxis& axis, double v) {
  return engine::physics::envelope_force_n(axis, v, kConditions.mass_kg, car.mass_nominal_kg);
}

// The tolerances, for a fit that reaches the measurement's floor (1 km/h rounding, 4 Hz): from
// the Jacobian at the known car, one standard error is ~0.2 % of c1 and c3, ~2 % of d1 braking,
// ~1 % of d3 braking and 0.05 % of cd0; the tolerances leave room for Levenberg-Marquardt's
// stopping rule (relative cost change 1e-3).
//   cd0 2 %; c1 and c3 not individually: with c2 free, c1 v^2 + c2 v + c3 is nearly collinear over
//   the 20-60 m/s of Sakhir's corners (a higher c2 trades against lower c1 and c3 with the same
//   grip), so the lateral half-axis F_max(v) at 25, 40 and 60 m/s within 2 %;
//   braking d1 10 % and d3 5 % (braking from 80 m/s and more down to 25 m/s separates them), and
//   the braking half-axis at 30, 55 and 80 m/s within 3 %.
void expect_known_car(const Car& fitted, const char* what) {
  const Car truth = known_car();
  EXPECT_NEAR(fitted.cd0_kg_per_m, truth.cd0_kg_per_m, 0.02 * truth.cd0_kg_per_m) << what;
  for (const double v : {25.0, 40.0, 60.0}) {
    const double known = half_axis(truth, truth.lateral, v);
    EXPECT_NEAR(half_axis(fitted, fitted.lateral, v), known, 0.02 * known)
        << what << ": lateral F_max at " << v << " m/s";
  }
  EXPECT_NEAR(fitted.braking.quadratic_n_s2_per_m2, truth.braking.quadratic_n_s2_per_m2,
              0.10 * truth.braking.quadratic_n_s2_per_m2)
      << what;
  EXPECT_NEAR(fitted.braking.constant_n, truth.braking.constant_n, 0.05 * truth.braking.constant_n)
      << what;
  for (const double v : {30.0, 55.0, 80.0}) {
    const double known = half_axis(truth, truth.braking, v);
    EXPECT_NEAR(half_axis(fitted, fitted.braking, v), known, 0.03 * known)
        << what << ": braking F_max at " << v << " m/s";
  }
}

TEST(CarFitSynthetic, TheKnownCarMatchesItsOwnMeasurementToTheRoundingFloor) {
  // The premise of the fit: at the true alignment, the known car's lap differs from the
  // measurement by the feed's degradation only. 1 km/h rounding alone is 1/sqrt(12) = 0.29 km/h
  // RMS. Each corner minimum of the measurement (the lowest 4 Hz sample) is within 2 km/h of the
  // model's corner speed: sampling at ~8 m near an apex misses at most a few tenths of a m/s.
  const AlignedLap al = exactly_aligned();
  const auto c = engine::ident::compare_lap(measured(), al.s_on_line, al.corners, known_trace());
  EXPECT_LT(c.speed_rms_mps * 3.6, 0.4);
  EXPECT_GE(al.corners.size(), 8u);
  for (const auto& k : c.corners) {
    const double at_place = engine::ident::periodic_interpolate(
        known_trace().s_m, known_trace().v_mps, known_trace().length_m, k.s_m);
    EXPECT_NEAR(k.model_mps * 3.6, k.measured_mps * 3.6, 2.0)
        << "corner at s = " << k.s_m << " m: measured " << k.measured_mps * 3.6
        << " km/h, model corner speed " << k.model_mps * 3.6 << " km/h, model at that place "
        << at_place * 3.6 << " km/h (the model's lowest speed within "
        << engine::ident::kCornerSearchM << " m)";
  }
  EXPECT_NEAR(c.top_speed_model_mps * 3.6, c.top_speed_measured_mps * 3.6, 1.0);
}

// fit_car recovers the known car: the alignment, convergence, the parameters and the fitted lap.
TEST(CarFitSynthetic, FitRecoversTheKnownCar) {
  const CarFitResult& r = fitted();
  {
    SCOPED_TRACE("AlignmentAgainstTheStartCarsQssLapFindsTheShift");
    // fit_car aligns against the start car's QSS lap; the measured lap was driven by another car
    // with energy management (lift and coast, deploy). Corners sit at the same places, so the shift
    // must still be found to 1 m: at 1 m the known car's lap misses the measurement by ~0.4 m/s in
    // the braking zones already.
    ASSERT_EQ(r.alignment.size(), 1u);
    EXPECT_NEAR(r.alignment[0].distance_scale, 1.0 / kFeedScale, 1e-12);
    EXPECT_NEAR(r.alignment[0].shift_m, kStartOnLineM, 1.0);
    // Against the known car's own NLP lap the correlation peak is the true shift.
    const auto& tr = synthetic().known_lap.trajectory;
    const AlignmentResult own = engine::ident::align_to_reference(
        measured(), synthetic().problem.track.length_m, tr.s_m, tr.v_mps, 400.0);
    EXPECT_NEAR(own.shift_m, kStartOnLineM, 0.5);
  }
  {
    SCOPED_TRACE("Converges");
    ASSERT_EQ(r.status, engine::ident::CarFitStatus::kConverged) << r.reason;
    ASSERT_EQ(r.stages.size(), 3u);
    EXPECT_EQ(r.stages[0].name, "envelope");
    EXPECT_EQ(r.stages[1].name, "qss");
    EXPECT_EQ(r.stages[2].name, "nlp");
    for (const auto& st : r.stages) EXPECT_LE(st.cost_end, st.cost_start) << st.name;
    ASSERT_EQ(r.parameters.size(), kFitted.size());
  }
  {
    SCOPED_TRACE("RecoversTheKnownCar");
    ASSERT_NE(r.status, engine::ident::CarFitStatus::kInvalidInput) << r.reason;
    expect_known_car(r.car, "fit_car");
    // The report's values are the fitted car's.
    for (const auto p : kFitted)
      EXPECT_EQ(value_in(r.parameters, p), engine::ident::parameter_value(r.car, p));
    // Held parameters are untouched.
    EXPECT_EQ(r.car.traction.constant_n, known_car().traction.constant_n);
    EXPECT_EQ(r.car.braking.linear_n_s_per_m, known_car().braking.linear_n_s_per_m);
  }
  {
    SCOPED_TRACE("FittedLapMatchesTheMeasurementToTheRoundingFloor");
    ASSERT_EQ(r.comparison.size(), 1u);
    ASSERT_EQ(r.start_comparison.size(), 1u);
    // The rounding floor is 0.29 km/h (the known car at the true alignment: 0.27 km/h).
    EXPECT_LT(r.comparison[0].speed_rms_mps * 3.6, 0.5);
    EXPECT_LT(r.comparison[0].speed_rms_mps, 0.2 * r.start_comparison[0].speed_rms_mps);
    EXPECT_NEAR(r.comparison[0].lap_time_model_s, synthetic().known_lap.lap_time_s, 0.05);
  }
}

TEST(CarFitSynthetic, NlpRefinementAtTheTrueAlignmentRecoversTheKnownCar) {
  // Step 2 alone, without the alignment: the lap-NLP refinement from the perturbed start car with
  // the samples at their true places.
  engine::ident::RefineSettings settings;
  settings.model = engine::ident::LapModel::kNlp;
  const AlignedLap al = exactly_aligned();
  const auto r = engine::ident::refine_car(start_car(), kFitted, synthetic().problem.track,
                                           synthetic().problem.rules, {al}, settings);
  ASSERT_FALSE(r.lap_failed) << r.reason;
  std::printf("refinement at the true alignment: %s, cost %.3f -> %.3f\n", r.stage.message.c_str(),
              r.stage.cost_start, r.stage.cost_end);
  for (const auto p : kFitted)
    std::printf("  %-12s known %10.4f fitted %10.4f\n", engine::ident::to_string(p),
                engine::ident::parameter_value(known_car(), p),
                engine::ident::parameter_value(r.car, p));
  EXPECT_TRUE(r.stage.converged) << r.stage.message;
  expect_known_car(r.car, "refine_car");
}

}  // namespace
}  // namespace pitwall::car_fit_synthetic_test
