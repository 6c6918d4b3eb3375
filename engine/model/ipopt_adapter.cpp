#include "engine/model/ipopt_adapter.hpp"

#include <IpIpoptCalculatedQuantities.hpp>

#include <algorithm>
#include <type_traits>

namespace pitwall::engine {
namespace {

static_assert(std::is_same_v<Ipopt::Index, int> && std::is_same_v<Ipopt::Number, double>,
              "SmoothNlp passes int indices and double values straight through");

using Clock = std::chrono::steady_clock;

// Adds the time spent in a callback to a counter when it goes out of scope.
class EvalTimer {
 public:
  explicit EvalTimer(double& total) : total_(total), start_(Clock::now()) {}
  ~EvalTimer() { total_ += std::chrono::duration<double>(Clock::now() - start_).count(); }
  EvalTimer(const EvalTimer&) = delete;
  EvalTimer& operator=(const EvalTimer&) = delete;

 private:
  double& total_;
  Clock::time_point start_;
};

}  // namespace

IpoptAdapter::IpoptAdapter(SmoothNlp& nlp, IpoptAdapterOptions options)
    : nlp_(nlp), options_(options), start_(Clock::now()) {}

bool IpoptAdapter::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                                Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) {
  const NlpSizes s = nlp_.sizes();
  n = s.n;
  m = s.m;
  nnz_jac_g = s.jacobian_nonzeros;
  nnz_h_lag = s.hessian_nonzeros;
  index_style = C_STYLE;
  return true;
}

bool IpoptAdapter::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u,
                                   Ipopt::Index, Ipopt::Number* g_l, Ipopt::Number* g_u) {
  nlp_.bounds(x_l, x_u, g_l, g_u);
  return true;
}

bool IpoptAdapter::get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z,
                                      Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index,
                                      bool init_lambda, Ipopt::Number* lambda) {
  if (init_x) nlp_.starting_point(x);
  if (init_z && !nlp_.starting_bound_multipliers(z_L, z_U)) return false;
  if (init_lambda && !nlp_.starting_row_multipliers(lambda)) return false;
  return true;
}

bool IpoptAdapter::eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x,
                          Ipopt::Number& obj_value) {
  EvalTimer timer(result_.evaluation_seconds);
  return nlp_.objective(x, new_x, obj_value);
}

bool IpoptAdapter::eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool new_x,
                               Ipopt::Number* grad_f) {
  EvalTimer timer(result_.evaluation_seconds);
  return nlp_.objective_gradient(x, new_x, grad_f);
}

bool IpoptAdapter::eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index,
                          Ipopt::Number* g) {
  EvalTimer timer(result_.evaluation_seconds);
  return nlp_.constraints(x, new_x, g);
}

bool IpoptAdapter::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index,
                              Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
                              Ipopt::Number* values) {
  EvalTimer timer(result_.evaluation_seconds);
  if (values == nullptr) {
    nlp_.jacobian_structure(iRow, jCol);
    return true;
  }
  return nlp_.jacobian_values(x, new_x, values);
}

bool IpoptAdapter::eval_h(Ipopt::Index, const Ipopt::Number* x, bool new_x,
                          Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number* lambda, bool,
                          Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
                          Ipopt::Number* values) {
  EvalTimer timer(result_.evaluation_seconds);
  if (values == nullptr) {
    nlp_.hessian_structure(iRow, jCol);
    return true;
  }
  return nlp_.hessian_values(x, new_x, obj_factor, lambda, values);
}

void IpoptAdapter::finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n,
                                     const Ipopt::Number* x, const Ipopt::Number* z_L,
                                     const Ipopt::Number* z_U, Ipopt::Index m,
                                     const Ipopt::Number* g, const Ipopt::Number* lambda,
                                     Ipopt::Number obj_value, const Ipopt::IpoptData*,
                                     Ipopt::IpoptCalculatedQuantities* ip_cq) {
  status_ = status;
  result_.finalized = true;
  result_.solver_status = static_cast<int>(status);
  result_.x.assign(x, x + n);
  result_.z_l.assign(z_L, z_L + n);
  result_.z_u.assign(z_U, z_U + n);
  result_.lambda.assign(lambda, lambda + m);
  result_.g.assign(g, g + m);
  result_.objective = obj_value;
  if (options_.kkt_residuals && ip_cq != nullptr) {
    result_.dual_infeasibility = ip_cq->unscaled_curr_dual_infeasibility(Ipopt::NORM_MAX);
    result_.constraint_violation = ip_cq->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX);
    result_.complementarity = ip_cq->unscaled_curr_complementarity(0.0, Ipopt::NORM_MAX);
  }
  nlp_.finalize(result_);
}

bool IpoptAdapter::intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter,
                                         Ipopt::Number obj_value, Ipopt::Number inf_pr,
                                         Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number,
                                         Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                                         const Ipopt::IpoptData*,
                                         Ipopt::IpoptCalculatedQuantities*) {
  result_.iterations = iter;
  nlp_.on_iteration(iter, mu, inf_pr, inf_du);
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  if (options_.on_iteration) options_.on_iteration({iter, obj_value, inf_pr, inf_du, mu, elapsed});
  if (elapsed > options_.wall_time_limit_s) {
    result_.stopped_by_time_limit = true;
    return false;
  }
  return true;
}

}  // namespace pitwall::engine
