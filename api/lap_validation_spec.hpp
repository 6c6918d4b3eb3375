#pragma once
// What `pitwall validate lap` solves and what it holds the solutions to, as data: the scenarios
// (which laps: track, allocation, variant, model switches) and the checks (what is measured,
// the reference it is compared with, the tolerance, and why). api/lap_validation.cpp runs them,
// api/lap_validation_doc.cpp renders docs/validation.md from the results. The definitions and
// the page's template hash to one value (definitions_hash) that the page records, so a page
// written before the definitions changed is recognisably stale.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_use_case.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api::lap_validation {

inline constexpr double kMj = 1e6;

// The paper's figures (Duhr et al. 2023) the checks and the page compare with.
inline constexpr double kPaperMassSensBahrain = 0.0351;  // s/kg, §V mass-sensitivity table
inline constexpr double kPaperMassSensSpa = 0.0528;      // s/kg, §V mass-sensitivity table
inline constexpr double kPaperLapBahrainS = 101.0;  // Fig. 5 text: "a lap time of roughly 101 s"
inline constexpr double kPaperKinkPct = 105.0;      // Fig. 8: the kink, % of nominal ΔE_f
// Fig. 5's scenarios, in the paper's absolute MJ. The paper does not print its nominal
// allocation; with the 2014-18 race fuel of 100 kg over 57 laps its nominal is 100/110 of ours,
// so the scenarios are scaled by our race fuel / 100 kg (the page says so).
inline constexpr double kPaperRaceFuelKg = 100.0;
inline constexpr double kFig5LightFuelMj = 78.1, kFig5LightBatteryMj = -1.0;
inline constexpr double kFig5LightMassKg = 760.0;
inline constexpr double kFig5HeavyFuelMj = 70.0, kFig5HeavyBatteryMj = 0.0;
inline constexpr double kFig5HeavyMassKg = 860.0;

// Model switches a scenario applies to the resolved problem.
enum class Tweak {
  kNone,
  kFreeFuel,   // (36) dropped: the free-fuel lap
  kLimitsOff,  // (36), (39), per-lap MGU-K limits and brake balance off: the QSS lap's problem
  kEnvelope,  // weight terms c3, d3 of (48)-(50) × weight_factor, aero terms c1, d1 × aero_factor
};

// One lap to solve. Omitted parameters are the track's nominal allocation (§V).
struct Scenario {
  std::string id;
  std::string label;
  std::string section;     // the page's section it belongs to
  std::string track;       // built-in track
  bool fine_step = false;  // at the request's fine_step_m (the convergence check) instead of step_m
  // ΔE_f, one of: the paper's figure in MJ scaled by our race fuel / kPaperRaceFuelKg; a
  // percentage of nominal; nominal + an offset; nominal (none of them).
  std::optional<double> paper_fuel_mj;
  std::optional<double> fuel_pct_nominal;
  std::optional<double> fuel_offset_mj;
  std::optional<double> battery_mj;
  std::optional<double> mass_kg;         // absolute, or:
  std::optional<double> mass_offset_kg;  // nominal + offset
  std::optional<double> battery_init_mj;
  std::string variant = "nominal";
  Tweak tweak = Tweak::kNone;
  double weight_factor = 1.0, aero_factor = 1.0;  // kEnvelope only
  bool quick = true;  // part of the --quick run (false: the slow rising branch of Fig. 8)
};

// A solved scenario.
struct Case {
  const Scenario* scenario = nullptr;
  engine::LapProblem problem;
  engine::LapSolution sol;
  bool ok() const { return sol.converged(); }
  double t() const;      // lap time, s; NaN unless converged
  double dfuel() const;  // dT/dΔE_f, s/MJ; NaN without valid sensitivities
  double dbatt() const;  // dT/dΔE_b, s/MJ
  double dmass() const;  // dT/dm, s/kg
};

// Everything a check or the page reads: the solved cases by scenario id, the nominal laps, and
// the QSS laps of the limits-off cases (by case id).
struct Results {
  double step_m = 5.0;
  double fine_step_m = 2.5;
  std::map<std::string, NominalLap> nominal;  // by track
  std::map<std::string, Case> cases;
  std::map<std::string, engine::QssResult> qss;
  std::vector<std::string> sweep;  // the Fig. 8 cases that ran, in order of ΔE_f

  bool has(const std::string& id) const { return cases.count(id) != 0; }
  const Case& at(const std::string& id) const;
};

// How a measured value is compared with its reference.
enum class Op {
  kAbove,     // value > reference
  kBelow,     // value < reference
  kAtMost,    // value <= reference
  kBetween,   // reference <= value <= upper
  kEqual,     // value == reference (counts)
  kNear,      // |value − reference| < tolerance × basis + floor
  kNearOrOn,  // |value − reference| <= tolerance × basis + floor
  kHolds,     // a property that holds or not (value 1 or 0); the note says which
};

struct Criterion {
  Op op = Op::kHolds;
  double reference = 0.0;         // a measurement may supply it instead (from_measurement)
  double upper = 0.0;             // kBetween
  double tolerance = 0.0;         // kNear, kNearOrOn
  double floor = 0.0;             // kNear, kNearOrOn: added to the tolerance, in the value's unit
  bool relative = false;          // tolerance × |reference| (or × the measurement's basis)
  bool from_measurement = false;  // the reference is measured too (finite differences, counts)
};

// What a metric measures on the results.
struct Measured {
  double value = std::nan("");
  std::optional<double> reference;  // with Criterion::from_measurement
  std::optional<double> basis;      // the relative tolerance's basis, when not the reference
  bool valid = true;                // false: a solve it needs failed (the check fails)
  std::string text;                 // the value as the page prints it; empty: from the format
};

struct Check {
  std::string id;  // the page's placeholders name checks by id: {{check.<id>.value}}
  std::string section;
  std::string name;
  bool informational = false;  // a comparison with the paper, not a pass/fail property
  Criterion criterion;
  // Printing: value × display_scale with value_format, reference and tolerance with
  // ref_format, followed by the unit.
  std::string unit;
  double display_scale = 1.0;
  std::string value_format = "%.4g";
  std::string ref_format = "%.4g";
  std::string basis_text;  // what a relative tolerance is relative to, when not the reference
  std::string note;        // printed after the expected value: where the reference comes from
  std::string why;         // why this is checked and why this bar
  std::vector<std::string> needs;  // scenario ids; the check runs only when all of them ran
  std::function<Measured(const Results&)> measure;
};

// A check's outcome.
struct Outcome {
  const Check* check = nullptr;
  Measured measured;
  double reference = std::nan("");
  double tolerance = std::nan("");  // the absolute tolerance applied (kNear, kNearOrOn)
  bool pass = false;
  std::string value_text;
  std::string expected_text;
  std::string result_text() const;  // pass / **FAIL** / agrees / differs
};

const std::vector<Scenario>& scenarios();
const std::vector<Check>& checks();

// The check applied to the results.
Outcome evaluate(const Check& check, const Results& results);

// The scenarios and checks as JSON (the measure functions by check id), hashed with the page's
// template into definitions_hash().
nlohmann::json definitions_json();
std::string definitions_hash();

std::string fmt(double x, const char* spec = "%.4g");
std::string pct(double x);  // 0.123 -> "12.3 %"

}  // namespace pitwall::api::lap_validation
