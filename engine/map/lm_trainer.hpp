#pragma once
// Levenberg-Marquardt training of a TanhNetwork (the second-order least-squares method the paper
// uses through Matlab's trainlm), written here because no Debian package trains tiny networks by
// LM; with ~100 weights the normal matrix J^T J is small and dense (Eigen).
//
// Samples are of three kinds so that one trainer serves the two-branch fit (eq. 58) and the
// conservative battery correction (eqs. 59-62):
//   equality:     residual  sqrt(w) (y - t)
//   upper bound:  residual  sqrt(w) max(0, y - t)   (the network must stay at or below t)
//   lower bound:  residual  sqrt(w) min(0, y - t)   (the network must stay at or above t)
// The one-sided residuals are squared hinges: the loss stays C1 and Gauss-Newton applies on the
// currently violated set.
//
// Shape samples (CurvatureSamples) bound the network's second derivative in one input from
// below at collocation points, e.g. convexity of N1 and N2 in ΔE_b (nominal_fit.cpp).
//
// Gradient samples (GradientSamples) fit the network's first derivative in one input to a known
// derivative at data points (Sobolev training): the lap solver gives dT/dΔE_f, dT/dΔE_b and dT/dm
// at every solved lap from its multipliers, three more numbers per lap at no extra solve.
//
// Determinism: the initial weights come from FitRng (raw mt19937_64 words), restarts use derived
// seeds, and everything else is plain sequential arithmetic: two runs give identical weights.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/map/tanh_network.hpp"

namespace pitwall::engine {

enum class SampleKind : std::uint8_t { kEquality, kUpperBound, kLowerBound };

struct TrainingSamples {
  Eigen::Index inputs = 0;
  std::vector<double> x;  // inputs * size(), sample-major, SI units
  std::vector<double> target;
  std::vector<double> weight;
  std::vector<SampleKind> kind;

  explicit TrainingSamples(Eigen::Index n = 0) : inputs(n) {}
  std::size_t size() const { return target.size(); }
  void add(const double* values, double t, double w, SampleKind k);
  void add(std::initializer_list<double> values, double t, double w, SampleKind k) {
    add(values.begin(), t, w, k);
  }
};

// Collocation points (inputs only, no lap times) where the network's second derivative in one
// input must be at least a given value:
//   residual  sqrt(w) min(0, d2y_n/dx_n,i^2 - c_n)   (normalised units, c_n = c s_i^2 / s_y)
// a squared hinge like the bounds above. They count in the training loss and in the score that
// picks the kept weights (early stopping, restarts), so that the kept network meets them, but
// not in the reported RMSEs, which are the data's.
struct CurvatureSamples {
  Eigen::Index inputs = 0;
  Eigen::Index input = 0;             // the second derivative is taken in this input
  std::vector<double> x;              // inputs * size(), sample-major, SI units
  std::vector<double> min_curvature;  // output units per input unit squared (SI)
  std::vector<double> weight;

  explicit CurvatureSamples(Eigen::Index n = 0, Eigen::Index i = 0) : inputs(n), input(i) {}
  std::size_t size() const { return weight.size(); }
  void add(const double* values, double min_curvature_si, double w);
};

// Points where the network's first derivative in one input is fitted to a target:
//   residual  sqrt(w) (dy_n/dx_n,i - g_n)   (normalised units, g_n = g s_i / s_y)
// with s_i the input's scale and s_y the output's: the derivative with respect to the input
// scaled to the network's range, in output units per half-range, commensurate with a value
// residual, so w is relative to a data point's weight 1. One entry is one (point, input) pair,
// so that a point may carry any subset of its derivatives.
//
// Training entries count in the training loss and, like the values, held-out entries count in
// the validation score that picks the kept weights (early stopping, restarts): the kept network
// is the one that best predicts the held-out laps' values and slopes together, the objective it
// was trained on. The reported RMSEs stay the data's values only.
struct GradientSamples {
  Eigen::Index inputs = 0;
  std::vector<double> x;            // inputs * size(), sample-major, SI units
  std::vector<Eigen::Index> input;  // the derivative is taken in this input
  std::vector<double> target;       // dy/dx_input, output units per input unit (SI)
  std::vector<double> weight;

  explicit GradientSamples(Eigen::Index n = 0) : inputs(n) {}
  std::size_t size() const { return weight.size(); }
  void add(const double* values, Eigen::Index i, double derivative_si, double w);
};

struct LmOptions {
  int max_epochs = 400;  // LM iterations per restart
  int patience = 12;     // early stopping: epochs without a validation improvement
  int min_epochs = 30;   // no early stopping before this (LM's first steps are erratic and a
                         // small validation set is noisy)
  int restarts = 3;      // deterministic restarts, screened on screen_epochs epochs each;
                         // the best on validation is continued to the end
  int screen_epochs = 25;
  double mu_initial = 1e-3;
  double mu_decrease = 0.1;
  double mu_increase = 10.0;
  double mu_max = 1e10;
  double weight_decay = 0.0;      // lambda * |p|^2 added to the loss (normalised units)
  double min_gradient = 1e-12;    // stop when |J^T e| falls below this
  double min_improvement = 1e-9;  // stop after `patience` epochs with relative train gain below it
  // An epoch counts as a validation improvement (resetting `patience`) only when the validation
  // loss falls by more than this fraction; the best weights are kept regardless.
  double min_validation_gain = 1e-3;
  std::uint64_t seed = 1;
};

struct LmReport {
  int restart_used = -1;
  int epochs = 0;                // epochs run by the kept restart (screening included)
  int best_epoch = 0;            // epoch whose weights were kept
  double train_rmse = 0.0;       // sqrt(loss / sum of weights), output units (SI)
  double validation_rmse = 0.0;  // same on the validation samples; 0 when there are none
  std::string stop_reason;       // of the kept restart
  std::vector<double> restart_validation_rmse;  // best of each restart (after screening)
};

// Trains `net` in place. Its shape and scalings must be set (set_scalings); its weights are
// overwritten. With an empty `validation`, no early stopping: each restart runs to convergence
// (or max_epochs) and restarts are compared on the training loss.
LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options);
// The same with curvature bounds on the training (`shape` may be empty).
LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options,
                       const CurvatureSamples& shape);
// The same with gradient samples on the training and validation splits (either may be empty).
// The one implementation; the overloads above forward to it.
LmReport train_network(TanhNetwork& net, const TrainingSamples& train,
                       const TrainingSamples& validation, const LmOptions& options,
                       const CurvatureSamples& shape, const GradientSamples& gradients,
                       const GradientSamples& validation_gradients);

// The residuals of `shape` for `net` (normalised units, 0 where a bound holds) and, when
// `jacobian` is given, their derivatives with respect to net.parameters() (the rows of the
// Gauss-Newton step; exposed for the derivative test).
Eigen::VectorXd curvature_residuals(const TanhNetwork& net, const CurvatureSamples& shape,
                                    Eigen::MatrixXd* jacobian = nullptr);

// The residuals of `gradients` for `net` (normalised units) and, when `jacobian` is given, their
// derivatives with respect to net.parameters() (exposed for the derivative test).
Eigen::VectorXd gradient_residuals(const TanhNetwork& net, const GradientSamples& gradients,
                                   Eigen::MatrixXd* jacobian = nullptr);

// Weighted RMSE of the value residuals of `samples` (equality and bound), in output (SI) units.
double samples_rmse(const TanhNetwork& net, const TrainingSamples& samples);

}  // namespace pitwall::engine
