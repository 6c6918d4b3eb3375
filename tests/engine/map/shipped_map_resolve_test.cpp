// The shipped maps' lap times against the lap solver of this build: for each map of data/maps,
// a fixed sample of its stored points is solved again exactly as `pitwall map build` solved it
// (the map's own resolved inputs: track, car, rules, variant, the build's LapOptions; the same
// worker chain task with the build's ChainPolicy), and every lap time must match the stored one.
// tests/engine/map/shipped_map_test.cpp checks that a map is consistent with its own points; this
// checks that the points are still what the solver answers. A change of the lap problem's
// physics or of where the solver converges that moves a sampled lap time by more than
// kLapTimeTolS fails here: the shipped maps are then stale and are rebuilt (docs/maps.md,
// "Shipped maps and staleness"). The points file stores lap times only (no sensitivities), so
// lap times, and which points were solved, are what is compared.
//
// Warm starts: a build solves each chain (a line along ΔE_f, or along E_b,init in the
// battery-limit set) in order, each point from the last converged one, and on the rising
// branch of Fig. 8 that start decides which local minimum a solve lands in: the default map's
// 88 MJ point of the line ΔE_b = 0, 810 kg, solved after only its predecessor (solved cold),
// lands 0.045 s slower than stored, in another minimum. So a sample is a run of a chain from its
// first point to a chosen one, as the build ran it, and every point of the run is compared: runs
// are chosen short (lines whose kink comes early), and they cover a chain's cold first point,
// points below the kink, the rising branch right of it, and battery-limit points with bounds
// binding and with bounds inactive (answered by the line's nominal lap).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "api/lap_json.hpp"
#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "api/rising_branch_stop.hpp"
#include "api/worker_protocol.hpp"
#include "engine/map/map_point.hpp"
#include "tests/engine/map/scratch_dir.hpp"

namespace pitwall {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Lap time, absolute. A run here repeats the build's computation, and where it was measured it
// reproduced every stored lap time to the last bit. Elsewhere another
// compiler, BLAS or LAPACK may round differently, and a solve stops anywhere within Ipopt's
// tol = 1e-6 (scaled KKT error, the build's LapOptions) of the optimum, i.e. within about
// 1e-6 s of the lap time. 1e-4 s leaves two orders of magnitude for that and lies far below what
// a change of the physics moves: 1 % more drag on the default car moves every sampled lap time,
// by 0.06-0.26 s below the kink and by 0.006-0.11 s on the rising branch, where the kink moves
// with it (docs/maps.md, "Shipped maps and staleness").
constexpr double kLapTimeTolS = 1e-4;

// A run of one chain from its first point to the point given by its coordinates (MJ, kg).
struct Sample {
  const char* why;
  bool battery_bounds = false;
  double fuel_mj = 0.0;
  double battery_delta_mj = 0.0;
  double mass_kg = 0.0;
  double battery_init_mj = 2.0;  // the nominal set's E_b,init (MapGrid::nominal_battery_init_j)
};

struct ShippedMap {
  const char* variant;
  std::vector<Sample> samples;
  const char* car = "f1-2021";
  const char* regulations = "f1-2014-2021";
};

// The sample, per map. The default grid's nominal lines run 58-100 MJ in 26 points, the pit
// grid's 60-98 MJ in 11 (data/grids); the kink of Fig. 8 is at 79-81 MJ on the default car's
// lightest, most deploying line, at 82-84 MJ (in-lap) and 78 MJ (out-lap) on the lines below.
const ShippedMap kDefault{
    "nominal",
    {{"58-82 MJ, deploying, light: below the kink, the kink and the rising branch right of it",
      false, 82, -4, 752},
     {"a chain's first point, charging, heavy", false, 58, 2, 862},
     {"battery bounds (40)-(41) binding, 100 % of the race's nominal fuel", true, 83.83, 0, 807, 0},
     {"battery bounds inactive: answered by the line's nominal lap", true, 83.83, -3, 807, 3}}};
const ShippedMap kInLap{
    "in-lap",
    {{"60-86 MJ: below the kink, the kink and the rising branch right of it", false, 86, 0, 790},
     {"a chain's first point, deploying, light", false, 60, -4, 752},
     {"battery bounds (40)-(41) binding", true, 78, 0, 807, 0}}};
const ShippedMap kOutLap{
    "out-lap",
    {{"60-82 MJ, charging, heavy: below the kink and the rising branch right of it", false, 82, 2,
      862},
     {"a chain's first point, deploying, light", false, 60, -4, 752},
     {"battery bounds (40)-(41) binding", true, 78, 0, 807, 0}}};

// The 2026 map's grid (data/grids/f1-2026.json) runs 36-76 MJ; its lines' kinks lie near the
// fuel-free burn, 68-69 MJ, too far up a chain to sample cheaply, so it samples a chain's cold
// start and the upper battery bound binding (a store filling towards full, ΔE_b = +3 MJ).
const ShippedMap kDefault2026{
    "nominal",
    {{"a chain's first points, charging fully, heavy", false, 40, 4, 843},
     {"battery bound (41) binding: +3 MJ from 0-0.5 MJ at 62 MJ", true, 62, 3, 805, 0.5}},
    "f1-2026",
    "f1-2026"};
// The 2026 overtake map (variant overtake, the same grid): a chain's cold start.
const ShippedMap kOvertake2026{
    "overtake",
    {{"a chain's first points, deploying fully, heavy: the Overtake curve", false, 38, -4, 843}},
    "f1-2026",
    "f1-2026"};

bool same_point(const api::GridPoint& g, const Sample& s) {
  return g.battery_bounds == s.battery_bounds && std::abs(g.fuel_j - s.fuel_mj * 1e6) < 1.0 &&
         std::abs(g.battery_delta_j - s.battery_delta_mj * 1e6) < 1.0 &&
         std::abs(g.mass_kg - s.mass_kg) < 1e-9 &&
         (!s.battery_bounds || std::abs(g.battery_init_j - s.battery_init_mj * 1e6) < 1.0);
}

bool same_point(const engine::MapPoint& p, const api::GridPoint& g) {
  return p.nominal == !g.battery_bounds && p.fuel_j == g.fuel_j &&
         p.battery_delta_j == g.battery_delta_j && p.mass_kg == g.mass_kg &&
         p.battery_init_j == g.battery_init_j;
}

std::string describe(const Sample& s) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s (%s, %.2f MJ, %+.1f MJ, %.0f kg, E_b,init %.2f MJ)", s.why,
                s.battery_bounds ? "battery" : "nominal", s.fuel_mj, s.battery_delta_mj, s.mass_kg,
                s.battery_init_mj);
  return buf;
}

