#include "engine/map/lm_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

void TrainingSamples::add(const double* values, double t, double w, SampleKind k) {
  x.insert(x.end(), values, values + inputs);
  target.push_back(t);
  weight.push_back(w);
  kind.push_back(k);
}

void CurvatureSamples::add(const double* values, double min_curvature_si, double w) {
  x.insert(x.end(), values, values + inputs);
  min_curvature.push_back(min_curvature_si);
  weight.push_back(w);
}

void GradientSamples::add(const double* values, Eigen::Index i, double derivative_si, double w) {
  x.insert(x.end(), values, values + inputs);
  input.push_back(i);
  target.push_back(derivative_si);
  weight.push_back(w);
}

namespace {

// Curvature bounds in normalised units, columns = collocation points.
struct NormalisedCurvature {
  Eigen::Index input = 0;
  Eigen::MatrixXd x;   // n x M
  Eigen::VectorXd c;   // M, d2y_n/dx_n^2 bound
  Eigen::VectorXd sw;  // sqrt(weight)
};

NormalisedCurvature normalise(const TanhNetwork& net, const CurvatureSamples& s) {
  const Eigen::Index n = net.inputs();
  const auto count = static_cast<Eigen::Index>(s.size());
  NormalisedCurvature out;
  out.input = s.input;
  out.x.resize(n, count);
  out.c.resize(count);
  out.sw.resize(count);
  // d2y/dx_i^2 = (s_y / s_i^2) d2y_n/dx_n,i^2.
  const double to_n = net.input_scale(s.input) * net.input_scale(s.input) / net.output_scale;
  for (Eigen::Index j = 0; j < count; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = s.x[static_cast<std::size_t>(j * n + i)];
      out.x(i, j) = (v - net.input_center(i)) / net.input_scale(i);
    }
    out.c(j) = s.min_curvature[static_cast<std::size_t>(j)] * to_n;
    out.sw(j) = std::sqrt(s.weight[static_cast<std::size_t>(j)]);
  }
  return out;
}

// Residuals sqrt(w) min(0, D - c) with D = d2y_n/dx_b^2 = sum_k w2_k W1_kb^2 tanh''(a_k), and,
// when `jac` is given, their Jacobian (rows of the active bounds only, in `rows`):
//   dD/dw2_k  = W1_kb^2 tanh''(a_k)
//   dD/db1_k  = w2_k W1_kb^2 tanh'''(a_k)
//   dD/dW1_ki = w2_k W1_kb^2 tanh'''(a_k) x_i + [i = b] 2 w2_k W1_kb tanh''(a_k)
// with tanh'' = -2 t (1 - t^2) and tanh''' = (6 t^2 - 2)(1 - t^2).
Eigen::VectorXd curvature_terms(const TanhNetwork& net, const NormalisedCurvature& cs,
                                Eigen::MatrixXd* jac, std::vector<Eigen::Index>* rows) {
  const Eigen::Index m = cs.x.cols();
  Eigen::VectorXd r = Eigen::VectorXd::Zero(m);
  if (m == 0) return r;
  const Eigen::Index n = net.inputs();
  const Eigen::Index h = net.hidden();
  const Eigen::Index b = cs.input;
  const Eigen::ArrayXXd t = ((net.w1 * cs.x).colwise() + net.b1).array().tanh();
  const Eigen::ArrayXXd dt = 1.0 - t.square();
  const Eigen::ArrayXXd d2t = -2.0 * t * dt;
  const Eigen::ArrayXd wb = net.w1.col(b).array();
  const Eigen::ArrayXd coef = net.w2.array() * wb.square();  // w2_k W1_kb^2
  const Eigen::VectorXd d = d2t.matrix().transpose() * coef.matrix();
  std::vector<Eigen::Index> active;
  for (Eigen::Index j = 0; j < m; ++j) {
    const double e = d(j) - cs.c(j);
    if (e < 0.0) {
      r(j) = cs.sw(j) * e;
      active.push_back(j);
    }
  }
  if (jac == nullptr) return r;
  const auto ma = static_cast<Eigen::Index>(active.size());
  jac->setZero(ma, net.parameter_count());
  for (Eigen::Index a = 0; a < ma; ++a) {
    const Eigen::Index j = active[static_cast<std::size_t>(a)];
    const double sw = cs.sw(j);
    for (Eigen::Index k = 0; k < h; ++k) {
      const double tk = t(k, j);
      const double d3 = (6.0 * tk * tk - 2.0) * dt(k, j);
      const double g = sw * coef(k) * d3;  // dD/da_k
      for (Eigen::Index i = 0; i < n; ++i) (*jac)(a, k * (n + 1) + i) = g * cs.x(i, j);
      (*jac)(a, k * (n + 1) + b) += sw * 2.0 * net.w2(k) * wb(k) * d2t(k, j);
      (*jac)(a, k * (n + 1) + n) = g;
      (*jac)(a, h * (n + 1) + k) = sw * wb(k) * wb(k) * d2t(k, j);
    }
  }
  if (rows != nullptr) *rows = std::move(active);
  return r;
}

