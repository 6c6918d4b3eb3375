#pragma once
// A smooth NLP  min f(x)  s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u  with exact first and
// second derivatives, in plain C++ and free of any solver's types (as ifopt's and drake's
// problems are): the lap and race NLPs implement it, and one thin adapter
// (engine/model/ipopt_adapter.hpp) hands it to Ipopt. Sparse matrices are coordinate lists with
// 0-based indices; the Hessian of the Lagrangian holds the lower triangle only.
#include <functional>
#include <vector>

namespace pitwall::engine {

struct NlpSizes {
  int n = 0;                  // variables
  int m = 0;                  // constraint rows
  int jacobian_nonzeros = 0;  // entries of dg/dx
  int hessian_nonzeros = 0;   // lower-triangle entries of the Hessian of the Lagrangian
};

// What a solve left: the last point with its multipliers, and how it got there.
struct NlpResult {
  bool finalized = false;  // the solver reported a point (everything below is set)
  int solver_status = 0;   // the solver's own return code for the point
  std::vector<double> x, z_l, z_u, lambda, g;
  double objective = 0.0;
  int iterations = 0;                  // as counted by the iteration callback
  double evaluation_seconds = 0.0;     // wall time inside the NLP's callbacks
  bool stopped_by_time_limit = false;  // the adapter's wall-clock limit stopped the solve
  double dual_infeasibility = 0.0;     // unscaled KKT residuals at x (max norms), when the
  double constraint_violation = 0.0;   // solver provides them
  double complementarity = 0.0;
};

// One iteration of a solve as the solver reports it: what progress reports show while a long
// solve runs (an interior-point solver's barrier parameter mu falls towards its tolerance).
struct NlpIteration {
  int iteration = 0;  // the solver's count, from 0 (the starting point)
  double objective = 0.0;
  double inf_pr = 0.0;  // scaled primal infeasibility (max norm)
  double inf_du = 0.0;  // scaled dual infeasibility (max norm)
  double mu = 0.0;
  double wall_time_s = 0.0;  // since the solve started
};
using NlpIterationCallback = std::function<void(const NlpIteration&)>;

class SmoothNlp {
 public:
  virtual ~SmoothNlp() = default;

  virtual NlpSizes sizes() const = 0;
  // Arrays of n (x) and m (g) entries; +-1e19 or beyond means unbounded (Ipopt's convention).
  virtual void bounds(double* x_l, double* x_u, double* g_l, double* g_u) const = 0;
  virtual void starting_point(double* x) const = 0;
  // Warm-start multipliers of the bounds (n each) and of the rows (m); false when there are none.
  virtual bool starting_bound_multipliers(double*, double*) const { return false; }
  virtual bool starting_row_multipliers(double*) const { return false; }

  // `new_x` is false when x is the point of the previous call (the NLP may reuse its caches).
  // Each returns false when it cannot evaluate at x.
  virtual bool objective(const double* x, bool new_x, double& f) = 0;
  virtual bool objective_gradient(const double* x, bool new_x, double* grad_f) = 0;
  virtual bool constraints(const double* x, bool new_x, double* g) = 0;
  virtual void jacobian_structure(int* rows, int* cols) = 0;
  virtual bool jacobian_values(const double* x, bool new_x, double* values) = 0;
  // Of obj_factor * f + lambda^T g.
  virtual void hessian_structure(int* rows, int* cols) = 0;
  virtual bool hessian_values(const double* x, bool new_x, double obj_factor, const double* lambda,
                              double* values) = 0;

  // Called after each solver iteration with its barrier parameter mu (an interior-point
  // solver's) and the scaled primal and dual infeasibilities of the iterate.
  virtual void on_iteration(int /*iteration*/, double /*mu*/, double /*inf_pr*/,
                            double /*inf_du*/) {}

  // Called once when the solver reports its point.
  virtual void finalize(const NlpResult&) {}
};

}  // namespace pitwall::engine