// One point's answer in a run.
struct Answer {
  std::size_t point = 0;  // index into MapGrid::points
  std::string status;
  std::optional<double> lap_time_s;
};

// Runs the chain through grid point `target` from its first point as build_map_points does: the
// chain without its inadmissible points (stored without a solve), the same task and policy.
// Returns every point's answer; an error of the task or a missing chain fails the test.
std::vector<Answer> run_as_built(const api::ResolvedMapInputs& in, std::size_t target) {
  std::vector<std::size_t> run;
  for (const auto& c : in.grid.chains) {
    run.clear();
    for (const auto i : c.points) {
      if (api::inadmissible_battery_point(in.grid.points[i], in.setup.rules.battery_window_j))
        continue;
      run.push_back(i);
      if (i == target) break;
    }
    if (!run.empty() && run.back() == target) break;
  }
  if (run.empty() || run.back() != target) {
    ADD_FAILURE() << "point " << target << " is in no chain of grid " << in.grid.name;
    return {};
  }
  std::vector<api::GridPoint> points;
  for (const auto i : run) points.push_back(in.grid.points[i]);
  // The build's policy (api/map_build.cpp).
  const auto task = api::lap_chain_task(
      api::lap_setup_to_json(in.setup), in.options, points,
      {.nominal_answers_inactive_bounds = true, .stop_after_rising_failure = true});
  std::ostringstream out;
  api::handle_worker_task(task.dump(), out);
  std::istringstream lines(out.str());
  std::vector<Answer> answers;
  for (std::string line; std::getline(lines, line);) {
    const auto msg = json::parse(line);
    if (msg.at("type") == "error") {
      ADD_FAILURE() << "the chain task failed: " << msg.value("message", "");
      return {};
    }
    if (msg.at("type") != "point") continue;
    Answer a;
    a.point = run.at(answers.size());
    a.status = msg.at("status").get<std::string>();
    if (!msg.at("lap_time_s").is_null()) a.lap_time_s = msg.at("lap_time_s").get<double>();
    answers.push_back(a);
  }
  EXPECT_EQ(answers.size(), run.size()) << "the worker answered fewer points than it was given";
  return answers;
}

