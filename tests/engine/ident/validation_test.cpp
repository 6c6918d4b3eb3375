// What the car fit refuses (car_fit_problem_problems, CarFitOptions::problems, fit_car's
// kInvalidInput) naming the field, and the fit parameters' names and values (fit_parameters.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "engine/ident/car_fit.hpp"
#include "engine/qss/qss.hpp"
#include "tests/engine/ident/ident_fixtures.hpp"

namespace pitwall {
namespace {

using engine::FieldProblem;
using engine::ident::CarFitOptions;
using engine::ident::CarFitProblem;
using engine::ident::FitParameter;

// A valid problem: the public car's QSS lap on Sakhir at 10 m as the measured lap.
const CarFitProblem& valid_problem() {
  static const CarFitProblem problem = [] {
    CarFitProblem p;
    p.track = ident_fixtures::sakhir(10.0);
    p.start_car = ident_fixtures::public_car();
    p.rules = ident_fixtures::rules_2014_2021();
    engine::QssOptions q;
    q.mass_kg = 754.0;
    const engine::QssResult r = engine::simulate_qss(p.track, p.start_car, p.rules, q);
    ident_fixtures::FeedDegradation d;
    d.distance_scale = 1.003;
    const auto lap = ident_fixtures::feed_lap(
        {p.track.length_m, r.lap_time_s, p.track.s_m, r.t_s, r.v_mps}, d, "qss.csv");
    p.laps.push_back({lap, {754.0, -3.5e6, 4e6}});
    return p;
  }();
  return problem;
}

bool names(const std::vector<FieldProblem>& problems, const std::string& field) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const FieldProblem& q) { return q.field == field; });
}

std::string listing(const std::vector<FieldProblem>& problems) {
  std::string s;
  for (const auto& q : problems) s += q.field + ": " + q.message + " (" + q.limit + "); ";
  return s;
}

TEST(CarFitValidation, TheValidProblemHasNoProblems) {
  const auto p = engine::ident::car_fit_problem_problems(valid_problem());
  EXPECT_TRUE(p.empty()) << listing(p);
  EXPECT_NO_THROW(engine::ident::validate_car_fit_problem(valid_problem()));
  EXPECT_TRUE(CarFitOptions{}.IsValid()) << listing(CarFitOptions{}.problems());
}

TEST(CarFitValidation, MeasuredLengthMoreThanThreePercentOffTheLine) {
  CarFitProblem p = valid_problem();
  const double line = p.track.length_m;
  p.laps[0].lap.measured_length_m = 1.029 * line;  // within 3 %: accepted
  EXPECT_FALSE(names(engine::ident::car_fit_problem_problems(p), "laps[0].measured_length_m"));
  for (const double factor : {1.031, 0.969, 1.5}) {
    p.laps[0].lap.measured_length_m = factor * line;
    const auto problems = engine::ident::car_fit_problem_problems(p);
    EXPECT_TRUE(names(problems, "laps[0].measured_length_m"))
        << factor << ": " << listing(problems);
  }
  p.laps[0].lap.measured_length_m = 0.0;
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].measured_length_m"));
}

TEST(CarFitValidation, MassOutsideCarToCarPlusTank) {
  CarFitProblem p = valid_problem();
  const engine::Car& car = p.start_car;  // 752 kg, 110 kg tank
  for (const double m : {car.mass_car_kg, car.mass_car_kg + car.fuel_tank_capacity_kg}) {
    p.laps[0].conditions.mass_kg = m;
    EXPECT_FALSE(names(engine::ident::car_fit_problem_problems(p), "laps[0].conditions.mass_kg"))
        << m;
  }
  for (const double m :
       {car.mass_car_kg - 1.0, car.mass_car_kg + car.fuel_tank_capacity_kg + 1.0}) {
    p.laps[0].conditions.mass_kg = m;
    EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].conditions.mass_kg"))
        << m;
  }
}

