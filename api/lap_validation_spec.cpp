#include "api/lap_validation_spec.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace pitwall::api::lap_validation {
namespace {

using nlohmann::json;

double nan() {
  return std::nan("");
}

// ---- The scenarios, in the order they are solved (the page's list of solves).

Scenario nominal_of(std::string id, std::string label, std::string section, std::string track) {
  Scenario s;
  s.id = std::move(id);
  s.label = std::move(label);
  s.section = std::move(section);
  s.track = std::move(track);
  return s;
}

std::vector<Scenario> make_scenarios() {
  std::vector<Scenario> out;
  auto add = [&](Scenario s) -> Scenario& { return out.emplace_back(std::move(s)); };

  // §1: the nominal laps (§V) and the free-fuel lap, which shows whether (36) binds.
  add(nominal_of("bahrain-nominal", "Bahrain nominal", "nominal", "bahrain"));
  add(nominal_of("spa-nominal", "Spa nominal", "nominal", "spa"));
  add(nominal_of("bahrain-free-fuel", "Bahrain, fuel unconstrained", "nominal", "bahrain")).tweak =
      Tweak::kFreeFuel;

  // §2: central differences around the nominal laps (ΔE_f ± 1 MJ, ΔE_b ± 0.25 MJ, m ± 5 kg).
  add(nominal_of("bahrain-fuel+1", "Bahrain ΔE_f + 1 MJ", "sensitivities", "bahrain"))
      .fuel_offset_mj = 1.0;
  add(nominal_of("bahrain-fuel-1", "Bahrain ΔE_f − 1 MJ", "sensitivities", "bahrain"))
      .fuel_offset_mj = -1.0;
  add(nominal_of("bahrain-batt+", "Bahrain ΔE_b + 0.25 MJ", "sensitivities", "bahrain"))
      .battery_mj = 0.25;
  add(nominal_of("bahrain-batt-", "Bahrain ΔE_b − 0.25 MJ", "sensitivities", "bahrain"))
      .battery_mj = -0.25;
  add(nominal_of("bahrain-mass+5", "Bahrain m + 5 kg", "sensitivities", "bahrain")).mass_offset_kg =
      5.0;
  add(nominal_of("bahrain-mass-5", "Bahrain m − 5 kg", "sensitivities", "bahrain")).mass_offset_kg =
      -5.0;
  add(nominal_of("spa-mass+5", "Spa m + 5 kg", "sensitivities", "spa")).mass_offset_kg = 5.0;
  add(nominal_of("spa-mass-5", "Spa m − 5 kg", "sensitivities", "spa")).mass_offset_kg = -5.0;
  // Grip moved from the weight terms to the aero terms of (48)-(50): why dT/dm is what it is.
  for (const auto& [id, k3, k1] :
       {std::tuple{"bahrain-aero-0.7", 0.7, 1.4}, std::tuple{"bahrain-aero-0.5", 0.5, 1.8}}) {
    Scenario& s = add(nominal_of(
        id, "Bahrain, weight terms x " + fmt(k3, "%.1f") + ", aero terms x " + fmt(k1, "%.1f"),
        "sensitivities", "bahrain"));
    s.tweak = Tweak::kEnvelope;
    s.weight_factor = k3;
    s.aero_factor = k1;
    s.quick = false;  // explains dT/dm on the page; no check reads it
  }

  // §3: Fig. 5's two scenarios.
  Scenario& light =
      add(nominal_of("fig5-light", "Fig. 5 light, plenty of energy", "fig5", "bahrain"));
  light.paper_fuel_mj = kFig5LightFuelMj;
  light.battery_mj = kFig5LightBatteryMj;
  light.mass_kg = kFig5LightMassKg;
  Scenario& heavy = add(nominal_of("fig5-heavy", "Fig. 5 heavy, little energy", "fig5", "bahrain"));
  heavy.paper_fuel_mj = kFig5HeavyFuelMj;
  heavy.battery_mj = kFig5HeavyBatteryMj;
  heavy.mass_kg = kFig5HeavyMassKg;

  // §4: Fig. 6, ΔE_b = +1 MJ with the battery path bounds (40)-(41) and E_b,init = 1, 2, 3 MJ.
  for (double init : {1.0, 2.0, 3.0}) {
    Scenario& s =
        add(nominal_of("fig6-init-" + fmt(init, "%.0f"),
                       "Fig. 6 E_b,init = " + fmt(init, "%.0f") + " MJ", "fig6", "bahrain"));
    s.variant = "bounds";
    s.battery_mj = 1.0;
    s.battery_init_mj = init;
  }

  // §5: Fig. 8, ΔE_f from 70 % to 120 % of nominal. The quick run keeps the points that still
  // bracket the kink (70, 100, 102.5, 105 %); far up the rising branch a solve takes seconds.
  for (int k = 0; k <= 20; ++k) {
    const double p = 70.0 + 2.5 * k;
    Scenario& s = add(nominal_of("fig8-" + fmt(p, "%.1f"), "Fig. 8 ΔE_f = " + fmt(p, "%.1f") + " %",
                                 "fig8", "bahrain"));
    s.fuel_pct_nominal = p;
    s.quick = p == 70.0 || p == 100.0 || p == 102.5 || p == 105.0;
  }

  // §6: the step convergence; §7: the QSS lap's problem at both steps.
  add(nominal_of("bahrain-nominal-fine", "Bahrain nominal", "convergence", "bahrain")).fine_step =
      true;
  add(nominal_of("bahrain-unconstrained", "Bahrain, energy and brake balance off", "qss",
                 "bahrain"))
      .tweak = Tweak::kLimitsOff;
  Scenario& free_fine = add(nominal_of("bahrain-unconstrained-fine",
                                       "Bahrain, energy and brake balance off", "qss", "bahrain"));
  free_fine.tweak = Tweak::kLimitsOff;
  free_fine.fine_step = true;
  return out;
}

// ---- Helpers of the measurements.

double coast_m(const Case& c) {
  return lift_and_coast_m(c.problem.track, c.sol.trajectory);
}

// Central difference of two solves, (T+ - T-) / (x+ - x-).
double central(const Case& plus, const Case& minus, double h2) {
  return (plus.ok() && minus.ok()) ? (plus.t() - minus.t()) / h2 : nan();
}

// The Fig. 8 sweep: its fastest converged point (the kink) and its last converged point.
struct Sweep {
  std::vector<const Case*> cases;
  std::size_t kmin = 0, klast = 0;
  const Case& first() const { return *cases.front(); }
  const Case& best() const { return *cases[kmin]; }
  const Case& last() const { return *cases[klast]; }
  double pct(std::size_t k) const { return *cases[k]->scenario->fuel_pct_nominal; }
};

Sweep sweep_of(const Results& r) {
  Sweep s;
  for (const auto& id : r.sweep) s.cases.push_back(&r.at(id));
  for (std::size_t k = 0; k < s.cases.size(); ++k) {
    const Case& c = *s.cases[k];
    if (c.ok() && (!s.cases[s.kmin]->ok() || c.t() < s.cases[s.kmin]->t())) s.kmin = k;
  }
  // The last converged point (the rising branch is where solves are hardest).
  s.klast = s.cases.size() - 1;
  while (s.klast > 0 && !s.cases[s.klast]->ok()) --s.klast;
  return s;
}

Measured value(double v, bool valid = true) {
  Measured m;
  m.value = v;
  m.valid = valid;
  return m;
}

Measured holds(bool v, std::string text, bool valid = true) {
  Measured m = value(v ? 1.0 : 0.0, valid);
  m.text = std::move(text);
  return m;
}

// ---- The checks.

Check multiplier_vs_fd(std::string id, std::string name, std::string unit,
                       std::vector<std::string> needs, double (Case::*mult)() const,
                       std::string base, std::string plus, std::string minus, double h2) {
  Check c;
  c.id = std::move(id);
  c.section = "sensitivities";
  c.name = std::move(name) + ": multiplier vs finite difference";
  c.criterion = {Op::kNearOrOn, 0.0, 0.0, 0.1, 1e-4, true, true};
  c.unit = std::move(unit);
  c.value_format = c.ref_format = "%.5f";
  c.note = "of the central difference";
  c.why =
      "The multipliers are the sensitivities the race level uses (§III); a central difference "
      "of two solves must agree with them, or the NLP's dual solution is wrong. The floor "
      "absorbs the solves' own tolerance where the sensitivity is near zero.";
  c.needs = std::move(needs);
  c.measure = [mult, base, plus, minus, h2](const Results& r) {
    const Case& b = r.at(base);
    Measured m = value((b.*mult)());
    m.reference = central(r.at(plus), r.at(minus), h2);
    m.valid = std::isfinite(m.value) && std::isfinite(*m.reference);
    m.text = fmt(m.value, "%.5f") + " vs " + fmt(*m.reference, "%.5f");
    return m;
  };
  return c;
}

std::vector<Check> make_checks() {
  std::vector<Check> out;
  auto add = [&](Check c) -> Check& { return out.emplace_back(std::move(c)); };
  auto check = [](std::string id, std::string section, std::string name, Criterion crit) {
    Check c;
    c.id = std::move(id);
    c.section = std::move(section);
    c.name = std::move(name);
    c.criterion = crit;
    return c;
  };
  const std::string kB0 = "bahrain-nominal", kS0 = "spa-nominal";

  // ---- §1 nominal.
  {
    Check& c = add(check("bahrain-lap-time", "nominal", "Bahrain nominal lap time",
                         {Op::kBetween, 92.0, 97.5}));
    c.unit = "s";
    c.value_format = "%.3f";
    c.note = "2021 race, green-flag laps";
    c.why =
        "The bar is measured reality, not the paper: the 2021 Bahrain race's green-flag laps, "
        "which an ideal lap of a mid-race car should not miss.";
    c.needs = {kB0};
    c.measure = [kB0](const Results& r) {
      const Case& b = r.at(kB0);
      return value(b.t(), b.ok());
    };
  }
  {
    Check& c =
        add(check("free-fuel-burns-more", "nominal", "fuel a free-fuel lap burns > nominal ΔE_f",
                  {Op::kAbove, 0.0, 0.0, 0.0, 0.0, false, true}));
    c.unit = "MJ";
    c.display_scale = 1.0 / kMj;
    c.value_format = c.ref_format = "%.2f";
    c.why =
        "Equality (36) binds only if a minimum-time lap would burn more than the allocation; "
        "the free-fuel lap (36 dropped) measures what it would burn.";
    c.needs = {"bahrain-free-fuel"};
    c.measure = [](const Results& r) {
      const Case& f = r.at("bahrain-free-fuel");
      Measured m = value(f.sol.energy.fuel_j, f.ok());
      m.reference = r.nominal.at("bahrain").fuel_j;
      return m;
    };
  }
  {
    Check& c =
        add(check("bahrain-fuel-binds-paper", "nominal",
                  "Bahrain nominal dT/dΔE_f vs the paper (fuel binds)", {Op::kAtMost, -0.02}));
    c.informational = true;
    c.unit = "s/MJ";
    c.value_format = "%.4f";
    c.note = "paper: the fuel allocation binds";
    c.why =
        "In the paper the nominal allocation binds: the multiplier of (36) is clearly negative "
        "and the nominal lap lifts and coasts.";
    c.needs = {kB0};
    c.measure = [kB0](const Results& r) {
      const Case& b = r.at(kB0);
      return value(b.dfuel(), b.ok());
    };
  }
  {
    Check& c = add(check("bahrain-lift-coast-paper", "nominal",
                         "Bahrain nominal lift and coast vs the paper", {Op::kAbove, 0.0}));
    c.informational = true;
    c.unit = "m";
    c.value_format = "%.0f";
    c.note = "paper";
    c.why = "The paper's nominal Bahrain lap lifts and coasts before braking points (Fig. 5).";
    c.needs = {kB0};
    c.measure = [kB0](const Results& r) {
      const Case& b = r.at(kB0);
      return value(b.ok() ? coast_m(b) : 0.0, b.ok());
    };
  }
  {
    Check& c = add(check("spa-converges", "nominal", "Spa nominal converges", {Op::kHolds}));
    c.note = "optimal/acceptable";
    c.why = "The second track of the paper's §V must solve at its nominal allocation.";
    c.needs = {kS0};
    c.measure = [kS0](const Results& r) {
      const Case& s = r.at(kS0);
      return holds(s.ok(), engine::to_string(s.sol.status));
    };
  }
  {
    Check& c = add(check("bahrain-lap-time-paper", "nominal", "Bahrain lap time vs the paper",
                         {Op::kNear, kPaperLapBahrainS, 0.0, 3.0}));
    c.informational = true;
    c.unit = "s";
    c.value_format = "%.1f";
    c.note = "Fig. 5 text";
    c.why = "The paper's car is its own and withheld; ours is identified from the 2021 race.";
    c.needs = {kB0};
    c.measure = [kB0](const Results& r) {
      const Case& b = r.at(kB0);
      return value(b.t(), b.ok());
    };
  }

  // ---- §2 sensitivities.
  add(multiplier_vs_fd("bahrain-dfuel-fd", "Bahrain dT/dΔE_f", "s/MJ",
                       {kB0, "bahrain-fuel+1", "bahrain-fuel-1"}, &Case::dfuel, kB0,
                       "bahrain-fuel+1", "bahrain-fuel-1", 2.0));
  add(multiplier_vs_fd("bahrain-dbatt-fd", "Bahrain dT/dΔE_b", "s/MJ",
                       {kB0, "bahrain-batt+", "bahrain-batt-"}, &Case::dbatt, kB0, "bahrain-batt+",
                       "bahrain-batt-", 0.5));
  add(multiplier_vs_fd("bahrain-dmass-fd", "Bahrain dT/dm", "s/kg",
                       {kB0, "bahrain-mass+5", "bahrain-mass-5"}, &Case::dmass, kB0,
                       "bahrain-mass+5", "bahrain-mass-5", 10.0));
  add(multiplier_vs_fd("spa-dmass-fd", "Spa dT/dm", "s/kg", {kS0, "spa-mass+5", "spa-mass-5"},
                       &Case::dmass, kS0, "spa-mass+5", "spa-mass-5", 10.0));
  for (const auto& [id, track, base, paper] :
       {std::tuple{"bahrain-dmass-paper", "Bahrain", kB0, kPaperMassSensBahrain},
        std::tuple{"spa-dmass-paper", "Spa", kS0, kPaperMassSensSpa}}) {
    Check& c = add(check(id, "sensitivities", std::string(track) + " dT/dm vs the paper",
                         {Op::kNearOrOn, paper, 0.0, 0.2, 0.0, true}));
    c.informational = true;
    c.unit = "s/kg";
    c.value_format = "%.4f";
    c.note = "paper, §V";
    c.why =
        "The paper's dT/dm is an average over the mass range of its Fig. 9 data with its own "
        "envelope; ours is the local derivative at the nominal lap.";
    c.needs = {base};
    c.measure = [base = base](const Results& r) { return value(r.at(base).dmass()); };
  }
  for (const auto& [id, label, base] : {std::tuple{"bahrain-dmass-range", "Bahrain nominal", kB0},
                                        std::tuple{"spa-dmass-range", "Spa nominal", kS0}}) {
    Check& c =
        add(check(id, "sensitivities", std::string(label) + " dT/dm in the range of 2014-21 cars",
                  {Op::kBetween, 0.026, 0.044}));
    c.unit = "s/kg";
    c.value_format = "%.4f";
    c.why =
        "The mass-sensitivity bar of the public figures (TUMFTM race-simulation files for "
        "Sakhir 2014-19, 0.023-0.041 s/kg, and the 0.030-0.040 s/kg the paper cites): a "
        "property of a car that drives like a 2014-21 car.";
    c.needs = {base};
    c.measure = [base = base](const Results& r) {
      const Case& b = r.at(base);
      return value(b.dmass(), b.ok());
    };
  }
  {
    Check& c = add(check("bahrain-dmass-literature", "sensitivities",
                         "Bahrain dT/dm vs the literature", {Op::kBetween, 0.030, 0.040}));
    c.informational = true;
    c.unit = "s/kg";
    c.value_format = "%.4f";
    c.ref_format = "%.3f";
    c.note = "§V: refs. [56], [34], [33]";
    c.why = "The values the paper cites from the literature.";
    c.needs = {kB0};
    c.measure = [kB0](const Results& r) { return value(r.at(kB0).dmass()); };
  }
  {
    Check& c = add(
        check("dmass-ratio-paper", "sensitivities", "Spa / Bahrain dT/dm ratio",
              {Op::kNearOrOn, kPaperMassSensSpa / kPaperMassSensBahrain, 0.0, 0.15, 0.0, true}));
    c.informational = true;
    c.value_format = c.ref_format = "%.3f";
    c.note = "paper";
    c.why = "The ratio cancels most of the car: which track is the more mass-sensitive.";
    c.needs = {kB0, kS0};
    c.measure = [kB0, kS0](const Results& r) {
      return value(r.at(kS0).dmass() / r.at(kB0).dmass());
    };
  }

  // ---- §3 Fig. 5.
  auto fig5_gap = [](const Results& r) {
    const Case& l = r.at("fig5-light");
    const Case& h = r.at("fig5-heavy");
    return value(h.t() - l.t(), l.ok() && h.ok());
  };
  {
    Check& c = add(
        check("fig5-gap", "fig5", "heavy/little minus light/plenty lap time", {Op::kAbove, 0.0}));
    c.unit = "s";
    c.value_format = "%.2f";
    c.why = "Fig. 5: more mass and less energy cost lap time.";
    c.needs = {"fig5-light", "fig5-heavy"};
    c.measure = fig5_gap;
  }
  {
    Check& c = add(check("fig5-gap-paper", "fig5", "Fig. 5 lap time gap vs the paper",
                         {Op::kNear, 5.0, 0.0, 1.5}));
    c.informational = true;
    c.unit = "s";
    c.value_format = "%.2f";
    c.note = "paper";
    c.why = "The paper's Fig. 5 shows a gap of about 5 s with its own car.";
    c.needs = {"fig5-light", "fig5-heavy"};
    c.measure = fig5_gap;
  }

  // ---- §4 Fig. 6.
  {
    Check& c = add(check("fig6-init-1-vs-2", "fig6", "E_b,init 1 vs 2 MJ identical",
                         {Op::kNear, 0.0, 0.0, 2e-3}));
    c.unit = "ms";
    c.display_scale = 1e3;
    c.value_format = "%.2f";
    c.why =
        "With E_b,init = 1 and 2 MJ the store never reaches the bounds (40)-(41), so the "
        "bounds must not change the lap.";
    c.needs = {"fig6-init-1", "fig6-init-2"};
    c.measure = [](const Results& r) {
      return value(r.at("fig6-init-2").t() - r.at("fig6-init-1").t());
    };
  }
  {
    Check& c = add(
        check("fig6-init-3-slower", "fig6", "E_b,init 3 MJ slower than 2 MJ", {Op::kAbove, 2e-3}));
    c.unit = "ms";
    c.display_scale = 1e3;
    c.value_format = "%.2f";
    c.why =
        "With E_b,init = 3 MJ the lap must end at the top of the window, 4 MJ: the upper "
        "bound (41) binds during the lap and costs time.";
    c.needs = {"fig6-init-2", "fig6-init-3"};
    c.measure = [](const Results& r) {
      return value(r.at("fig6-init-3").t() - r.at("fig6-init-2").t());
    };
  }

  // ---- §5 Fig. 8 (on the points of the sweep that ran).
  const std::vector<std::string> sweep_needs = {"fig8-70.0"};
  {
    Check& c = add(check("fig8-converged", "fig8", "sweep solves converged",
                         {Op::kEqual, 0.0, 0.0, 0.0, 0.0, false, true}));
    c.value_format = c.ref_format = "%.0f";
    c.note = "all";
    c.why = "Every point of the sweep, on both branches, must solve.";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      std::size_t converged = 0;
      for (const Case* k : s.cases) converged += k->ok() ? 1 : 0;
      Measured m = value(static_cast<double>(converged));
      m.reference = static_cast<double>(s.cases.size());
      m.text = std::to_string(converged) + " / " + std::to_string(s.cases.size());
      return m;
    };
  }
  {
    Check& c = add(check("fig8-kink-inside", "fig8", "kink inside the sweep", {Op::kHolds}));
    c.note = "a converged point on each side";
    c.why = "The sweep must show both branches of Fig. 8, not only one.";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      return holds(s.kmin > 0 && s.klast > s.kmin, fmt(s.pct(s.kmin), "%.1f") + " %");
    };
  }
  {
    Check& c =
        add(check("fig8-falling", "fig8", "falling branch: T(70 %) − T(kink)", {Op::kAbove, 0.1}));
    c.unit = "s";
    c.value_format = "%.3f";
    c.why = "Below the kink more fuel shortens the lap (lift and coast shrinks).";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      return value(s.first().t() - s.best().t(), s.first().ok());
    };
  }
  {
    Check& c = add(check("fig8-rising", "fig8", "rising branch: T(last converged) − T(kink)",
                         {Op::kAbove, 0.1}));
    c.unit = "s";
    c.why =
        "Beyond the kink (36) forces burning fuel a full-power lap cannot use, and the lap "
        "time rises.";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      Measured m = value(s.last().t() - s.best().t(), s.klast > s.kmin);
      m.text = fmt(m.value, "%.3f") + " s at " + fmt(s.pct(s.klast), "%.1f") + " %";
      return m;
    };
  }
  {
    Check& c =
        add(check("fig8-multiplier-signs", "fig8", "multiplier signs at the ends", {Op::kHolds}));
    c.note = "< 0 at 70 %, > 0 at the last converged point";
    c.why =
        "The multiplier of (36) is dT/dΔE_f: negative on the falling, positive on the rising "
        "branch.";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      const double a = s.first().dfuel(), b = s.last().dfuel();
      return holds(a < 0.0 && b > 0.0, fmt(a, "%.3f") + " / " + fmt(b, "%.3f") + " s/MJ");
    };
  }
  {
    Check& c = add(check("fig8-reproducible", "fig8",
                         "reproducible: the 100 % point re-solves the nominal lap",
                         {Op::kNear, 0.0, 0.0, 1e-6}));
    c.unit = "ms";
    c.display_scale = 1e3;
    c.value_format = "%.3f";
    c.why = "The same problem solved twice in one process must give the same lap.";
    c.needs = {"fig8-100.0", kB0};
    c.measure = [kB0](const Results& r) {
      const Case& p = r.at("fig8-100.0");
      const Case& b = r.at(kB0);
      return value(p.t() - b.t(), p.ok() && b.ok());
    };
  }
  {
    Check& c = add(check("fig8-kink-paper", "fig8", "kink position vs the paper",
                         {Op::kNearOrOn, kPaperKinkPct, 0.0, 5.0}));
    c.informational = true;
    c.unit = "%";
    c.value_format = "%.1f";
    c.note = "paper";
    c.why = "The paper's kink sits at about 105 % of nominal.";
    c.needs = sweep_needs;
    c.measure = [](const Results& r) {
      const Sweep s = sweep_of(r);
      return value(s.pct(s.kmin));
    };
  }

  // ---- §6 convergence.
  {
    Check& c = add(check("step-convergence", "convergence", "Bahrain T(Δs) vs T(fine Δs)",
                         {Op::kBelow, 5e-4}));
    c.unit = "%";
    c.display_scale = 100.0;
    c.value_format = "%.4f";
    c.why = "The lap time must have converged in the step at the step every other solve uses.";
    c.needs = {kB0, "bahrain-nominal-fine"};
    c.measure = [kB0](const Results& r) {
      const Case& b = r.at(kB0);
      const Case& f = r.at("bahrain-nominal-fine");
      return value(std::abs(b.t() - f.t()) / f.t(), b.ok() && f.ok());
    };
  }

  // ---- §7 QSS.
  auto qss_gap = [](const Results& r, const std::string& id) {
    return r.at(id).t() - r.qss.at(id).lap_time_s;
  };
  {
    Check& c = add(check("qss-gap", "qss", "NLP (limits off) − QSS at Δs",
                         {Op::kNear, 0.0, 0.0, 2e-3, 0.0, true}));
    c.unit = "ms";
    c.display_scale = 1e3;
    c.value_format = "%.1f";
    c.basis_text = "of the QSS lap";
    c.why =
        "With (36), (39), the per-lap MGU-K limits and brake balance off, the NLP solves the "
        "QSS lap's problem (full power, unlimited energy) and must reproduce it.";
    c.needs = {"bahrain-unconstrained"};
    c.measure = [qss_gap](const Results& r) {
      Measured m = value(qss_gap(r, "bahrain-unconstrained"), r.at("bahrain-unconstrained").ok());
      m.basis = r.qss.at("bahrain-unconstrained").lap_time_s;
      return m;
    };
  }
  {
    Check& c = add(check("qss-discretisation", "qss",
                         "NLP faster than QSS only by discretisation error", {Op::kHolds}));
    c.note = "NLP >= QSS, or |gap| shrinking with the step";
    c.why =
        "Where the NLP is faster, the gap must be discretisation error: it shrinks with the step.";
    c.needs = {"bahrain-unconstrained", "bahrain-unconstrained-fine"};
    c.measure = [qss_gap](const Results& r) {
      const double d = qss_gap(r, "bahrain-unconstrained");
      const double df = qss_gap(r, "bahrain-unconstrained-fine");
      const bool ok = r.at("bahrain-unconstrained").ok() && r.at("bahrain-unconstrained-fine").ok();
      return holds(d >= 0.0 || std::abs(df) < std::abs(d),
                   fmt(d * 1e3, "%.1f") + " ms at " + fmt(r.step_m) + " m, " +
                       fmt(df * 1e3, "%.1f") + " ms at " + fmt(r.fine_step_m) + " m",
                   ok);
    };
  }
  return out;
}