// The stored point's status as the points file has it: 1 answered, "bound" a far-rising lower
// bound, 0 not answered (api/map_use_cases.cpp).
const char* stored_kind(const engine::MapPoint& p) {
  return p.lower_bound ? "bound" : (p.ok ? "solved" : "not answered");
}
const char* answer_kind(const Answer& a) {
  if (!api::is_answered(a.status) || !a.lap_time_s) return "not answered";
  return a.status == api::kFarRisingBoundStatus ? "bound" : "solved";
}

void expect_points_reproduce(const ShippedMap& shipped) {
  map_test::scratch_dir();
  api::MapInputs inputs;
  inputs.track = "bahrain";
  inputs.variant = shipped.variant;
  inputs.car = shipped.car;
  inputs.regulations = shipped.regulations;
  api::StoredMap map;
  try {
    map = api::map_for_inputs(inputs);
  } catch (const engine::InputError& e) {
    FAIL() << "no shipped map for variant " << shipped.variant << ": " << e.what();
  }
  const auto in = api::resolve_map_inputs(inputs);
  const auto points = api::read_map_points(map);
  std::printf("%s: built by solver revision %s, this build %s\n", map.path.c_str(),
              map.document.provenance.value("solver", "?").c_str(), in.solver_revision.c_str());
  // Every run is checked, so that a stale map shows all its mismatches at once.
  for (const auto& sample : shipped.samples) {
    SCOPED_TRACE(describe(sample));
    std::optional<std::size_t> target;
    for (std::size_t i = 0; i < in.grid.points.size(); ++i) {
      if (same_point(in.grid.points[i], sample)) target = i;
    }
    if (!target) {
      ADD_FAILURE() << "not a point of grid " << in.grid.name;
      continue;
    }
    std::printf("  %s\n", sample.why);
    for (const auto& a : run_as_built(in, *target)) {
      const auto& g = in.grid.points[a.point];
      const engine::MapPoint* stored = nullptr;
      for (const auto& p : points) {
        if (same_point(p, g)) stored = &p;
      }
      char where[160];
      std::snprintf(where, sizeof where, "%s %.2f MJ, %+.1f MJ, %.0f kg, E_b,init %.3f MJ",
                    g.battery_bounds ? "battery" : "nominal", g.fuel_j / 1e6,
                    g.battery_delta_j / 1e6, g.mass_kg, g.battery_init_j / 1e6);
      if (stored == nullptr) {
        ADD_FAILURE() << where << ": not in " << map.path;
        continue;
      }
      const std::string was = stored_kind(*stored), now = answer_kind(a);
      const double diff = a.lap_time_s ? *a.lap_time_s - stored->lap_time_s : 0.0;
      std::printf("    %-58s stored %-12s %.9f s, now %-12s %+.2e s\n", where, was.c_str(),
                  stored->lap_time_s, now.c_str(), diff);
      EXPECT_EQ(now, was) << where << ": status now " << a.status;
      if (was != "not answered" && now == was) {
        EXPECT_LE(std::abs(diff), kLapTimeTolS) << where << ": stored " << stored->lap_time_s
                                                << " s, solved now " << *a.lap_time_s << " s";
      }
    }
  }
}

TEST(ShippedMapResolve, BahrainDefaultPointsAreWhatTheSolverAnswers) {
  expect_points_reproduce(kDefault);
}

TEST(ShippedMapResolve, BahrainInLapPointsAreWhatTheSolverAnswers) {
  expect_points_reproduce(kInLap);
}

TEST(ShippedMapResolve, BahrainOutLapPointsAreWhatTheSolverAnswers) {
  expect_points_reproduce(kOutLap);
}

TEST(ShippedMapResolve, Bahrain2026PointsAreWhatTheSolverAnswers) {
  expect_points_reproduce(kDefault2026);
}

TEST(ShippedMapResolve, Bahrain2026OvertakePointsAreWhatTheSolverAnswers) {
  expect_points_reproduce(kOvertake2026);
}

}  // namespace
}  // namespace pitwall
