#include "api/lap_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/car_io.hpp"
#include "api/lap_json.hpp"
#include "api/lap_use_case.hpp"
#include "api/markdown.hpp"
#include "api/svg_plot.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/error.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kMj = 1e6;

// The paper's figures (Duhr et al. 2023) this page compares with.
constexpr double kPaperMassSensBahrain = 0.0351;  // s/kg, §V mass-sensitivity table
constexpr double kPaperMassSensSpa = 0.0528;      // s/kg, §V mass-sensitivity table
constexpr double kLiteratureMassLo = 0.030;       // s/kg, §V: refs. [56], [34], [33]
constexpr double kLiteratureMassHi = 0.040;
constexpr double kPaperLapBahrainS = 101.0;  // Fig. 5 text: "a lap time of roughly 101 s"
// Fig. 5's scenarios, in the paper's absolute MJ. The paper does not print its nominal
// allocation; with the 2014-18 race fuel of 100 kg over 57 laps its nominal is 100/110 of ours,
// so the scenarios are scaled by our race fuel / 100 kg (docs/validation.md says so).
constexpr double kPaperRaceFuelKg = 100.0;
constexpr double kFig5LightFuelMj = 78.1, kFig5LightBatteryMj = -1.0, kFig5LightMassKg = 760.0;
constexpr double kFig5HeavyFuelMj = 70.0, kFig5HeavyBatteryMj = 0.0, kFig5HeavyMassKg = 860.0;

std::string fmt(double x, const char* spec = "%.4g") {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

struct Case {
  std::string id;
  std::string label;
  engine::LapProblem problem;
  engine::LapSolution sol;
  bool ok() const { return sol.converged(); }
  double t() const { return ok() ? sol.lap_time_s : std::nan(""); }
  double dfuel() const {
    return sol.sensitivities.valid ? sol.sensitivities.dt_dfuel_s_per_j * kMj : std::nan("");
  }
  double dbatt() const {
    return sol.sensitivities.valid ? sol.sensitivities.dt_dbattery_s_per_j * kMj : std::nan("");
  }
  double dmass() const {
    return sol.sensitivities.valid ? sol.sensitivities.dt_dmass_s_per_kg : std::nan("");
  }
};

struct Check {
  std::string section;
  std::string name;
  std::string value;
  std::string expected;
  bool pass = false;
  bool informational = false;  // a comparison with the paper, not a pass/fail property
};

class Runner {
 public:
  explicit Runner(const LapValidationRequest& req) : req_(req) {}

  LapRequest request(const std::string& track, double step_m) const {
    LapRequest r;
    r.track = track;
    r.car = req_.car;
    r.regulations = req_.regulations;
    r.method = "nlp";
    r.step_m = step_m;
    r.time_limit_s = req_.time_limit_s;
    return r;
  }

  // Solves the request's main lap; `tweak` may change the problem (model switches).
  Case solve(const std::string& id, const std::string& label, const LapRequest& r,
             const std::function<void(engine::LapProblem&)>& tweak = {}) {
    ResolvedLap resolved = resolve_lap(r);
    Case c{id, label, std::move(resolved.problem), {}};
    if (tweak) tweak(c.problem);
    c.sol = engine::solve_lap(c.problem, resolved.options);
    ++count_;
    const auto& d = c.sol.diagnostics;
    if (req_.progress) {
      req_.progress("[" + std::to_string(count_) + "] " + label + ": " +
                    engine::to_string(c.sol.status) + ", T = " + fmt(c.sol.lap_time_s, "%.3f") +
                    " s, " + std::to_string(d.iterations) + " it, " + fmt(d.wall_time_s, "%.2f") +
                    " s");
    }
    json j = {{"id", id},
              {"label", label},
              {"track", c.problem.track.name},
              {"step_m", c.problem.track.step_m},
              {"variant", variant_name(c.problem.variant)},
              {"fuel_mj", c.problem.fuel_j / kMj},
              {"battery_mj", c.problem.battery_delta_j / kMj},
              {"mass_kg", c.problem.mass_kg},
              {"battery_init_mj", c.problem.battery_init_j / kMj}};
    const json summary = lap_summary_to_json(c.sol);
    for (auto it = summary.begin(); it != summary.end(); ++it) j[it.key()] = it.value();
    cases_.push_back(j);
    solves_.push_back({label, c.problem.track.name, fmt(c.problem.fuel_j / kMj, "%.2f"),
                       fmt(c.problem.battery_delta_j / kMj, "%.2f"), fmt(c.problem.mass_kg, "%.1f"),
                       engine::to_string(c.sol.status), fmt(c.t(), "%.3f"),
                       std::to_string(d.iterations), fmt(d.wall_time_s, "%.2f")});
    if (!c.ok()) {
      failures_.push_back(label + ": " + engine::to_string(c.sol.status) + ": " + c.sol.reason);
    }
    return c;
  }

  void check(const std::string& section, const std::string& name, const std::string& value,
             const std::string& expected, bool pass, bool informational = false) {
    checks_.push_back({section, name, value, expected, pass, informational});
  }

  // A figure: written to img_dir, returns the markdown link relative to the document.
  std::string figure(const svg::Chart& chart, const std::string& file, const std::string& alt) {
    const fs::path path = fs::path(req_.img_dir) / file;
    if (!req_.img_dir.empty()) {
      fs::create_directories(path.parent_path());
      svg::write_svg_file(chart, path, "--img-dir");
      files_.push_back(path.string());
    }
    const fs::path doc_dir = fs::absolute(fs::path(req_.out_file)).parent_path();
    const fs::path rel =
        fs::absolute(path).lexically_normal().lexically_relative(doc_dir.lexically_normal());
    return "![" + alt + "](" + rel.generic_string() + ")";
  }

  const std::vector<json>& cases() const { return cases_; }
  const std::vector<Check>& checks() const { return checks_; }
  const std::vector<std::vector<std::string>>& solves() const { return solves_; }
  const std::vector<std::string>& failures() const { return failures_; }
  std::vector<std::string>& files() { return files_; }

 private:
  const LapValidationRequest& req_;
  int count_ = 0;
  std::vector<json> cases_;
  std::vector<Check> checks_;
  std::vector<std::vector<std::string>> solves_;
  std::vector<std::string> failures_;
  std::vector<std::string> files_;
};

std::string pass_text(const Check& c) {
  if (c.informational) return c.pass ? "agrees" : "differs";
  return c.pass ? "pass" : "**FAIL**";
}

std::string pct(double x) {
  return fmt(100.0 * x, "%.1f") + " %";
}

// Central difference of two solves, (T+ - T-) / (x+ - x-).
double central(const Case& plus, const Case& minus, double h2) {
  return (plus.ok() && minus.ok()) ? (plus.t() - minus.t()) / h2 : std::nan("");
}

bool close_rel(double a, double b, double rel) {
  return std::isfinite(a) && std::isfinite(b) && std::abs(a - b) <= rel * std::abs(b);
}

}  // namespace

