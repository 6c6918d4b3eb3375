#include "engine/race/race_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpJournalist.hpp>
#include <IpSolveStatistics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "engine/model/cached_mumps.hpp"
#include "engine/model/error.hpp"
#include "engine/model/ipopt_adapter.hpp"
#include "engine/model/ipopt_capture.hpp"
#include "engine/model/ipopt_guard.hpp"
#include "engine/race/race_bounds.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_nlp.hpp"
#include "engine/race/race_plan.hpp"

namespace pitwall::engine {

const char* race_status_name(RaceStatus status) {
  switch (status) {
    case RaceStatus::kOptimal:
      return "optimal";
    case RaceStatus::kAcceptable:
      return "acceptable";
    case RaceStatus::kInfeasible:
      return "infeasible";
    case RaceStatus::kIterationLimit:
      return "iteration_limit";
    case RaceStatus::kTimeLimit:
      return "time_limit";
    case RaceStatus::kNumericalFailure:
      return "numerical_failure";
    case RaceStatus::kBusy:
      return "busy";
  }
  return "numerical_failure";
}

RaceWarmStart RaceWarmStart::shifted(int laps_done) const {
  RaceWarmStart out;
  if (laps_done < 0 || laps_done >= static_cast<int>(laps.size())) return out;
  out.laps.assign(laps.begin() + laps_done, laps.end());
  out.x_end = x_end;
  out.z_l_end = z_l_end;
  out.z_u_end = z_u_end;
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
using race::kMJ;

RaceStatus map_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return RaceStatus::kOptimal;
    case Ipopt::Solved_To_Acceptable_Level:
      return RaceStatus::kAcceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return RaceStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return RaceStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return RaceStatus::kTimeLimit;
    default:
      return RaceStatus::kNumericalFailure;
  }
}

void set_options(Ipopt::OptionsList& o, const RaceOptions& opt, bool warm) {
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", opt.print_level);
  o.SetNumericValue("tol", opt.tolerance);
  o.SetNumericValue("acceptable_tol", std::max(1e-6, 100.0 * opt.tolerance));
  // The dynamics (3), (7), (12) hold to 1e-9 MJ = 1 mJ (Ipopt's default allows 1e-4 = 100 J).
  o.SetNumericValue("constr_viol_tol", 1e-9);
  o.SetNumericValue("acceptable_constr_viol_tol", 1e-6);
  o.SetIntegerValue("max_iter", opt.max_iterations);
  o.SetNumericValue("max_cpu_time", opt.max_cpu_time_s);
  if (opt.linear_solver == RaceLinearSolver::kFrontal) {
    cached_mumps::select(o);
  } else {
    o.SetStringValue("linear_solver", "mumps");
    // MUMPS' default 1000 % workspace margin costs more to allocate than the factorization of
    // this small banded system; Ipopt doubles it on demand.
    o.SetIntegerValue("mumps_mem_percent", 50);
  }
  // Monotone barrier from a small mu: on the fitted maps (nonconvex networks) the adaptive
  // strategy drops mu too early and crawls along the bounds (2x the iterations, measured).
  o.SetStringValue("mu_strategy", "monotone");
  o.SetNumericValue("mu_init", warm ? 1e-5 : 1e-3);
  o.SetStringValue("nlp_scaling_method", "none");  // the internal units are the scaling
  // No bound relaxation: the returned point satisfies the map ranges and (6), (9)-(11) exactly
  // without a projection that would break the dynamics (3), (7), (12).
  o.SetNumericValue("bound_relax_factor", 0.0);
  if (warm) {
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", 1e-9);
    o.SetNumericValue("warm_start_bound_frac", 1e-9);
    o.SetNumericValue("warm_start_slack_bound_push", 1e-9);
    o.SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-9);
  }
  if (opt.derivative_check) {
    o.SetStringValue("derivative_test", "second-order");
    o.SetNumericValue("derivative_test_tol", 1e-4);
    o.SetNumericValue("derivative_test_perturbation", 1e-6);
  }
}

RaceWarmStart warm_from(const race::RaceNlp& nlp, const NlpResult& r) {
  const race::NlpSetup& s = nlp.setup();
  RaceWarmStart w;
  w.laps.resize(s.laps);
  for (int i = 0; i < s.laps; ++i) {
    for (int v = 0; v < RaceWarmStart::kLapVariables; ++v) {
      const int k = s.lap_var(i, v);
      w.laps[i].x[v] = r.x[k];
      w.laps[i].z_l[v] = r.z_l[k];
      w.laps[i].z_u[v] = r.z_u[k];
    }
    w.laps[i].lambda.assign(r.lambda.begin() + s.layout.block_begin(i),
                            r.lambda.begin() + s.layout.block_end(i));
    for (int f = 0; f < race::kFamilyCount; ++f)
      w.laps[i].family_rows[f] = s.layout.count(static_cast<race::Family>(f), i);
  }
  for (int v = 0; v < RaceWarmStart::kEndVariables; ++v) {
    const int k = s.end_var(v);
    w.x_end[v] = r.x[k];
    w.z_l_end[v] = r.z_l[k];
    w.z_u_end[v] = r.z_u[k];
  }
  return w;
}

