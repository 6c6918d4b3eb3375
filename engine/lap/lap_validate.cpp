// Validation of LapProblem and LapOptions: every value the NLP relies on, each problem naming
// its field and the limit it broke.
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/lap/lap_limits.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine {
namespace {

class Checker {
 public:
  explicit Checker(std::vector<FieldProblem>& out) : out_(out) {}
  void finite(const std::string& field, double v) {
    if (!std::isfinite(v)) add(field, "must be a finite number", "finite");
  }
  void positive(const std::string& field, double v) {
    if (!(std::isfinite(v) && v > 0.0)) add(field, "must be positive", "> 0");
  }
  void non_negative(const std::string& field, double v) {
    if (!(std::isfinite(v) && v >= 0.0)) add(field, "must be zero or positive", ">= 0");
  }
  void in_range(const std::string& field, double v, double lo, double hi,
                const std::string& limit) {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) add(field, "is out of range", limit);
  }
  void add(const std::string& field, const std::string& message, const std::string& limit) {
    out_.push_back({field, message, limit});
  }

 private:
  std::vector<FieldProblem>& out_;
};

constexpr std::size_t kMinNodes = 8;

// "name[i]", built by appending (GCC 12 warns falsely on chained + of short strings).
std::string indexed(const char* name, std::size_t i) {
  std::string s = name;
  s += '[';
  s += std::to_string(i);
  s += ']';
  return s;
}

void check_track(const Track& t, Checker& c) {
  const std::size_t n = t.size();
  if (n < kMinNodes) {
    c.add("track.s_m", "has " + std::to_string(n) + " samples", ">= " + std::to_string(kMinNodes));
    return;
  }
  if (t.curvature_per_m.size() != n)
    c.add("track.curvature_per_m", "has a different length than s_m", "one value per sample");
  if (t.slope_rad.size() != n)
    c.add("track.slope_rad", "has a different length than s_m", "one value per sample");
  c.positive("track.step_m", t.step_m);
  c.positive("track.length_m", t.length_m);
  if (!(t.step_m > 0.0 && t.length_m > 0.0)) return;
  if (std::abs(static_cast<double>(n) * t.step_m - t.length_m) > 1e-6 * t.length_m)
    c.add("track.step_m", "times the number of samples does not equal length_m",
          "n * step_m = length_m");
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(t.s_m[i] - static_cast<double>(i) * t.step_m) > 1e-6 * t.step_m) {
      c.add(indexed("track.s_m", i), "is not i * step_m", "constant step");
      break;
    }
  }
  for (std::size_t i = 0; i < t.curvature_per_m.size(); ++i) {
    if (!std::isfinite(t.curvature_per_m[i])) {
      c.add(indexed("track.curvature_per_m", i), "must be finite", "finite");
      break;
    }
  }
  for (std::size_t i = 0; i < t.slope_rad.size(); ++i) {
    if (!(std::isfinite(t.slope_rad[i]) && std::abs(t.slope_rad[i]) < 0.5)) {
      c.add(indexed("track.slope_rad", i), "is out of range", "|slope| < 0.5 rad");
      break;
    }
  }
}

// The car's and the rules' own limits (engine/model/car.hpp, regulations.hpp), named as members
// of the problem: "car.c_s", "rules.mgu_k_deploy_taper[0].v_mps".
void append_prefixed(std::vector<FieldProblem> problems, const std::string& prefix,
                     std::vector<FieldProblem>& out) {
  for (auto& p : problems) {
    p.field = prefix + p.field;
    out.push_back(std::move(p));
  }
}

}  // namespace

