#include "engine/ident/refine.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <ceres/ceres.h>
#include <Eigen/Dense>

namespace pitwall::engine::ident {
namespace {

using Clock = std::chrono::steady_clock;

Car apply(const Car& start, const std::vector<FitParameter>& parameters, const double* x) {
  Car car = start;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const ParameterScale sc = parameter_scale(parameters[i]);
    set_parameter_value(car, parameters[i],
                        parameter_value(start, parameters[i]) + sc.scale * x[i]);
  }
  return car;
}

// The residuals of one measured lap as a function of the parameters; the Jacobian by forward
// differences. A lap that does not solve makes the point unusable (Ceres shrinks its step).
class LapSpeedCost final : public ceres::CostFunction {
 public:
  LapSpeedCost(const Car& start, const std::vector<FitParameter>& parameters, const Track& track,
               const Regulations& rules, const AlignedLap& lap, const RefineSettings& settings,
               int& solves, std::string& last_failure)
      : start_(start),
        parameters_(parameters),
        track_(track),
        rules_(rules),
        lap_(lap),
        settings_(settings),
        solves_(solves),
        last_failure_(last_failure) {
    set_num_residuals(static_cast<int>(residual_count(lap.s_on_line.size(), lap.corners.size())));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(parameters.size()));
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const std::size_t p = parameters_.size();
    std::vector<double> base;
    if (!residuals_at(x[0], base, true)) return false;
    std::copy(base.begin(), base.end(), residuals);
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    const std::size_t m = base.size();
    std::vector<double> xp(x[0], x[0] + p);
    for (std::size_t i = 0; i < p; ++i) {
      const double h = settings_.difference_step;
      xp[i] = x[0][i] + h;
      std::vector<double> r;
      if (!residuals_at(xp.data(), r, false)) {
        // A step that breaks the lap: difference backwards instead.
        xp[i] = x[0][i] - h;
        if (!residuals_at(xp.data(), r, false)) return false;
        for (std::size_t k = 0; k < m; ++k) jacobians[0][k * p + i] = (base[k] - r[k]) / h;
      } else {
        for (std::size_t k = 0; k < m; ++k) jacobians[0][k * p + i] = (r[k] - base[k]) / h;
      }
      xp[i] = x[0][i];
    }
    return true;
  }

 private:
  bool residuals_at(const double* x, std::vector<double>& r, bool keep_warm) const {
    const Car car = apply(start_, parameters_, x);
    ++solves_;
    ModelLap lap = drive_lap(settings_.model, track_, car, rules_, lap_.conditions,
                             settings_.lap_options, warm_.empty() ? nullptr : &warm_);
    if (!lap.ok) {
      last_failure_ = lap.reason;
      return false;
    }
    if (keep_warm && settings_.model == LapModel::kNlp) warm_ = std::move(lap.warm_start);
    r = weighted_residuals(compare_lap(*lap_.lap, lap_.s_on_line, lap_.corners, lap.trace),
                           settings_.weights);
    return true;
  }

  const Car& start_;
  const std::vector<FitParameter>& parameters_;
  const Track& track_;
  const Regulations& rules_;
  const AlignedLap& lap_;
  const RefineSettings& settings_;
  int& solves_;
  std::string& last_failure_;
  mutable WarmStart warm_;
};

class Progress final : public ceres::IterationCallback {
 public:
  Progress(const RefineSettings& settings, const char* stage)
      : settings_(settings), stage_(stage) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (settings_.on_progress) settings_.on_progress(stage_, summary.iteration, summary.cost);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const RefineSettings& settings_;
  std::string stage_;
};

}  // namespace