// The plan at the NLP's point: states as the NLP holds them (inside their bounds exactly).
RacePlan plan_from(const RaceProblem& p, const race::RaceNlp& nlp, const NlpResult& r,
                   double& epigraph_gap_s) {
  const race::NlpSetup& s = nlp.setup();
  const std::vector<double>& x = r.x;
  std::vector<race::PlanState> states(p.lap_count() + 1);
  std::vector<Allocation> alloc(p.lap_count());
  for (int i = 0; i < p.lap_count(); ++i) {
    alloc[i] = {x[s.lap_var(i, race::kFuel)] * kMJ, x[s.lap_var(i, race::kBatteryDelta)] * kMJ};
    states[i] = {x[s.lap_var(i, race::kFuelUsed)] * kMJ, x[s.lap_var(i, race::kBattery)] * kMJ,
                 x[s.lap_var(i, race::kMass)]};
  }
  states.back() = {x[s.end_var(race::kEndFuelUsed)] * kMJ, x[s.end_var(race::kEndBattery)] * kMJ,
                   x[s.end_var(race::kEndMass)]};
  RacePlan plan = race::plan_with_states(p, alloc, states);
  epigraph_gap_s = 0.0;
  for (int i = 0; i < p.lap_count(); ++i) {
    const double t = x[s.lap_var(i, race::kNominal)] + x[s.lap_var(i, race::kCorrection)];
    epigraph_gap_s = std::max(epigraph_gap_s, t - plan.laps[i].lap_time_s);
  }
  return plan;
}

}  // namespace

RaceSolution solve_race(const RaceProblem& problem, const RaceOptions& options,
                        const RaceWarmStart* warm) {
  const auto t0 = Clock::now();
  validate_race_problem(problem);
  RaceSolution sol;
  auto finish = [&]() -> RaceSolution& {
    sol.diagnostics.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return sol;
  };

  const RaceFeasibility feas = check_race_feasibility(problem);
  sol.minimum_fuel_load_kg = feas.minimum_fuel_load_kg;
  if (!feas.feasible) {
    sol.status = RaceStatus::kInfeasible;
    sol.binding_constraint = feas.constraint;
    sol.binding_lap = feas.lap;
    sol.reason = feas.reason;
    return finish();
  }

  IpoptSolveGuard guard;
  if (!guard.acquired()) {
    sol.status = RaceStatus::kBusy;
    sol.reason =
        "another race solve is running in this process; Ipopt 3.11.9 with MUMPS is not "
        "thread-safe, so run one solve per process at a time (use worker processes)";
    return finish();
  }

  race::NlpSetup setup = race::build_nlp_setup(problem);
  std::vector<std::string> warnings;
  bool warm_ok = false;
  if (warm != nullptr && !warm->empty()) {
    warm_ok = race::apply_warm_start(setup, *warm);
    if (!warm_ok) warnings.push_back("warm start ignored: it has another number of laps");
  }
  sol.diagnostics.variables = setup.n;
  sol.diagnostics.constraints = setup.m;
  sol.diagnostics.warm_started = warm_ok;

  race::RaceNlp nlp(std::move(setup));
  Ipopt::SmartPtr<IpoptAdapter> adapter =
      new IpoptAdapter(nlp, {.kkt_residuals = true, .on_iteration = {}});
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  set_options(*app->Options(), options, warm_ok);
  if (!options.ipopt_options.empty()) {
    std::istringstream extra(options.ipopt_options);
    if (!app->Options()->ReadFromStream(*app->Jnlst(), extra))
      throw InputError("options.ipopt_options", "Ipopt rejected the extra options",
                       "valid Ipopt options");
  }
  if (app->Initialize(std::string()) != Ipopt::Solve_Succeeded) {
    sol.status = RaceStatus::kNumericalFailure;
    sol.reason = "Ipopt failed to initialise";
    return finish();
  }
  Ipopt::SmartPtr<IpoptCaptureJournal> capture;
  if (options.derivative_check) {
    capture = new IpoptCaptureJournal("pitwall-race-capture");
    capture->SetAllPrintLevels(Ipopt::J_WARNING);
    app->Jnlst()->AddJournal(Ipopt::SmartPtr<Ipopt::Journal>(Ipopt::GetRawPtr(capture)));
  }

  const auto t_ipopt = Clock::now();
  const Ipopt::ApplicationReturnStatus rs = app->OptimizeTNLP(Ipopt::GetRawPtr(adapter));
  sol.diagnostics.ipopt_time_s = std::chrono::duration<double>(Clock::now() - t_ipopt).count();
  sol.diagnostics.ipopt_return_code = static_cast<int>(rs);
  if (auto stats = app->Statistics(); Ipopt::IsValid(stats))
    sol.diagnostics.iterations = stats->IterationCount();
  if (Ipopt::IsValid(capture)) {
    sol.diagnostics.derivative_check_output = capture->text;
    sol.diagnostics.derivative_check_errors = count_derivative_errors(capture->text);
  }
  sol.status = map_status(rs);
  if (sol.status == RaceStatus::kInfeasible) {
    // The feasibility check is exact for the linear part, so this is Ipopt failing to find
    // the feasible region (a numerical problem), reported as such.
    sol.binding_constraint = "none identified";
    sol.reason = "Ipopt reported local infeasibility although the constraints admit a plan";
    sol.status = RaceStatus::kNumericalFailure;
  } else if (!sol.ok()) {
    sol.reason = std::string("Ipopt stopped: ") + race_status_name(sol.status) + " (return code " +
                 std::to_string(static_cast<int>(rs)) + ")";
  }
  const NlpResult& result = adapter->result();
  if (result.finalized && !result.x.empty()) {
    sol.plan = plan_from(problem, nlp, result, sol.diagnostics.epigraph_gap_s);
    sol.warm = warm_from(nlp, result);
    sol.diagnostics.objective_s = result.objective;
    sol.diagnostics.dual_infeasibility = result.dual_infeasibility;
    sol.diagnostics.constraint_violation = result.constraint_violation;
    sol.diagnostics.complementarity = result.complementarity;
  } else if (sol.ok()) {
    sol.status = RaceStatus::kNumericalFailure;
    sol.reason = "Ipopt returned no point";
  }
  sol.plan.warnings.insert(sol.plan.warnings.begin(), warnings.begin(), warnings.end());
  return finish();
}

