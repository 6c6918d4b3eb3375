#pragma once
// Step 2 of the car fit: Levenberg-Marquardt (Ceres) on the parameters, so that the model's
// minimum-time lap at each measured lap's conditions reproduces the measured speed trace
// (lap_comparison.hpp's weighted residuals). The Jacobian is by forward differences, one lap
// solve per parameter, the NLP's warm-started from the unperturbed lap.
#include <functional>
#include <string>
#include <vector>

#include "engine/ident/car_fit.hpp"
#include "engine/ident/lap_comparison.hpp"
#include "engine/ident/model_lap.hpp"

namespace pitwall::engine::ident {

// One measured lap as the refinement sees it: where its samples lie on the line and which are
// corner minima.
struct AlignedLap {
  const MeasuredLap* lap = nullptr;
  LapConditions conditions;
  std::vector<double> s_on_line;
  std::vector<std::size_t> corners;
};

// Each parameter is moved in units of a typical magnitude (x = (p - p_start) / scale), so that
// one difference step and one trust region suit all of them; the bounds, through a smooth clamp
// (refine.cpp), keep the car one the lap NLP and the car loader accept.
struct ParameterScale {
  double scale = 1.0;
  double lower = 0.0;
  double upper = 0.0;
};
ParameterScale parameter_scale(FitParameter parameter);

// How far the refinement may move a lap's shift from its alignment.
inline constexpr double kMaxShiftChangeM = 50.0;

struct RefineResult {
  Car car;
  std::vector<double> shift_change_m;  // per lap, added to its alignment's shift
  CarFitStage stage;
  bool lap_failed = false;
  std::string reason;
  // Standard errors of the parameters, from the final Jacobian (NaN where JᵀJ is singular).
  std::vector<double> std_error;
};

struct RefineSettings {
  LapModel model = LapModel::kQss;
  std::string stage_name;  // in the stage record and progress; empty: "qss" or "nlp"
  int max_iterations = 30;
  ResidualWeights weights;
  LapOptions lap_options;
  double difference_step = 1e-2;  // in units of ParameterScale::scale
  std::function<void(const std::string&, int, double)> on_progress;
};

RefineResult refine_car(const Car& start, const std::vector<FitParameter>& parameters,
                        const Track& track, const Regulations& rules,
                        const std::vector<AlignedLap>& laps, const RefineSettings& settings);

}  // namespace pitwall::engine::ident