double curvature_loss(const TanhNetwork& net, const NormalisedCurvature& cs) {
  return cs.x.cols() > 0 ? curvature_terms(net, cs, nullptr, nullptr).squaredNorm() : 0.0;
}

// Gradient samples in normalised units, columns = samples.
struct NormalisedGradients {
  Eigen::MatrixXd x;  // n x M
  std::vector<Eigen::Index> input;
  Eigen::VectorXd g;   // M, dy_n/dx_n,i target
  Eigen::VectorXd sw;  // sqrt(weight)
};

NormalisedGradients normalise(const TanhNetwork& net, const GradientSamples& s) {
  const Eigen::Index n = net.inputs();
  const auto count = static_cast<Eigen::Index>(s.size());
  NormalisedGradients out;
  out.x.resize(n, count);
  out.input = s.input;
  out.g.resize(count);
  out.sw.resize(count);
  for (Eigen::Index j = 0; j < count; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = s.x[static_cast<std::size_t>(j * n + i)];
      out.x(i, j) = (v - net.input_center(i)) / net.input_scale(i);
    }
    // dy/dx_i = (s_y / s_i) dy_n/dx_n,i.
    const Eigen::Index i = s.input[static_cast<std::size_t>(j)];
    out.g(j) = s.target[static_cast<std::size_t>(j)] * net.input_scale(i) / net.output_scale;
    out.sw(j) = std::sqrt(s.weight[static_cast<std::size_t>(j)]);
  }
  return out;
}

// Residuals sqrt(w) (G - g) with G = dy_n/dx_i = sum_k w2_k W1_ki tanh'(a_k), and, when `jac` is
// given, their Jacobian:
//   dG/dw2_k  = W1_ki tanh'(a_k)
//   dG/db1_k  = w2_k W1_ki tanh''(a_k)
//   dG/dW1_kl = w2_k W1_ki tanh''(a_k) x_l + [l = i] w2_k tanh'(a_k)
//   dG/db2    = 0
// with tanh' = 1 - t^2 and tanh'' = -2 t (1 - t^2).
Eigen::VectorXd gradient_terms(const TanhNetwork& net, const NormalisedGradients& gs,
                               Eigen::MatrixXd* jac) {
  const Eigen::Index m = gs.x.cols();
  Eigen::VectorXd r = Eigen::VectorXd::Zero(m);
  if (jac != nullptr) jac->setZero(m, net.parameter_count());
  if (m == 0) return r;
  const Eigen::Index n = net.inputs();
  const Eigen::Index h = net.hidden();
  const Eigen::ArrayXXd t = ((net.w1 * gs.x).colwise() + net.b1).array().tanh();
  const Eigen::ArrayXXd dt = 1.0 - t.square();
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Index in = gs.input[static_cast<std::size_t>(j)];
    double g = 0.0;
    for (Eigen::Index k = 0; k < h; ++k) g += net.w2(k) * net.w1(k, in) * dt(k, j);
    r(j) = gs.sw(j) * (g - gs.g(j));
    if (jac == nullptr) continue;
    const double sw = gs.sw(j);
    for (Eigen::Index k = 0; k < h; ++k) {
      const double d2 = -2.0 * t(k, j) * dt(k, j);
      const double c = sw * net.w2(k) * net.w1(k, in) * d2;  // dG/da_k
      for (Eigen::Index i = 0; i < n; ++i) (*jac)(j, k * (n + 1) + i) = c * gs.x(i, j);
      (*jac)(j, k * (n + 1) + in) += sw * net.w2(k) * dt(k, j);
      (*jac)(j, k * (n + 1) + n) = c;
      (*jac)(j, h * (n + 1) + k) = sw * net.w1(k, in) * dt(k, j);
    }
  }
  return r;
}

