#pragma once
// The lap NLP's constraint families (engine/model/row_families.hpp, the mechanism the race NLP
// shares): each family is one descriptor - its name, whether it has a row per interval (a block)
// or one per lap (per problem), when a problem has it, the bounds of its rows and what its
// violation means to a person - and the pieces of lap_pieces.hpp that add to its rows name it
// (Piece::kFamily). The row layout, the warm-start key and the remap of multipliers between
// layouts, the row bounds and the diagnostics are all generated from this table (lap_nlp.cpp,
// lap_setup.cpp, lap_postprocess.cpp).
//
// Adding a constraint (docs/lap-solver.md, "Adding a constraint"): a Family value here, its
// descriptor in lap_families.cpp, and its piece in lap_pieces.hpp (appended to LapPieceList).
#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include "engine/lap/lap_problem.hpp"
#include "engine/model/row_families.hpp"

namespace pitwall::engine::lap {

// In row order: the per-interval families in the order of an interval's block, then the lap
// rows. A family that a problem does not have takes no row.
enum class Family : int {
  kPower,                // (20)-(24): longitudinal dynamics per metre
  kIntervalGrip,         // (43)-(47) on the interval, at its mean speed
  kNodeGrip,             // (43)-(47) at the interval's start node
  kFuelPower,            // (27)
  kDeployPower,          // MGU-K deploy shaft power limit
  kMguKPower,            // deploy and harvest limits in one row when they are equal
  kHarvestPower,         // MGU-K harvest shaft power limit
  kDeployTaper,          // 2026 C5.2.8: speed-dependent MGU-K deploy limit (normal or Overtake)
  kFullThrottleHarvest,  // 2026 C5.12.4: MGU-K harvest limit falling with the fuel power
  kRearBrake,            // (23) rear friction brake under the balance (51)-(52)
  kBrakeBalance,         // (55) on braking intervals (fixed brake regimes only)
  kBatteryState,         // (37) per interval with E_b node states, path bounds (40)-(41)
  kFuel,                 // (36): lap fuel energy
  kDeploy,               // per-lap store -> MGU-K DC energy
  kHarvest,              // per-lap MGU-K -> store DC energy
  kBattery,              // (39): lap battery energy, without node states
  kCount,
};
inline constexpr int kFamilyCount = static_cast<int>(Family::kCount);
constexpr int index_of(Family f) {
  return static_cast<int>(f);
}

// Which families a problem has, and whether the battery energy is a node state E_b (the
// variant battery_path_bounds), which adds a variable per node.
struct LayoutRows {
  std::array<bool, kFamilyCount> has{};
  bool battery_states = false;
  // Laps of the run (LapProblem::laps): the per-lap energy limits have a row for each.
  int laps = 1;
  bool operator[](Family f) const { return has[index_of(f)]; }
  bool& operator[](Family f) { return has[index_of(f)]; }
};

// Per-interval brake regime (docs/lap-solver.md, "Brake balance").
enum BrakeRegime : signed char {
  kRegimeFree = 0,        // friction brakes free, (55) not imposed (phase 1)
  kRegimeBraking = 1,     // (55) imposed as a row; the car decelerates at least as in coasting
  kRegimeNotBraking = 2,  // no friction braking, B = 0
};

// Width of the deploy taper's smooth corners (physics::SmoothDeployTaper, Family::kDeployTaper):
// 0.9 km/h, so that the smooth limit is within 1 % of the 2026 table at its corners and on it
// 2 km/h away.
inline constexpr double kDeployTaperSmoothingMps = 0.25;

// The power limits of a problem's effective car under its rules (lap_setup.cpp).
struct PowerLimits {
  double fuel_power_max_w = 0.0;  // (27)
  double deploy_max_w = 0.0;      // MGU-K shaft deploy limit, min(car, rules)
  double harvest_max_w = 0.0;     // MGU-K shaft harvest limit (magnitude)
  // The full-throttle harvest rule (C5.12.4, Family::kFullThrottleHarvest), both at the rules'
  // measuring point: its limit at full throttle (infinite: no rule) and the harvest limit at zero
  // fuel power, harvest_max_w measured there.
  double full_throttle_harvest_w = 0.0;
  double harvest_max_measured_w = 0.0;
  bool harvest_measured_at_dc = false;
};

// What a family's presence and bounds depend on.
struct FamilyContext {
  const LapProblem* problem = nullptr;
  const PowerLimits* limits = nullptr;
  const std::vector<signed char>* regime = nullptr;  // per interval; empty: phase 1
  double energy_unit_j = 1e6;                        // the NLP's energy scale (Scales::e_j)
  int nodes = 0;
  int laps = 1;  // LapProblem::laps
};

// Blocks are intervals: a per-block family has one row per interval, a per-problem family one
// row per lap (rows: one). Bounds get the interval (per lap: -1) and k = 0.
using FamilyDescriptor = RowFamily<Family, FamilyContext>;

// The table, indexed by Family.
const RowFamilyTable<Family, FamilyContext>& family_descriptors();
inline const FamilyDescriptor& descriptor(Family f) {
  return family_descriptors()[index_of(f)];
}

// The families a problem has for the given brake regimes (empty: phase 1, no (55) rows).
LayoutRows present_families(const FamilyContext& context);

}  // namespace pitwall::engine::lap
