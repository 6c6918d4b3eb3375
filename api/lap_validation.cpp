#include "api/lap_validation.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "api/car_io.hpp"
#include "api/lap_json.hpp"
#include "api/lap_use_case.hpp"
#include "api/lap_validation_doc.hpp"
#include "api/lap_validation_spec.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/error.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;
namespace lv = lap_validation;
using lv::fmt;
using lv::kMj;
using nlohmann::json;

json number_or_null(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

// The model switches of a scenario, applied to the resolved problem.
void apply_tweak(const lv::Scenario& s, engine::LapProblem& p) {
  switch (s.tweak) {
    case lv::Tweak::kNone:
      break;
    case lv::Tweak::kFreeFuel:
      p.model.fuel_energy = false;
      break;
    case lv::Tweak::kLimitsOff:
      p.model.fuel_energy = false;
      p.model.battery_energy = false;
      p.model.per_lap_mgu_k_limits = false;
      p.model.brake_balance = false;
      break;
    case lv::Tweak::kEnvelope:
      for (auto* axis : {&p.car.lateral, &p.car.traction, &p.car.braking}) {
        axis->constant_n *= s.weight_factor;
        axis->quadratic_n_s2_per_m2 *= s.aero_factor;
      }
      break;
  }
}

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

  // The scenario's lap request: its allocation against the track's nominal one.
  LapRequest request(const lv::Scenario& s, const NominalLap& nom) const {
    LapRequest r = request(s.track, s.fine_step ? req_.fine_step_m : req_.step_m);
    if (s.paper_fuel_mj) {
      r.fuel_mj = *s.paper_fuel_mj * (nom.race_fuel_kg / lv::kPaperRaceFuelKg);
    } else if (s.fuel_pct_nominal) {
      r.fuel_mj = nom.fuel_j / kMj * *s.fuel_pct_nominal / 100.0;
    } else if (s.fuel_offset_mj) {
      r.fuel_mj = nom.fuel_j / kMj + *s.fuel_offset_mj;
    }
    r.battery_mj = s.battery_mj;
    if (s.mass_kg) {
      r.mass_kg = s.mass_kg;
    } else if (s.mass_offset_kg) {
      r.mass_kg = nom.mass_kg + *s.mass_offset_kg;
    }
    r.battery_init_mj = s.battery_init_mj;
    r.variant = s.variant;
    return r;
  }

  lv::Case solve(const lv::Scenario& s, const NominalLap& nom) {
    const std::string label =
        s.fine_step ? s.label + ", Δs = " + fmt(req_.fine_step_m) + " m" : s.label;
    ResolvedLap resolved = resolve_lap(request(s, nom));
    lv::Case c{&s, std::move(resolved.problem), {}};
    apply_tweak(s, c.problem);
    c.sol = engine::solve_lap(c.problem, resolved.options);
    ++count_;
    const auto& d = c.sol.diagnostics;
    if (req_.progress) {
      req_.progress("[" + std::to_string(count_) + "] " + label + ": " +
                    engine::to_string(c.sol.status) + ", T = " + fmt(c.sol.lap_time_s, "%.3f") +
                    " s, " + std::to_string(d.iterations) + " it, " + fmt(d.wall_time_s, "%.2f") +
                    " s");
    }
    json j = {{"id", s.id},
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

  const std::vector<json>& cases() const { return cases_; }
  const std::vector<std::vector<std::string>>& solves() const { return solves_; }
  const std::vector<std::string>& failures() const { return failures_; }

 private:
  const LapValidationRequest& req_;
  int count_ = 0;
  std::vector<json> cases_;
  std::vector<std::vector<std::string>> solves_;
  std::vector<std::string> failures_;
};

bool ran_all(const lv::Check& c, const lv::Results& r) {
  for (const auto& id : c.needs)
    if (!r.has(id)) return false;
  return true;
}

}  // namespace

Report validate_lap(const LapValidationRequest& req) {
  Runner run(req);
  const auto car = resolve_car(req.car, "--car");
  const auto rules = resolve_regulations(req.regulations, "--regulations");

  lv::Results res;
  res.step_m = req.step_m;
  res.fine_step_m = req.fine_step_m;
  for (const auto& s : lv::scenarios()) {
    if (!res.nominal.count(s.track))
      res.nominal[s.track] = resolve_lap(run.request(s.track, req.step_m)).nominal;
  }
  for (const auto& s : lv::scenarios()) {
    if (req.quick && !s.quick) continue;
    lv::Case c = run.solve(s, res.nominal.at(s.track));
    if (s.tweak == lv::Tweak::kLimitsOff) {
      engine::QssOptions qo;
      qo.mass_kg = c.problem.mass_kg;
      res.qss[s.id] = engine::simulate_qss(c.problem.track, c.problem.car, c.problem.rules, qo);
    }
    if (s.section == "fig8") res.sweep.push_back(s.id);
    res.cases.emplace(s.id, std::move(c));
  }

  std::vector<lv::Outcome> outcomes;
  for (const auto& c : lv::checks())
    if (ran_all(c, res)) outcomes.push_back(lv::evaluate(c, res));

  Table checks{"checks", {"section", "check", "value", "expected", "result"}, {}};
  json checks_json = json::array();
  for (const auto& o : outcomes) {
    const lv::Check& c = *o.check;
    checks.rows.push_back({c.section, c.name, o.value_text, o.expected_text, o.result_text()});
    checks_json.push_back({{"id", c.id},
                           {"section", c.section},
                           {"check", c.name},
                           {"value", o.value_text},
                           {"expected", o.expected_text},
                           {"measured", number_or_null(o.measured.value)},
                           {"reference", number_or_null(o.reference)},
                           {"tolerance", number_or_null(o.tolerance)},
                           {"pass", o.pass},
                           {"informational", c.informational},
                           {"why", c.why}});
  }

  std::vector<std::string> files;
  if (!req.out_file.empty()) {
    lv::PageInput in;
    in.results = &res;
    in.outcomes = &outcomes;
    in.car = car.name;
    in.regulations = rules.name;
    in.out_file = req.out_file;
    in.img_dir = req.img_dir;
    in.quick = req.quick;
    in.time_limit_s = req.time_limit_s;
    in.solves = run.solves();
    in.failures = run.failures();
    const lv::Page page = lv::render_page(in);
    files = page.files;
    const fs::path out(req.out_file);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    std::ofstream f(out, std::ios::binary | std::ios::trunc);
    if (f) f << page.text;
    if (!f)
      throw engine::InputError("--out", "cannot write '" + req.out_file + "'", "a writable file");
    files.push_back(req.out_file);
  }

  Report report;
  report.document = {{"quick", req.quick},
                     {"definitions_hash", lv::definitions_hash()},
                     {"cases", run.cases()},
                     {"checks", checks_json},
                     {"files", files}};
  checks.name = "checks";
  report.tables.push_back(std::move(checks));
  Table solves{"solves",
               {"solve", "track", "fuel_mj", "battery_mj", "mass_kg", "status", "lap_time_s",
                "iterations", "wall_time_s"},
               {}};
  for (const auto& r : run.solves()) {
    std::vector<json> row(r.begin(), r.end());
    solves.rows.push_back(row);
  }
  solves.name = "solves";
  report.tables.push_back(std::move(solves));
  for (const auto& f : files) report.notes.push_back("wrote " + f);
  return report;
}

bool validation_passed(const Report& report) {
  for (const auto& c : report.document.value("checks", json::array())) {
    if (!c.value("informational", false) && !c.value("pass", false)) return false;
  }
  return true;
}

}  // namespace pitwall::api
