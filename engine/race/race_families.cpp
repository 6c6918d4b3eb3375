#include "engine/race/race_families.hpp"

namespace pitwall::engine::race {
namespace {

constexpr double kInf = 2e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf

bool always(const FamilyContext&) {
  return true;
}
int one_row(const FamilyContext&, int) {
  return 1;
}
RowBounds equality_zero(const FamilyContext&, int, int) {
  return {0.0, 0.0};
}
RowBounds at_least_zero(const FamilyContext&, int, int) {
  return {0.0, kInf};
}

constexpr RowFamilyTable<Family, FamilyContext> kTable = {{
    {Family::kFuelBalance, "fuel_balance", "fuel energy balance (3)", RowExtent::kPerBlock, one_row,
     always, equality_zero},
    {Family::kBatteryBalance, "battery_balance", "battery energy balance (7)", RowExtent::kPerBlock,
     one_row, always, equality_zero},
    {Family::kMassBalance, "mass_balance", "mass balance (12)", RowExtent::kPerBlock, one_row,
     always, equality_zero},
    {Family::kNominalEpigraph, "nominal_epigraph", "nominal lap time epigraph (63)",
     RowExtent::kPerBlock,
     [](const FamilyContext& c, int lap) { return c.problem->laps[lap].model->nominal_pieces(); },
     always, at_least_zero},
    // A map without corrections has no (64) rows; ΔT_b is then fixed to 0 by its bounds.
    {Family::kCorrectionEpigraph, "correction_epigraph", "lap time correction epigraph (64)",
     RowExtent::kPerBlock,
     [](const FamilyContext& c, int lap) {
       return c.problem->laps[lap].model->correction_pieces();
     },
     always, at_least_zero},
}};

static_assert(in_family_order(kTable), "kTable lists the families in the order of Family");

}  // namespace

const RowFamilyTable<Family, FamilyContext>& family_descriptors() {
  return kTable;
}

RaceLayout make_race_layout(const RaceProblem& problem) {
  return make_row_layout(family_descriptors(), FamilyContext{&problem}, problem.lap_count());
}

}  // namespace pitwall::engine::race
