#include "engine/ident/envelope_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "engine/ident/alignment.hpp"
#include "engine/model/physics.hpp"

namespace pitwall::engine::ident {
namespace {

// The slope of the line at s (held over a sample step, as the solvers hold it).
double slope_at(const Track& track, double s) {
  if (track.slope_rad.empty()) return 0.0;
  const auto i = static_cast<std::size_t>(std::floor(s / track.step_m)) % track.size();
  return track.slope_rad[i];
}

// Wheel power of the full power unit at speed v: engine at the waste-gate end of most power at
// the fuel limit (27), MGU-K at its deploy limit.
double wheel_power_max_w(const Car& car, const Regulations& rules, double v) {
  const double p_f_max = fuel_power_max_w(rules, car.h_lhv_j_per_kg);
  const double r_wg = physics::wastegate_for_max_power(car);
  const double p_e = physics::engine_power_w(car, p_f_max, r_wg);
  return car.c_s * (p_e + physics::mgu_k_deploy_limit_w(car, rules, v));
}

struct AxisSpec {
  EnvelopeAxis Car::*axis;
  std::array<FitParameter, 3> parameters;
  const char* name;
};

std::vector<EnvelopeBand> envelope_bands(const std::vector<double>& v,
                                         const std::vector<double>& force,
                                         const std::vector<double>& mass, double band_mps,
                                         int rank) {
  std::map<long, std::vector<std::size_t>> bands;
  for (std::size_t j = 0; j < v.size(); ++j)
    bands[static_cast<long>(std::floor(v[j] / band_mps))].push_back(j);
  std::vector<EnvelopeBand> out;
  const auto k = static_cast<std::size_t>(rank);
  for (auto& [key, idx] : bands) {
    // A band needs a few points beyond the k-th: one corner's two samples are not a band.
    if (idx.size() < 2 * k) continue;
    std::sort(idx.begin(), idx.end(),
              [&](std::size_t a, std::size_t b) { return force[a] > force[b]; });
    const std::size_t j = idx[k - 1];
    if (force[j] <= 0.0) continue;
    out.push_back({v[j], force[j], mass[j]});
  }
  return out;
}

// Least squares of F = q v^2 + l v + c m / m_nom over the bands, the coefficients not in `free`
// held, with a weak pull to the start values. Every coefficient stays >= 0 (the lap NLP's limits,
// engine/lap/lap_validate.cpp): a negative one is held at 0 (c: at its start value) and the rest
// refitted.
bool fit_axis(const std::vector<EnvelopeBand>& bands, EnvelopeAxis& axis, double m_nom,
              std::array<bool, 3> free, double& rms) {
  const EnvelopeAxis start = axis;
  for (int attempt = 0; attempt < 4; ++attempt) {
    std::vector<int> cols;
    for (int c = 0; c < 3; ++c)
      if (free[static_cast<std::size_t>(c)]) cols.push_back(c);
    if (cols.empty()) return false;
    if (bands.size() < cols.size() + 1) return false;
    const auto rows = static_cast<Eigen::Index>(bands.size() + cols.size());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, static_cast<Eigen::Index>(cols.size()));
    Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
    const std::array<double, 3> s0{start.quadratic_n_s2_per_m2, start.linear_n_s_per_m,
                                   start.constant_n};
    for (std::size_t r = 0; r < bands.size(); ++r) {
      const auto& bd = bands[r];
      const std::array<double, 3> basis{bd.v_mps * bd.v_mps, bd.v_mps, bd.mass_kg / m_nom};
      double rhs = bd.force_n;
      for (int c = 0; c < 3; ++c)
        if (!free[static_cast<std::size_t>(c)])
          rhs -= basis[static_cast<std::size_t>(c)] * (c == 0   ? axis.quadratic_n_s2_per_m2
                                                       : c == 1 ? axis.linear_n_s_per_m
                                                                : axis.constant_n);
      for (std::size_t k = 0; k < cols.size(); ++k)
        a(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
            basis[static_cast<std::size_t>(cols[k])];
      b(static_cast<Eigen::Index>(r)) = rhs;
    }
    // The pull: each coefficient's force at a representative 50 m/s, a tenth of a band's weight.
    constexpr double kPull = 0.3162;  // sqrt(0.1)
    const std::array<double, 3> at50{2500.0, 50.0, 1.0};
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const auto c = static_cast<std::size_t>(cols[k]);
      const auto r = static_cast<Eigen::Index>(bands.size() + k);
      a(r, static_cast<Eigen::Index>(k)) = kPull * at50[c];
      b(r) = kPull * at50[c] * s0[c];
    }
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
    EnvelopeAxis trial = axis;
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const double value = x(static_cast<Eigen::Index>(k));
      if (cols[k] == 0) trial.quadratic_n_s2_per_m2 = value;
      if (cols[k] == 1) trial.linear_n_s_per_m = value;
      if (cols[k] == 2) trial.constant_n = value;
    }
    bool redo = false;
    if (free[0] && trial.quadratic_n_s2_per_m2 < 0.0) {
      axis.quadratic_n_s2_per_m2 = 0.0;
      free[0] = false;
      redo = true;
    }
    if (free[1] && trial.linear_n_s_per_m < 0.0) {
      axis.linear_n_s_per_m = 0.0;
      free[1] = false;
      redo = true;
    }
    if (free[2] && trial.constant_n <= 0.0) {
      axis.constant_n = start.constant_n;
      free[2] = false;
      redo = true;
    }
    if (redo) continue;
    axis = trial;
    double sum2 = 0.0;
    for (const auto& bd : bands) {
      const double f = physics::envelope_force_n(axis, bd.v_mps, bd.mass_kg, m_nom);
      sum2 += (f - bd.force_n) * (f - bd.force_n);
    }
    rms = std::sqrt(sum2 / static_cast<double>(bands.size()));
    return true;
  }
  return false;
}

}  // namespace