double gradient_loss(const TanhNetwork& net, const NormalisedGradients& gs) {
  return gs.x.cols() > 0 ? gradient_terms(net, gs, nullptr).squaredNorm() : 0.0;
}

// Samples in normalised units, columns = samples.
struct NormalisedSet {
  Eigen::MatrixXd x;   // n x N
  Eigen::VectorXd t;   // N
  Eigen::VectorXd sw;  // sqrt(weight)
  std::vector<SampleKind> kind;
  double weight_sum = 0.0;
  NormalisedCurvature curvature;  // shape bounds (training set only)
  NormalisedGradients gradients;  // derivative samples of this split
};

NormalisedSet normalise(const TanhNetwork& net, const TrainingSamples& s) {
  const Eigen::Index n = net.inputs();
  const auto count = static_cast<Eigen::Index>(s.size());
  NormalisedSet out;
  out.x.resize(n, count);
  out.t.resize(count);
  out.sw.resize(count);
  out.kind = s.kind;
  for (Eigen::Index j = 0; j < count; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = s.x[static_cast<std::size_t>(j * n + i)];
      out.x(i, j) = (v - net.input_center(i)) / net.input_scale(i);
    }
    out.t(j) = net.normalise_output(s.target[static_cast<std::size_t>(j)]);
    const double w = s.weight[static_cast<std::size_t>(j)];
    out.sw(j) = std::sqrt(w);
    out.weight_sum += w;
  }
  return out;
}

// Residual of one sample given its prediction; 0 for a satisfied bound.
double residual(double y, double t, double sw, SampleKind kind) {
  const double d = y - t;
  switch (kind) {
    case SampleKind::kEquality:
      return sw * d;
    case SampleKind::kUpperBound:
      return d > 0.0 ? sw * d : 0.0;
    case SampleKind::kLowerBound:
      return d < 0.0 ? sw * d : 0.0;
  }
  return 0.0;
}

// Hidden activations and predictions for every sample of `set`.
void forward(const TanhNetwork& net, const NormalisedSet& set, Eigen::MatrixXd& tanh_out,
             Eigen::VectorXd& y) {
  tanh_out = ((net.w1 * set.x).colwise() + net.b1).array().tanh().matrix();
  y = (tanh_out.transpose() * net.w2).array() + net.b2;
}

// The data's part of the loss (what the reported RMSEs are).
double data_loss(const TanhNetwork& net, const NormalisedSet& set) {
  if (set.t.size() == 0) return 0.0;
  Eigen::MatrixXd h;
  Eigen::VectorXd y;
  forward(net, set, h, y);
  double sse = 0.0;
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    const double e = residual(y(j), set.t(j), set.sw(j), set.kind[static_cast<std::size_t>(j)]);
    sse += e * e;
  }
  return sse;
}

double loss(const TanhNetwork& net, const NormalisedSet& set, double weight_decay) {
  if (set.t.size() == 0) return 0.0;
  double sse =
      data_loss(net, set) + curvature_loss(net, set.curvature) + gradient_loss(net, set.gradients);
  if (weight_decay > 0.0) sse += weight_decay * net.parameters().squaredNorm();
  return sse;
}

// What picks the kept weights: the validation data's loss (values and derivatives) plus the
// shape bounds (which hold on collocation points, not data, and so are the same for both splits),
// or the training loss.
double score(const TanhNetwork& net, const NormalisedSet& train, const NormalisedSet& validation,
             double weight_decay) {
  return validation.t.size() > 0
             ? data_loss(net, validation) + gradient_loss(net, validation.gradients) +
                   curvature_loss(net, train.curvature)
             : loss(net, train, weight_decay);
}

double to_rmse(const TanhNetwork& net, double sse, double weight_sum) {
  return weight_sum > 0.0 ? net.output_scale * std::sqrt(sse / weight_sum) : 0.0;
}

