#include "engine/lap/lap_solver.hpp"

#include <fmt/format.h>
#include <malloc.h>
#include <IpIpoptApplication.hpp>
#include <IpJournalist.hpp>
#include <IpSolveStatistics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <memory>
#include <sstream>
#include <string>

#include "engine/lap/lap_guess.hpp"
#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_postprocess.hpp"
#include "engine/lap/lap_setup.hpp"
#include "engine/lap/rising_tangent.hpp"
#include "engine/model/cached_mumps.hpp"
#include "engine/model/ipopt_adapter.hpp"
#include "engine/model/ipopt_capture.hpp"
#include "engine/model/physics.hpp"

namespace pitwall::engine {
namespace {

using Clock = std::chrono::steady_clock;
using lap::NlpLayout;
using lap::NlpSetup;

// MUMPS allocates and clears its factor storage at every factorisation; with glibc's default
// thresholds those blocks are mmap'ed and returned to the kernel each time, and the page faults
// cost 10-15 % of a solve. Keep them in the heap instead (process-wide, set once; the service
// runs solves in dedicated worker processes).
void keep_large_allocations_in_heap() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
    return true;
  }();
  (void)done;
}

Car effective_car(const Car& car, const Regulations& rules) {
  Car out = car;
  out.has_mgu_h = car.has_mgu_h && rules.mgu_h_allowed;
  return out;
}

std::string mj(double j) {
  return fmt::format("{:.4g} MJ", j / 1e6);
}

// Cheap necessary conditions, checked before Ipopt. Empty when none is violated.
std::string precheck(const LapProblem& p, const Car& car, const lap::PowerLimits& limits) {
  const Regulations& r = p.rules;
  if (p.variant.battery_path_bounds) {
    const double end = p.battery_init_j + p.battery_delta_j;
    if (end < 0.0 || end > r.battery_window_j)
      return "battery path bounds (40)-(41): E_b,init + Delta E_b = " + mj(end) +
             " lies outside the store window [0, " + mj(r.battery_window_j) + "]";
  }
  // Without (36) the fuel of the lap is bounded only by the flow limit (27) times a lap time not
  // yet known, so the MGU-H's share has no bound to check against.
  if (p.model.fuel_energy && p.model.battery_energy && p.battery_delta_j > 0.0 &&
      p.model.per_lap_mgu_k_limits && std::isfinite(r.k_to_es_max_per_lap_j)) {
    // Charge sources: MGU-K DC harvest (per-lap limit) and MGU-H DC harvest, at most
    // |eta_h,closed| of the fuel energy; auxiliaries and losses only take energy away.
    const double h_max = car.has_mgu_h ? -std::min(car.eta_h_wg_closed, car.eta_h_wg_open) : 0.0;
    const double recoverable = r.k_to_es_max_per_lap_j + h_max * p.fuel_j;
    if (p.battery_delta_j > recoverable)
      return "battery charge Delta E_b = " + mj(p.battery_delta_j) +
             " exceeds what the MGUs can recover in a lap: MGU-K -> store limit " +
             mj(r.k_to_es_max_per_lap_j) + " + MGU-H at most " + mj(h_max * p.fuel_j) +
             " from the allocated fuel";
  }
  if (p.model.battery_energy && p.battery_delta_j < 0.0 && p.model.per_lap_mgu_k_limits &&
      std::isfinite(r.es_to_k_max_per_lap_j) && limits.deploy_max_w <= 0.0 && car.p_aux_w <= 0.0)
    return "battery discharge Delta E_b = " + mj(p.battery_delta_j) +
           " but the MGU-K cannot deploy (power limit 0) and there are no auxiliaries";
  return {};
}

LapStatus map_status(Ipopt::ApplicationReturnStatus s, bool time_stop) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return LapStatus::kOptimal;
    case Ipopt::Solved_To_Acceptable_Level:
      return LapStatus::kAcceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return LapStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return LapStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return LapStatus::kTimeLimit;
    case Ipopt::User_Requested_Stop:
      return time_stop ? LapStatus::kTimeLimit : LapStatus::kNumericalFailure;
    default:
      return LapStatus::kNumericalFailure;
  }
}