const char* op_name(Op op) {
  switch (op) {
    case Op::kAbove:
      return "above";
    case Op::kBelow:
      return "below";
    case Op::kAtMost:
      return "at_most";
    case Op::kBetween:
      return "between";
    case Op::kEqual:
      return "equal";
    case Op::kNear:
      return "near";
    case Op::kNearOrOn:
      return "near_or_on";
    case Op::kHolds:
      return "holds";
  }
  return "?";
}

const char* tweak_name(Tweak t) {
  switch (t) {
    case Tweak::kNone:
      return "none";
    case Tweak::kFreeFuel:
      return "free_fuel";
    case Tweak::kLimitsOff:
      return "limits_off";
    case Tweak::kEnvelope:
      return "envelope";
  }
  return "?";
}

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

// The expected column: the criterion in the value's unit, then where the reference comes from.
std::string expected_text(const Check& c, double reference) {
  const Criterion& k = c.criterion;
  const char* rf = c.ref_format.c_str();
  const std::string u = c.unit.empty() ? "" : " " + c.unit;
  auto r = [&](double x) { return fmt(x * c.display_scale, rf); };
  std::string text;
  switch (k.op) {
    case Op::kAbove:
      text = "> " + r(reference) + u;
      break;
    case Op::kBelow:
      text = "< " + r(reference) + u;
      break;
    case Op::kAtMost:
      text = "≤ " + r(reference) + u;
      break;
    case Op::kBetween:
      text = r(k.reference) + "-" + r(k.upper) + u;
      break;
    case Op::kEqual:
      text = "= " + r(reference) + u;
      break;
    case Op::kNear:
    case Op::kNearOrOn: {
      const std::string sign = k.op == Op::kNear ? " < " : " ≤ ";
      const std::string floor = k.floor != 0.0 ? " + " + r(k.floor) + u : "";
      if (k.relative && k.from_measurement) {
        text = "within " + pct(k.tolerance) + floor;
      } else if (k.relative && !c.basis_text.empty()) {
        text = (reference == 0.0 ? "|value|" : "|value − " + r(reference) + u + "|") + sign +
               pct(k.tolerance) + " " + c.basis_text + floor;
      } else if (k.relative) {
        text = r(reference) + u + " ± " + pct(k.tolerance) + floor;
      } else if (reference == 0.0) {
        text = "|value|" + sign + r(k.tolerance + k.floor) + u;
      } else {
        text = r(reference) + " ± " + r(k.tolerance + k.floor) + u;
      }
      break;
    }
    case Op::kHolds:
      return c.note;
  }
  if (!c.note.empty()) text += " (" + c.note + ")";
  return text;
}

}  // namespace