// Nguyen-Widrow: hidden weights of norm 0.7 H^(1/n) with random directions and biases spread
// over the same width, so that the neurons' active regions tile the normalised input box; then
// the output layer by (ridge) linear least squares on the equality samples.
void initialise(TanhNetwork& net, const NormalisedSet& set, std::uint64_t seed) {
  FitRng rng(seed);
  const Eigen::Index n = net.inputs();
  const Eigen::Index h = net.hidden();
  const double beta = 0.7 * std::pow(static_cast<double>(h), 1.0 / static_cast<double>(n));
  for (Eigen::Index k = 0; k < h; ++k) {
    Eigen::VectorXd w(n);
    do {
      for (Eigen::Index i = 0; i < n; ++i) w(i) = rng.uniform(-1.0, 1.0);
    } while (w.norm() < 1e-3);
    net.w1.row(k) = (beta / w.norm()) * w.transpose();
    net.b1(k) = rng.uniform(-beta, beta);
  }
  std::vector<Eigen::Index> eq;
  for (Eigen::Index j = 0; j < set.t.size(); ++j)
    if (set.kind[static_cast<std::size_t>(j)] == SampleKind::kEquality) eq.push_back(j);
  net.w2.setZero();
  net.b2 = 0.0;
  if (eq.empty()) return;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(eq.size()), h + 1);
  Eigen::VectorXd b(static_cast<Eigen::Index>(eq.size()));
  for (std::size_t r = 0; r < eq.size(); ++r) {
    const auto row = static_cast<Eigen::Index>(r);
    const Eigen::Index j = eq[r];
    a.row(row).head(h) =
        (net.w1 * set.x.col(j) + net.b1).array().tanh().matrix().transpose() * set.sw(j);
    a(row, h) = set.sw(j);
    b(row) = set.t(j) * set.sw(j);
  }
  Eigen::MatrixXd ata = a.transpose() * a;
  ata.diagonal().array() += 1e-6 * (1.0 + ata.diagonal().maxCoeff());
  const Eigen::VectorXd sol = ata.ldlt().solve(a.transpose() * b);
  net.w2 = sol.head(h);
  net.b2 = sol(h);
}

// J^T J and J^T e over the samples whose residual is nonzero (the active hinges and all
// equality samples), built column by column so that each column is one contiguous array op.
void normal_equations(const TanhNetwork& net, const NormalisedSet& set, Eigen::MatrixXd& jtj,
                      Eigen::VectorXd& jte, double& sse) {
  const Eigen::Index n = net.inputs();
  const Eigen::Index h = net.hidden();
  const Eigen::Index p = net.parameter_count();
  Eigen::MatrixXd act;
  Eigen::VectorXd y;
  forward(net, set, act, y);
  std::vector<Eigen::Index> rows;
  rows.reserve(static_cast<std::size_t>(y.size()));
  Eigen::VectorXd e_all(y.size());
  sse = 0.0;
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    const SampleKind kind = set.kind[static_cast<std::size_t>(j)];
    e_all(j) = residual(y(j), set.t(j), set.sw(j), kind);
    sse += e_all(j) * e_all(j);
    if (kind == SampleKind::kEquality || e_all(j) != 0.0) rows.push_back(j);
  }
  const auto m = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd xa(m, n);  // active inputs, sample-major columns
  Eigen::MatrixXd ta(m, h);  // active activations
  Eigen::VectorXd swa(m), ea(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const Eigen::Index j = rows[static_cast<std::size_t>(r)];
    xa.row(r) = set.x.col(j).transpose();
    ta.row(r) = act.col(j).transpose();
    swa(r) = set.sw(j);
    ea(r) = e_all(j);
  }
  Eigen::MatrixXd jac(m, p);
  for (Eigen::Index k = 0; k < h; ++k) {
    // dy/da_k = w2_k (1 - tanh^2), times sqrt(w).
    const Eigen::ArrayXd d = net.w2(k) * (1.0 - ta.col(k).array().square()) * swa.array();
    for (Eigen::Index i = 0; i < n; ++i)
      jac.col(k * (n + 1) + i) = (d * xa.col(i).array()).matrix();
    jac.col(k * (n + 1) + n) = d.matrix();
    jac.col(h * (n + 1) + k) = (ta.col(k).array() * swa.array()).matrix();
  }
  jac.col(h * (n + 2)) = swa;
  jtj.setZero(p, p);
  jtj.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
  jte.noalias() = jac.transpose() * ea;
  if (set.curvature.x.cols() > 0) {
    Eigen::MatrixXd cjac;
    std::vector<Eigen::Index> active;
    const Eigen::VectorXd rc = curvature_terms(net, set.curvature, &cjac, &active);
    sse += rc.squaredNorm();
    if (!active.empty()) {
      Eigen::VectorXd ra(cjac.rows());
      for (std::size_t a = 0; a < active.size(); ++a)
        ra(static_cast<Eigen::Index>(a)) = rc(active[a]);
      jtj.selfadjointView<Eigen::Lower>().rankUpdate(cjac.transpose());
      jte.noalias() += cjac.transpose() * ra;
    }
  }
  if (set.gradients.x.cols() > 0) {
    Eigen::MatrixXd gjac;
    const Eigen::VectorXd rg = gradient_terms(net, set.gradients, &gjac);
    sse += rg.squaredNorm();
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(gjac.transpose());
    jte.noalias() += gjac.transpose() * rg;
  }
  jtj.triangularView<Eigen::StrictlyUpper>() = jtj.transpose();
}