// How a run starts: from the guess, from a warm start's point and multipliers, or from a point
// only (phase 2 from phase 1's point, docs/lap-solver.md "Rising branch").
enum class Start { kCold, kWarm, kPrimal };

// Ipopt settings, tuned on the Bahrain lap (docs/lap-solver.md, "Solver settings"). The lap
// time's multipliers are ~1e-3..1e-1 s per unit, so the objective is scaled up to make them
// O(1); a cold start sits on many bounds, so it is pushed 1 % inside; a monotone barrier avoids
// the adaptive rule's extra factorisations and detours. MUMPS's own scalings cost more than they
// help on this system, which is scaled by construction (lap_pieces.hpp).
// restart_mu > 0: the barrier starts there (and a warm start is pushed as far inside its bounds),
// for runs with fixed brake regimes (LapRelaxation::fixed_regime_mu_init).
void configure_ipopt(Ipopt::OptionsList& o, const LapOptions& options, Start start,
                     double restart_mu, double time_limit_s) {
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", options.print_level);
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("acceptable_tol", std::max(1e-4, 100.0 * options.tolerance));
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("max_cpu_time", time_limit_s);
  if (options.reuse_mumps_analysis) {
    cached_mumps::select(o, {.pivot_order = options.mumps_pivot_order,
                             .mem_percent = 5,
                             .eliminate_slacks = options.eliminate_slack_rows,
                             .frontal = options.frontal_factorisation});
  } else {
    o.SetStringValue("linear_solver", "mumps");
    o.SetIntegerValue("mumps_pivot_order", options.mumps_pivot_order);
    o.SetIntegerValue("mumps_permuting_scaling", 0);
    o.SetIntegerValue("mumps_scaling", 0);
    o.SetIntegerValue("mumps_mem_percent", 5);
  }
  // Iterative refinement only when the residual asks for it (Ipopt's default always does one
  // step): a back-solve less per iteration, about 10 % of a solve here (docs/lap-solver.md).
  o.SetIntegerValue("min_refinement_steps", 0);
  o.SetStringValue("print_timing_statistics", options.print_timing_statistics ? "yes" : "no");
  o.SetStringValue("nlp_scaling_method", "none");
  o.SetNumericValue("obj_scaling_factor", 100.0);
  o.SetStringValue("mu_strategy", "monotone");
  if (start == Start::kWarm) {
    const double push = restart_mu > 0.0 ? restart_mu : 1e-3;
    o.SetNumericValue("mu_init", push);
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", push);
    o.SetNumericValue("warm_start_bound_frac", push);
    o.SetNumericValue("warm_start_slack_bound_push", push);
    o.SetNumericValue("warm_start_slack_bound_frac", push);
    o.SetNumericValue("warm_start_mult_bound_push", push);
  } else {
    // A cold start, or a point without its multipliers (Ipopt estimates them).
    o.SetStringValue("warm_start_init_point", "no");
    o.SetNumericValue("mu_init", start == Start::kPrimal && restart_mu > 0.0 ? restart_mu : 1e-2);
    o.SetNumericValue("bound_push", 1e-2);
    o.SetNumericValue("bound_frac", 1e-2);
  }
  if (options.derivative_check) {
    o.SetStringValue("derivative_test", "second-order");
    o.SetNumericValue("derivative_test_tol", 1e-4);
    o.SetNumericValue("derivative_test_perturbation", 1e-7);
  }
}

// The lap's fuel price dT/dE_f in s/MJ: minus the multiplier of (36), whose row is in MJ; 0
// without that row.
double fuel_price_s_per_mj(const std::vector<double>& lambda, const lap::NlpLayout& layout) {
  const int row = layout.row(lap::Family::kFuel);
  return row >= 0 && static_cast<std::size_t>(row) < lambda.size()
             ? -lambda[static_cast<std::size_t>(row)]
             : 0.0;
}