RaceKkt race_kkt_residuals(const RaceProblem& problem, const RaceSolution& solution) {
  RaceKkt out;
  if (solution.warm.empty()) return out;
  race::NlpSetup s = race::build_nlp_setup(problem);
  if (!race::apply_warm_start(s, solution.warm)) return out;
  // Unclamped values, exactly as returned.
  std::vector<double> x = s.x0;
  for (int i = 0; i < s.laps; ++i)
    for (int v = 0; v < RaceWarmStart::kLapVariables; ++v)
      x[s.lap_var(i, v)] = solution.warm.laps[i].x[v];
  for (int v = 0; v < RaceWarmStart::kEndVariables; ++v) x[s.end_var(v)] = solution.warm.x_end[v];
  const std::vector<double> z_l = s.z_l0, z_u = s.z_u0, lambda = s.lambda0;
  race::RaceNlp nlp(s);
  std::vector<double> grad(s.n), g(s.m), jac(s.nnz_jac);
  std::vector<int> rows(s.nnz_jac), cols(s.nnz_jac);
  nlp.objective_gradient(x.data(), true, grad.data());
  nlp.constraints(x.data(), true, g.data());
  nlp.jacobian_structure(rows.data(), cols.data());
  nlp.jacobian_values(x.data(), false, jac.data());
  std::vector<double> r = grad;
  for (int k = 0; k < s.nnz_jac; ++k) r[cols[k]] += jac[k] * lambda[rows[k]];
  for (int k = 0; k < s.n; ++k) {
    const bool fixed = s.x_l[k] == s.x_u[k];
    if (!fixed) out.stationarity = std::max(out.stationarity, std::abs(r[k] - z_l[k] + z_u[k]));
    if (s.x_l[k] > -1e19) {
      out.primal = std::max(out.primal, s.x_l[k] - x[k]);
      if (!fixed)
        out.complementarity = std::max(out.complementarity, std::abs(z_l[k] * (x[k] - s.x_l[k])));
    }
    if (s.x_u[k] < 1e19) {
      out.primal = std::max(out.primal, x[k] - s.x_u[k]);
      if (!fixed)
        out.complementarity = std::max(out.complementarity, std::abs(z_u[k] * (s.x_u[k] - x[k])));
    }
    if (!fixed) out.dual_sign = std::max({out.dual_sign, -z_l[k], -z_u[k]});
  }
  for (int j = 0; j < s.m; ++j) {
    out.primal = std::max({out.primal, s.g_l[j] - g[j], s.g_u[j] < 1e19 ? g[j] - s.g_u[j] : 0.0});
    if (s.g_u[j] > 1e19) {  // g >= 0 rows: λ <= 0 in Ipopt's convention
      out.complementarity = std::max(out.complementarity, std::abs(lambda[j] * g[j]));
      out.dual_sign = std::max(out.dual_sign, lambda[j]);
    }
  }
  return out;
}

}  // namespace pitwall::engine
