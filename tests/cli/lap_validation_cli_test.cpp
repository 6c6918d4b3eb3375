// `pitwall validate lap` (api/lap_validation*, cli/cmd_validate): the criteria of the checks,
// the page's template renderer, docs/validation.md against the current definitions (its
// recorded hash), and the --quick run: every check on the quick scenarios, none of which may
// fail where the published page passes, and the page it renders.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_validation_doc.hpp"
#include "api/lap_validation_spec.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/text.hpp"

namespace pitwall {
namespace {

using testing::read_file;

namespace fs = std::filesystem;
namespace lv = api::lap_validation;
using nlohmann::json;
using testing::run_cli;

const fs::path kPage = fs::path(PITWALL_SOURCE_DIR) / "docs" / "validation.md";

// The cells of a markdown table row ("| a | b\|c |"), '\|' unescaped.
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '\\' && i + 1 < row.size() && row[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (row[i] == '|') {
      out.push_back(cell.substr(1, cell.size() >= 2 ? cell.size() - 2 : 0));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return out;
}

// The page's summary of checks: "section / check" -> result.
std::map<std::string, std::string> page_results(const std::string& page) {
  std::map<std::string, std::string> out;
  std::istringstream in(page.substr(page.find("## Summary of checks")));
  std::string line;
  bool table = false;
  while (std::getline(in, line)) {
    if (line.rfind("|", 0) != 0) {
      if (table) break;
      continue;
    }
    table = true;
    const auto c = cells(line);
    if (c.size() != 5 || c[0] == "section" || c[0] == "---") continue;
    out[c[0] + " / " + c[1]] = c[4];
  }
  return out;
}

lv::Results no_results() {
  return {};
}

lv::Check check_of(lv::Criterion crit, lv::Measured m) {
  lv::Check c;
  c.id = "test";
  c.section = "test";
  c.name = "test";
  c.criterion = crit;
  c.measure = [m](const lv::Results&) { return m; };
  return c;
}

lv::Measured measured(double v, std::optional<double> ref = {}, bool valid = true) {
  lv::Measured m;
  m.value = v;
  m.reference = ref;
  m.valid = valid;
  return m;
}

bool passes(lv::Criterion crit, lv::Measured m) {
  const lv::Results r = no_results();
  return lv::evaluate(check_of(crit, m), r).pass;
}

TEST(LapValidationChecks, CriteriaCompareAsDefined) {
  using lv::Op;
  EXPECT_TRUE(passes({Op::kAbove, 0.1}, measured(0.2)));
  EXPECT_FALSE(passes({Op::kAbove, 0.1}, measured(0.1)));
  EXPECT_TRUE(passes({Op::kBetween, 92.0, 97.5}, measured(97.5)));
  EXPECT_FALSE(passes({Op::kBetween, 92.0, 97.5}, measured(91.9)));
  // kNear is strict, kNearOrOn is not: a Fig. 8 kink exactly 5 points from the paper's agrees.
  EXPECT_FALSE(passes({Op::kNear, 105.0, 0.0, 5.0}, measured(100.0)));
  EXPECT_TRUE(passes({Op::kNearOrOn, 105.0, 0.0, 5.0}, measured(100.0)));
  // Relative to a measured reference (a finite difference), with a floor.
  const lv::Criterion fd{Op::kNearOrOn, 0.0, 0.0, 0.1, 1e-4, true, true};
  EXPECT_TRUE(passes(fd, measured(1.1, 1.0)));
  EXPECT_FALSE(passes(fd, measured(1.2, 1.0)));
  EXPECT_TRUE(passes(fd, measured(1e-4, 0.0)));
  EXPECT_FALSE(passes(fd, measured(1.0)));  // no reference measured: NaN fails
  // A failed solve fails the check whatever the number.
  EXPECT_FALSE(passes({Op::kAbove, 0.0}, measured(1.0, {}, false)));
  EXPECT_FALSE(passes({Op::kAbove, 0.0}, measured(std::nan(""))));
}

TEST(LapValidationChecks, DefinitionsAreConsistent) {
  std::set<std::string> scenario_ids, check_ids;
  for (const auto& s : lv::scenarios()) EXPECT_TRUE(scenario_ids.insert(s.id).second) << s.id;
  for (const auto& c : lv::checks()) {
    EXPECT_TRUE(check_ids.insert(c.id).second) << c.id;
    EXPECT_FALSE(c.why.empty()) << c.id;
    EXPECT_TRUE(c.measure) << c.id;
    for (const auto& n : c.needs) EXPECT_TRUE(scenario_ids.count(n)) << c.id << " needs " << n;
  }
}

TEST(LapValidationPage, TemplatePlaceholders) {
  EXPECT_EQ(lv::render("a {{x}} b {{{y}}}", {{"x", "1"}, {"y", "2"}}), "a 1 b {2}");
  EXPECT_THROW(lv::render("{{missing}}", {}), std::logic_error);
}

// docs/validation.md must be the output of the current scenarios, checks and template: editing
// any of them without regenerating the page (`pitwall validate lap`, several minutes) fails here.
TEST(LapValidationPage, PublishedPageRecordsTheCurrentDefinitions) {
  const std::string page = read_file(kPage);
  ASSERT_FALSE(page.empty()) << kPage;
  EXPECT_EQ(lv::recorded_hash(page), lv::definitions_hash())
      << "docs/validation.md was written from other scenarios, checks or template: regenerate "
         "it with `pitwall validate lap`";
  // The published page is the full run: every check is on it.
  const auto results = page_results(page);
  for (const auto& c : lv::checks()) {
    EXPECT_TRUE(results.count(c.section + " / " + c.name)) << c.id << " is not on the page";
  }
}

// The CI form of the page: the quick scenarios (about 25 solves at 5 m) and every check on them.
// A property check may fail only where the published page shows it failing too, and outside
// Fig. 8 (whose quick sweep is shorter than the page's) every result must be the page's: a
// change of the solver that moves a result makes the page stale.
TEST(LapValidationQuick, ChecksAgreeWithThePublishedPage) {
  const fs::path dir = fs::temp_directory_path() / ("validate-lap-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r =
      run_cli("validate lap --quick --quiet --format json --out " +
                  (dir / "validation.md").string() + " --img-dir " + (dir / "img").string(),
              testing::Stderr::kSeparate);
  const json doc = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(doc.is_discarded()) << r.out;
  EXPECT_TRUE(doc.at("quick").get<bool>());
  EXPECT_EQ(doc.at("definitions_hash"), lv::definitions_hash());
  const auto published = page_results(read_file(kPage));
  bool failed = false;
  std::size_t n = 0;
  for (const auto& c : doc.at("checks")) {
    ++n;
    const std::string key =
        c.at("section").get<std::string>() + " / " + c.at("check").get<std::string>();
    SCOPED_TRACE(key + ": " + c.at("value").get<std::string>());
    const bool informational = c.at("informational").get<bool>();
    const bool pass = c.at("pass").get<bool>();
    const std::string result =
        informational ? (pass ? "agrees" : "differs") : (pass ? "pass" : "**FAIL**");
    failed = failed || (!informational && !pass);
    ASSERT_TRUE(published.count(key));
    if (!informational && !pass) {
      EXPECT_EQ(published.at(key), "**FAIL**");
    }
    if (c.at("section") != "fig8") {
      EXPECT_EQ(published.at(key), result);
    }
  }
  EXPECT_EQ(n, lv::checks().size());  // the quick scenarios serve every check
  EXPECT_EQ(r.code, failed ? 1 : 0);
  // The page it renders: the same template, every placeholder filled, the figures written.
  const std::string page = read_file(dir / "validation.md");
  EXPECT_EQ(lv::recorded_hash(page), lv::definitions_hash());
  EXPECT_EQ(page.find("{{"), std::string::npos);
  EXPECT_NE(page.find("--quick run"), std::string::npos);
  for (const char* svg :
       {"validation-bahrain-nominal.svg", "validation-spa-nominal.svg", "validation-fig5.svg",
        "validation-fig6.svg", "validation-fig8.svg", "validation-qss.svg"}) {
    EXPECT_TRUE(fs::exists(dir / "img" / svg)) << svg;
    EXPECT_NE(page.find(std::string("(img/") + svg + ")"), std::string::npos) << svg;
  }
  fs::remove_all(dir);
}

TEST(LapValidationQuick, BadStepsAreNamedBeforeAnySolve) {
  const auto r = run_cli("validate lap --quick --step-m 5 --fine-step-m 5");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--fine-step-m"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pitwall