// One LM run, resumable so that restarts can be screened on a few epochs before the best one
// is continued to convergence.
struct LmRun {
  TanhNetwork net;
  Eigen::VectorXd p;
  Eigen::VectorXd best;
  double mu = 0.0;
  double best_score = std::numeric_limits<double>::infinity();  // validation loss (or train)
  double reference = std::numeric_limits<double>::infinity();   // last significant improvement
  int epochs = 0;
  int best_epoch = 0;
  int fails = 0;
  int stalls = 0;
  bool finished = false;
  std::string stop_reason = "max_epochs";
};

LmRun start_run(const TanhNetwork& shape, const NormalisedSet& train,
                const NormalisedSet& validation, const LmOptions& o, std::uint64_t seed) {
  LmRun run;
  run.net = shape;
  initialise(run.net, train, seed);
  run.p = run.net.parameters();
  run.best = run.p;
  run.mu = o.mu_initial;
  run.best_score = score(run.net, train, validation, o.weight_decay);
  run.reference = run.best_score;
  return run;
}

// Runs LM epochs until `until_epoch` or a stopping rule. Early stopping counts an epoch as an
// improvement only when the validation loss falls by more than min_validation_gain (relative)
// below the last improvement, so that the slow tail of LM does not run to max_epochs; the kept
// weights are the best seen, however small the gain.
void advance(LmRun& run, const NormalisedSet& train, const NormalisedSet& validation,
             const LmOptions& o, int until_epoch) {
  const bool has_validation = validation.t.size() > 0;
  const double lambda = o.weight_decay;
  TanhNetwork& net = run.net;
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jte;
  double sse = 0.0;
  while (!run.finished && run.epochs < std::min(until_epoch, o.max_epochs)) {
    normal_equations(net, train, jtj, jte, sse);
    if (lambda > 0.0) {
      sse += lambda * run.p.squaredNorm();
      jtj.diagonal().array() += lambda;
      jte += lambda * run.p;
    }
    if (jte.norm() < o.min_gradient) {
      run.finished = true;
      run.stop_reason = "gradient";
      break;
    }
    bool accepted = false;
    double trial_sse = sse;
    while (run.mu <= o.mu_max) {
      Eigen::MatrixXd a = jtj;
      a.diagonal().array() += run.mu;
      const Eigen::VectorXd step = a.ldlt().solve(-jte);
      const Eigen::VectorXd trial = run.p + step;
      net.set_parameters(trial);
      trial_sse =
          step.allFinite() ? loss(net, train, lambda) : std::numeric_limits<double>::infinity();
      if (trial_sse < sse) {
        run.p = trial;
        run.mu = std::max(run.mu * o.mu_decrease, 1e-20);
        accepted = true;
        break;
      }
      run.mu *= o.mu_increase;
    }
    net.set_parameters(run.p);
    ++run.epochs;
    if (!accepted) {
      run.finished = true;
      run.stop_reason = "mu_max";
      break;
    }
    const double v = has_validation ? score(net, train, validation, lambda) : trial_sse;
    if (v < run.best_score) {
      run.best_score = v;
      run.best = run.p;
      run.best_epoch = run.epochs;
    }
    if (v < run.reference * (1.0 - o.min_validation_gain)) {
      run.reference = v;
      run.fails = 0;
    } else if (++run.fails >= o.patience && run.epochs >= o.min_epochs) {
      run.finished = true;
      run.stop_reason = has_validation ? "early_stopping" : "converged";
      break;
    }
    run.stalls = (sse - trial_sse) < o.min_improvement * sse ? run.stalls + 1 : 0;
    if (run.stalls >= o.patience) {
      run.finished = true;
      run.stop_reason = "converged";
      break;
    }
  }
  if (run.epochs >= o.max_epochs && !run.finished) {
    run.finished = true;
    run.stop_reason = "max_epochs";
  }
}

}  // namespace

LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options) {
  return train_network(net, train, validation, options, CurvatureSamples(net.inputs()),
                       GradientSamples(net.inputs()), GradientSamples(net.inputs()));
}

LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options,
                       const CurvatureSamples& shape) {
  return train_network(net, train, validation, options, shape, GradientSamples(net.inputs()),
                       GradientSamples(net.inputs()));
}

LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options,
                       const CurvatureSamples& shape, const GradientSamples& gradients,
                       const GradientSamples& validation_gradients) {
  if (train.size() == 0) throw InputError("training samples", "no samples to fit", ">= 1");
  if (train.inputs != net.inputs() || (validation.size() > 0 && validation.inputs != net.inputs()))
    throw InputError("training samples", "input count differs from the network's");
  if (shape.size() > 0 &&
      (shape.inputs != net.inputs() || shape.input < 0 || shape.input >= net.inputs()))
    throw InputError("curvature samples", "input count or input index differs from the network's");
  for (const GradientSamples* g : {&gradients, &validation_gradients}) {
    if (g->size() == 0) continue;
    bool bad = g->inputs != net.inputs();
    for (const Eigen::Index i : g->input) bad = bad || i < 0 || i >= net.inputs();
    if (bad)
      throw InputError("gradient samples", "input count or input index differs from the network's");
  }
  if (options.restarts < 1 || options.max_epochs < 1 || options.patience < 1 ||
      options.screen_epochs < 1)
    throw InputError("lm options", "restarts, patience, screen_epochs and max_epochs must be >= 1",
                     ">= 1");
  NormalisedSet tr = normalise(net, train);
  if (shape.size() > 0) tr.curvature = normalise(net, shape);
  tr.gradients = normalise(net, gradients);
  NormalisedSet va = normalise(net, validation);
  va.gradients = normalise(net, validation_gradients);
  LmReport report;
  // Screening: every restart runs screen_epochs epochs; the best continues to the end.
  std::vector<LmRun> runs;
  std::size_t best = 0;
  for (int r = 0; r < options.restarts; ++r) {
    runs.push_back(
        start_run(net, tr, va, options, derive_seed(options.seed, static_cast<std::uint64_t>(r))));
    advance(runs.back(), tr, va, options,
            options.restarts > 1 ? options.screen_epochs : options.max_epochs);
    if (runs.back().best_score < runs[best].best_score) best = runs.size() - 1;
  }
  LmRun& kept = runs[best];
  advance(kept, tr, va, options, options.max_epochs);
  for (const LmRun& run : runs)
    report.restart_validation_rmse.push_back(
        to_rmse(net, run.best_score, va.t.size() > 0 ? va.weight_sum : tr.weight_sum));
  report.restart_used = static_cast<int>(best);
  report.epochs = kept.epochs;
  report.best_epoch = kept.best_epoch;
  report.stop_reason = kept.stop_reason;
  net.set_parameters(kept.best);
  report.train_rmse = to_rmse(net, data_loss(net, tr), tr.weight_sum);
  report.validation_rmse = to_rmse(net, data_loss(net, va), va.weight_sum);
  return report;
}

double samples_rmse(const TanhNetwork& net, const TrainingSamples& samples) {
  const NormalisedSet set = normalise(net, samples);
  return to_rmse(net, data_loss(net, set), set.weight_sum);
}

Eigen::VectorXd curvature_residuals(const TanhNetwork& net, const CurvatureSamples& shape,
                                    Eigen::MatrixXd* jacobian) {
  const NormalisedCurvature cs = normalise(net, shape);
  if (jacobian == nullptr) return curvature_terms(net, cs, nullptr, nullptr);
  Eigen::MatrixXd active_rows;
  std::vector<Eigen::Index> active;
  Eigen::VectorXd r = curvature_terms(net, cs, &active_rows, &active);
  jacobian->setZero(r.size(), net.parameter_count());
  for (std::size_t a = 0; a < active.size(); ++a)
    jacobian->row(active[a]) = active_rows.row(static_cast<Eigen::Index>(a));
  return r;
}

Eigen::VectorXd gradient_residuals(const TanhNetwork& net, const GradientSamples& gradients,
                                   Eigen::MatrixXd* jacobian) {
  return gradient_terms(net, normalise(net, gradients), jacobian);
}

}  // namespace pitwall::engine
