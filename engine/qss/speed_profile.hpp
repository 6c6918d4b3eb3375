#pragma once
// The periodic forward-backward speed profile: the fastest v(s) that never exceeds the
// per-sample speed limit, accelerates no harder than the full-power envelope allows and
// brakes no harder than the braking envelope allows, on a closed lap (v(0) = v(S), eq. 21).
#include <vector>

#include "engine/qss/point_mass.hpp"

namespace pitwall::engine::qss {

struct SpeedProfile {
  std::vector<double> v_mps;
  int sweeps = 0;  // forward + backward sweep pairs until nothing changed
};

// `steps[i]` is the step from sample i to sample (i + 1) mod n; `cap_mps[i]` the speed limit
// at sample i (may be infinite). Throws std::runtime_error if the profile does not settle.
SpeedProfile periodic_speed_profile(const PointMass& car, const std::vector<StepGeometry>& steps,
                                    const std::vector<double>& cap_mps);

// A speed no lap can exceed: the flat-out equilibrium of full power against drag on the
// steepest downhill sample (speed only grows where propulsion beats drag).
double speed_bound_mps(const PointMass& car, const std::vector<StepGeometry>& steps);

}  // namespace pitwall::engine::qss
