#include "engine/ident/refine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <ceres/ceres.h>
#include <Eigen/Dense>

namespace pitwall::engine::ident {
namespace {

using Clock = std::chrono::steady_clock;

// The physical value of a parameter at x, and its slope dp/dx. The bounds enter through a
// smooth clamp, p = lo + (z + sqrt(z^2 + eps^2)) / 2 below and likewise above, not as bounds of
// the optimiser: Ceres projects a step that crosses a bound onto it, and the projected step's
// real cost change no longer matches the model's, so steps that raise the cost would be accepted.
// eps is a hundredth of the scale: away from a bound, p = p_start + scale x to within eps^2/z.
struct Mapped {
  double value, slope;
};
Mapped map_parameter(const ParameterScale& sc, double start, double x) {
  const double eps = 0.01 * sc.scale;
  // (z + sqrt(z^2 + eps^2)) / 2 and its slope, written so that neither cancels for z << 0.
  auto soft_positive = [eps](double z, double& slope) {
    const double root = std::sqrt(z * z + eps * eps);
    slope = 0.5 * (1.0 + z / root);
    return z >= 0.0 ? 0.5 * (z + root) : 0.5 * eps * eps / (root - z);
  };
  double slope_lo = 0.0, slope_hi = 0.0;
  const double above_lo = soft_positive(start + sc.scale * x - sc.lower, slope_lo);
  const double below_hi = soft_positive(sc.upper - sc.lower - above_lo, slope_hi);
  // Rounding aside, lower < value < upper; the clamp only keeps the last bit of it.
  const double value = std::clamp(sc.upper - below_hi, sc.lower, sc.upper);
  return {value, sc.scale * slope_lo * slope_hi};
}

Car apply(const Car& start, const std::vector<FitParameter>& parameters, const double* x) {
  Car car = start;
  for (std::size_t i = 0; i < parameters.size(); ++i)
    set_parameter_value(
        car, parameters[i],
        map_parameter(parameter_scale(parameters[i]), parameter_value(start, parameters[i]), x[i])
            .value);
  return car;
}

// The residuals of one measured lap as a function of the car's parameters and of the lap's
// shift along the line (metres added to the alignment's: the shift that best matches a QSS lap
// is a few metres off the one that matches an energy-managed lap). The Jacobian is by forward
// differences: one lap solve per car parameter, none for the shift (the same lap, interpolated
// elsewhere). Ceres asks for one point's values more than once; the laps of the last point and
// of its difference steps are kept. A lap that does not solve makes the point unusable (Ceres
// shrinks its step).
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
    mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const std::size_t p = parameters_.size();
    const double shift = x[1][0];
    if (!base_at(x[0])) return false;
    const std::vector<double> base = residuals_of(base_trace_, shift);
    std::copy(base.begin(), base.end(), residuals);
    if (jacobians == nullptr) return true;
    const std::size_t m = base.size();
    if (jacobians[0] != nullptr) {
      if (!steps_at(x[0])) return false;
      for (std::size_t i = 0; i < p; ++i) {
        const std::vector<double> r = residuals_of(step_traces_[i], shift);
        for (std::size_t k = 0; k < m; ++k)
          jacobians[0][k * p + i] = (r[k] - base[k]) / step_sizes_[i];
      }
    }
    if (jacobians[1] != nullptr) {
      constexpr double kShiftStepM = 0.25;
      const std::vector<double> r = residuals_of(base_trace_, shift + kShiftStepM);
      for (std::size_t k = 0; k < m; ++k) jacobians[1][k] = (r[k] - base[k]) / kShiftStepM;
    }
    return true;
  }

 private:
  // The unperturbed lap, solved cold so that one point always gives the same residuals (a warm
  // start may inherit another point's brake regimes and land in another local minimum).
  bool base_at(const double* x) const {
    const std::vector<double> key(x, x + parameters_.size());
    if (base_ok_ && key == base_x_) return true;
    base_x_ = key;
    step_x_.clear();
    base_ok_ = false;
    ModelLap lap = solve(x, nullptr);
    if (!lap.ok) return false;
    base_trace_ = std::move(lap.trace);
    warm_ = std::move(lap.warm_start);
    base_ok_ = true;
    return true;
  }

