#pragma once
// The nominal lap time T_nom = max{N1, N2} of eq. (58), fitted to the points solved without
// battery path bounds.
//
// Each network is trained by least squares on its own branch (branches.hpp) plus a one-sided
// hinge on the other branch's points: N1 must stay at or below the data on the rising branch and
// N2 at or below the data on the falling branch. The max of two continuous functions is
// continuous; the hinges make it pick the right one (where N1 fits, N2 is below it, and the
// other way round), so the max follows the data instead of an extrapolating network. N1 is
// fitted first; N2 is in addition held below N1 at the held-out falling points' positions and
// halfway between falling points (nominal_fit.cpp: add_virtual_hinges).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/map/branches.hpp"
#include "engine/map/lm_trainer.hpp"
#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"
#include "engine/map/tanh_network.hpp"

namespace pitwall::engine {

struct NominalFitReport {
  LmReport n1;
  LmReport n2;
  BranchAssignment assignment;
  std::vector<std::string> warnings;
};

struct NominalFit {
  TanhNetwork n1;
  TanhNetwork n2;
  NominalFitReport report;
};

// `points`: ok nominal points; `is_validation`: one flag per point (the 25 % held out for early
// stopping and metrics). `seed` drives the restarts (N1 and N2 get derived seeds).
NominalFit fit_nominal(const std::vector<MapPoint>& points, const std::vector<bool>& is_validation,
                       const NominalFitOptions& options, std::uint64_t seed);

}  // namespace pitwall::engine
