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
  const double recharge_max_j = recharge_max_of_lap_j(r, p.overtake);
  if (p.model.fuel_energy && p.model.battery_energy && p.battery_delta_j > 0.0 &&
      p.model.per_lap_mgu_k_limits && std::isfinite(recharge_max_j)) {
    // Charge sources: MGU-K DC harvest (per-lap limit) and MGU-H DC harvest, at most
    // |eta_h,closed| of the fuel energy; auxiliaries and losses only take energy away.
    const double h_max = car.has_mgu_h ? -std::min(car.eta_h_wg_closed, car.eta_h_wg_open) : 0.0;
    const double recoverable = recharge_max_j * p.laps + h_max * p.fuel_j;
    if (p.battery_delta_j > recoverable)
      return "battery charge Delta E_b = " + mj(p.battery_delta_j) +
             " exceeds what the MGUs can recover in " +
             (p.laps > 1 ? std::to_string(p.laps) + " laps" : std::string("a lap")) +
             ": MGU-K -> store limit " + mj(recharge_max_j * p.laps) + " + MGU-H at most " +
             mj(h_max * p.fuel_j) + " from the allocated fuel";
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

// How a run starts: from the initial guess, or from a warm start's point and multipliers.
enum class Start { kCold, kWarm };

// Ipopt settings, tuned on the Bahrain lap (docs/lap-solver.md, "Solver settings"). The lap
// time's multipliers are ~1e-3..1e-1 s per unit, so the objective is scaled up to make them
// O(1); a cold start sits on many bounds, so it is pushed 1 % inside; a monotone barrier avoids
// the adaptive rule's extra factorisations and detours. MUMPS's own scalings cost more than they
// help on this system, which is scaled by construction (lap_pieces.hpp).
void configure_ipopt(Ipopt::OptionsList& o, const LapOptions& options, Start start,
                     double time_limit_s) {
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
    constexpr double kPush = 1e-3;
    o.SetNumericValue("mu_init", kPush);
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", kPush);
    o.SetNumericValue("warm_start_bound_frac", kPush);
    o.SetNumericValue("warm_start_slack_bound_push", kPush);
    o.SetNumericValue("warm_start_slack_bound_frac", kPush);
    o.SetNumericValue("warm_start_mult_bound_push", kPush);
  } else {
    o.SetStringValue("warm_start_init_point", "no");
    o.SetNumericValue("mu_init", 1e-2);
    o.SetNumericValue("bound_push", 1e-2);
    o.SetNumericValue("bound_frac", 1e-2);
  }
  if (options.derivative_check) {
    o.SetStringValue("derivative_test", "second-order");
    o.SetNumericValue("derivative_test_tol", 1e-4);
    o.SetNumericValue("derivative_test_perturbation", 1e-7);
  }
}

// What one Ipopt run solves and from where: the brake regimes it holds fixed (empty: phase 1,
// without the (55) coupling; docs/lap-solver.md, "Brake balance"), its start (nullptr: cold,
// from the initial guess) and its share of the solve's wall-clock limit.
struct PhaseRun {
  std::vector<signed char> regime;
  const WarmStart* from = nullptr;
  double time_limit_s = 0.0;
};

// The outcome of one run.
struct Phase {
  std::unique_ptr<lap::LapNlp> nlp;
  NlpResult result;  // of the solve (finalized = false when Ipopt reported no point)
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  double ipopt_s = 0.0;
  int iterations = 0;
  bool warm = false;
  bool init_failed = false;
  std::string checker_text;

  bool converged() const {
    return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  }
};

Phase run_phase(const LapProblem& problem, const Car& car, const lap::PowerLimits& limits,
                const lap::ProblemData& data, const LapOptions& options, const PhaseRun& run,
                LapSolution& sol) {
  Phase out;
  NlpSetup setup = lap::build_setup(problem, car, limits, data, options, run.regime);
  const NlpLayout& layout = setup.layout;
  // Fixed brake regimes: the rising branch's conditioning (LapRelaxation, docs/lap-solver.md).
  setup.convex_energy_hessian =
      !run.regime.empty() && options.relaxation.fixed_regime_convex_hessian;
  setup.exact_hessian_mu = options.tolerance;
  const WarmStart* warm = run.from;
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
      setup.warm_start = true;
    } else {
      sol.warnings.push_back(
          "warm start ignored: it belongs to another track sampling, variant or switch set");
    }
  }

  out.nlp = std::make_unique<lap::LapNlp>(std::move(setup));
  Ipopt::SmartPtr<IpoptAdapter> adapter =
      new IpoptAdapter(*out.nlp, {.wall_time_limit_s = run.time_limit_s,
                                  .kkt_residuals = false,
                                  .on_iteration = options.iteration_callback});
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  Ipopt::SmartPtr<IpoptCaptureJournal> capture;
  configure_ipopt(*app->Options(), options, out.warm ? Start::kWarm : Start::kCold,
                  run.time_limit_s);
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