  // One lap per parameter, each started from the unperturbed lap.
  bool steps_at(const double* x) const {
    const std::vector<double> key(x, x + parameters_.size());
    if (key == step_x_) return true;
    const std::size_t p = parameters_.size();
    step_traces_.assign(p, {});
    step_sizes_.assign(p, 0.0);
    std::vector<double> xp(key);
    const WarmStart* warm = warm_.empty() ? nullptr : &warm_;
    for (std::size_t i = 0; i < p; ++i) {
      const double h = settings_.difference_step;
      xp[i] = key[i] + h;
      ModelLap lap = solve(xp.data(), warm);
      step_sizes_[i] = h;
      if (!lap.ok) {
        // A step that breaks the lap: difference backwards instead.
        xp[i] = key[i] - h;
        lap = solve(xp.data(), warm);
        step_sizes_[i] = -h;
        if (!lap.ok) return false;
      }
      step_traces_[i] = std::move(lap.trace);
      xp[i] = key[i];
    }
    step_x_ = key;
    return true;
  }

  ModelLap solve(const double* x, const WarmStart* warm) const {
    ++solves_;
    ModelLap lap = drive_lap(settings_.model, track_, apply(start_, parameters_, x), rules_,
                             lap_.conditions, settings_.lap_options, warm);
    if (!lap.ok) last_failure_ = lap.reason;
    return lap;
  }

  std::vector<double> residuals_of(const ModelTrace& trace, double shift) const {
    std::vector<double> s(lap_.s_on_line);
    for (double& v : s) v += shift;
    return weighted_residuals(compare_lap(*lap_.lap, s, lap_.corners, trace), settings_.weights);
  }

  const Car& start_;
  const std::vector<FitParameter>& parameters_;
  const Track& track_;
  const Regulations& rules_;
  const AlignedLap& lap_;
  const RefineSettings& settings_;
  int& solves_;
  std::string& last_failure_;
  mutable std::vector<double> base_x_, step_x_;
  mutable bool base_ok_ = false;
  mutable ModelTrace base_trace_;
  mutable WarmStart warm_;
  mutable std::vector<ModelTrace> step_traces_;
  mutable std::vector<double> step_sizes_;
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
  out.stage.name = !settings.stage_name.empty()       ? settings.stage_name
                   : settings.model == LapModel::kQss ? "qss"
                                                      : "nlp";
  const std::size_t p = parameters.size();
  std::vector<double> x(p, 0.0);
  int solves = 0;
  std::string last_failure;

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::vector<double> shifts(laps.size(), 0.0);
  for (std::size_t i = 0; i < laps.size(); ++i) {
    problem.AddResidualBlock(
        new LapSpeedCost(start, parameters, track, rules, laps[i], settings, solves, last_failure),
        nullptr, x.data(), &shifts[i]);
    problem.SetParameterLowerBound(&shifts[i], 0, -kMaxShiftChangeM);
    problem.SetParameterUpperBound(&shifts[i], 0, kMaxShiftChangeM);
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
  options.function_tolerance = 1e-4;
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
  out.shift_change_m = shifts;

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
    // Both blocks' columns count: the car's parameters first, then the laps' shifts.
    const auto dof = static_cast<double>(residuals.size()) - static_cast<double>(jac.num_cols);
    if (dof > 0) {
      const double s2 = 2.0 * cost / dof;
      const Eigen::MatrixXd jtj = j.transpose() * j;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
      if (lu.isInvertible()) {
        const Eigen::MatrixXd cov = s2 * lu.inverse();
        for (std::size_t i = 0; i < p; ++i) {
          const double var = cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
          const Mapped m = map_parameter(parameter_scale(parameters[i]),
                                         parameter_value(start, parameters[i]), x[i]);
          if (var >= 0.0) out.std_error[i] = m.slope * std::sqrt(var);
        }
      }
    }
  }
  out.stage.lap_solves = solves;
  out.stage.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace pitwall::engine::ident