std::string fmt(double x, const char* spec) {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

std::string pct(double x) {
  return fmt(100.0 * x, "%.1f") + " %";
}

double Case::t() const {
  return ok() ? sol.lap_time_s : nan();
}
double Case::dfuel() const {
  return sol.sensitivities.valid ? sol.sensitivities.dt_dfuel_s_per_j * kMj : nan();
}
double Case::dbatt() const {
  return sol.sensitivities.valid ? sol.sensitivities.dt_dbattery_s_per_j * kMj : nan();
}
double Case::dmass() const {
  return sol.sensitivities.valid ? sol.sensitivities.dt_dmass_s_per_kg : nan();
}

const Case& Results::at(const std::string& id) const {
  const auto it = cases.find(id);
  if (it == cases.end()) throw std::logic_error("lap validation: no case '" + id + "'");
  return it->second;
}

std::string Outcome::result_text() const {
  if (check->informational) return pass ? "agrees" : "differs";
  return pass ? "pass" : "**FAIL**";
}

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> s = make_scenarios();
  return s;
}

const std::vector<Check>& checks() {
  static const std::vector<Check> c = make_checks();
  return c;
}

Outcome evaluate(const Check& check, const Results& results) {
  Outcome o;
  o.check = &check;
  o.measured = check.measure(results);
  const Criterion& k = check.criterion;
  const Measured& m = o.measured;
  const double v = m.value;
  o.reference = k.from_measurement ? m.reference.value_or(nan()) : k.reference;
  const double ref = o.reference;
  bool pass = false;
  switch (k.op) {
    case Op::kAbove:
      pass = v > ref;
      break;
    case Op::kBelow:
      pass = v < ref;
      break;
    case Op::kAtMost:
      pass = v <= ref;
      break;
    case Op::kBetween:
      pass = v >= ref && v <= k.upper;
      break;
    case Op::kEqual:
      pass = v == ref;
      break;
    case Op::kNear:
    case Op::kNearOrOn: {
      const double basis = m.basis ? *m.basis : std::abs(ref);
      o.tolerance = k.relative ? k.tolerance * basis + k.floor : k.tolerance + k.floor;
      const double d = std::abs(v - ref);
      pass = k.op == Op::kNear ? d < o.tolerance : d <= o.tolerance;
      break;
    }
    case Op::kHolds:
      pass = v != 0.0;
      break;
  }
  o.pass = m.valid && pass;
  const std::string u = check.unit.empty() ? "" : " " + check.unit;
  o.value_text =
      !m.text.empty() ? m.text : fmt(v * check.display_scale, check.value_format.c_str()) + u;
  o.expected_text = expected_text(check, ref);
  return o;
}

