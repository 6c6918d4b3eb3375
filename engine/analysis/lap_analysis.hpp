#pragma once
// Reading a solved lap (Problem 2, engine/lap) as a driver would: the corners (apexes of the
// speed profile), the corner and braking zones, and lift and coast on the straights. The lap
// report's numbers and the Fig. 5 plot's shading both come from these functions.
#include <cstddef>
#include <vector>

#include "engine/lap/lap_solution.hpp"
#include "engine/model/track.hpp"

namespace pitwall::engine {

// Friction braking above this power counts as braking (1 kW: the solver's round-off is far below).
inline constexpr double kBrakingPowerW = 1e3;
// A radius below this is a corner.
inline constexpr double kCornerRadiusM = 300.0;
// Gaps between corner or braking nodes shorter than this are closed (a braking zone running
// into its corner).
inline constexpr double kZoneGapM = 20.0;
// A speed minimum is a corner when the speed rises this much on both sides.
inline constexpr double kCornerProminenceMps = 2.0;

// The nodes shaded as corner or braking zone: friction braking above kBrakingPowerW or a radius
// below kCornerRadiusM, with gaps shorter than kZoneGapM closed.
std::vector<bool> corner_or_braking_mask(const Track& track, const LapTrajectory& trajectory);

// Lift and coast at node i: outside the corners and braking zones (`corner`, as
// corner_or_braking_mask), neither engine power (P_e <= 0: fuel off or nearly, engine drag
// -P_e0) nor friction brakes, possibly with MGU-K harvest.
bool is_lift_and_coast(const LapTrajectory& trajectory, const std::vector<bool>& corner,
                       std::size_t i);

// is_lift_and_coast at every node.
std::vector<bool> lift_and_coast_mask(const Track& track, const LapTrajectory& trajectory);

// The distance driven in lift and coast, each node standing for the path to the next (the last
// to s = S).
double lift_and_coast_m(const Track& track, const LapTrajectory& trajectory);

// Full power at node i: fuel power within kFullPowerFraction of the fuel-flow limit (27),
// P_f >= kFullPowerFraction P_f,max. The solver's full-throttle nodes sit within 1e-6 of it.
inline constexpr double kFullPowerFraction = 0.99;
// The MGU-K counts as harvesting below this mechanical power (-1 kW).
inline constexpr double kHarvestPowerW = -1e3;

// The distance driven at full power, and of it the distance at full power while the MGU-K
// harvests (2026 C5.12.4: "superclipping", the engine's power partly turned into stored
// energy at the end of a straight). Each node stands for the path to the next.
struct FullPowerDistances {
  double full_power_m = 0.0;
  double full_power_harvest_m = 0.0;
};
FullPowerDistances full_power_distances(const Track& track, const LapTrajectory& trajectory,
                                        double fuel_power_max_w);

struct LapCorner {
  double s_m = 0.0;
  double v_mps = 0.0;
};

// The corners of a lap: the speed minima rising by kCornerProminenceMps on both sides, at the
// last node of a flat minimum, in order along the lap; none on a lap at constant speed.
std::vector<LapCorner> lap_corners(const LapTrajectory& trajectory);

}  // namespace pitwall::engine
