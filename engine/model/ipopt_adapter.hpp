#pragma once
// The one Ipopt::TNLP of the engine: it forwards Ipopt's callbacks to a SmoothNlp
// (engine/model/smooth_nlp.hpp), keeps the result of the solve, times the evaluations and stops
// the solve at an optional wall-clock limit. The NLPs themselves never see Ipopt's types.
#include <IpTNLP.hpp>

#include <chrono>
#include <limits>

#include "engine/model/smooth_nlp.hpp"

namespace pitwall::engine {

struct IpoptAdapterOptions {
  // Counted from the adapter's construction, checked once per iteration (intermediate_callback).
  double wall_time_limit_s = std::numeric_limits<double>::infinity();
  // Ipopt's unscaled KKT residuals at the final point into the result (they may cost
  // evaluations there, so only for who reports them).
  bool kkt_residuals = false;
  // Called after each iteration (progress reports); empty: none.
  NlpIterationCallback on_iteration;
};

class IpoptAdapter : public Ipopt::TNLP {
 public:
  // `nlp` must outlive the adapter.
  explicit IpoptAdapter(SmoothNlp& nlp, IpoptAdapterOptions options = {});

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number d_norm, Ipopt::Number regularization_size,
                             Ipopt::Number alpha_du, Ipopt::Number alpha_pr, Ipopt::Index ls_trials,
                             const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  // Results (after finalize_solution; the timing and iteration count also before).
  Ipopt::SolverReturn status() const { return status_; }
  const NlpResult& result() const { return result_; }
  NlpResult& result() { return result_; }

 private:
  SmoothNlp& nlp_;
  IpoptAdapterOptions options_;
  std::chrono::steady_clock::time_point start_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  NlpResult result_;
};

}  // namespace pitwall::engine