TEST(CarFitValidation, BatteryOutsideTheWindow) {
  CarFitProblem p = valid_problem();  // window 4 MJ
  auto problems_with = [&](double delta, double init) {
    p.laps[0].conditions.battery_delta_j = delta;
    p.laps[0].conditions.battery_init_j = init;
    return engine::ident::car_fit_problem_problems(p);
  };
  EXPECT_TRUE(problems_with(-4e6, 4e6).empty());
  EXPECT_TRUE(problems_with(4e6, 0.0).empty());
  EXPECT_TRUE(names(problems_with(-4.1e6, 4e6), "laps[0].conditions.battery_delta_j"));
  EXPECT_TRUE(names(problems_with(0.0, 4.1e6), "laps[0].conditions.battery_init_j"));
  EXPECT_TRUE(names(problems_with(0.0, -0.1e6), "laps[0].conditions.battery_init_j"));
  // Each within the window, but the lap would end outside it.
  EXPECT_TRUE(names(problems_with(-3e6, 2e6), "laps[0].conditions.battery_delta_j"));
  EXPECT_TRUE(names(problems_with(3e6, 2e6), "laps[0].conditions.battery_delta_j"));
}

TEST(CarFitValidation, DuplicateAndMissingParameters) {
  CarFitProblem p = valid_problem();
  p.parameters = {FitParameter::kC1, FitParameter::kCd0, FitParameter::kC1};
  auto problems = engine::ident::car_fit_problem_problems(p);
  ASSERT_TRUE(names(problems, "parameters")) << listing(problems);
  const auto it = std::find_if(problems.begin(), problems.end(),
                               [](const FieldProblem& q) { return q.field == "parameters"; });
  EXPECT_NE(it->message.find("c1"), std::string::npos) << it->message;
  p.parameters.clear();
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "parameters"));
  EXPECT_THROW(engine::ident::validate_car_fit_problem(p), engine::InputError);
}

TEST(CarFitValidation, BadSamplesAndLaps) {
  CarFitProblem p = valid_problem();
  p.laps[0].lap.time_s[5] = p.laps[0].lap.time_s[4];
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].time_s[5]"));
  p = valid_problem();
  p.laps[0].lap.distance_m[7] = p.laps[0].lap.distance_m[6] - 1.0;
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].distance_m[7]"));
  p = valid_problem();
  p.laps[0].lap.speed_mps[9] = 401.0 / 3.6;
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].speed_mps[9]"));
  p = valid_problem();
  p.laps[0].lap.speed_mps.pop_back();
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0]"));
  p = valid_problem();
  p.laps[0].lap.lap_time_s = 0.0;
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps[0].lap_time_s"));
  p = valid_problem();
  p.laps.clear();
  EXPECT_TRUE(names(engine::ident::car_fit_problem_problems(p), "laps"));
  // The second lap is named by its index.
  p = valid_problem();
  p.laps.push_back(p.laps[0]);
  p.laps[1].conditions.mass_kg = 700.0;
  const auto problems = engine::ident::car_fit_problem_problems(p);
  EXPECT_TRUE(names(problems, "laps[1].conditions.mass_kg"));
  EXPECT_FALSE(names(problems, "laps[0].conditions.mass_kg"));
}

TEST(CarFitValidation, OptionsOutOfRange) {
  struct Case {
    const char* field;
    void (*set)(CarFitOptions&);
  };
  const Case cases[] = {
      {"smoothing_half_window_s", [](CarFitOptions& o) { o.smoothing_half_window_s = 0.01; }},
      {"speed_band_mps", [](CarFitOptions& o) { o.speed_band_mps = 60.0; }},
      {"envelope_rank", [](CarFitOptions& o) { o.envelope_rank = 0; }},
      {"max_shift_m", [](CarFitOptions& o) { o.max_shift_m = -1.0; }},
      {"max_iterations", [](CarFitOptions& o) { o.max_iterations = 0; }},
      {"corner_weight", [](CarFitOptions& o) { o.corner_weight = -1.0; }},
      {"top_speed_weight", [](CarFitOptions& o) { o.top_speed_weight = 101.0; }},
      {"corner_prominence_mps", [](CarFitOptions& o) { o.corner_prominence_mps = 0.0; }},
      {"smoothing_half_window_s",
       [](CarFitOptions& o) {
         o.smoothing_half_window_s = std::numeric_limits<double>::quiet_NaN();
       }},
  };
  for (const auto& c : cases) {
    CarFitOptions o;
    c.set(o);
    const auto problems = o.problems();
    EXPECT_EQ(problems.size(), 1u) << c.field << ": " << listing(problems);
    EXPECT_TRUE(names(problems, c.field)) << c.field << ": " << listing(problems);
    EXPECT_FALSE(o.IsValid());
  }
  // The lap NLP's options are checked too, under their own prefix.
  CarFitOptions o;
  o.lap_options.tolerance = -1.0;
  const auto problems = o.problems();
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0].field.rfind("lap_options.", 0), 0u) << listing(problems);
}