// The warm start unless it belongs to another layout (track sampling, variant or switch set,
// e.g. a lap with the fuel allocation (36) offered to one without it): then it is dropped whole,
// point and brake regimes, with a warning.
const WarmStart* usable_warm_start(const LapProblem& problem, const lap::PowerLimits& limits,
                                   const WarmStart* warm, LapSolution& sol) {
  if (warm == nullptr || warm->empty()) return nullptr;
  const bool regimes =
      problem.model.brake_balance && warm->brake_regime.size() == problem.track.size();
  const lap::NlpLayout l = lap::make_layout(
      static_cast<int>(problem.track.size()),
      lap::layout_rows(problem, limits, regimes ? warm->brake_regime : std::vector<signed char>{}));
  if (warm->layout_key == l.key()) return warm;
  sol.warnings.push_back(
      "warm start ignored: it belongs to another track sampling, variant or switch set");
  return nullptr;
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

  // ---- The NLP (docs/lap-solver.md, "Brake balance"): phase 1 without the (55) coupling, or
  // with the brake regimes a warm start inherits; phase 2 with the regimes fixed if phase 1
  // burned fuel against the brakes beyond (55); for the free-fuel lap, phase 2 refined.
  const lap::ProblemData data = lap::build_problem_data(problem, car, limits);
  warm = usable_warm_start(problem, limits, warm, sol);
  std::vector<signed char> regime;
  if (warm != nullptr && problem.model.brake_balance &&
      warm->brake_regime.size() == problem.track.size())
    regime = warm->brake_regime;

  int iterations = 0;
  double ipopt_s = 0.0, eval_s = 0.0;
  auto time_left = [&] {
    return std::max(
        1e-3, options.max_cpu_time_s - std::chrono::duration<double>(Clock::now() - t0).count());
  };
  auto solve = [&](PhaseRun run) {  // one run, its work added to the solve's diagnostics
    run.time_limit_s = time_left();
    Phase ph = run_phase(problem, car, limits, data, options, run, sol);
    iterations += ph.iterations;
    ipopt_s += ph.ipopt_s;
    eval_s += ph.result.evaluation_seconds;
    return ph;
  };
  // A run's solution as the warm start of the next, whose layout may differ by the (55) rows
  // (present only with fixed regimes): their multipliers start at 0.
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
  auto brake_residual_w = [&](const Phase& ph) {
    return lap::check_brake_balance(problem, car, data, *ph.nlp, ph.result).residual_w;
  };
  const double tolerance_w = options.relaxation.brake_balance_tolerance_w;

  Phase phase = solve({.regime = regime, .from = warm});
  if (phase.init_failed) return sol;
  // Regimes inherited from a warm start hold the solution on its side of the kink of Fig. 8.
  // If (55) binds nowhere, fuel is not burned against the brakes any more: phase 1 proper, from
  // here, and that lap is kept when it passes the brake check.
  if (!regime.empty() && phase.converged() &&
      !lap::brake_balance_binds(car, data, regime, *phase.nlp, phase.result)) {
    const WarmStart from = warm_from(phase, {});
    Phase free = solve({.regime = {}, .from = &from});
    if (free.converged() && brake_residual_w(free) <= tolerance_w) {
      phase = std::move(free);
      regime.clear();
    }
  }
  // Phase 2: the brake regimes from the sign of r = P_p + c_s P_e0 on phase 1's lap, (55) as a
  // linear row on the braking intervals, warm from phase 1.
  if (problem.model.brake_balance && regime.empty() && phase.converged()) {
    const lap::BrakeCheck check =
        lap::check_brake_balance(problem, car, data, *phase.nlp, phase.result);
    if (check.residual_w > tolerance_w) {
      regime = check.regime;
      const WarmStart from = warm_from(phase, regime);
      phase = solve({.regime = regime, .from = &from});
      sol.diagnostics.brake_phases = 2;
    }
  }
  // The free-fuel lap (no (36)): phase 1 burns fuel against the brakes wherever the MGU-H gains
  // from it, so its regimes start braking zones an interval early, and phase 2, held to r < 0
  // there, ends slower than the lap at the fuel it burns (public car, Sakhir 5 m: 92.9851 s at
  // 83.65 MJ against 92.9834 s with that allocation). Braking intervals on which phase 2 applies
  // no friction braking are set to not braking and phase 2 runs again, warm, while that is
  // faster (the same lap: 92.9817 s at 83.93 MJ, the fastest of the fixed allocations).
  if (!problem.model.fuel_energy && !regime.empty() && phase.converged()) {
    for (int round = 0; round < options.relaxation.free_fuel_refinements; ++round) {
      std::vector<signed char> refined =
          lap::without_idle_braking(data, regime, *phase.nlp, phase.result, tolerance_w);
      if (refined.empty()) break;
      const WarmStart from = warm_from(phase, refined);
      Phase next = solve({.regime = refined, .from = &from});
      if (!next.converged() || next.result.objective >= phase.result.objective) break;
      phase = std::move(next);
      regime = std::move(refined);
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
    // Far up the rising branch, where a joule of fuel costs more time than the time at full
    // fuel power it takes (dT/dΔE_f > 1 / P_f,max), the NLP has local minima seconds apart and
    // which one phase 2 finds is fixed by its brake regimes (docs/lap-solver.md, "Rising
    // branch"): the lap is an upper bound on the fastest there. Race plans stay far below.
    const double full_power_price = 1.0 / limits.fuel_power_max_w;  // s/J
    if (sol.converged() && !regime.empty() &&
        sol.sensitivities.dt_dfuel_s_per_j > full_power_price) {
      char note[400];
      std::snprintf(note, sizeof note,
                    "far up the rising branch of Fig. 8 (dT/dΔE_f = %.2f s/MJ, above 1 / P_f,max "
                    "= %.2f s/MJ): the NLP's local minima lie seconds apart here, and this lap is "
                    "one of them, an upper bound on the fastest (docs/lap-solver.md)",
                    sol.sensitivities.dt_dfuel_s_per_j * 1e6, full_power_price * 1e6);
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
