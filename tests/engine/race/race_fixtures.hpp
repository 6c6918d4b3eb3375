#pragma once
// Analytic lap-time models for the race tests, whose race optimum is known in closed form, and
// a race problem on them shaped like Bahrain (57 laps, ~77 MJ of fuel energy per lap).
#include <cmath>
#include <memory>
#include <vector>

#include "engine/race/lap_time_model.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::engine::test {

inline constexpr double kH = 44e6;            // J/kg
inline constexpr double kNominalFuel = 77e6;  // J per lap

// Separable convex: T = t0 + β/2 (ΔE_f - c_f)² + δ/2 (ΔE_b - c_b)² + σ (m - 750)
// plus optionally a rising branch N2 = T + ρ (ΔE_f - k_f) (the kink of eq. 58) and a
// lower-battery correction κ (E_thr - E_b,init) + γ ΔE_b  (eqs. 59-62).
struct QuadraticModel final : LapTimeModel {
  double t0 = 92.0;
  double beta = 2.2e-14;  // s/J²
  double c_f = 1.10 * kNominalFuel;
  double delta = 1e-13;  // s/J²
  double c_b = -3e6;
  double sigma = 0.035;  // s/kg
  bool kink = false;
  double rho = 2e-7;  // s/J past the kink
  double k_f = 1.05 * kNominalFuel;
  bool lower_correction = false;
  double kappa = -0.3e-6;  // s/J
  double e_thr = 0.8e6;    // J
  MapRanges r;

  QuadraticModel() {
    r.fuel_j = {0.5 * kNominalFuel, 1.3 * kNominalFuel};
    r.battery_delta_j = {-2e6, 2e6};
    r.mass_kg = {700.0, 900.0};
    r.battery_init_j = {0.0, 4e6};
  }

  int nominal_pieces() const override { return kink ? 2 : 1; }
  int correction_pieces() const override { return lower_correction ? 1 : 0; }
  const MapRanges& ranges() const override { return r; }

  void evaluate(const MapInput& in, LapPieces& out) const override {
    out.nominal_count = nominal_pieces();
    out.correction_count = correction_pieces();
    PieceEval& p = out.nominal[0];
    const double df = in.fuel_j - c_f, db = in.battery_delta_j - c_b;
    p.value = t0 + 0.5 * beta * df * df + 0.5 * delta * db * db + sigma * (in.mass_kg - 750.0);
    p.gradient = Eigen::Vector4d(beta * df, delta * db, sigma, 0.0);
    p.hessian.setZero();
    p.hessian(0, 0) = beta;
    p.hessian(1, 1) = delta;
    if (kink) {
      PieceEval& q = out.nominal[1];
      q = p;
      q.value += rho * (in.fuel_j - k_f);
      q.gradient(0) += rho;
    }
    if (lower_correction) {
      PieceEval& c = out.correction[0];
      c.value = kappa * (in.battery_init_j - e_thr) - 0.05e-6 * in.battery_delta_j;
      c.gradient = Eigen::Vector4d(0.0, -0.05e-6, 0.0, kappa);
      c.hessian.setZero();
    }
  }
};

inline RaceProblem quadratic_problem(const std::shared_ptr<const LapTimeModel>& model,
                                     int laps = 57, double fuel_load_kg = 100.0) {
  RaceProblem p;
  p.laps.assign(laps, RaceLap{model, LapKind::kNormal, {}, {}});
  p.fuel_load_kg = fuel_load_kg;
  p.car_mass_kg = 752.0;
  p.h_lhv_j_per_kg = kH;
  p.battery_window_j = 4e6;
  return p;
}

// Closed-form optimum of the separable model without kink and correction when the fuel
// budget binds: β (f_i - c_f) - σ (N-1-i) / H + μ = 0 with sum f_i = budget.
inline std::vector<double> quadratic_optimal_fuel(const QuadraticModel& q, int n, double budget_j,
                                                  double h) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += q.sigma * (n - 1 - i) / h;
  const double mu = (n * q.beta * q.c_f + s - q.beta * budget_j) / n;
  std::vector<double> f(n);
  for (int i = 0; i < n; ++i) f[i] = q.c_f - (mu - q.sigma * (n - 1 - i) / h) / q.beta;
  return f;
}

}  // namespace pitwall::engine::test
