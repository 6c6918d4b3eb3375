// Validation of LapProblem and LapOptions: every value the NLP relies on, each problem naming
// its field and the limit it broke.
#include <cmath>
#include <string>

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

void check_car(const Car& car, Checker& c) {
  c.positive("car.mass_nominal_kg", car.mass_nominal_kg);
  c.non_negative("car.cd0_kg_per_m", car.cd0_kg_per_m);
  c.non_negative("car.cd1_kg", car.cd1_kg);
  c.non_negative("car.c_roll", car.c_roll);
  c.in_range("car.c_s", car.c_s, 1e-3, 1.0, "(0, 1]");
  c.positive("car.gravity_mps2", car.gravity_mps2);
  c.positive("car.h_lhv_j_per_kg", car.h_lhv_j_per_kg);
  c.in_range("car.eta_e_wg_closed", car.eta_e_wg_closed, 1e-3, 1.0, "(0, 1)");
  c.in_range("car.eta_e_wg_open", car.eta_e_wg_open, 1e-3, 1.0, "(0, 1)");
  c.non_negative("car.p_e0_w", car.p_e0_w);
  if (car.has_mgu_h) {
    // (29) needs P_h <= 0 at every waste-gate position.
    c.in_range("car.eta_h_wg_closed", car.eta_h_wg_closed, -1.0, 0.0, "[-1, 0]");
    c.in_range("car.eta_h_wg_open", car.eta_h_wg_open, -1.0, 0.0, "[-1, 0]");
  }
  c.non_negative("car.alpha_k_per_w", car.alpha_k_per_w);
  c.non_negative("car.alpha_h_per_w", car.alpha_h_per_w);
  c.non_negative("car.alpha_b_per_w", car.alpha_b_per_w);
  c.non_negative("car.p_aux_w", car.p_aux_w);
  c.non_negative("car.mgu_k_power_max_w", car.mgu_k_power_max_w);
  for (const auto& [name, axis] :
       {std::pair<const char*, const EnvelopeAxis*>{"lateral", &car.lateral},
        {"traction", &car.traction},
        {"braking", &car.braking}}) {
    const std::string f = std::string("car.") + name + ".";
    c.non_negative(f + "quadratic_n_s2_per_m2", axis->quadratic_n_s2_per_m2);
    c.non_negative(f + "linear_n_s_per_m", axis->linear_n_s_per_m);
    c.positive(f + "constant_n", axis->constant_n);
  }
  c.positive("car.k_bb_tot", car.k_bb_tot);
  c.non_negative("car.k_bb_fric", car.k_bb_fric);
}

void check_rules(const Regulations& r, double h_lhv, Checker& c) {
  const double p_f_max = fuel_power_max_w(r, h_lhv);
  if (!(std::isfinite(p_f_max) && p_f_max > 0.0))
    c.add("rules.fuel_mass_flow_max_kg_per_s",
          "the fuel power limit (27) must be finite and positive (set a mass or energy flow limit)",
          "0 < P_f,max < inf");
  if (!(r.mgu_k_power_max_w >= 0.0))
    c.add("rules.mgu_k_power_max_w", "must be zero or positive", ">= 0");
  if (!(r.es_to_k_max_per_lap_j >= 0.0))
    c.add("rules.es_to_k_max_per_lap_j", "must be zero or positive", ">= 0");
  if (!(r.k_to_es_max_per_lap_j >= 0.0))
    c.add("rules.k_to_es_max_per_lap_j", "must be zero or positive", ">= 0");
}

}  // namespace

std::vector<FieldProblem> lap_problem_problems(const LapProblem& p) {
  std::vector<FieldProblem> out;
  Checker c(out);
  check_track(p.track, c);
  check_car(p.car, c);
  check_rules(p.rules, p.car.h_lhv_j_per_kg, c);
  c.positive("mass_kg", p.mass_kg);
  c.non_negative("fuel_j", p.fuel_j);
  c.finite("battery_delta_j", p.battery_delta_j);
  c.finite("battery_init_j", p.battery_init_j);
  if (p.variant.battery_path_bounds) {
    c.positive("rules.battery_window_j", p.rules.battery_window_j);
    c.in_range("battery_init_j", p.battery_init_j, 0.0, p.rules.battery_window_j,
               "[0, rules.battery_window_j] (40)-(41)");
  }
  if (p.variant.pit != PitVariant::kNone) {
    if (!p.track.has_pit_lane())
      c.add("variant.pit", "the track has no pit lane (pit_entry_m / pit_exit_m)",
            "track with a pit lane");
    c.positive("rules.pit_lane_speed_limit_mps", p.rules.pit_lane_speed_limit_mps);
  }
  return out;
}

void validate_lap_problem(const LapProblem& problem) {
  auto problems = lap_problem_problems(problem);
  if (!problems.empty()) throw InputError(std::move(problems));
}

std::vector<FieldProblem> LapOptions::problems() const {
  std::vector<FieldProblem> out;
  Checker c(out);
  c.in_range("tolerance", tolerance, 1e-12, 1e-2, "[1e-12, 1e-2]");
  if (max_iterations < 1 || max_iterations > 100000)
    c.add("max_iterations", "is out of range", "[1, 100000]");
  c.in_range("max_cpu_time_s", max_cpu_time_s, 1e-3, 86400.0, "(0, 86400] s (always set)");
  c.in_range("relaxation.brake_balance_tolerance_w", relaxation.brake_balance_tolerance_w, 1e-6,
             1e5, "[1e-6, 1e5] W");
  c.in_range("relaxation.mgu_k_split_weight_s", relaxation.mgu_k_split_weight_s, 0.0, 1e6,
             "[0, 1e6]");
  if (!(relaxation.fixed_regime_mu_init == 0.0 ||
        (relaxation.fixed_regime_mu_init >= 1e-9 && relaxation.fixed_regime_mu_init <= 1.0)))
    c.add("relaxation.fixed_regime_mu_init", "is out of range", "0 (off) or [1e-9, 1]");
  c.in_range("relaxation.regime_search_weight_s", relaxation.regime_search_weight_s, 0.0, 1.0,
             "[0, 1] s per (10 kN)^2 (0: off)");
  c.in_range("relaxation.regime_search_min_gap_s", relaxation.regime_search_min_gap_s, 0.0, 100.0,
             "[0, 100] s (0: always search)");
  if (print_level < 0 || print_level > 12) c.add("print_level", "is out of range", "[0, 12]");
  if (!(mumps_pivot_order >= 0 && mumps_pivot_order <= 7))
    c.add("mumps_pivot_order", "is out of range", "[0, 7]");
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