ParameterScale parameter_scale(FitParameter parameter) {
  switch (parameter) {
    case FitParameter::kC1:
    case FitParameter::kTractionD1:
    case FitParameter::kBrakingD1:
      return {0.5, 0.0, 100.0};
    // The linear terms stay >= 0 as the lap NLP requires (engine/lap/lap_validate.cpp).
    case FitParameter::kC2:
    case FitParameter::kTractionD2:
    case FitParameter::kBrakingD2:
      return {20.0, 0.0, 1e4};
    case FitParameter::kC3:
    case FitParameter::kTractionD3:
    case FitParameter::kBrakingD3:
      return {1000.0, 100.0, 1e6};
    case FitParameter::kCd0:
      return {0.1, 0.05, 10.0};
    case FitParameter::kEngineEfficiency:
      return {0.02, 0.2, 0.6};
    case FitParameter::kBrakeBalance:
      return {0.05, 0.1, 1.0};
  }
  return {};
}

RefineResult refine_car(const Car& start, const std::vector<FitParameter>& parameters,
                        const Track& track, const Regulations& rules,
                        const std::vector<AlignedLap>& laps, const RefineSettings& settings) {
  const auto t0 = Clock::now();
  RefineResult out;
  out.car = start;
  out.stage.name = settings.model == LapModel::kQss ? "qss" : "nlp";
  const std::size_t p = parameters.size();
  std::vector<double> x(p, 0.0);
  int solves = 0;
  std::string last_failure;

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (const auto& lap : laps)
    problem.AddResidualBlock(
        new LapSpeedCost(start, parameters, track, rules, lap, settings, solves, last_failure),
        nullptr, x.data());
  for (std::size_t i = 0; i < p; ++i) {
    const ParameterScale sc = parameter_scale(parameters[i]);
    const double v0 = parameter_value(start, parameters[i]);
    problem.SetParameterLowerBound(x.data(), static_cast<int>(i), (sc.lower - v0) / sc.scale);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(i), (sc.upper - v0) / sc.scale);
  }

  double cost0 = 0.0;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost0, nullptr, nullptr, nullptr)) {
    out.lap_failed = true;
    out.reason = "the lap of the start car does not solve: " + last_failure;
    out.stage.converged = false;
    out.stage.message = out.reason;
    return out;
  }
  if (settings.on_progress) settings.on_progress(out.stage.name, 0, cost0);

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings.max_iterations;
  options.function_tolerance = 1e-3;
  options.parameter_tolerance = 1e-5;
  options.gradient_tolerance = 1e-8;
  options.num_threads = 1;  // lap solves: one per process (Ipopt/MUMPS are not thread-safe)
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  Progress progress(settings, out.stage.name.c_str());
  options.callbacks.push_back(&progress);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  out.stage.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.stage.cost_start = summary.initial_cost;
  out.stage.cost_end = summary.final_cost;
  out.stage.converged = summary.termination_type == ceres::CONVERGENCE;
  out.stage.message = summary.message + " (" + std::to_string(summary.num_residual_evaluations) +
                      " residual and " + std::to_string(summary.num_jacobian_evaluations) +
                      " Jacobian evaluations)";
  out.car = apply(start, parameters, x.data());

  // Standard errors: cov = s^2 (JᵀJ)^-1 with s^2 the residual variance, at the solution.
  out.std_error.assign(p, std::numeric_limits<double>::quiet_NaN());
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix jac;
  if (summary.IsSolutionUsable() &&
      problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, &jac)) {
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
    for (int r = 0; r < jac.num_rows; ++r)
      for (int k = jac.rows[static_cast<std::size_t>(r)];
           k < jac.rows[static_cast<std::size_t>(r) + 1]; ++k)
        j(r, jac.cols[static_cast<std::size_t>(k)]) = jac.values[static_cast<std::size_t>(k)];
    const auto dof = static_cast<double>(residuals.size()) - static_cast<double>(p);
    if (dof > 0) {
      const double s2 = 2.0 * cost / dof;
      const Eigen::MatrixXd jtj = j.transpose() * j;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
      if (lu.isInvertible()) {
        const Eigen::MatrixXd cov = s2 * lu.inverse();
        for (std::size_t i = 0; i < p; ++i) {
          const double var = cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
          if (var >= 0.0) out.std_error[i] = parameter_scale(parameters[i]).scale * std::sqrt(var);
        }
      }
    }
  }
  out.stage.lap_solves = solves;
  out.stage.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace pitwall::engine::ident
