// `pitwall lap` on the NLP (api/lap_use_case, cli/cmd_lap): the nominal defaults, a converged
// nominal Bahrain lap whose JSON trajectories and energies are consistent, the compare lap and
// the Fig. 5 plot, failed solves (exit 1) and bad flags (exit 2, naming the flag and limit).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "api/lap_use_case.hpp"
#include "api/track_io.hpp"
#include "engine/model/error.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/text.hpp"
#include "tests/support/xml_check.hpp"
#include "unlisted_line.hpp"

namespace pitwall {
namespace {

using testing::count_occurrences;
using testing::read_file;

namespace fs = std::filesystem;
using nlohmann::json;

using testing::CliRun;

// stderr apart: stdout is the JSON or CSV document the tests parse.
CliRun pitwall(const std::string& args) {
  return testing::run_cli(args, testing::Stderr::kSeparate);
}

// ---- Nominal parameters: what the docs say, resolved without a solve.

TEST(LapNominal, DefaultsAreTheDocumentedNominalAllocation) {
  EXPECT_EQ(api::race_laps_of("bahrain"), 57);
  EXPECT_EQ(api::race_laps_of("Sakhir"), 57);
  EXPECT_EQ(api::race_laps_of("spa"), 44);
  EXPECT_EQ(api::race_laps_of("Monza"), 53);
  EXPECT_FALSE(api::race_laps_of("Unlisted").has_value());

  api::LapRequest req;
  req.track = "bahrain";
  const api::ResolvedLap lap = api::resolve_lap(req);
  const auto& p = lap.problem;
  // 110 kg x 43.44 MJ/kg / 57 laps; car 752 kg + 55 kg; Delta E_b = 0; E_b,init = 2 MJ.
  const double fuel_mj = 110.0 * p.car.h_lhv_j_per_kg / 57.0 / 1e6;
  EXPECT_NEAR(p.fuel_j / 1e6, fuel_mj, 1e-9);
  EXPECT_NEAR(p.mass_kg, p.car.mass_car_kg + 55.0, 1e-9);
  EXPECT_EQ(p.battery_delta_j, 0.0);
  EXPECT_EQ(p.battery_init_j, 2e6);
  EXPECT_FALSE(p.variant.battery_path_bounds);
  EXPECT_EQ(p.car.name, "f1-2021");
  EXPECT_EQ(lap.parameters["sources"]["fuel_mj"], "nominal");

  // docs/model.md ("Calibration") states the same figures.
  const std::string model_md = read_file(fs::path(PITWALL_SOURCE_DIR) / "docs/model.md");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f MJ", fuel_mj);
  EXPECT_NE(model_md.find(buf), std::string::npos) << buf;
  EXPECT_NE(model_md.find("57 laps"), std::string::npos);
  EXPECT_NE(model_md.find("44 laps"), std::string::npos);

  req.track = "spa";
  req.fuel_mj = 90.0;
  req.compare = api::LapParameters{{}, {}, 780.0, {}};
  const api::ResolvedLap spa = api::resolve_lap(req);
  EXPECT_NEAR(spa.nominal.fuel_j / 1e6, 110.0 * p.car.h_lhv_j_per_kg / 44.0 / 1e6, 1e-9);
  EXPECT_NEAR(spa.problem.fuel_j, 90e6, 1e-3);
  ASSERT_TRUE(spa.compare.has_value());
  EXPECT_NEAR(spa.compare->fuel_j, 90e6, 1e-3);  // the main lap's, not nominal
  EXPECT_NEAR(spa.compare->mass_kg, 780.0, 1e-12);
  EXPECT_EQ(spa.compare_parameters["sources"]["fuel_mj"], "lap");
}

TEST(LapNominal, UnknownRaceLapsNeedLapsOrFuel) {
  api::LapRequest req;
  req.track = test::unlisted_line();
  req.step_m = 10.0;
  try {
    api::resolve_lap(req);
    FAIL() << "no error";
  } catch (const engine::InputError& e) {
    EXPECT_EQ(e.problems()[0].field, "laps");
  }
  req.laps = 53;
  EXPECT_NEAR(api::resolve_lap(req).problem.fuel_j,
              110.0 * api::resolve_lap(req).problem.car.h_lhv_j_per_kg / 53.0, 1e-3);
}

TEST(LapNominal, RequestBodiesCarryTheNewFields) {
  const json body = {{"track", "bahrain"},
                     {"fuel_mj", 80},
                     {"battery_mj", -0.5},
                     {"battery_init_mj", 3},
                     {"mass_kg", nullptr},
                     {"variant", "bounds"},
                     {"compare", {{"mass_kg", 800}}},
                     {"time_limit_s", 20}};
  const auto req = api::lap_request_from_json(body, "body");
  EXPECT_EQ(req.method, "nlp");
  EXPECT_DOUBLE_EQ(*req.fuel_mj, 80.0);
  EXPECT_DOUBLE_EQ(*req.battery_mj, -0.5);
  EXPECT_FALSE(req.mass_kg.has_value());
  EXPECT_EQ(req.variant, "bounds");
  ASSERT_TRUE(req.compare.has_value());
  EXPECT_DOUBLE_EQ(*req.compare->mass_kg, 800.0);
  EXPECT_EQ(req.fields.compare_mass_kg, "body: compare/mass_kg");

  const json bad = {
      {"track", "bahrain"}, {"fuel_mj", -3}, {"laps", 2.5}, {"compare", {{"fuel", 1}}}};
  try {
    api::lap_request_from_json(bad, "body");
    FAIL() << "no error";
  } catch (const engine::InputError& e) {
    std::string fields;
    for (const auto& q : e.problems()) fields += q.field + ";";
    EXPECT_NE(fields.find("body: fuel_mj;"), std::string::npos) << fields;
    EXPECT_NE(fields.find("body: laps;"), std::string::npos) << fields;
    EXPECT_NE(fields.find("body: compare/fuel;"), std::string::npos) << fields;
  }
}

// "fuel_mj": "free" asks for the free-fuel lap, in the main and the compare lap; the resolved
// parameters say "free" again, and a body made of them asks for the same lap.
TEST(LapNominal, RequestBodiesTakeFreeFuelAndItRoundTrips) {
  const json body = {{"track", "bahrain"}, {"fuel_mj", "free"}, {"compare", {{"fuel_mj", 80}}}};
  const auto req = api::lap_request_from_json(body, "body");
  EXPECT_TRUE(req.fuel_free);
  EXPECT_FALSE(req.fuel_mj.has_value());
  ASSERT_TRUE(req.compare.has_value());
  EXPECT_FALSE(req.compare->fuel_free);
  EXPECT_DOUBLE_EQ(*req.compare->fuel_mj, 80.0);

  const api::ResolvedLap lap = api::resolve_lap(req);
  EXPECT_FALSE(lap.problem.model.fuel_energy);
  EXPECT_EQ(lap.parameters["fuel_mj"], "free");
  EXPECT_EQ(lap.parameters["sources"]["fuel_mj"], "requested");
  ASSERT_TRUE(lap.compare.has_value());
  EXPECT_TRUE(lap.compare->model.fuel_energy);
  EXPECT_DOUBLE_EQ(lap.compare_parameters["fuel_mj"].get<double>(), 80.0);

  const json again = {{"track", "bahrain"}, {"fuel_mj", lap.parameters["fuel_mj"]}};
  const auto req2 = api::lap_request_from_json(again, "body");
  EXPECT_TRUE(req2.fuel_free);
  EXPECT_FALSE(api::resolve_lap(req2).problem.model.fuel_energy);

  // A compare lap given no fuel takes the main lap's mode.
  const json inherit = {{"track", "bahrain"}, {"fuel_mj", "free"}, {"compare", {{"mass_kg", 800}}}};
  const api::ResolvedLap l3 = api::resolve_lap(api::lap_request_from_json(inherit, "body"));
  ASSERT_TRUE(l3.compare.has_value());
  EXPECT_FALSE(l3.compare->model.fuel_energy);
  EXPECT_EQ(l3.compare_parameters["fuel_mj"], "free");

  for (const json& v : {json("fre"), json(true)}) {
    try {
      api::lap_request_from_json({{"track", "bahrain"}, {"fuel_mj", v}}, "body");
      FAIL() << "no error for " << v.dump();
    } catch (const engine::InputError& e) {
      ASSERT_EQ(e.problems().size(), 1u);
      EXPECT_EQ(e.problems()[0].field, "body: fuel_mj");
      EXPECT_NE(e.problems()[0].limit.find("0 < fuel_mj <= 500, or \"free\""), std::string::npos)
          << e.problems()[0].limit;
    }
  }
}

// ---- Bad flags: exit 2, naming the flag and its limit, before any solve.

TEST(LapCli, BadFlagsNameTheFlagAndLimit) {
  struct Bad {
    std::string args, flag, limit;
  };
  const std::string unlisted = test::unlisted_line();  // no known race laps
  const std::vector<Bad> cases = {
      {"--fuel-mj -5", "--fuel-mj", "0 < fuel_mj <= 500"},
      {"--fuel-mj abc", "--fuel-mj", "neither a number nor free"},
      {"--fuel-mj fre", "--fuel-mj", "0 < F <= 500 MJ, or free"},
      {"--compare-fuel-mj fre", "--compare-fuel-mj", "0 < F <= 500 MJ, or free"},
      {"--method qss --fuel-mj free", "--fuel-mj", "--method nlp"},
      {"--battery-mj 9", "--battery-mj", "-4 <= battery_mj <= 4"},
      {"--battery-init-mj 5", "--battery-init-mj", "0 <= battery_init_mj <= 4"},
      {"--mass-kg 900", "--mass-kg", "752 <= mass_kg <= 862"},
      {"--compare-mass-kg 700", "--compare-mass-kg", "752 <= mass_kg <= 862"},
      {"--variant sideways", "--variant", "nominal | bounds | in-lap"},
      {"--laps 2.5", "--laps", "1 <= laps <= 200"},
      {"--method qss --fuel-mj 80", "--fuel-mj", "--method nlp"},
      {"--method qss --plot x.svg", "--plot", "--method nlp"},
      {"--method magic", "--method", "nlp | qss"},
      {"--time-limit-s 0", "--time-limit-s", "0 < time_limit_s <= 3600"},
  };
  for (const auto& c : cases) {
    const auto r = pitwall("lap --track bahrain " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.limit), std::string::npos) << c.args << "\n" << r.err;
  }
  auto r = pitwall("lap --track " + unlisted + " --step-m 10");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--laps"), std::string::npos) << r.err;
  r = pitwall("lap --track " + unlisted + " --step-m 10 --laps 53 --variant in-lap");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--variant"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no pit lane"), std::string::npos) << r.err;
}

