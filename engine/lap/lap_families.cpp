#include "engine/lap/lap_families.hpp"

#include <cmath>

namespace pitwall::engine::lap {
namespace {

constexpr double kInf = 1e20;  // Ipopt treats |bound| >= 1e19 as no bound

const LapProblem& problem(const FamilyContext& c) {
  return *c.problem;
}
bool always(const FamilyContext&) {
  return true;
}
int one_row(const FamilyContext&, int) {
  return 1;
}
// The per-lap limits of a run of several laps hold lap by lap: a row per lap.
int row_per_lap(const FamilyContext& c, int) {
  return c.laps;
}
// Equal MGU-K deploy and harvest limits: one row f_k+ - f_k- <= P_max / v_mean bounds both (the
// same set wherever one of them is 0, which the split penalty makes so).
bool mgu_k_limits_equal(const FamilyContext& c) {
  return std::abs(c.limits->deploy_max_w - c.limits->harvest_max_w) <= 1e-6;
}
bool per_lap_limit(const FamilyContext& c, double limit_j) {
  return problem(c).model.per_lap_mgu_k_limits && std::isfinite(limit_j);
}

RowBounds equality_zero(const FamilyContext&, int, int) {
  return {0.0, 0.0};
}
RowBounds at_most_zero(const FamilyContext&, int, int) {
  return {-kInf, 0.0};
}
RowBounds at_least_zero(const FamilyContext&, int, int) {
  return {0.0, kInf};
}
RowBounds grip_at_most_one(const FamilyContext&, int, int) {
  return {-kInf, 1.0};
}

constexpr RowFamilyTable<Family, FamilyContext> kTable = {{
    {Family::kPower, "power_balance", "power balance (20)-(24)", RowExtent::kPerBlock, one_row,
     always, equality_zero},
    {Family::kIntervalGrip, "interval_grip", "grip (46)-(47) on an interval", RowExtent::kPerBlock,
     one_row, always, grip_at_most_one},
    {Family::kNodeGrip, "node_grip", "grip (46)-(47) at a node", RowExtent::kPerBlock, one_row,
     always, grip_at_most_one},
    {Family::kFuelPower, "fuel_power", "fuel power limit (27)", RowExtent::kPerBlock, one_row,
     always, at_most_zero},
    {Family::kDeployPower, "deploy_power", "MGU-K deploy power limit", RowExtent::kPerBlock,
     one_row, [](const FamilyContext& c) { return !mgu_k_limits_equal(c); }, at_most_zero},
    {Family::kMguKPower, "mgu_k_power", "MGU-K power limit", RowExtent::kPerBlock, one_row,
     mgu_k_limits_equal, at_most_zero},
    {Family::kHarvestPower, "harvest_power", "MGU-K harvest power limit", RowExtent::kPerBlock,
     one_row, [](const FamilyContext& c) { return !mgu_k_limits_equal(c); }, at_most_zero},
    // The lap's curve: the Overtake curve (ii) on a lap with Overtake, the taper (i) otherwise.
    {Family::kDeployTaper, "deploy_taper",
     "speed-dependent MGU-K deploy limit (regulations.mgu_k.deploy_taper, or overtake_taper on "
     "a lap with Overtake)",
     RowExtent::kPerBlock, one_row,
     [](const FamilyContext& c) {
       return !deploy_taper_of_lap(problem(c).rules, problem(c).overtake).empty() &&
              c.limits->deploy_max_w > 0.0;
     },
     at_most_zero},
    // Only where the rule is below the harvest limit it falls from: otherwise it never binds.
    {Family::kFullThrottleHarvest, "full_throttle_harvest",
     "MGU-K harvest limit at full throttle (regulations.mgu_k.full_throttle_harvest_max_w)",
     RowExtent::kPerBlock, one_row,
     [](const FamilyContext& c) {
       return c.limits->harvest_max_w > 0.0 &&
              c.limits->full_throttle_harvest_w < c.limits->harvest_max_measured_w;
     },
     at_most_zero},
    {Family::kRearBrake, "rear_brake", "rear friction brake (23) under the balance (51)-(52)",
     RowExtent::kPerBlock, one_row,
     [](const FamilyContext& c) { return problem(c).model.brake_balance; }, at_least_zero},
    // (55) is a row only once the regimes are fixed; in phase 1 it would be an inequality that
    // never binds, i.e. a slack and a row more per interval in every KKT factorisation. On the
    // intervals that are not braking a bound that never binds keeps the row's shape.
    {Family::kBrakeBalance, "brake_balance", "brake balance (54)-(55)", RowExtent::kPerBlock,
     one_row,
     [](const FamilyContext& c) { return problem(c).model.brake_balance && !c.regime->empty(); },
     [](const FamilyContext& c, int i, int) {
       return RowBounds{(*c.regime)[i] == kRegimeBraking ? 0.0 : -1e6, kInf};
     }},
    // (37) per interval; the last one ends at E_b(S) = E_b,init + Delta E_b (39).
    {Family::kBatteryState, "battery_state", "battery energy state (37) within (40)-(41)",
     RowExtent::kPerBlock, one_row,
     [](const FamilyContext& c) { return problem(c).variant.battery_path_bounds; },
     [](const FamilyContext& c, int i, int) {
       const LapProblem& p = problem(c);
       if (i + 1 < c.nodes) return RowBounds{0.0, 0.0};
       if (!p.model.battery_energy) return RowBounds{-kInf, kInf};
       const double e_end = -(p.battery_init_j + p.battery_delta_j) / c.energy_unit_j;
       // The row is -E_b(S); as a bound, E_b(S) >= E_b,init + Delta E_b within the window.
       if (p.budgets_as_bounds)
         return RowBounds{-p.rules.battery_window_j / c.energy_unit_j, e_end};
       return RowBounds{e_end, e_end};
     }},
    {Family::kFuel, "fuel_energy", "fuel energy (36)", RowExtent::kPerProblem, one_row,
     [](const FamilyContext& c) { return problem(c).model.fuel_energy; },
     [](const FamilyContext& c, int, int) {
       const double e = problem(c).fuel_j / c.energy_unit_j;
       return problem(c).budgets_as_bounds ? RowBounds{-kInf, e} : RowBounds{e, e};
     }},
    {Family::kDeploy, "deploy_energy", "per-lap store -> MGU-K energy limit",
     RowExtent::kPerProblem, row_per_lap,
     [](const FamilyContext& c) {
       return per_lap_limit(c, problem(c).rules.es_to_k_max_per_lap_j);
     },
     [](const FamilyContext& c, int, int) {
       return RowBounds{-kInf, problem(c).rules.es_to_k_max_per_lap_j / c.energy_unit_j};
     }},
    // C5.2.10: raised by the Overtake bonus on a lap with Overtake.
    {Family::kHarvest, "harvest_energy", "per-lap MGU-K -> store energy limit",
     RowExtent::kPerProblem, row_per_lap,
     [](const FamilyContext& c) {
       return per_lap_limit(c, recharge_max_of_lap_j(problem(c).rules, problem(c).overtake));
     },
     [](const FamilyContext& c, int, int) {
       return RowBounds{
           -kInf, recharge_max_of_lap_j(problem(c).rules, problem(c).overtake) / c.energy_unit_j};
     }},
    {Family::kBattery, "battery_energy", "battery energy (39)", RowExtent::kPerProblem, one_row,
     [](const FamilyContext& c) {
       return problem(c).model.battery_energy && !problem(c).variant.battery_path_bounds;
     },
     [](const FamilyContext& c, int, int) {
       // The row is -(E_b(S) - E_b,init); as a bound, E_b(S) >= E_b,init + Delta E_b.
       const double e = -problem(c).battery_delta_j / c.energy_unit_j;
       return problem(c).budgets_as_bounds ? RowBounds{-kInf, e} : RowBounds{e, e};
     }},
}};

static_assert(in_family_order(kTable), "kTable lists the families in the order of Family");

constexpr bool lap_rows_last() {
  bool seen_lap = false;
  for (const auto& d : kTable) {
    if (d.extent == RowExtent::kPerProblem) seen_lap = true;
    if (seen_lap && d.extent == RowExtent::kPerBlock) return false;
  }
  return true;
}
static_assert(lap_rows_last(), "the per-lap families follow the per-interval ones");

}  // namespace

const RowFamilyTable<Family, FamilyContext>& family_descriptors() {
  return kTable;
}

LayoutRows present_families(const FamilyContext& context) {
  LayoutRows rows;
  for (const FamilyDescriptor& d : family_descriptors()) rows[d.family] = d.present(context);
  rows.battery_states = context.problem->variant.battery_path_bounds;
  rows.laps = context.laps;
  return rows;
}

}  // namespace pitwall::engine::lap