ForcePoints force_points(const std::vector<double>& speed_mps,
                         const std::vector<double>& acceleration_mps2,
                         const std::vector<double>& s_on_line, const Track& track, const Car& car,
                         double mass_kg) {
  ForcePoints p;
  const std::size_t n = speed_mps.size();
  p.v_mps = speed_mps;
  p.longitudinal_n.resize(n);
  p.lateral_n.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double v = speed_mps[j];
    const double gamma =
        periodic_interpolate(track.s_m, track.curvature_per_m, track.length_m, s_on_line[j]);
    const double drag =
        physics::drag_force_n(car, v, gamma, slope_at(track, s_on_line[j]), mass_kg);
    p.longitudinal_n[j] = mass_kg * acceleration_mps2[j] + drag;
    p.lateral_n[j] = std::abs(physics::lateral_force_n(v, gamma, mass_kg));
  }
  return p;
}

EnvelopeFit fit_envelope(const std::vector<ForcePoints>& points,
                         const std::vector<double>& masses_kg, const Car& start,
                         const Regulations& rules, const std::vector<FitParameter>& free,
                         double speed_band_mps, int envelope_rank) {
  EnvelopeFit out;
  out.car = start;
  const std::array<AxisSpec, 3> specs{{
      {&Car::lateral, {FitParameter::kC1, FitParameter::kC2, FitParameter::kC3}, "lateral"},
      {&Car::traction,
       {FitParameter::kTractionD1, FitParameter::kTractionD2, FitParameter::kTractionD3},
       "traction"},
      {&Car::braking,
       {FitParameter::kBrakingD1, FitParameter::kBrakingD2, FitParameter::kBrakingD3},
       "braking"},
  }};
  for (const auto& spec : specs) {
    std::array<bool, 3> is_free{};
    for (std::size_t c = 0; c < 3; ++c)
      is_free[c] = std::find(free.begin(), free.end(), spec.parameters[c]) != free.end();
    EnvelopeAxisFit axis_fit;
    axis_fit.axis = spec.name;
    std::vector<double> v, f, m;
    for (std::size_t lap = 0; lap < points.size(); ++lap) {
      const auto& p = points[lap];
      for (std::size_t j = 0; j < p.v_mps.size(); ++j) {
        double force = 0.0;
        if (spec.axis == &Car::lateral) {
          force = p.lateral_n[j];
        } else if (spec.axis == &Car::braking) {
          force = -p.longitudinal_n[j];
        } else {
          force = p.longitudinal_n[j];
          if (force * p.v_mps[j] > 0.8 * wheel_power_max_w(start, rules, p.v_mps[j])) continue;
        }
        v.push_back(p.v_mps[j]);
        f.push_back(force);
        m.push_back(masses_kg[lap]);
      }
    }
    axis_fit.bands = envelope_bands(v, f, m, speed_band_mps, envelope_rank);
    if (is_free[0] || is_free[1] || is_free[2]) {
      EnvelopeAxis axis = start.*(spec.axis);
      axis_fit.fitted =
          fit_axis(axis_fit.bands, axis, start.mass_nominal_kg, is_free, axis_fit.rms_n);
      if (axis_fit.fitted) {
        out.car.*(spec.axis) = axis;
      } else {
        out.warnings.push_back(std::string("the ") + spec.name + " envelope has " +
                               std::to_string(axis_fit.bands.size()) +
                               " speed bands with enough points, too few to fit; step 1 keeps the "
                               "start car's and the refinement fits it");
      }
    }
    out.axes.push_back(std::move(axis_fit));
  }
  return out;
}

}  // namespace pitwall::engine::ident