// ---- A failed solve: exit 1, status and reason on stderr, the JSON document still printed.

TEST(LapCli, FailedSolveExitsOneWithStatusAndReason) {
  const auto r = pitwall("lap --track bahrain --step-m 10 --time-limit-s 0.001 --format json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("time_limit"), std::string::npos) << r.err;
  const json d = json::parse(r.out);
  EXPECT_FALSE(d["converged"].get<bool>());
  EXPECT_EQ(d["status"], "time_limit");
  EXPECT_TRUE(d["lap_time_s"].is_null());
  EXPECT_FALSE(d["reason"].get<std::string>().empty());
}

// ---- The nominal Bahrain lap, a compare lap and the plot: one run of the CLI, two solves.

class NominalBahrain : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    plot_ = new fs::path(fs::temp_directory_path() /
                         ("lap_cli_plot_" + std::to_string(::getpid()) + ".svg"));
    run_ = new CliRun(pitwall("lap --track bahrain --compare-fuel-mj 75 --plot " + plot_->string() +
                              " --format json"));
  }
  static void TearDownTestSuite() {
    fs::remove(*plot_);
    delete run_;
    delete plot_;
  }
  static CliRun* run_;
  static fs::path* plot_;
};
CliRun* NominalBahrain::run_ = nullptr;
fs::path* NominalBahrain::plot_ = nullptr;

