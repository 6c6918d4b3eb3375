// libFuzzer target: what the service does with a request before any solver runs. The first
// byte chooses a target (its value modulo kTargetCount), the rest is its input:
//   - kRequestChecks: the pre-routing checks (server/request_policy.hpp check_access, then
//     server/request_limits.hpp check_request; OPTIONS and 405 answers from the route table;
//     a refusal's answer), on an httplib::Request made of the bytes: "METHOD PATH [VERSION]" on
//     the first line, then "Name: value" header lines. The selector's next bit sets a token.
//   - every other target: a POST body, taken exactly as the server takes it (the body gate
//     check_json_body, then json_body), then the route's own parsing up to where it would hand
//     the request to a solver worker: the api/ reader of that request type, the references
//     resolution (server/references.hpp) and what the route checks itself.
// The only exceptions bad input may raise are engine::InputError (api/ readers) and HttpError
// (server/ checks), and both must make a 4xx problem document; anything else escaping, and
// every sanitizer report, is a bug the fuzzer reports. Stored files (grids, uploaded tracks)
// go to a temporary folder under $TMPDIR that is removed at exit.
//
// Seeds: tests/fuzz/seed_corpus.py writes them from openapi.yaml's request examples and data/;
// scripts/test-hardened.sh runs this target (docs/service.md "Fuzzing").
//
// Eigen first: httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include "api/car_fit_use_case.hpp"
#include "api/car_io.hpp"
#include "api/content_hash.hpp"
#include "api/json_fields.hpp"
#include "api/lap_use_case.hpp"
#include "api/map_build.hpp"
#include "api/map_grid.hpp"
#include "api/race_use_cases.hpp"
#include "api/service_requests.hpp"
#include "api/track_use_cases.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "engine/model/error.hpp"
#include "server/context.hpp"
#include "server/http_util.hpp"
#include "server/objects.hpp"
#include "server/problem.hpp"
#include "server/references.hpp"
#include "server/request_limits.hpp"
#include "server/request_policy.hpp"
#include "server/routes.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace pitwall;

// The order is the seed corpus's too (tests/fuzz/seed_corpus.py, TARGETS).
enum Target : unsigned {
  kRequestChecks,  // pre-routing checks of any request
  kLap,            // POST /v1/laps
  kPlan,           // POST /v1/plans
  kSweep,          // POST /v1/sweeps
  kMpcSession,     // POST /v1/mpc/sessions
  kMpcLap,         // POST /v1/mpc/sessions/{id}/laps
  kMap,            // POST /v1/maps
  kMapEval,        // POST /v1/maps/{id}/eval
  kBatch,          // POST /v1/batches
  kTrack,          // POST /v1/tracks
  kCar,            // POST /v1/cars (a car file)
  kRegulations,    // POST /v1/regulations (a regulations file)
  kCarFit,         // POST /v1/cars/fits
  kGrid,           // an inline map grid (POST /v1/maps "grid": {...}), a grid file
  kTargetCount
};