// One Ipopt run on the NLP with the given brake regimes, from the guess or a warm start.
struct Phase {
  std::unique_ptr<lap::LapNlp> nlp;
  NlpResult result;  // of the solve (finalized = false when Ipopt reported no point)
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  double ipopt_s = 0.0;
  int iterations = 0;
  bool warm = false;
  bool init_failed = false;
  std::string checker_text;
};

Phase run_phase(const LapProblem& problem, const Car& car, const lap::PowerLimits& limits,
                const lap::ProblemData& data, const LapOptions& options,
                const std::vector<signed char>& regime, const WarmStart* warm, double time_limit_s,
                LapSolution& sol, bool primal_only = false, bool restart = false) {
  Phase out;
  NlpSetup setup = lap::build_setup(problem, car, limits, data, options, regime);
  const NlpLayout& layout = setup.layout;
  // Fixed brake regimes: the rising branch's conditioning (LapRelaxation, docs/lap-solver.md).
  const bool fixed_regimes = !regime.empty();
  setup.convex_energy_hessian = fixed_regimes && options.relaxation.fixed_regime_convex_hessian;
  setup.exact_hessian_mu = options.tolerance;
  const double restart_mu =
      fixed_regimes && restart ? options.relaxation.fixed_regime_mu_init : 0.0;
  if (warm != nullptr && !warm->empty()) {
    if (warm->layout_key == layout.key() && warm->x.size() == static_cast<std::size_t>(layout.n) &&
        warm->lambda.size() == static_cast<std::size_t>(layout.m)) {
      out.warm = true;
      setup.x0 = warm->x;
      // Keep the start inside the (possibly changed) bounds.
      for (int k = 0; k < layout.n; ++k)
        setup.x0[k] = std::clamp(setup.x0[k], setup.x_l[k], setup.x_u[k]);
      setup.z_l0 = warm->z_l;
      setup.z_u0 = warm->z_u;
      setup.lambda0 = warm->lambda;
      setup.warm_start = !primal_only;
    } else {
      sol.warnings.push_back(
          "warm start ignored: it belongs to another track sampling, variant or switch set");
    }
  }

  out.nlp = std::make_unique<lap::LapNlp>(std::move(setup));
  Ipopt::SmartPtr<IpoptAdapter> adapter =
      new IpoptAdapter(*out.nlp, {.wall_time_limit_s = time_limit_s});
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  Ipopt::SmartPtr<IpoptCaptureJournal> capture;
  const Start start = !out.warm ? Start::kCold : (primal_only ? Start::kPrimal : Start::kWarm);
  configure_ipopt(*app->Options(), options, start, restart_mu, time_limit_s);
  if (options.derivative_check) {
    capture = new IpoptCaptureJournal("pitwall-lap-capture");
    capture->SetAllPrintLevels(Ipopt::J_WARNING);
  }
  if (!options.ipopt_options.empty()) {
    std::istringstream extra(options.ipopt_options);
    if (!app->Options()->ReadFromStream(*app->Jnlst(), extra)) {
      sol.status = LapStatus::kInvalidInput;
      sol.reason = "options.ipopt_options: Ipopt rejected the extra options";
      sol.input_problems.push_back(
          {"options.ipopt_options", "Ipopt rejected them", "valid Ipopt options"});
      out.init_failed = true;
      return out;
    }
  }
  const Ipopt::ApplicationReturnStatus init = app->Initialize(std::string());
  if (init != Ipopt::Solve_Succeeded) {
    sol.status = LapStatus::kNumericalFailure;
    sol.reason = "Ipopt failed to initialise (return code " + std::to_string(init) + ")";
    out.init_failed = true;
    return out;
  }
  if (Ipopt::IsValid(capture))
    app->Jnlst()->AddJournal(Ipopt::SmartPtr<Ipopt::Journal>(Ipopt::GetRawPtr(capture)));
  const auto t_ipopt = Clock::now();
  out.status = app->OptimizeTNLP(Ipopt::GetRawPtr(adapter));
  out.ipopt_s = std::chrono::duration<double>(Clock::now() - t_ipopt).count();
  out.result = std::move(adapter->result());
  out.iterations = out.result.iterations;
  if (auto stats = app->Statistics(); Ipopt::IsValid(stats))
    out.iterations = stats->IterationCount();
  if (Ipopt::IsValid(capture)) out.checker_text = capture->text;
  return out;
}

}  // namespace