TEST_F(NominalBahrain, ConvergesWithConsistentTrajectoriesAndClosedEnergies) {
  ASSERT_EQ(run_->code, 0) << run_->err;
  const json d = json::parse(run_->out);
  EXPECT_EQ(d["method"], "nlp");
  EXPECT_EQ(d["car"], "f1-2021");
  EXPECT_TRUE(d["converged"].get<bool>()) << d["status"] << " " << d["reason"];
  EXPECT_EQ(d["parameters"]["sources"]["fuel_mj"], "nominal");
  const double fuel_j = d["parameters"]["fuel_mj"].get<double>() * 1e6;
  const double lap_s = d["lap_time_s"].get<double>();
  EXPECT_GT(lap_s, 80.0);
  EXPECT_LT(lap_s, 120.0);

  const std::size_t n = d["track"]["samples"].get<std::size_t>();
  const json& tr = d["trajectory"];
  for (const char* key :
       {"s_m", "t_s", "v_mps", "p_f_w", "p_e_w", "p_k_w", "p_h_w", "p_b_w", "e_f_j", "e_b_j",
        "p_brake_front_w", "p_brake_rear_w", "r_wg", "grip_traction", "grip_braking"}) {
    ASSERT_EQ(tr[key].size(), n) << key;
  }
  // Sum P_f dt over the intervals (controls held from s_i; the last interval ends at T)
  // equals the allocation (36), and equals the fuel reported.
  double fuel_sum = 0.0, max_grip = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t1 = i + 1 < n ? tr["t_s"][i + 1].get<double>() : lap_s;
    const double dt = t1 - tr["t_s"][i].get<double>();
    ASSERT_GT(dt, 0.0) << i;
    fuel_sum += tr["p_f_w"][i].get<double>() * dt;
    max_grip = std::max(
        {max_grip, tr["grip_traction"][i].get<double>(), tr["grip_braking"][i].get<double>()});
    ASSERT_GE(tr["p_brake_front_w"][i].get<double>(), -1.0) << i;
    ASSERT_LE(tr["p_h_w"][i].get<double>(), 1.0) << i;
  }
  EXPECT_NEAR(fuel_sum, fuel_j, 1e-3 * fuel_j);
  EXPECT_NEAR(d["energy"]["fuel_mj"].get<double>() * 1e6, fuel_j, 1e-4 * fuel_j);
  EXPECT_NEAR(d["energy"]["fuel_kg"].get<double>() * 43.44e6, fuel_sum, 2e-3 * fuel_j);
  // E_f accumulates P_f dt from 0; the battery closes at Delta E_b = 0 (39).
  EXPECT_NEAR(tr["e_f_j"][0].get<double>(), 0.0, 1.0);
  EXPECT_NEAR(d["energy"]["battery_delta_mj"].get<double>(), 0.0, 1e-3);
  EXPECT_LE(max_grip, 1.0 + 1e-3);
  // Per-lap MGU-K limits (4 MJ deploy, 2 MJ harvest).
  EXPECT_LE(d["energy"]["es_to_k_mj"].get<double>(), 4.0 + 1e-3);
  EXPECT_LE(d["energy"]["k_to_es_mj"].get<double>(), 2.0 + 1e-3);
  // Sensitivities and diagnostics are reported.
  ASSERT_TRUE(d["sensitivities"].is_object());
  EXPECT_GT(d["sensitivities"]["dt_dmass_s_per_kg"].get<double>(), 0.0);
  EXPECT_GT(d["diagnostics"]["iterations"].get<int>(), 0);
  EXPECT_GT(d["diagnostics"]["wall_time_s"].get<double>(), 0.0);
  ASSERT_FALSE(d["corners"].empty());
}