json definitions_json() {
  json sc = json::array();
  for (const auto& s : scenarios()) {
    sc.push_back({{"id", s.id},
                  {"label", s.label},
                  {"section", s.section},
                  {"track", s.track},
                  {"fine_step", s.fine_step},
                  {"paper_fuel_mj", opt(s.paper_fuel_mj)},
                  {"fuel_pct_nominal", opt(s.fuel_pct_nominal)},
                  {"fuel_offset_mj", opt(s.fuel_offset_mj)},
                  {"battery_mj", opt(s.battery_mj)},
                  {"mass_kg", opt(s.mass_kg)},
                  {"mass_offset_kg", opt(s.mass_offset_kg)},
                  {"battery_init_mj", opt(s.battery_init_mj)},
                  {"variant", s.variant},
                  {"tweak", tweak_name(s.tweak)},
                  {"weight_factor", s.weight_factor},
                  {"aero_factor", s.aero_factor},
                  {"quick", s.quick}});
  }
  json ch = json::array();
  for (const auto& c : checks()) {
    const Criterion& k = c.criterion;
    ch.push_back({{"id", c.id},
                  {"section", c.section},
                  {"name", c.name},
                  {"informational", c.informational},
                  {"criterion",
                   {{"op", op_name(k.op)},
                    {"reference", k.reference},
                    {"upper", k.upper},
                    {"tolerance", k.tolerance},
                    {"floor", k.floor},
                    {"relative", k.relative},
                    {"from_measurement", k.from_measurement}}},
                  {"unit", c.unit},
                  {"display_scale", c.display_scale},
                  {"value_format", c.value_format},
                  {"ref_format", c.ref_format},
                  {"basis_text", c.basis_text},
                  {"note", c.note},
                  {"why", c.why},
                  {"needs", c.needs}});
  }
  return {{"scenarios", sc}, {"checks", ch}};
}

}  // namespace pitwall::api::lap_validation
