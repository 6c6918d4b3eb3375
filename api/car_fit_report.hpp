#pragma once
// The report and plots of `car fit` and `car check` (api/car_fit_use_case.hpp), built from the
// engine's results and the resolved inputs, so the document, the tables and the car file's
// provenance all come from one place.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/report.hpp"
#include "api/svg_plot.hpp"
#include "api/telemetry_io.hpp"
#include "engine/ident/car_fit.hpp"

namespace pitwall::api {

// The inputs as resolved by the use case, with where each came from.
struct CarFitInputs {
  engine::ident::CarFitProblem problem;
  engine::ident::CarFitOptions options;
  std::vector<Telemetry> telemetry;  // one per lap of problem.laps
  nlohmann::json line;               // {name, source, sha256, length_m, step_m}
  nlohmann::json start_car;          // {name, source, sha256}
  nlohmann::json regulations;        // {name, source, sha256}
  std::string fitted_name;           // fit: the fitted car's name
};

nlohmann::json lap_comparison_json(const engine::ident::LapComparison& c);
// The provenance block a fitted car file carries.
nlohmann::json car_fit_provenance(const CarFitInputs& in, const engine::ident::CarFitResult& r);

Report car_fit_report(const CarFitInputs& in, const engine::ident::CarFitResult& r);
Report car_check_report(const CarFitInputs& in, const engine::ident::CarCheckResult& r);

// One lap of the speed plot: measured against one or two models (nullptr: none).
struct SpeedPlotLap {
  std::string label;
  const engine::ident::LapComparison* start = nullptr;  // dashed grey
  const engine::ident::LapComparison* model = nullptr;  // the fitted (or checked) car
  std::string model_label;
};
// Speed against s on the line per lap (measured, start and fitted car) and model - measured,
// corners (the measured minima) shaded.
svg::Chart car_fit_speed_chart(const std::string& title, double length_m,
                               const std::vector<SpeedPlotLap>& laps);
// The g-g diagram: the force points of step 1 (longitudinal against |lateral|, in g at the
// lap's mass), coloured by speed band, and the car's envelope (48)-(50) at the bands' speeds.
svg::Chart car_fit_gg_chart(const std::string& title, const engine::Car& car, double mass_kg,
                            const std::vector<engine::ident::ForcePoints>& points);
// "fit.svg" -> "fit-gg.svg".
std::filesystem::path gg_plot_path(const std::filesystem::path& plot_path);

}  // namespace pitwall::api