std::vector<FieldProblem> lap_problem_problems(const LapProblem& p) {
  std::vector<FieldProblem> out;
  Checker c(out);
  check_track(p.track, c);
  // With both valid, the fuel power limit P_f,max (27) is finite and positive.
  append_prefixed(p.car.problems(), "car.", out);
  append_prefixed(p.rules.problems(), "rules.", out);
  c.positive("mass_kg", p.mass_kg);
  c.non_negative("fuel_j", p.fuel_j);
  c.finite("battery_delta_j", p.battery_delta_j);
  c.finite("battery_init_j", p.battery_init_j);
  if (p.variant.battery_path_bounds) {
    c.in_range("battery_init_j", p.battery_init_j, 0.0, p.rules.battery_window_j,
               "[0, rules.battery_window_j] (40)-(41)");
  }
  if (p.overtake && p.rules.mgu_k_overtake_taper.empty())
    c.add("rules.mgu_k_overtake_taper",
          "is empty: regulations '" + p.rules.name +
              "' have no Overtake (C5.2.8(ii)), so a lap "
              "with overtake cannot be solved under them",
          "an Overtake curve, or overtake off");
  for (std::size_t i = 0; i < p.track.straight_mode_zones.size(); ++i) {
    const TrackZone& z = p.track.straight_mode_zones[i];
    const std::string field = indexed("track.straight_mode_zones", i);
    if (!(std::isfinite(z.start_m) && std::isfinite(z.end_m) && z.start_m >= 0.0 &&
          z.end_m >= 0.0 && z.start_m < p.track.length_m && z.end_m <= p.track.length_m &&
          z.start_m != z.end_m))
      c.add(field, "is not a range of the line",
            "0 <= start_m < length_m, 0 <= end_m <= length_m, start_m != end_m");
  }
  // A run of several laps (engine/race_direct/): the track holds them, one grid each.
  const std::size_t n = p.track.size();
  if (p.laps < 1 || p.laps > kLapsPerRunMax || (n > 0 && n % static_cast<std::size_t>(p.laps) != 0))
    c.add("laps",
          "is " + std::to_string(p.laps) + " for a track of " + std::to_string(n) + " samples",
          "1.." + std::to_string(kLapsPerRunMax) + ", dividing the track's samples");
  auto per_interval = [&](const char* field, const std::vector<double>& values, bool positive) {
    if (values.empty()) return;
    if (values.size() != n) {
      c.add(field, "has " + std::to_string(values.size()) + " values",
            "one per track sample (" + std::to_string(n) + "), or none");
      return;
    }
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(values[i]) || (positive && !(values[i] > 0.0))) {
        c.add(indexed(field, i), "is not " + std::string(positive ? "positive" : "finite"),
              positive ? "> 0" : "finite");
        return;
      }
  };
  if (!p.lap_pit.empty()) {
    if (static_cast<int>(p.lap_pit.size()) != p.laps)
      c.add("lap_pit", "has " + std::to_string(p.lap_pit.size()) + " laps",
            "one per lap of the run (" + std::to_string(p.laps) + "), or none");
    const bool stops = std::any_of(p.lap_pit.begin(), p.lap_pit.end(),
                                   [](PitVariant v) { return v != PitVariant::kNone; });
    if (stops && !p.track.has_pit_lane())
      c.add("lap_pit", "the track has no pit lane (pit_entry_m / pit_exit_m)",
            "track with a pit lane");
  }
  per_interval("interval_mass_kg", p.interval_mass_kg, true);
  per_interval("fuel_price_s_per_j", p.fuel_price_s_per_j, false);
  if (p.variant.pit != PitVariant::kNone) {
    if (!p.track.has_pit_lane())
      c.add("variant.pit", "the track has no pit lane (pit_entry_m / pit_exit_m)",
            "track with a pit lane");
  }
  return out;
}

void validate_lap_problem(const LapProblem& problem) {
  auto problems = lap_problem_problems(problem);
  if (!problems.empty()) throw InputError(std::move(problems));
}

std::vector<FieldProblem> LapOptions::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(lap_options_limit_table(), *this, namer, "", out);
  // A setting no request sets: not a row of the table.
  if (print_level < 0 || print_level > 12) {
    if (const auto n = name_field(namer, "print_level"))
      out.push_back({n->field, "is out of range", "[0, 12]"});
  }
  return out;
}

void LapOptions::validate() const {
  auto p = problems();
  if (!p.empty()) throw InputError(std::move(p));
}

const char* to_string(LapStatus status) {
  switch (status) {
    case LapStatus::kOptimal:
      return "optimal";
    case LapStatus::kAcceptable:
      return "acceptable";
    case LapStatus::kInfeasible:
      return "infeasible";
    case LapStatus::kIterationLimit:
      return "iteration_limit";
    case LapStatus::kTimeLimit:
      return "time_limit";
    case LapStatus::kNumericalFailure:
      return "numerical_failure";
    case LapStatus::kInvalidInput:
      return "invalid_input";
    case LapStatus::kBusy:
      return "busy";
  }
  return "unknown";
}

}  // namespace pitwall::engine