[[noreturn]] void bug(const std::string& what) {
  std::fprintf(stderr, "fuzz_requests: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// A server context on a temporary database and files folder; no worker process is ever
// started (nothing is submitted to its compute queue) and no job runs.
class Fixture {
 public:
  Fixture() {
    std::string dir = (fs::temp_directory_path() / "pitwall-fuzz-XXXXXX").string();
    if (::mkdtemp(dir.data()) == nullptr) bug("cannot make a temporary folder in " + dir);
    dir_ = dir;
    server::ServerConfig c;
    c.db_path = (dir_ / "fuzz.db").string();
    c.files_dir = (dir_ / "files").string();
    c.workers = 1;
    c.worker_argv = {"/nonexistent/pitwall", "worker"};
    c.response_cache_bytes = 0;
    c.cors_origins = {"https://dashboard.example"};
    ctx_ = std::make_unique<server::Context>(c);
    // Every route, as the server registers them: the route table the pre-routing answers
    // (OPTIONS, 405) read.
    http_ = std::make_unique<httplib::Server>();
    for (auto* group :
         {server::register_ops_routes, server::register_catalog_routes, server::register_lap_routes,
          server::register_map_routes, server::register_race_routes, server::register_mpc_routes,
          server::register_batch_routes, server::register_job_routes,
          server::register_car_fit_routes}) {
      group(*http_, *ctx_);
    }
  }
  ~Fixture() {
    http_.reset();
    ctx_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Fixture(const Fixture&) = delete;
  Fixture& operator=(const Fixture&) = delete;

  server::Context& ctx() { return *ctx_; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  std::unique_ptr<server::Context> ctx_;
  std::unique_ptr<httplib::Server> http_;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// What the client would get for a refusal: a 4xx problem document that can be sent.
void check_answer(const server::Problem& p) {
  if (p.status < 400 || p.status > 499) {
    bug("bad input answered with status " + std::to_string(p.status) + ": " + p.detail);
  }
  httplib::Response res;
  server::send_problem(res, p);
  if (res.body.empty()) bug("a problem document with no body");
}

// Runs one route's parsing; the documented refusals are answers, anything else escapes.
template <class F>
void refusals_are_answers(F&& parse) {
  try {
    parse();
  } catch (const server::HttpError& e) {
    check_answer(e.problem());
  } catch (const engine::InputError& e) {
    if (e.problems().empty()) bug("an InputError naming no problem");
    check_answer(server::problem_from_input_error(e));
  } catch (const std::exception& e) {
    bug(std::string("uncaught ") + typeid(e).name() + ": " + e.what());
  }
}

// The body as a route handler sees it (server/http_util.cpp add_route and json_body); nullopt
// when the gate refused it (its answer checked).
std::optional<json> body_of(const std::string& text) {
  const auto& limits = fixture().ctx().config.limits;
  if (!text.empty()) {
    if (auto p = server::check_json_body(text, limits)) {
      check_answer(*p);
      return std::nullopt;
    }
    // The gate and the parser must read the same bytes the same way: what the gate let
    // through parses (else its limits were checked on something the handler never sees).
    try {
      (void)json::parse(text);
    } catch (const json::exception& e) {
      bug(std::string("check_json_body accepted a body json::parse refuses: ") + e.what());
    }
  }
  std::optional<json> body;
  refusals_are_answers([&] {
    httplib::Request req;
    req.body = text;
    body = server::json_body(req);
  });
  return body;
}

// ---- The pre-routing checks (server/server.cpp's pre-routing handler).

void request_checks(const std::string& text, bool token) {
  httplib::Request req;
  std::size_t at = 0;
  bool first = true;
  while (at <= text.size()) {
    auto end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    at = end + 1;
    if (first) {  // METHOD PATH [VERSION]
      first = false;
      std::istringstream words(line);
      words >> req.method >> req.path >> req.version;
      if (req.path.empty()) req.path = "/";
      if (req.version.empty()) req.version = "HTTP/1.1";
      continue;
    }
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    auto value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    req.headers.emplace(line.substr(0, colon), value);
  }
  auto& ctx = fixture().ctx();
  auto config = ctx.config;
  if (token) config.token = "fuzz-token";
  httplib::Response res;
  std::optional<server::Problem> problem;
  try {
    // Host and Origin first, then the request limits (server/server.cpp's pre-routing handler).
    problem = server::check_access(req, res, ctx.access);
    if (!problem) problem = server::check_request(req, config);
    if (!problem) {
      if (req.method == "OPTIONS") {
        server::answer_options(req, res, ctx.access, ctx.routes);
      } else {
        // What the server answers when no route takes the method (its error handler).
        (void)server::answer_method_not_allowed(req, res, ctx.routes);
      }
      return;
    }
  } catch (const std::exception& e) {
    bug(std::string("the pre-routing checks threw ") + typeid(e).name() + ": " + e.what());
  }
  check_answer(*problem);
  server::send_problem(res, *problem);
  server::close_after_answer(req, res);
}

// ---- The routes' own parsing, in the order of their handlers (server/routes_*.cpp).

void on_lap(json body) {
  // server/routes_laps.cpp: samples and the time limit are the route's, the rest the reader's.
  if (body.contains("samples")) {
    const auto& s = body["samples"];
    if (!s.is_number_integer() || s.get<std::int64_t>() < 0 || s.get<std::int64_t>() > 100000) {
      server::fail(400, "invalid-field", "The request has invalid fields", "/samples");
    }
    body.erase("samples");
  }
  const bool qss = body.contains("method") && body["method"] == "qss";
  if (!qss && (!body.contains("time_limit_s") || body["time_limit_s"].is_null())) {
    body["time_limit_s"] = 30.0;
  }
  if (body.contains("time_limit_s") && !qss) {
    const auto& tl = body["time_limit_s"];
    if (!tl.is_number() || !(tl.get<double>() > 0.0 && tl.get<double>() <= 120.0)) {
      server::fail(400, "invalid-field", "The request has invalid fields", "/time_limit_s");
    }
  }
  auto resolved = body;
  server::resolve_references(fixture().ctx(), resolved);
  (void)api::lap_request_from_json(resolved, "request body");
  (void)server::inputs_hash_of("lap", body);
}

void on_plan_or_sweep(const json& body, bool plan) {
  auto resolved = body;
  server::resolve_references(fixture().ctx(), resolved);
  if (plan) {
    (void)api::plan_request_from_json(resolved, "request body");
  } else {
    (void)api::sweep_request_from_json(resolved, "request body");
  }
  (void)server::inputs_hash_of(plan ? "plan" : "sweep", body);
}

void on_mpc_session(const json& definition) {
  if (definition.contains("post_evaluate") && definition["post_evaluate"] == true) {
    server::fail(400, "invalid-field", "The request has invalid fields", "post_evaluate");
  }
  auto resolved = definition;
  server::resolve_references(fixture().ctx(), resolved);
  (void)api::plan_request_from_json(resolved, "request body");
  (void)server::inputs_hash_of("mpc_session", definition);
}

// One lap's measurement against a session whose race has pit stops (its definition passed
// mpc_session's checks), read as the route and the worker read it (api/worker_protocol.hpp's
// mpc_lap).
void on_mpc_lap(const json& measurement) {
  static const json definition = {{"track", "bahrain"}, {"laps", 57}, {"pit_laps", {10, 35}}};
  (void)api::mpc_lap_request_from_json(definition, measurement, "request body");
  (void)measurement.value("lap", 0);  // the stored lap's number
}

void on_map(const json& body) {
  auto resolved = body;
  server::resolve_references(fixture().ctx(), resolved);
  const auto inputs = api::map_inputs_from_json(resolved, "request body");
  (void)api::resolve_map_inputs(inputs).id;
}

void on_map_eval(const json& body) {
  (void)api::map_eval_request_from_json(body, "request body");
}

// server/routes_batches.cpp: every item validated before the batch is stored.
void on_batch(const json& body) {
  const auto items = body.value("items", json());
  if (!items.is_array() || items.empty() || items.size() > 100 || body.size() != 1) {
    server::fail(400, "invalid-field", "The request has invalid fields", "items");
  }
  std::vector<engine::FieldProblem> problems;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto at = "request body: items/" + std::to_string(i);
    const auto& item = items[i];
    const auto* kind_member = item.is_object() && item.contains("kind") ? &item["kind"] : nullptr;
    const std::string kind =
        kind_member && kind_member->is_string() ? kind_member->get<std::string>() : "";
    if (!item.is_object() || (kind != "plan" && kind != "sweep") || !item.contains("request") ||
        item.size() != 2) {
      problems.push_back({at, "must be {kind, request}", "kind plan | sweep"});
      continue;
    }
    auto resolved = item["request"];
    try {
      server::resolve_references(fixture().ctx(), resolved,
                                 "/items/" + std::to_string(i) + "/request");
      if (kind == "plan") {
        (void)api::plan_request_from_json(resolved, at + "/request");
      } else {
        (void)api::sweep_request_from_json(resolved, at + "/request");
      }
    } catch (const engine::InputError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  if (!problems.empty()) throw engine::InputError(problems);
  (void)server::inputs_hash_of("batch", body);
}

// server/routes_catalog.cpp: the members, then the file as it is stored, read as a track.
void on_track(const json& body) {
  std::vector<engine::FieldProblem> problems;
  api::JsonFields top(&body, "request body", "", problems);
  (void)top.text("name");
  const auto csv = top.optional_text("csv");
  const json* segments = top.member("segments");
  top.finish();
  if (csv.has_value() == (segments != nullptr)) top.problem("csv", "one of", "csv | segments");
  if (segments != nullptr && !segments->is_object()) top.problem("segments", "object", "");
  if (!problems.empty()) throw engine::InputError(problems);
  const auto file = fixture().dir() / (csv ? "track.csv" : "track.json");
  std::ofstream(file, std::ios::binary) << (csv ? *csv : segments->dump(1) + "\n");
  (void)api::show_track({file.string(), 5.0});
}

// The answer carries the canonical document (server/routes_catalog.cpp), which must read back
// as the same values: to_json then from_json is the identity (api/car_io.hpp).
template <class Read>
void round_trip(const json& body, Read read, const char* what) {
  const json canonical = api::to_json(read(body, "request body"));
  if (api::to_json(read(canonical, "canonical")) != canonical) {
    bug(std::string("a ") + what + " does not read back as itself: " + canonical.dump());
  }
}

void on_car(const json& body) {
  round_trip(body, api::car_from_json, "car");
}

void on_regulations(const json& body) {
  round_trip(body, api::regulations_from_json, "regulation set");
}

void on_car_fit(const json& body) {
  api::check_car_fit_request(api::car_fit_request_from_json(body, "request body", false), true);
  (void)server::inputs_hash_of("car_fit", body);
}

void on_grid(const json& body) {
  (void)api::grid_from_json(body, "request body: grid");
  (void)api::content_hash(body);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned selector = data[0];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto target = static_cast<Target>(selector % kTargetCount);
  if (target == kRequestChecks) {
    request_checks(text, (selector / kTargetCount) % 2 == 1);
    return 0;
  }
  const auto body = body_of(text);
  if (!body) return 0;
  refusals_are_answers([&] {
    switch (target) {
      case kLap:
        on_lap(*body);
        break;
      case kPlan:
        on_plan_or_sweep(*body, true);
        break;
      case kSweep:
        on_plan_or_sweep(*body, false);
        break;
      case kMpcSession:
        on_mpc_session(*body);
        break;
      case kMpcLap:
        on_mpc_lap(*body);
        break;
      case kMap:
        on_map(*body);
        break;
      case kMapEval:
        on_map_eval(*body);
        break;
      case kBatch:
        on_batch(*body);
        break;
      case kTrack:
        on_track(*body);
        break;
      case kCar:
        on_car(*body);
        break;
      case kRegulations:
        on_regulations(*body);
        break;
      case kCarFit:
        on_car_fit(*body);
        break;
      case kGrid:
        on_grid(*body);
        break;
      case kRequestChecks:
      case kTargetCount:
        break;
    }
  });
  return 0;
}
