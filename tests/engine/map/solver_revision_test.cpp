// The lap solver revision in map provenance (docs/maps.md, "Shipped maps and staleness"): computed
// from the sources, recorded by the build database when a build starts, copied into the fitted
// map's provenance.solver, kept out of the map id, and reported by `map show` against this
// build's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "engine/map/synthetic.hpp"
#include "engine/revision/lap_solver_revision.hpp"
#include "storage/map_build_store.hpp"
#include "tests/engine/map/scratch_dir.hpp"
#include "tests/engine/map/synthetic_build.hpp"

namespace pitwall {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

api::MapInputs bahrain() {
  api::MapInputs in;
  in.track = "bahrain";
  return in;
}

TEST(SolverRevision, IsTheSha256OfTheSources) {
  const std::string r(engine::lap_solver_revision());
  ASSERT_EQ(r.size(), 7u + 64u) << r;
  EXPECT_EQ(r.substr(0, 7), "sha256:");
  for (const char c : r.substr(7)) EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(c))) << r;
}

TEST(SolverRevision, IsRecordedBesideTheInputsNotInTheMapId) {
  map_test::scratch_dir();
  const auto in = api::resolve_map_inputs(bahrain());
  EXPECT_EQ(in.solver_revision, engine::lap_solver_revision());
  EXPECT_FALSE(in.inputs.contains("solver_revision"));
  const auto record = api::build_record(in);
  EXPECT_EQ(record.at("solver_revision"), in.solver_revision);
  // Beside the revision, the request that named the inputs (api/map_build.hpp, build_record).
  EXPECT_EQ(record.at("request").at("track"), "bahrain");
  auto without = record;
  without.erase("solver_revision");
  without.erase("request");
  EXPECT_EQ(without, in.inputs);
  EXPECT_EQ(api::recorded_solver_revision(record.dump()), in.solver_revision);
  // Databases written before revisions were recorded, and the empty record some tests write.
  EXPECT_EQ(api::recorded_solver_revision(in.inputs.dump()), api::kUnrecordedSolverRevision);
  EXPECT_EQ(api::recorded_solver_revision(""), api::kUnrecordedSolverRevision);
}

// A build started by this binary, fitted: the map names this build's revision, and `map show`
// reports it as this build's; the same map with another revision is reported as such, no error.
TEST(SolverRevision, AFittedMapNamesTheBuildsRevisionAndMapShowComparesIt) {
  const auto dir = map_test::scratch_dir() / "fit";
  fs::create_directories(dir);
  std::ofstream(dir / "grid.json") << R"({"name": "revision",
    "nominal": {"fuel_mj": [60, 66, 72, 76, 80, 82, 84, 86, 88, 90, 92, 94, 97, 100],
                "battery_delta_mj": [-2, 0, 2], "mass_kg": [752, 807, 862]},
    "battery": {"fuel_mj": [83.83], "battery_delta_mj": [-2, 0, 2], "mass_kg": [807],
                "battery_init_mj": [0, 1, 2, 3, 4]}})";
  auto inputs = bahrain();
  inputs.grid = (dir / "grid.json").string();
  const auto in = api::resolve_map_inputs(inputs);
  map_test::store_synthetic_points(in, (dir / "build.db").string(), api::build_record(in).dump());
  api::MapFitRequest fit;
  fit.inputs = inputs;
  fit.db_path = (dir / "build.db").string();
  fit.out_dir = (dir / "maps").string();
  fit.name = "revision";
  api::fit_map(fit);
  auto m = api::resolve_map((dir / "maps" / "revision.json").string(), "map");
  EXPECT_EQ(m.id, in.id);
  EXPECT_EQ(m.document.provenance.at("solver"), engine::lap_solver_revision());
  const auto same = api::show_map(m);
  EXPECT_EQ(same.document.at("solver_revision"),
            (json{{"map", engine::lap_solver_revision()},
                  {"this_build", engine::lap_solver_revision()},
                  {"same", true}}));
  EXPECT_TRUE(same.notes.empty());

  m.document.provenance["solver"] = "lap-nlp-1";
  const auto other = api::show_map(m);
  EXPECT_EQ(other.document.at("solver_revision").at("map"), "lap-nlp-1");
  EXPECT_FALSE(other.document.at("solver_revision").at("same").get<bool>());
  const auto& rows = other.tables.at(0).rows;
  bool found = false;
  for (const auto& row : rows) {
    if (row.at(0) == "solver") {
      found = true;
      EXPECT_EQ(row.at(1).get<std::string>(),
                "built by solver revision lap-nlp-1 (this build: " +
                    std::string(engine::lap_solver_revision()).substr(0, 7 + 16) + ")");
    }
  }
  EXPECT_TRUE(found);
  ASSERT_EQ(other.notes.size(), 1u);
  EXPECT_NE(other.notes[0].find("not an error"), std::string::npos) << other.notes[0];
}

}  // namespace
}  // namespace pitwall