TEST(CarFitValidation, FitCarReturnsInvalidInputWithoutSolving) {
  CarFitProblem p = valid_problem();
  p.laps[0].conditions.mass_kg = 100.0;
  CarFitOptions o;
  o.envelope_rank = 0;
  int progress_calls = 0;
  o.on_progress = [&](const std::string&, int, double) { ++progress_calls; };
  const auto r = engine::ident::fit_car(p, o);
  EXPECT_EQ(r.status, engine::ident::CarFitStatus::kInvalidInput);
  EXPECT_FALSE(r.converged());
  EXPECT_TRUE(names(r.input_problems, "laps[0].conditions.mass_kg")) << listing(r.input_problems);
  EXPECT_TRUE(names(r.input_problems, "envelope_rank")) << listing(r.input_problems);
  EXPECT_TRUE(r.stages.empty());
  EXPECT_EQ(progress_calls, 0);
  const auto check = engine::ident::check_car(p, o);
  EXPECT_EQ(check.status, engine::ident::CarFitStatus::kInvalidInput);
  EXPECT_TRUE(names(check.input_problems, "laps[0].conditions.mass_kg"));
}

TEST(FitParameters, NamesRoundTripForAllTwelve) {
  const std::vector<std::pair<FitParameter, std::string>> all{
      {FitParameter::kC1, "c1"},
      {FitParameter::kC2, "c2"},
      {FitParameter::kC3, "c3"},
      {FitParameter::kTractionD1, "d1_traction"},
      {FitParameter::kTractionD2, "d2_traction"},
      {FitParameter::kTractionD3, "d3_traction"},
      {FitParameter::kBrakingD1, "d1_braking"},
      {FitParameter::kBrakingD2, "d2_braking"},
      {FitParameter::kBrakingD3, "d3_braking"},
      {FitParameter::kCd0, "cd0"},
      {FitParameter::kEngineEfficiency, "eta_e"},
      {FitParameter::kBrakeBalance, "k_bb_tot"},
  };
  std::set<std::string> seen;
  for (const auto& [parameter, name] : all) {
    EXPECT_EQ(engine::ident::to_string(parameter), name);
    const auto back = engine::ident::fit_parameter_from_string(name);
    ASSERT_TRUE(back.has_value()) << name;
    EXPECT_EQ(*back, parameter) << name;
    EXPECT_TRUE(seen.insert(name).second) << name;
  }
  EXPECT_FALSE(engine::ident::fit_parameter_from_string("C1").has_value());
  EXPECT_FALSE(engine::ident::fit_parameter_from_string("d1").has_value());
  EXPECT_FALSE(engine::ident::fit_parameter_from_string("").has_value());
  EXPECT_FALSE(engine::ident::fit_parameter_from_string("cd0 ").has_value());
  // The default set: the three half-ellipses and cd0.
  const auto defaults = engine::ident::default_fit_parameters();
  EXPECT_EQ(defaults.size(), 10u);
  EXPECT_EQ(std::set<FitParameter>(defaults.begin(), defaults.end()).size(), 10u);
  EXPECT_EQ(std::count(defaults.begin(), defaults.end(), FitParameter::kEngineEfficiency), 0);
  EXPECT_EQ(std::count(defaults.begin(), defaults.end(), FitParameter::kBrakeBalance), 0);
}