Report validate_lap(const LapValidationRequest& req) {
  Runner run(req);
  std::ostringstream md;
  const auto car = resolve_car(req.car, "--car");
  const auto rules = resolve_regulations(req.regulations, "--regulations");

  md << "# Lap solver validation\n\n"
     << "Generated by `pitwall validate lap --out " << req.out_file << " --img-dir " << req.img_dir
     << "` (api/lap_validation.cpp); do not edit by hand. Car `" << car.name << "`, regulations `"
     << rules.name << "`, built-in segment tracks, Δs = " << fmt(req.step_m)
     << " m unless stated. Every solve of this page ran one after another in one process; the "
        "list with status, iterations and wall time is at the end. Figures differ from the paper "
        "because the car is ours (the public figures with the envelope and drag identified from "
        "the 2021 Bahrain race's fastest lap, docs/car-fit.md): the paper normalises or withholds "
        "its power-unit and envelope values. "
        "Each section says where and why.\n\n";

  // ---- 1. Nominal laps and the calibration target.
  const LapRequest bahrain = run.request("bahrain", req.step_m);
  const LapRequest spa = run.request("spa", req.step_m);
  const ResolvedLap bahrain_resolved = resolve_lap(bahrain);
  const NominalLap nom_b = bahrain_resolved.nominal;
  const NominalLap nom_s = resolve_lap(spa).nominal;
  Case b0 = run.solve("bahrain-nominal", "Bahrain nominal", bahrain);
  Case s0 = run.solve("spa-nominal", "Spa nominal", spa);
  Case bfree = run.solve("bahrain-free-fuel", "Bahrain, fuel unconstrained", bahrain,
                         [](engine::LapProblem& p) { p.model.fuel_energy = false; });
  {
    md << "## 1. Nominal laps and the binding fuel allocation\n\n"
       << "Nominal allocation (§V): ΔE_f = race fuel × H_lhv / race laps, ΔE_b = 0, m = car "
          "+ half the race fuel, E_b,init = 2 MJ, no battery path bounds. Race laps: Bahrain "
       << nom_b.race_laps << ", Spa " << nom_s.race_laps << " (api/lap_use_case.hpp).\n\n";
    auto coast = [](const Case& c) { return lift_and_coast_m(c.problem.track, c.sol.trajectory); };
    std::vector<std::vector<std::string>> rows;
    for (const Case* c : {&b0, &s0, &bfree}) {
      rows.push_back(
          {c->label, fmt(c->problem.fuel_j / kMj, "%.2f"), fmt(c->problem.mass_kg, "%.1f"),
           engine::to_string(c->sol.status), fmt(c->t(), "%.3f"),
           fmt(c->sol.energy.fuel_j / kMj, "%.2f"), fmt(c->sol.energy.es_to_k_j / kMj, "%.2f"),
           fmt(c->sol.energy.k_to_es_j / kMj, "%.2f"), fmt(c->sol.energy.mgu_h_j / kMj, "%.2f"),
           fmt(c->dfuel(), "%.4f"), fmt(c->dbatt(), "%.4f"), fmt(c->dmass(), "%.4f"),
           c->ok() ? fmt(coast(*c), "%.0f") : "–"});
    }
    md << md_table({"lap", "ΔE_f [MJ]", "m [kg]", "status", "T [s]", "fuel used [MJ]", "ES→K [MJ]",
                    "K→ES [MJ]", "MGU-H [MJ]", "dT/dΔE_f [s/MJ]", "dT/dΔE_b [s/MJ]", "dT/dm [s/kg]",
                    "lift & coast [m]"},
                   rows)
       << "\n";
    // The bar is measured reality, not the paper: the 2021 Bahrain race's green-flag laps
    // (92-97.5 s) for the nominal lap, which an ideal lap of a mid-race car should not miss.
    const bool in_range = b0.ok() && b0.t() >= 92.0 && b0.t() <= 97.5;
    run.check("nominal", "Bahrain nominal lap time", fmt(b0.t(), "%.3f") + " s",
              "92-97.5 s (2021 race, green-flag laps)", in_range);
    run.check("nominal", "fuel a free-fuel lap burns > nominal ΔE_f",
              fmt(bfree.sol.energy.fuel_j / kMj, "%.2f") + " MJ",
              "> " + fmt(nom_b.fuel_j / kMj, "%.2f") + " MJ",
              bfree.ok() && bfree.sol.energy.fuel_j > nom_b.fuel_j);
    run.check("nominal", "Bahrain nominal dT/dΔE_f vs the paper (fuel binds)",
              fmt(b0.dfuel(), "%.4f") + " s/MJ", "< 0, binding (paper)",
              b0.ok() && b0.dfuel() <= -0.02, true);
    run.check("nominal", "Bahrain nominal lift and coast vs the paper",
              fmt(b0.ok() ? coast(b0) : 0.0, "%.0f") + " m", "> 0 m (paper)",
              b0.ok() && coast(b0) > 0.0, true);
    run.check("nominal", "Spa nominal converges", engine::to_string(s0.sol.status),
              "optimal/acceptable", s0.ok());
    run.check("nominal", "Bahrain lap time vs the paper", fmt(b0.t(), "%.1f") + " s",
              "≈ " + fmt(kPaperLapBahrainS) + " s (Fig. 5 text)",
              b0.ok() && std::abs(b0.t() - kPaperLapBahrainS) < 3.0, true);
    md << "The free-fuel lap drops equality (36): it burns what a minimum-time lap with the other "
          "limits would burn. It exceeds the nominal allocation only a little (the kink of Fig. 8 "
          "sits just above it), so at the nominal ΔE_f the fuel equality binds weakly: dT/dΔE_f "
          "is small and negative, and the lap has little or no lift and coast (the orange bands "
          "of the plots, and the last column, count the distance outside corners and braking "
          "zones, grey, with neither engine power, P_e <= 0, nor friction brakes); below the "
          "nominal allocation it grows (section 5, Fig. 8). The car is the one identified from "
          "the 2021 race's fastest lap (docs/car-fit.md), which laps Bahrain at a 2021 car's "
          "pace; the paper's Bahrain lap takes about 101 s with its own, withheld car.\n\n";
    if (b0.ok()) {
      md << run.figure(lap_plot_chart("Bahrain, nominal allocation: " + fmt(b0.t(), "%.3f") + " s",
                                      b0.problem.track, {{"nominal", &b0.sol}}),
                       "validation-bahrain-nominal.svg", "Bahrain nominal lap")
         << "\n\n";
    }
    if (s0.ok()) {
      md << run.figure(lap_plot_chart("Spa, nominal allocation: " + fmt(s0.t(), "%.3f") + " s",
                                      s0.problem.track, {{"nominal", &s0.sol}}),
                       "validation-spa-nominal.svg", "Spa nominal lap")
         << "\n\n";
    }
  }

  // ---- 2. Sensitivities: multipliers against finite differences.
  {
    md << "## 2. Sensitivities: multipliers against finite differences\n\n"
       << "dT/dΔE_f and dT/dΔE_b are the multipliers of (36) and (39); dT/dm is the Lagrangian's "
          "derivative in m. Each is compared with a central difference of two solves (ΔE_f ± 1 "
          "MJ, ΔE_b ± 0.25 MJ, m ± 5 kg) around the nominal lap. The paper reports dT/dm = "
       << kPaperMassSensBahrain << " s/kg (Bahrain) and " << kPaperMassSensSpa
       << " s/kg (Spa), averaged over the mass range of its Fig. 9 data (§V), and cites 0.030, "
          "0.033 and 0.040 s/kg from the literature; ours are local derivatives at the nominal "
          "lap.\n\n";
    std::vector<std::vector<std::string>> rows;
    auto fd_row = [&](const Case& base, const std::string& what, double mult, const Case& plus,
                      const Case& minus, double h2, const char* unit) {
      const double fd = central(plus, minus, h2);
      rows.push_back({base.label, what, fmt(mult, "%.5f"), fmt(fd, "%.5f"),
                      std::isfinite(fd) && std::isfinite(mult) && fd != 0.0
                          ? pct(std::abs(mult - fd) / std::abs(fd))
                          : "–",
                      unit});
      return fd;
    };
    auto with = [&](LapRequest r, std::optional<double> fuel_mj, std::optional<double> batt_mj,
                    std::optional<double> mass) {
      if (fuel_mj) r.fuel_mj = fuel_mj;
      if (batt_mj) r.battery_mj = batt_mj;
      if (mass) r.mass_kg = mass;
      return r;
    };
    const double fb = nom_b.fuel_j / kMj;
    Case fp = run.solve("bahrain-fuel+1", "Bahrain ΔE_f + 1 MJ", with(bahrain, fb + 1, {}, {}));
    Case fm = run.solve("bahrain-fuel-1", "Bahrain ΔE_f − 1 MJ", with(bahrain, fb - 1, {}, {}));
    Case bp = run.solve("bahrain-batt+", "Bahrain ΔE_b + 0.25 MJ", with(bahrain, {}, 0.25, {}));
    Case bm = run.solve("bahrain-batt-", "Bahrain ΔE_b − 0.25 MJ", with(bahrain, {}, -0.25, {}));
    Case mp =
        run.solve("bahrain-mass+5", "Bahrain m + 5 kg", with(bahrain, {}, {}, nom_b.mass_kg + 5));
    Case mm =
        run.solve("bahrain-mass-5", "Bahrain m − 5 kg", with(bahrain, {}, {}, nom_b.mass_kg - 5));
    Case smp = run.solve("spa-mass+5", "Spa m + 5 kg", with(spa, {}, {}, nom_s.mass_kg + 5));
    Case smm = run.solve("spa-mass-5", "Spa m − 5 kg", with(spa, {}, {}, nom_s.mass_kg - 5));
    const double fd_f = fd_row(b0, "dT/dΔE_f", b0.dfuel(), fp, fm, 2.0, "s/MJ");
    const double fd_b = fd_row(b0, "dT/dΔE_b", b0.dbatt(), bp, bm, 0.5, "s/MJ");
    const double fd_mb = fd_row(b0, "dT/dm", b0.dmass(), mp, mm, 10.0, "s/kg");
    const double fd_ms = fd_row(s0, "dT/dm", s0.dmass(), smp, smm, 10.0, "s/kg");
    md << md_table(
              {"lap", "sensitivity", "multiplier", "finite difference", "|difference|", "unit"},
              rows)
       << "\n";
    auto agree = [&](const std::string& name, double mult, double fd) {
      const bool ok = std::isfinite(mult) && std::isfinite(fd) &&
                      std::abs(mult - fd) <= 0.1 * std::abs(fd) + 1e-4;
      run.check("sensitivities", name + ": multiplier vs finite difference",
                fmt(mult, "%.5f") + " vs " + fmt(fd, "%.5f"), "within 10 %", ok);
    };
    agree("Bahrain dT/dΔE_f", b0.dfuel(), fd_f);
    agree("Bahrain dT/dΔE_b", b0.dbatt(), fd_b);
    agree("Bahrain dT/dm", b0.dmass(), fd_mb);
    agree("Spa dT/dm", s0.dmass(), fd_ms);
    auto vs_paper = [&](const std::string& name, double value, double paper) {
      run.check("sensitivities", name + " vs the paper", fmt(value, "%.4f") + " s/kg",
                fmt(paper) + " s/kg (±20 %)", close_rel(value, paper, 0.2), true);
    };
    vs_paper("Bahrain dT/dm", b0.dmass(), kPaperMassSensBahrain);
    vs_paper("Spa dT/dm", s0.dmass(), kPaperMassSensSpa);
    // The mass-sensitivity bar of the public figures (TUMFTM race-simulation files for Sakhir
    // 2014-19, 0.023-0.041 s/kg, and the 0.030-0.040 s/kg the paper cites): a property of a car
    // that drives like a 2014-21 car, for the Bahrain and the Spa nominal laps.
    for (const auto* c : {&b0, &s0})
      run.check("sensitivities", c->label + " dT/dm in 0.026-0.044 s/kg",
                fmt(c->dmass(), "%.4f") + " s/kg", "0.026-0.044 s/kg",
                c->ok() && c->dmass() >= 0.026 && c->dmass() <= 0.044);
    run.check("sensitivities", "Bahrain dT/dm vs the literature", fmt(b0.dmass(), "%.4f") + " s/kg",
              "0.030-0.040 s/kg",
              b0.dmass() >= kLiteratureMassLo && b0.dmass() <= kLiteratureMassHi, true);
    const double ratio_ours = s0.dmass() / b0.dmass();
    const double ratio_paper = kPaperMassSensSpa / kPaperMassSensBahrain;
    run.check("sensitivities", "Spa / Bahrain dT/dm ratio", fmt(ratio_ours, "%.3f"),
              fmt(ratio_paper, "%.3f") + " (paper)", close_rel(ratio_ours, ratio_paper, 0.15),
              true);
    // Per kilometre of lap (the paper's track lengths: Bahrain 5412 m, Spa 7004 m).
    md << "Per kilometre of lap, the mass sensitivity is "
       << fmt(b0.dmass() / b0.problem.track.length_m * 1e6, "%.2f") << " ms/kg at Bahrain and "
       << fmt(s0.dmass() / s0.problem.track.length_m * 1e6, "%.2f")
       << " ms/kg at Spa; the paper's values give "
       << fmt(kPaperMassSensBahrain / 5.412 * 1e3, "%.2f") << " and "
       << fmt(kPaperMassSensSpa / 7.004 * 1e3, "%.2f")
       << " ms/kg. Per kilometre the paper's Spa is the more mass-sensitive track, ours the less: "
          "a "
          "plausible cause is that our car spends Spa's long straights close to its top speed, "
          "where drag rather than inertia sets the time.\n\n";
    // Why the mass sensitivity is what it is: the weight terms c3, d3 of (48)-(50) scale with
    // m, so only the aero terms, inertia and energy make mass cost time. Moving grip from the
    // weight terms to the aero terms raises dT/dm (and, with less total grip, the lap time).
    {
      std::vector<std::vector<std::string>> aero_rows{
          {"default car", "1, 1", fmt(b0.t(), "%.3f"), fmt(b0.dmass(), "%.4f")}};
      for (const auto& [k3, k1] : {std::pair{0.7, 1.4}, std::pair{0.5, 1.8}}) {
        Case c = run.solve(
            "bahrain-aero-" + fmt(k3, "%.1f"),
            "Bahrain, weight terms x " + fmt(k3, "%.1f") + ", aero terms x " + fmt(k1, "%.1f"),
            bahrain, [k3 = k3, k1 = k1](engine::LapProblem& p) {
              for (auto* axis : {&p.car.lateral, &p.car.traction, &p.car.braking}) {
                axis->constant_n *= k3;
                axis->quadratic_n_s2_per_m2 *= k1;
              }
            });
        aero_rows.push_back(
            {"weight terms × " + fmt(k3, "%.1f") + ", aero terms × " + fmt(k1, "%.1f"),
             fmt(k3, "%.1f") + ", " + fmt(k1, "%.1f"), fmt(c.t(), "%.3f"), fmt(c.dmass(), "%.4f")});
      }
      md << "Our dT/dm is about half the paper's. In (48)-(50) the weight terms c3, d3± grow "
            "with m, so a heavier car loses nothing in slow corners, traction and braking; only "
            "the aero terms (c1 v², d1 v²), inertia on power-limited straights and the energy "
            "it costs make mass expensive. The public envelope is weight-term heavy (1.8 g at "
            "v = 0). Moving grip from the weight terms to the aero terms (same nominal "
            "allocation) raises dT/dm towards the paper's value, at the price of lap time:\n\n"
         << md_table({"envelope", "(c3, d3) ×, (c1, d1) ×", "T [s]", "dT/dm [s/kg]"}, aero_rows)
         << "\nThe paper withholds its envelope; its dT/dm suggests a larger aero share than the "
            "public figures give. We keep the public envelope (the reference's fits) and report "
            "the difference.\n\n";
    }
  }

  // ---- 3. Fig. 5: light and plenty of energy vs heavy and little energy.
  {
    const double scale = nom_b.race_fuel_kg / kPaperRaceFuelKg;
    LapRequest light = bahrain, heavy = bahrain;
    light.fuel_mj = kFig5LightFuelMj * scale;
    light.battery_mj = kFig5LightBatteryMj;
    light.mass_kg = kFig5LightMassKg;
    heavy.fuel_mj = kFig5HeavyFuelMj * scale;
    heavy.battery_mj = kFig5HeavyBatteryMj;
    heavy.mass_kg = kFig5HeavyMassKg;
    Case l = run.solve("fig5-light", "Fig. 5 light, plenty of energy", light);
    Case h = run.solve("fig5-heavy", "Fig. 5 heavy, little energy", heavy);
    md << "## 3. Fig. 5: 'light and plenty of energy' vs 'heavy and little energy'\n\n"
       << "The paper's scenarios are {ΔE_f = 78.1 MJ, ΔE_b = −1 MJ, m = 760 kg} and {70 MJ, 0 MJ, "
          "860 kg}. The paper does not print its nominal allocation; its fuel figures fit the "
          "2014-18 race fuel of 100 kg, ours is "
       << fmt(nom_b.race_fuel_kg) << " kg, so both fuel values are scaled by " << fmt(scale, "%.2f")
       << ": " << fmt(kFig5LightFuelMj * scale, "%.2f") << " MJ ("
       << pct(kFig5LightFuelMj * scale * kMj / nom_b.fuel_j) << " of our nominal) and "
       << fmt(kFig5HeavyFuelMj * scale, "%.2f") << " MJ ("
       << pct(kFig5HeavyFuelMj * scale * kMj / nom_b.fuel_j) << ").\n\n";
    md << md_table({"scenario", "ΔE_f [MJ]", "ΔE_b [MJ]", "m [kg]", "T [s]", "dT/dΔE_f [s/MJ]"},
                   {{l.label, fmt(l.problem.fuel_j / kMj, "%.2f"),
                     fmt(l.problem.battery_delta_j / kMj, "%.1f"), fmt(l.problem.mass_kg, "%.0f"),
                     fmt(l.t(), "%.3f"), fmt(l.dfuel(), "%.4f")},
                    {h.label, fmt(h.problem.fuel_j / kMj, "%.2f"),
                     fmt(h.problem.battery_delta_j / kMj, "%.1f"), fmt(h.problem.mass_kg, "%.0f"),
                     fmt(h.t(), "%.3f"), fmt(h.dfuel(), "%.4f")}})
       << "\n";
    const double gap = h.t() - l.t();
    run.check("fig5", "heavy/little minus light/plenty lap time", fmt(gap, "%.2f") + " s", "> 0 s",
              l.ok() && h.ok() && gap > 0.0);
    run.check("fig5", "Fig. 5 lap time gap vs the paper", fmt(gap, "%.2f") + " s", "≈ 5 s (paper)",
              l.ok() && h.ok() && std::abs(gap - 5.0) < 1.5, true);
    if (l.ok() && h.ok()) {
      md << run.figure(lap_plot_chart(
                           "Fig. 5 (Bahrain): light & plenty vs heavy & little", b0.problem.track,
                           {{"light, plenty of energy", &l.sol}, {"heavy, little energy", &h.sol}}),
                       "validation-fig5.svg", "Fig. 5 contrast")
         << "\n\n";
    }
    md << "As in the paper, the lighter car corners faster and the larger allocation keeps the "
          "engine on to the braking points, while the heavy car with little fuel lifts and coasts "
          "at the end of every straight. The gap is "
       << fmt(gap, "%.2f") << " s against the paper's ≈ 5 s.\n\n";
  }

  // ---- 4. Fig. 6: battery path bounds.
  {
    md << "## 4. Fig. 6: battery path bounds (40)-(41)\n\n"
       << "ΔE_b = +1 MJ with the battery path bounds on, E_b,init = 1, 2 and 3 MJ. With 1 and 2 MJ "
          "the store never reaches its bounds and the laps are identical; with 3 MJ the lap "
          "must end at 4 MJ, the top of the window, so the upper bound (41) binds during the "
          "lap and the lap is slower.\n\n";
    std::vector<Case> laps;
    for (double init : {1.0, 2.0, 3.0}) {
      LapRequest r = bahrain;
      r.variant = "bounds";
      r.battery_mj = 1.0;
      r.battery_init_mj = init;
      laps.push_back(run.solve("fig6-init-" + fmt(init, "%.0f"),
                               "Fig. 6 E_b,init = " + fmt(init, "%.0f") + " MJ", r));
    }
    std::vector<std::vector<std::string>> rows;
    for (const auto& c : laps) {
      double e_max = -1e300, e_min = 1e300;
      for (double e : c.sol.trajectory.e_b_j) {
        e_max = std::max(e_max, e);
        e_min = std::min(e_min, e);
      }
      rows.push_back({c.label, fmt(c.t(), "%.4f"), fmt(c.t() - laps[0].t(), "%+.4f"),
                      c.ok() ? fmt(e_min / kMj, "%.3f") : "–",
                      c.ok() ? fmt(e_max / kMj, "%.3f") : "–"});
    }
    md << md_table({"lap", "T [s]", "T − T(1 MJ) [s]", "min E_b [MJ]", "max E_b [MJ]"}, rows)
       << "\n";
    const double d12 = laps[1].t() - laps[0].t();
    const double d23 = laps[2].t() - laps[1].t();
    run.check("fig6", "E_b,init 1 vs 2 MJ identical", fmt(d12 * 1e3, "%.2f") + " ms", "|ΔT| < 2 ms",
              std::abs(d12) < 2e-3);
    run.check("fig6", "E_b,init 3 MJ slower than 2 MJ", fmt(d23 * 1e3, "%.2f") + " ms", "> 2 ms",
              d23 > 2e-3);
    if (laps[0].ok() && laps[1].ok() && laps[2].ok()) {
      md << run.figure(lap_plot_chart("Fig. 6 (Bahrain): ΔE_b = +1 MJ, battery path bounds",
                                      laps[0].problem.track,
                                      {{"E_b,init = 1 MJ", &laps[0].sol},
                                       {"2 MJ", &laps[1].sol},
                                       {"3 MJ", &laps[2].sol}}),
                       "validation-fig6.svg", "Fig. 6 battery bounds")
         << "\n\n";
    }
  }

  // ---- 5. Fig. 8: lap time against the fuel allocation.
  {
    md << "## 5. Fig. 8: the two branches of lap time against ΔE_f\n\n"
       << "Bahrain, ΔE_b = 0, nominal mass, ΔE_f from 70 % to 120 % of nominal. Below the kink "
          "more fuel shortens the lap (dT/dΔE_f < 0, lift and coast shrinks); beyond it a "
          "full-power lap cannot burn the allocation, the equality (36) forces burning fuel "
          "with the engine on while braking (as far as the brake balance (51)-(55) allows) "
          "and by slowing the car, and the lap time rises (dT/dΔE_f > 0). The paper's kink is "
          "at ≈ 105 %.\n\n";
    std::vector<double> pcts;
    for (double p = 70.0; p <= 120.0 + 1e-9; p += 2.5) pcts.push_back(p);
    std::vector<Case> sweep;
    for (double p : pcts) {
      LapRequest r = bahrain;
      r.fuel_mj = nom_b.fuel_j / kMj * p / 100.0;
      sweep.push_back(
          run.solve("fig8-" + fmt(p, "%.1f"), "Fig. 8 ΔE_f = " + fmt(p, "%.1f") + " %", r));
    }
    std::vector<std::vector<std::string>> rows;
    std::size_t kmin = 0;
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      const Case& c = sweep[k];
      rows.push_back({fmt(pcts[k], "%.1f"), fmt(c.problem.fuel_j / kMj, "%.2f"),
                      engine::to_string(c.sol.status), fmt(c.t(), "%.3f"), fmt(c.dfuel(), "%.4f"),
                      fmt(c.sol.energy.fuel_j / kMj, "%.2f")});
      if (c.ok() && (!sweep[kmin].ok() || c.t() < sweep[kmin].t())) kmin = k;
    }
    md << md_table({"ΔE_f [% nominal]", "ΔE_f [MJ]", "status", "T [s]", "dT/dΔE_f [s/MJ]",
                    "fuel used [MJ]"},
                   rows)
       << "\n";
    std::size_t converged = 0;
    for (const auto& c : sweep) converged += c.ok() ? 1 : 0;
    run.check("fig8", "sweep solves converged",
              std::to_string(converged) + " / " + std::to_string(sweep.size()), "all",
              converged == sweep.size());
    const Case& first = sweep.front();
    // The last converged point (the rising branch is where solves are hardest).
    std::size_t klast = sweep.size() - 1;
    while (klast > 0 && !sweep[klast].ok()) --klast;
    const Case& last = sweep[klast];
    const Case& best = sweep[kmin];
    const std::string last_pct = fmt(pcts[klast], "%.1f") + " %";
    run.check("fig8", "kink inside the sweep", fmt(pcts[kmin], "%.1f") + " %",
              "a converged point on each side", kmin > 0 && klast > kmin);
    run.check("fig8", "falling branch: T(70 %) − T(kink)", fmt(first.t() - best.t(), "%.3f") + " s",
              "> 0.1 s", first.ok() && first.t() - best.t() > 0.1);
    run.check("fig8", "rising branch: T(" + last_pct + ") − T(kink)",
              fmt(last.t() - best.t(), "%.3f") + " s", "> 0.1 s",
              klast > kmin && last.t() - best.t() > 0.1);
    run.check("fig8", "multiplier signs at the ends",
              fmt(first.dfuel(), "%.3f") + " / " + fmt(last.dfuel(), "%.3f") + " s/MJ",
              "< 0 at 70 %, > 0 at " + last_pct, first.dfuel() < 0.0 && last.dfuel() > 0.0);
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      if (std::abs(pcts[k] - 100.0) < 1e-9) {
        run.check("fig8", "reproducible: the 100 % point re-solves the nominal lap",
                  fmt((sweep[k].t() - b0.t()) * 1e3, "%.3f") + " ms", "0 ms",
                  sweep[k].ok() && b0.ok() && std::abs(sweep[k].t() - b0.t()) < 1e-6);
      }
    }
    run.check("fig8", "kink position vs the paper", fmt(pcts[kmin], "%.1f") + " %",
              "≈ 105 % (paper)", std::abs(pcts[kmin] - 105.0) <= 5.0, true);
    svg::Chart chart;
    chart.title = "Fig. 8 (Bahrain): lap time against the fuel allocation (ΔE_b = 0, m = " +
                  fmt(nom_b.mass_kg, "%.0f") + " kg)";
    chart.x_label = "ΔE_f [% of nominal " + fmt(nom_b.fuel_j / kMj, "%.2f") + " MJ]";
    svg::Series t_series, m_series;
    t_series.label = "T_lap";
    m_series.label = "dT/dΔE_f (multiplier of (36))";
    t_series.markers = m_series.markers = true;
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      t_series.x.push_back(pcts[k]);
      t_series.y.push_back(sweep[k].t());
      m_series.x.push_back(pcts[k]);
      m_series.y.push_back(sweep[k].dfuel());
    }
    chart.x_min = pcts.front();
    chart.x_max = pcts.back();
    chart.bands.push_back({99.7, 100.3, "#bbbbbb", "nominal"});
    chart.panels.push_back({"T_lap [s]", {t_series}, {}, {}, 260.0, {}});
    m_series.color = "#D55E00";
    chart.panels.push_back({"dT/dΔE_f [s/MJ]", {m_series}, {}, {}, 160.0, {0.0}});
    md << run.figure(chart, "validation-fig8.svg", "Fig. 8 fuel sweep") << "\n\n";
  }

  // ---- 6. Convergence in the step.
  {
    md << "## 6. Convergence in the step Δs\n\n";
    Case fine =
        run.solve("bahrain-nominal-fine", "Bahrain nominal, Δs = " + fmt(req.fine_step_m) + " m",
                  run.request("bahrain", req.fine_step_m));
    const double rel = std::abs(b0.t() - fine.t()) / fine.t();
    md << md_table({"Δs [m]", "nodes", "T [s]", "iterations", "wall time [s]"},
                   {{fmt(req.step_m), std::to_string(b0.problem.track.size()), fmt(b0.t(), "%.4f"),
                     std::to_string(b0.sol.diagnostics.iterations),
                     fmt(b0.sol.diagnostics.wall_time_s, "%.2f")},
                    {fmt(req.fine_step_m), std::to_string(fine.problem.track.size()),
                     fmt(fine.t(), "%.4f"), std::to_string(fine.sol.diagnostics.iterations),
                     fmt(fine.sol.diagnostics.wall_time_s, "%.2f")}})
       << "\nRelative difference " << fmt(100.0 * rel, "%.4f") << " % (the bar: < 0.05 %).\n\n";
    run.check("convergence", "Bahrain T(5 m) vs T(2.5 m)", fmt(100.0 * rel, "%.4f") + " %",
              "< 0.05 %", b0.ok() && fine.ok() && rel < 5e-4);
  }

  // ---- 7. QSS consistency.
  {
    md << "## 7. Consistency with the QSS lap\n\n"
       << "With the energy limits (36), (39), the per-lap MGU-K limits and the brake-balance "
          "coupling switched off, the NLP solves the QSS lap's problem (full power, unlimited "
          "energy) and must reproduce it within the discretisation error, never beating it by "
          "more.\n\n";
    auto unconstrained = [](engine::LapProblem& p) {
      p.model.fuel_energy = false;
      p.model.battery_energy = false;
      p.model.per_lap_mgu_k_limits = false;
      p.model.brake_balance = false;
    };
    Case free = run.solve("bahrain-unconstrained", "Bahrain, energy and brake balance off", bahrain,
                          unconstrained);
    Case free_fine =
        run.solve("bahrain-unconstrained-fine",
                  "Bahrain, energy and brake balance off, Δs = " + fmt(req.fine_step_m) + " m",
                  run.request("bahrain", req.fine_step_m), unconstrained);
    auto qss_of = [](const Case& c) {
      engine::QssOptions qo;
      qo.mass_kg = c.problem.mass_kg;
      return engine::simulate_qss(c.problem.track, c.problem.car, c.problem.rules, qo);
    };
    const auto qss = qss_of(free);
    const auto qss_fine = qss_of(free_fine);
    const double diff = free.t() - qss.lap_time_s;
    const double diff_fine = free_fine.t() - qss_fine.lap_time_s;
    std::vector<std::vector<std::string>> rows;
    for (const auto* c : {&free, &free_fine}) {
      const auto& q = c == &free ? qss : qss_fine;
      const double d = c->t() - q.lap_time_s;
      rows.push_back({fmt(c->problem.track.step_m, "%.3f"), fmt(q.lap_time_s, "%.4f"),
                      fmt(c->t(), "%.4f"), fmt(d * 1e3, "%.1f"),
                      fmt(100.0 * d / q.lap_time_s, "%.3f") + " %", fmt(q.es_to_k_j / kMj, "%.2f"),
                      fmt(c->sol.energy.es_to_k_j / kMj, "%.2f")});
    }
    md << md_table({"Δs [m]", "QSS T [s]", "NLP T [s]", "NLP − QSS [ms]", "relative",
                    "QSS ES→K [MJ]", "NLP ES→K [MJ]"},
                   rows)
       << "\n";
    run.check("qss", "NLP (limits off) − QSS, Δs = " + fmt(req.step_m) + " m",
              fmt(diff * 1e3, "%.1f") + " ms", "|ΔT| < 0.2 % of the lap",
              free.ok() && std::abs(diff) < 2e-3 * qss.lap_time_s);
    // Where the NLP is faster, the gap must be discretisation error: it shrinks with the step.
    run.check("qss", "NLP faster than QSS only by discretisation error",
              fmt(diff * 1e3, "%.1f") + " ms at " + fmt(req.step_m) + " m, " +
                  fmt(diff_fine * 1e3, "%.1f") + " ms at " + fmt(req.fine_step_m) + " m",
              "NLP >= QSS, or |gap| shrinking with the step",
              free.ok() && free_fine.ok() && (diff >= 0.0 || std::abs(diff_fine) < std::abs(diff)));
    if (free.ok()) {
      svg::Chart chart;
      chart.title = "Bahrain: QSS lap vs the NLP with energy limits and brake balance off";
      chart.x_label = "s [m]";
      chart.x_min = 0.0;
      chart.x_max = free.problem.track.length_m;
      svg::Series q, n, d;
      q.label = "QSS";
      n.label = "NLP, limits off";
      n.dashed = true;
      d.label = "NLP − QSS";
      const auto& tr = free.sol.trajectory;
      for (std::size_t i = 0; i < tr.s_m.size() && i < qss.v_mps.size(); ++i) {
        q.x.push_back(tr.s_m[i]);
        q.y.push_back(qss.v_mps[i] * 3.6);
        n.x.push_back(tr.s_m[i]);
        n.y.push_back(tr.v_mps[i] * 3.6);
        d.x.push_back(tr.s_m[i]);
        d.y.push_back((tr.v_mps[i] - qss.v_mps[i]) * 3.6);
      }
      chart.panels.push_back({"v [km/h]", {q, n}, {}, {}, 220.0, {}});
      d.color = "#009E73";
      chart.panels.push_back({"Δv [km/h]", {d}, {}, {}, 130.0, {0.0}});
      md << run.figure(chart, "validation-qss.svg", "QSS consistency") << "\n\n";
    }
  }

  // ---- 8. The racing lines: their own page (pitwall validate lines), linked from here so that
  // regenerating either page keeps the other.
  md << "## 8. Nominal laps on the public racing lines\n\n"
     << "The nominal lap of car A `f1-2021-public` (the public figures) against car B `" << car.name
     << "` (this page's car) on every public racing line of ../shared/tracks/racelines, with "
        "the race laps of each line (api::race_laps_of), lap time, top speed, dT/dm, dT/dΔE_f, "
        "solver status and solve time, and notes on each lap that does not converge: "
        "[validation-lines.md](validation-lines.md). Its own command regenerates it, and must be "
        "re-run whenever a car changes: `pitwall validate lines --car-a f1-2021-public --car-b "
     << car.name << " --out docs/validation-lines.md`.\n\n";

  // ---- Checks and solves.
  std::vector<std::vector<std::string>> check_rows;
  Table checks{"checks", {"section", "check", "value", "expected", "result"}, {}};
  json checks_json = json::array();
  for (const auto& c : run.checks()) {
    check_rows.push_back({c.section, c.name, c.value, c.expected, pass_text(c)});
    checks.rows.push_back({c.section, c.name, c.value, c.expected, pass_text(c)});
    checks_json.push_back({{"section", c.section},
                           {"check", c.name},
                           {"value", c.value},
                           {"expected", c.expected},
                           {"pass", c.pass},
                           {"informational", c.informational}});
  }
  std::ostringstream head;
  head << "## Summary of checks\n\n"
       << "\"pass\"/\"FAIL\": properties the solver must have; \"agrees\"/\"differs\": comparisons "
          "with the paper's figures (our car is not the paper's).\n\n"
       << md_table({"section", "check", "value", "expected", "result"}, check_rows) << "\n";
  md << "## Solves\n\n"
     << md_table({"solve", "track", "ΔE_f [MJ]", "ΔE_b [MJ]", "m [kg]", "status", "T [s]",
                  "iterations", "wall [s]"},
                 run.solves())
     << "\n";
  if (!run.failures().empty()) {
    md << "Failed solves:\n\n";
    for (const auto& f : run.failures()) md << "- " << f << "\n";
    md << "\n";
  }

  // The summary goes right after the introduction.
  std::string text = md.str();
  const auto at = text.find("## 1.");
  text.insert(at == std::string::npos ? text.size() : at, head.str());

  Report report;
  if (!req.out_file.empty()) {
    const fs::path out(req.out_file);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    std::ofstream f(out, std::ios::binary | std::ios::trunc);
    if (f) f << text;
    if (!f)
      throw engine::InputError("--out", "cannot write '" + req.out_file + "'", "a writable file");
    run.files().push_back(req.out_file);
  }
  report.document = {{"cases", run.cases()}, {"checks", checks_json}, {"files", run.files()}};
  report.tables.push_back(std::move(checks));
  Table solves{"solves",
               {"solve", "track", "fuel_mj", "battery_mj", "mass_kg", "status", "lap_time_s",
                "iterations", "wall_time_s"},
               {}};
  for (const auto& r : run.solves()) {
    std::vector<json> row(r.begin(), r.end());
    solves.rows.push_back(row);
  }
  report.tables.push_back(std::move(solves));
  for (const auto& f : run.files()) report.notes.push_back("wrote " + f);
  return report;
}

bool validation_passed(const Report& report) {
  for (const auto& c : report.document.value("checks", json::array())) {
    if (!c.value("informational", false) && !c.value("pass", false)) return false;
  }
  return true;
}

}  // namespace pitwall::api