TEST_F(NominalBahrain, CompareLapWithLessFuelIsSlower) {
  ASSERT_EQ(run_->code, 0) << run_->err;
  const json d = json::parse(run_->out);
  const json& c = d["compare"];
  ASSERT_TRUE(c.is_object());
  EXPECT_TRUE(c["converged"].get<bool>());
  EXPECT_NEAR(c["parameters"]["fuel_mj"].get<double>(), 75.0, 1e-9);
  EXPECT_EQ(c["parameters"]["sources"]["fuel_mj"], "requested");
  EXPECT_EQ(c["parameters"]["sources"]["mass_kg"], "lap");
  EXPECT_NEAR(c["parameters"]["mass_kg"].get<double>(), d["parameters"]["mass_kg"].get<double>(),
              1e-12);
  EXPECT_NEAR(c["energy"]["fuel_mj"].get<double>(), 75.0, 1e-3);
  // Less fuel cannot be faster: the fuel constraint is binding (or not) at the nominal lap.
  EXPECT_GT(c["delta_lap_time_s"].get<double>(), -1e-3);
  EXPECT_NEAR(c["delta_lap_time_s"].get<double>(),
              c["lap_time_s"].get<double>() - d["lap_time_s"].get<double>(), 1e-9);
  EXPECT_EQ(c["trajectory"]["v_mps"].size(), d["trajectory"]["v_mps"].size());
}

