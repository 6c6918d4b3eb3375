#pragma once
// The race NLP's constraint families (engine/model/row_families.hpp, the mechanism the lap NLP
// shares), with the laps as blocks: per lap the balances (3), (7), (12) and the epigraph rows
// (63)/(64), one per piece of that lap's map. The row layout, the row bounds, the warm start's
// multipliers and the diagnostics are generated from this table (race_nlp.cpp,
// race_solver.cpp).
#include "engine/model/row_families.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::engine::race {

// In row order within a lap's block.
enum class Family : int {
  kFuelBalance,         // (3): E_f[i+1] - E_f[i] - ΔE_f[i] = 0
  kBatteryBalance,      // (7): E_b[i+1] - E_b[i] - ΔE_b[i] = 0
  kMassBalance,         // (12): m[i+1] - m[i] + ΔE_f[i] / H_lhv = 0
  kNominalEpigraph,     // (63): T_nom[i] - N_j >= 0, one row per nominal piece
  kCorrectionEpigraph,  // (64): ΔT_b[i] - ΔT_j >= 0, one row per correction piece
  kCount,
};
inline constexpr int kFamilyCount = static_cast<int>(Family::kCount);

// What the families' rows depend on: each lap's map.
struct FamilyContext {
  const RaceProblem* problem = nullptr;
};

using FamilyDescriptor = RowFamily<Family, FamilyContext>;
using RaceLayout = RowLayout<Family>;

// The table, indexed by Family.
const RowFamilyTable<Family, FamilyContext>& family_descriptors();
inline const FamilyDescriptor& descriptor(Family f) {
  return family_descriptors()[static_cast<int>(f)];
}

// The rows of a problem: one block per lap.
RaceLayout make_race_layout(const RaceProblem& problem);

}  // namespace pitwall::engine::race
