#include <array>
#include <utility>

#include "engine/ident/car_fit.hpp"

namespace pitwall::engine::ident {
namespace {

constexpr std::array<std::pair<FitParameter, const char*>, 12> kNames{{
    {FitParameter::kC1, "c1"},
    {FitParameter::kC2, "c2"},
    {FitParameter::kC3, "c3"},
    {FitParameter::kTractionD1, "d1_traction"},
    {FitParameter::kTractionD2, "d2_traction"},
    {FitParameter::kTractionD3, "d3_traction"},
    {FitParameter::kBrakingD1, "d1_braking"},
    {FitParameter::kBrakingD2, "d2_braking"},
    {FitParameter::kBrakingD3, "d3_braking"},
    {FitParameter::kCd0, "cd0"},
    {FitParameter::kEngineEfficiency, "eta_e"},
    {FitParameter::kBrakeBalance, "k_bb_tot"},
}};

}  // namespace

const char* to_string(FitParameter parameter) {
  for (const auto& [p, name] : kNames)
    if (p == parameter) return name;
  return "?";
}

std::optional<FitParameter> fit_parameter_from_string(std::string_view name) {
  for (const auto& [p, n] : kNames)
    if (name == n) return p;
  return std::nullopt;
}

std::vector<FitParameter> default_fit_parameters() {
  return {FitParameter::kC1,         FitParameter::kC2,         FitParameter::kC3,
          FitParameter::kTractionD1, FitParameter::kTractionD2, FitParameter::kTractionD3,
          FitParameter::kBrakingD1,  FitParameter::kBrakingD2,  FitParameter::kBrakingD3,
          FitParameter::kCd0};
}

double parameter_value(const Car& car, FitParameter parameter) {
  switch (parameter) {
    case FitParameter::kC1:
      return car.lateral.quadratic_n_s2_per_m2;
    case FitParameter::kC2:
      return car.lateral.linear_n_s_per_m;
    case FitParameter::kC3:
      return car.lateral.constant_n;
    case FitParameter::kTractionD1:
      return car.traction.quadratic_n_s2_per_m2;
    case FitParameter::kTractionD2:
      return car.traction.linear_n_s_per_m;
    case FitParameter::kTractionD3:
      return car.traction.constant_n;
    case FitParameter::kBrakingD1:
      return car.braking.quadratic_n_s2_per_m2;
    case FitParameter::kBrakingD2:
      return car.braking.linear_n_s_per_m;
    case FitParameter::kBrakingD3:
      return car.braking.constant_n;
    case FitParameter::kCd0:
      return car.cd0_kg_per_m;
    case FitParameter::kEngineEfficiency:
      return car.eta_e_wg_closed;
    case FitParameter::kBrakeBalance:
      return car.k_bb_tot;
  }
  return 0.0;
}

void set_parameter_value(Car& car, FitParameter parameter, double value) {
  switch (parameter) {
    case FitParameter::kC1:
      car.lateral.quadratic_n_s2_per_m2 = value;
      break;
    case FitParameter::kC2:
      car.lateral.linear_n_s_per_m = value;
      break;
    case FitParameter::kC3:
      car.lateral.constant_n = value;
      break;
    case FitParameter::kTractionD1:
      car.traction.quadratic_n_s2_per_m2 = value;
      break;
    case FitParameter::kTractionD2:
      car.traction.linear_n_s_per_m = value;
      break;
    case FitParameter::kTractionD3:
      car.traction.constant_n = value;
      break;
    case FitParameter::kBrakingD1:
      car.braking.quadratic_n_s2_per_m2 = value;
      break;
    case FitParameter::kBrakingD2:
      car.braking.linear_n_s_per_m = value;
      break;
    case FitParameter::kBrakingD3:
      car.braking.constant_n = value;
      break;
    case FitParameter::kCd0:
      car.cd0_kg_per_m = value;
      break;
    case FitParameter::kEngineEfficiency: {
      // One factor on both waste-gate ends of (28): the fit moves the Willans line's slope, not
      // the shape the reference gives it.
      const double factor = car.eta_e_wg_closed > 0.0 ? value / car.eta_e_wg_closed : 1.0;
      car.eta_e_wg_closed = value;
      car.eta_e_wg_open *= factor;
      break;
    }
    case FitParameter::kBrakeBalance:
      car.k_bb_tot = value;
      break;
  }
}

}  // namespace pitwall::engine::ident