TEST(FitParameters, SetAndGetEveryParameter) {
  const engine::Car start = ident_fixtures::public_car();
  const std::vector<std::pair<FitParameter, double engine::Car::*>> plain{
      {FitParameter::kCd0, &engine::Car::cd0_kg_per_m},
      {FitParameter::kBrakeBalance, &engine::Car::k_bb_tot},
  };
  int index = 0;
  for (const auto p :
       {FitParameter::kC1, FitParameter::kC2, FitParameter::kC3, FitParameter::kTractionD1,
        FitParameter::kTractionD2, FitParameter::kTractionD3, FitParameter::kBrakingD1,
        FitParameter::kBrakingD2, FitParameter::kBrakingD3, FitParameter::kCd0,
        FitParameter::kBrakeBalance}) {
    engine::Car car = start;
    const double value = 0.123 + index++;
    engine::ident::set_parameter_value(car, p, value);
    EXPECT_EQ(engine::ident::parameter_value(car, p), value) << engine::ident::to_string(p);
    // Only that parameter moved: setting it back gives the start car's values everywhere.
    engine::ident::set_parameter_value(car, p, engine::ident::parameter_value(start, p));
    for (const auto q : engine::ident::default_fit_parameters())
      EXPECT_EQ(engine::ident::parameter_value(car, q), engine::ident::parameter_value(start, q));
  }
  // Each maps to its own field.
  engine::Car car = start;
  engine::ident::set_parameter_value(car, FitParameter::kC2, 41.0);
  engine::ident::set_parameter_value(car, FitParameter::kTractionD3, 9000.0);
  engine::ident::set_parameter_value(car, FitParameter::kBrakingD1, 2.5);
  engine::ident::set_parameter_value(car, FitParameter::kCd0, 1.1);
  engine::ident::set_parameter_value(car, FitParameter::kBrakeBalance, 0.6);
  EXPECT_EQ(car.lateral.linear_n_s_per_m, 41.0);
  EXPECT_EQ(car.traction.constant_n, 9000.0);
  EXPECT_EQ(car.braking.quadratic_n_s2_per_m2, 2.5);
  EXPECT_EQ(car.cd0_kg_per_m, 1.1);
  EXPECT_EQ(car.k_bb_tot, 0.6);
  EXPECT_EQ(car.lateral.quadratic_n_s2_per_m2, start.lateral.quadratic_n_s2_per_m2);
}

TEST(FitParameters, EngineEfficiencyScalesBothWastegateEnds) {
  const engine::Car start = ident_fixtures::public_car();  // 0.489 closed, 0.5097 open
  engine::Car car = start;
  EXPECT_EQ(engine::ident::parameter_value(car, FitParameter::kEngineEfficiency),
            start.eta_e_wg_closed);
  const double target = 0.45;
  engine::ident::set_parameter_value(car, FitParameter::kEngineEfficiency, target);
  EXPECT_DOUBLE_EQ(car.eta_e_wg_closed, target);
  EXPECT_DOUBLE_EQ(car.eta_e_wg_open, start.eta_e_wg_open * target / start.eta_e_wg_closed);
  // The shape of (28) is kept: the ratio of the two ends.
  EXPECT_DOUBLE_EQ(car.eta_e_wg_open / car.eta_e_wg_closed,
                   start.eta_e_wg_open / start.eta_e_wg_closed);
  EXPECT_EQ(car.p_e0_w, start.p_e0_w);
  // And back.
  engine::ident::set_parameter_value(car, FitParameter::kEngineEfficiency, start.eta_e_wg_closed);
  EXPECT_NEAR(car.eta_e_wg_open, start.eta_e_wg_open, 1e-15);
}

TEST(FitParameters, StatusNames) {
  EXPECT_STREQ(engine::ident::to_string(engine::ident::CarFitStatus::kConverged), "converged");
  EXPECT_STREQ(engine::ident::to_string(engine::ident::CarFitStatus::kNotConverged),
               "not_converged");
  EXPECT_STREQ(engine::ident::to_string(engine::ident::CarFitStatus::kLapFailed), "lap_failed");
  EXPECT_STREQ(engine::ident::to_string(engine::ident::CarFitStatus::kInvalidInput),
               "invalid_input");
}

}  // namespace
}  // namespace pitwall