LapSolution solve_lap(const LapProblem& problem, const LapOptions& options, const WarmStart* warm) {
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  LapSolution sol;
  const IpoptSolveGuard guard;
  if (!guard.acquired()) {
    sol.status = LapStatus::kBusy;
    sol.reason =
        "another solve is running in this process; Ipopt 3.11.9 with MUMPS is not "
        "thread-safe, so run one solve per process at a time (use worker processes)";
    return sol;
  }
  sol.input_problems = lap_problem_problems(problem);
  for (auto& p : options.problems())
    sol.input_problems.push_back({"options." + p.field, p.message, p.limit});
  if (!sol.input_problems.empty()) {
    sol.status = LapStatus::kInvalidInput;
    sol.reason = InputError(sol.input_problems).what();
    return sol;
  }

  keep_large_allocations_in_heap();
  const Car car = effective_car(problem.car, problem.rules);
  const lap::PowerLimits limits = lap::power_limits(car, problem.rules);
  if (car.k_bb_tot * car.k_bb_fric >= 1.0 && problem.model.brake_balance) {
    sol.warnings.push_back(
        "k_bb_tot * k_bb_fric >= 1: (52) and (55) together cap the friction braking at a few "
        "times the MGU-K harvest power, forcing harvest in every braking zone");
  }
  if (const std::string why = precheck(problem, car, limits); !why.empty()) {
    sol.status = LapStatus::kInfeasible;
    sol.reason = why;
    sol.diagnostics.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return sol;
  }

  // ---- The NLP: phase 1 without the (55) coupling (or with the warm start's regimes), phase 2
  // with the brake regimes fixed if phase 1 burned fuel against the brakes beyond (55).
  const lap::ProblemData data = lap::build_problem_data(problem, car, limits);
  // A warm start of another layout (track sampling, variant or switch set, e.g. a lap with the
  // fuel allocation (36) offered to one without it) is dropped whole: its point, its brake
  // regimes and the tangent of its lap belong to another problem.
  if (warm != nullptr && !warm->empty()) {
    const bool regimes =
        problem.model.brake_balance && warm->brake_regime.size() == problem.track.size();
    const lap::NlpLayout l = lap::make_layout(
        static_cast<int>(problem.track.size()),
        lap::layout_rows(problem, limits,
                         regimes ? warm->brake_regime : std::vector<signed char>{}));
    if (warm->layout_key != l.key()) {
      sol.warnings.push_back(
          "warm start ignored: it belongs to another track sampling, variant or switch set");
      warm = nullptr;
    }
  }
  std::vector<signed char> regime;
  if (warm != nullptr && problem.model.brake_balance &&
      warm->brake_regime.size() == problem.track.size())
    regime = warm->brake_regime;
  // A warm start with regimes restarts the barrier when its lap is far up the rising branch: its
  // fuel price dT/dE_f (the multiplier of (36)) beyond kRestartFuelPriceSPerMj (measured: from
  // 98 to 100 MJ, default car, the plain warm start fails in 120 iterations, the restart takes
  // 82; across the kink, public car 83.8 -> 84.8 MJ, the restart costs 118 against 67).
  constexpr double kRestartFuelPriceSPerMj = 0.5;
  bool restart_warm = false;
  if (!regime.empty() && warm != nullptr) {
    const lap::NlpLayout l = lap::make_layout(static_cast<int>(problem.track.size()),
                                              lap::layout_rows(problem, limits, regime));
    restart_warm = warm->lambda.size() == static_cast<std::size_t>(l.m) &&
                   fuel_price_s_per_mj(warm->lambda, l) > kRestartFuelPriceSPerMj;
  }
  Phase phase = run_phase(problem, car, limits, data, options, regime, warm, options.max_cpu_time_s,
                          sol, false, restart_warm);
  int iterations = phase.iterations;
  double ipopt_s = phase.ipopt_s, eval_s = phase.result.evaluation_seconds;
  auto add_work = [&](const Phase& ph) {  // a further run's work, into the solve's diagnostics
    iterations += ph.iterations;
    ipopt_s += ph.ipopt_s;
    eval_s += ph.result.evaluation_seconds;
  };
  const bool phase1_converged =
      phase.status == Ipopt::Solve_Succeeded || phase.status == Ipopt::Solved_To_Acceptable_Level;
  auto converged = [](const Phase& ph) {
    return ph.status == Ipopt::Solve_Succeeded || ph.status == Ipopt::Solved_To_Acceptable_Level;
  };
  // A phase's solution as the warm start of the next phase, whose layout may differ by the
  // (55) rows (present only with fixed regimes): their multipliers start at 0.
  auto warm_from = [&](const Phase& ph, const std::vector<signed char>& next_regime) {
    const lap::NlpLayout to = lap::make_layout(static_cast<int>(problem.track.size()),
                                               lap::layout_rows(problem, limits, next_regime));
    WarmStart w;
    w.x = ph.result.x;
    w.z_l = ph.result.z_l;
    w.z_u = ph.result.z_u;
    w.lambda = lap::remap_row_values(ph.result.lambda, ph.nlp->layout(), to);
    w.layout_key = to.key();
    return w;
  };
  auto time_left = [&] {
    return std::max(
        1e-3, options.max_cpu_time_s - std::chrono::duration<double>(Clock::now() - t0).count());
  };
  // Regimes inherited from a warm start hold the solution on its side of the kink of Fig. 8.
  // If (55) binds nowhere, fuel is not burned against the brakes any more: solve again without
  // the coupling from here, and keep that solution when it passes the brake check.
  if (!regime.empty() && converged(phase) &&
      !lap::brake_balance_binds(car, data, regime, *phase.nlp, phase.result)) {
    const WarmStart from = warm_from(phase, {});
    Phase free = run_phase(problem, car, limits, data, options, {}, &from, time_left(), sol);
    add_work(free);
    if (converged(free) &&
        lap::check_brake_balance(problem, car, data, *free.nlp, free.result).residual_w <=
            options.relaxation.brake_balance_tolerance_w) {
      phase = std::move(free);
      regime.clear();
    }
  }
  if (problem.model.brake_balance && regime.empty() && phase1_converged) {
    const lap::BrakeCheck check =
        lap::check_brake_balance(problem, car, data, *phase.nlp, phase.result);
    if (check.residual_w > options.relaxation.brake_balance_tolerance_w) {
      regime = check.regime;
      const WarmStart from1 = warm_from(phase, regime);
      // Far from phase 2's feasible set (more than kRestartResidualJ of PU work against the
      // brakes beyond (55) to move elsewhere: default car 98 MJ 1.1 MJ, 100 MJ 1.8 MJ; public
      // car at the nominal 83.8 MJ 0.6 MJ), phase 2 restarts the barrier from phase 1's point
      // without its multipliers, which belong to a problem without (55) and a far lower fuel
      // price dT/dE_f (docs/lap-solver.md, "Rising branch"). Nearer, the warm start is better.
      constexpr double kRestartResidualJ = 1e6;
      const bool restart =
          options.relaxation.fixed_regime_mu_init > 0.0 && check.residual_j > kRestartResidualJ;
      phase = run_phase(problem, car, limits, data, options, regime, &from1, time_left(), sol,
                        restart, restart);
      add_work(phase);
      sol.diagnostics.brake_phases = 2;
    }
  }
  if (phase.init_failed) return sol;
  // The free-fuel lap (no (36)): phase 1 burns fuel against the brakes wherever the MGU-H gains
  // from it, so its regimes start braking zones an interval early, and phase 2, held to r < 0
  // there, ends slower than the lap at the fuel it burns (public car, Sakhir 5 m: 92.9851 s at
  // 83.65 MJ against 92.9834 s with that allocation). Braking intervals on which phase 2 applies
  // no friction braking are set to not braking and phase 2 runs again, warm, while that is
  // faster (the same lap: 92.9817 s at 83.93 MJ, the fastest of the fixed allocations).
  if (!problem.model.fuel_energy && !regime.empty() && converged(phase)) {
    constexpr int kMaxRefinements = 3;
    for (int round = 0; round < kMaxRefinements; ++round) {
      std::vector<signed char> refined = lap::without_idle_braking(
          data, regime, *phase.nlp, phase.result, options.relaxation.brake_balance_tolerance_w);
      if (refined.empty()) break;
      const WarmStart from = warm_from(phase, refined);
      Phase next = run_phase(problem, car, limits, data, options, refined, &from, time_left(), sol);
      add_work(next);
      if (next.init_failed || !converged(next) || next.result.objective >= phase.result.objective)
        break;
      phase = std::move(next);
      regime = std::move(refined);
    }
  }
  // Far up the rising branch: the regimes of a weighted free lap as a second candidate
  // (LapRelaxation::regime_search_weight_s). Right of the kink the NLP has families of minima
  // seconds apart, and which one phase 2 finds is fixed by the regimes it is given: those of
  // phase 1's lap, or inherited along a line from a point near the kink. The slow families
  // burn the surplus fuel by costlier means than more time at full power (crawling through a
  // hairpin at the 1 m/s bound, default car 102 MJ: 115.55 s), so their fuel price dT/dE_f
  // exceeds 1 / P_f,max; a lap free of (55) with the controls' squares weighted is smooth, and
  // its regimes lead phase 2 to the fast family (102 MJ: 103.21 s, docs/lap-solver.md).
  // With a warm start from lower down the line, a lap near that lap's tangent - a lower bound
  // (engine/lap/rising_tangent.hpp) - is left as it is: the search could gain at most the gap.
  const double search_weight_s = options.relaxation.regime_search_weight_s;
  if (warm != nullptr && converged(phase) && !regime.empty()) {
    if (const auto tangent = rising_tangent_s(*warm, problem, limits.fuel_power_max_w))
      sol.diagnostics.rising_tangent_gap_s = phase.result.objective - *tangent;
  }
  bool search_won = false;  // then its note says what the lap is
  const bool near_tangent =
      !std::isnan(sol.diagnostics.rising_tangent_gap_s) &&
      sol.diagnostics.rising_tangent_gap_s <= options.relaxation.regime_search_min_gap_s;
  if (!regime.empty() && search_weight_s > 0.0 && !phase.result.x.empty() && !near_tangent &&
      (!converged(phase) || fuel_price_s_per_mj(phase.result.lambda, phase.nlp->layout()) * 1e-6 >
                                1.0 / limits.fuel_power_max_w)) {
    LapOptions weighted = options;
    weighted.relaxation.control_regularization_s = search_weight_s;
    // From the current lap if it converged, else from the guess.
    const WarmStart from = warm_from(phase, {});
    Phase smooth = run_phase(problem, car, limits, data, weighted, {},
                             converged(phase) ? &from : nullptr, time_left(), sol);
    add_work(smooth);
    if (converged(smooth)) {
      const lap::BrakeCheck check =
          lap::check_brake_balance(problem, car, data, *smooth.nlp, smooth.result);
      const WarmStart from2 = warm_from(smooth, check.regime);
      const bool restart = options.relaxation.fixed_regime_mu_init > 0.0;
      Phase other = run_phase(problem, car, limits, data, options, check.regime, &from2,
                              time_left(), sol, restart, restart);
      add_work(other);
      sol.diagnostics.regime_candidates = 2;
      if (converged(other) &&
          (!converged(phase) || other.result.objective < phase.result.objective)) {
        char note[320];
        if (converged(phase))
          std::snprintf(
              note, sizeof note,
              "far up the rising branch of Fig. 8: the brake regimes of a smooth lap "
              "gave a lap %.3f s faster than the plain ones; local minima lie seconds apart "
              "here, so the lap time is the better of two (docs/lap-solver.md)",
              phase.result.objective - other.result.objective);
        else
          std::snprintf(note, sizeof note,
                        "far up the rising branch of Fig. 8: phase 2 failed with the plain brake "
                        "regimes and converged with those of a smooth lap (docs/lap-solver.md)");
        sol.warnings.push_back(note);
        search_won = true;
        phase = std::move(other);
        regime = check.regime;
        sol.diagnostics.brake_phases = 2;
      }
    }
  }

  const lap::NlpLayout& layout = phase.nlp->layout();
  sol.status = map_status(phase.status, phase.result.stopped_by_time_limit);
  sol.diagnostics.ipopt_return_code = static_cast<int>(phase.status);
  sol.diagnostics.iterations = iterations;
  sol.diagnostics.ipopt_time_s = ipopt_s;
  sol.diagnostics.evaluation_time_s = eval_s;
  sol.diagnostics.variables = layout.n;
  sol.diagnostics.constraints = layout.m;
  sol.diagnostics.warm_started = phase.warm;
  if (options.derivative_check) {
    sol.diagnostics.derivative_check_output = phase.checker_text;
    sol.diagnostics.derivative_check_errors = count_derivative_errors(phase.checker_text);
  }
  if (!phase.result.finalized || phase.result.x.empty()) {
    if (sol.status == LapStatus::kOptimal) sol.status = LapStatus::kNumericalFailure;
    sol.reason = "Ipopt stopped before producing a point (return code " +
                 std::to_string(static_cast<int>(phase.status)) + ")";
  } else {
    lap::postprocess(problem, car, data, *phase.nlp, phase.result, sol);
    sol.warm_start.brake_regime = regime;
    // Far up the rising branch a converged lap is one of several local minima seconds apart
    // (docs/lap-solver.md, "Rising branch: the regimes decide"): say which, and what was tried.
    const double full_power_price = 1.0 / limits.fuel_power_max_w;  // s/J
    if (sol.converged() && !regime.empty() && !search_won &&
        sol.sensitivities.dt_dfuel_s_per_j > full_power_price) {
      char what[200];
      if (near_tangent)
        std::snprintf(what, sizeof what,
                      "it lies %.3f s above the tangent bound of the lap it was warm-started "
                      "from, so the regime search was not made",
                      sol.diagnostics.rising_tangent_gap_s);
      else
        std::snprintf(what, sizeof what, "%s",
                      search_weight_s <= 0.0
                          ? "the regime search is off (relaxation.regime_search_weight_s = 0)"
                      : sol.diagnostics.regime_candidates == 2
                          ? "the brake regimes of a smooth lap gave no faster one"
                          : "the regime search's smooth lap did not converge, so only the plain "
                            "regimes were tried");
      char note[480];
      std::snprintf(note, sizeof note,
                    "far up the rising branch of Fig. 8 (dT/dΔE_f = %.2f s/MJ, above 1 / P_f,max "
                    "= %.2f s/MJ): the NLP's local minima lie seconds apart here, and this lap is "
                    "one of them, an upper bound on the fastest; %s (docs/lap-solver.md)",
                    sol.sensitivities.dt_dfuel_s_per_j * 1e6, full_power_price * 1e6, what);
      sol.warnings.push_back(note);
    }
    if (sol.converged())
      sol.warm_start.origin = {.valid = true,
                               .fuel_j = problem.fuel_j,
                               .battery_delta_j = problem.battery_delta_j,
                               .mass_kg = problem.mass_kg,
                               .battery_init_j = problem.battery_init_j,
                               .battery_path_bounds = problem.variant.battery_path_bounds,
                               .objective_s = phase.result.objective,
                               .dt_dfuel_s_per_j = sol.sensitivities.dt_dfuel_s_per_j};
  }
  sol.diagnostics.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  sol.diagnostics.cpu_time_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return sol;
}

}  // namespace pitwall::engine