TEST_F(NominalBahrain, PlotIsWellFormedSvgWithTheFigureFivePanels) {
  ASSERT_EQ(run_->code, 0) << run_->err;
  ASSERT_TRUE(fs::exists(*plot_));
  const std::string svg = read_file(*plot_);
  const std::string error = test::xml_error(svg);
  EXPECT_TRUE(error.empty()) << error;
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  for (const char* label :
       {">v [km/h]<", ">P_e [kW]<", ">P_k [kW]<", ">P_h [kW]<", ">P_brk fric. [kW]<", ">E_b [MJ]<",
        ">accumulated Δt [s]<", ">s [m]<"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(count_occurrences(svg, "<g class=\"panel\""), 7u);
  EXPECT_EQ(count_occurrences(svg, "<g class=\"series\""),
            13u);  // 6 panels x 2 laps + 1 time difference
  EXPECT_GT(count_occurrences(svg, "class=\"band\""),
            7u);  // corners and braking zones in each panel
  const json d = json::parse(run_->out);
  EXPECT_EQ(d["plot_file"], plot_->string());
}

TEST(LapCli, TableAndCsvFormats) {
  // CSV: one table, the summary (the main one), or the trajectory with --table.
  auto r = pitwall("lap --track bahrain --step-m 10 --format csv --trajectory");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("quantity,value\n", 0), 0u) << r.out.substr(0, 200);
  EXPECT_NE(r.out.find("\nlap_time_s,"), std::string::npos);
  EXPECT_NE(r.out.find("\ndt_dmass_s_per_kg,"), std::string::npos);
  EXPECT_EQ(r.out.find("s_m,t_s,v_kph"), std::string::npos) << "one table only";
  r = pitwall("lap --track bahrain --step-m 10 --format csv --trajectory --table trajectory");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("s_m,t_s,v_kph,p_f_kw,p_e_kw", 0), 0u) << r.out.substr(0, 200);
  r = pitwall("lap --track bahrain --step-m 10");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* row :
       {"lap_time_s", "status", "iterations", "wall_time_s", "evaluation_time_s", "fuel_used_mj",
        "fuel_used_kg", "es_to_k_mj", "k_to_es_mj", "mgu_h_mj", "battery_delta_mj",
        "dt_dfuel_s_per_mj", "dt_dbattery_s_per_mj", "dt_dmass_s_per_kg", "fuel_residual_j"}) {
    EXPECT_NE(r.out.find(row), std::string::npos) << row;
  }
  EXPECT_NE(r.out.find("fuel allocation"), std::string::npos);  // the nominal-value note
}

}  // namespace
}  // namespace pitwall

namespace pitwall {
namespace {

// The free-fuel lap from the CLI: the table says the mode and the fuel burned; the JSON says
// "free", burns fuel, has no fuel price; as a compare lap it is faster than 80 MJ (left of the
// kink of Fig. 8 more fuel is faster, and the free lap is the fastest of all allocations).
TEST(LapCli, FreeFuelLapSaysItsModeAndIsTheFastest) {
  const auto table = pitwall("lap --track bahrain --step-m 10 --fuel-mj free");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("free (flow limit only)"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("fuel_used_mj"), std::string::npos) << table.out;

  const auto r =
      pitwall("lap --track bahrain --step-m 10 --fuel-mj 80 --compare-fuel-mj free --format json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_DOUBLE_EQ(d["parameters"]["fuel_mj"].get<double>(), 80.0);
  ASSERT_TRUE(d["sensitivities"]["dt_dfuel_s_per_mj"].is_number());
  const json& c = d["compare"];
  EXPECT_EQ(c["parameters"]["fuel_mj"], "free");
  EXPECT_EQ(c["parameters"]["sources"]["fuel_mj"], "requested");
  EXPECT_TRUE(c["sensitivities"]["dt_dfuel_s_per_mj"].is_null());
  EXPECT_GT(c["sensitivities"]["dt_dbattery_s_per_mj"].get<double>(), 0.0);
  EXPECT_GT(c["sensitivities"]["dt_dmass_s_per_kg"].get<double>(), 0.0);
  EXPECT_TRUE(c["diagnostics"]["fuel_residual_j"].is_null());
  EXPECT_GT(c["energy"]["fuel_mj"].get<double>(), 80.0);
  EXPECT_LT(c["delta_lap_time_s"].get<double>(), 0.0);
  bool noted = false;
  for (const auto& n : d["notes"])
    noted |= n.get<std::string>().find("fuel free") != std::string::npos;
  EXPECT_TRUE(noted) << d["notes"].dump();
}

}  // namespace
}  // namespace pitwall
