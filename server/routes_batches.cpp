// Batches: many plan or sweep requests in one call (at most 100), computed by one batch job;
// each item's state and result are retrievable on their own.
#include "api/race_use_cases.hpp"
#include "server/http_util.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

constexpr std::size_t kBatchItemsMax = 100;

json item_json(const storage::ChildRecord& c) {
  const std::string plural = c.kind == "plan" ? "plans" : "sweeps";
  return {{"n", c.n},
          {"kind", c.kind},
          {"state", c.state},
          {"result_url", c.object_id.empty() ? json() : json("/v1/" + plural + "/" + c.object_id)},
          {"error", json::parse(c.error_json)}};
}

}  // namespace

void register_batch_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/batches", "/v1/batches",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        const auto items = body.value("items", json());
        if (!items.is_array() || items.empty() || items.size() > kBatchItemsMax ||
            body.size() != 1) {
          Problem p = make_problem(400, "invalid-field", "The request has invalid fields",
                                   "items must be an array of 1..100 {kind, request} objects");
          p.errors = json::array({{{"path", "/items"},
                                   {"field", "request body: items"},
                                   {"message", "must be an array of {kind, request}"},
                                   {"limit", "1..100 items"}}});
          throw HttpError(p);
        }
        // Every item is validated now, so a batch never fails on a malformed item later.
        json resolved_items = json::array();
        std::vector<engine::FieldProblem> problems;
        for (std::size_t i = 0; i < items.size(); ++i) {
          const auto at = "request body: items/" + std::to_string(i);
          const auto& item = items[i];
          // value() would throw type_error on a kind that is not a string: checked first.
          const auto* kind_member =
              item.is_object() && item.contains("kind") ? &item["kind"] : nullptr;
          const std::string kind =
              kind_member && kind_member->is_string() ? kind_member->get<std::string>() : "";
          if (!item.is_object() || (kind != "plan" && kind != "sweep") ||
              !item.contains("request") || item.size() != 2) {
            problems.push_back({at, "must be {\"kind\": \"plan\" | \"sweep\", \"request\": {...}}",
                                "kind plan | sweep"});
            continue;
          }
          auto resolved = item["request"];
          try {
            resolve_references(ctx, resolved, "/items/" + std::to_string(i) + "/request");
            if (kind == "plan") {
              if (api::plan_request_from_json(resolved, at + "/request").post_evaluation.enabled) {
                problems.push_back(
                    {at + "/request/post_evaluate", "is not available in batches", "false"});
              }
            } else {
              api::sweep_request_from_json(resolved, at + "/request");
            }
          } catch (const engine::InputError& e) {
            problems.insert(problems.end(), e.problems().begin(), e.problems().end());
          }
          resolved_items.push_back({{"kind", kind}, {"request", resolved}});
        }
        if (!problems.empty()) throw engine::InputError(problems);
        const auto hash = inputs_hash_of("batch", body);
        const auto stored = ctx.store.find_object_by_hash("batch", hash);
        if (stored) {
          const auto r = json::parse(stored->result_json);
          const auto job = ctx.store.find_job(r.value("job_id", ""));
          // A batch whose job was cancelled or failed runs again when it is asked for again
          // (as a map build does); its finished plans and sweeps are found by their inputs.
          if (!job || (job->state != "cancelled" && job->state != "failed")) {
            send_json(res, 200,
                      {{"batch_id", stored->id},
                       {"url", "/v1/batches/" + stored->id},
                       {"job", job ? job_json(*job) : json()}});
            return;
          }
        }
        for (std::size_t i = 0; i < resolved_items.size(); ++i) {
          storage::ChildRecord c;
          c.parent_id = hash;
          c.n = static_cast<std::int64_t>(i);
          c.kind = resolved_items[i]["kind"];
          c.state = "queued";
          c.request_json = resolved_items[i]["request"].dump();
          ctx.store.put_child("batch_items", c);
        }
        const auto job_id = ctx.jobs->create("batch", hash, {{"items", resolved_items}});
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = "batch";
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json = json{{"job_id", job_id}, {"items", items.size()}}.dump();
        if (stored) {
          ctx.store.update_object("batch", hash, stored->status, o.result_json);
        } else {
          ctx.store.insert_object(o);
        }
        res.set_header("Location", "/v1/batches/" + hash);
        send_json(res, 202,
                  {{"batch_id", hash},
                   {"url", "/v1/batches/" + hash},
                   {"job", job_json(*ctx.store.find_job(job_id))}});
      },
      Creates::kYes);
  add_route(http, ctx, Method::kDelete, "/v1/batches/([0-9a-f]{1,64})", "/v1/batches/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, "batch", req.matches[1], "batch");
            });
  add_route(http, ctx, Method::kGet, "/v1/batches/([0-9a-f]{1,64})", "/v1/batches/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("batch", id);
              if (!o) not_found("batch", id);
              auto doc = object_json(*o);
              const auto job = ctx.store.find_job(doc["result"].value("job_id", ""));
              json items = json::array();
              for (const auto& c : ctx.store.children("batch_items", id))
                items.push_back(item_json(c));
              doc["job"] = job ? job_json(*job) : json();
              doc["items"] = items;
              send_json(res, 200, doc);
            });
  add_route(http, ctx, Method::kGet, "/v1/batches/([0-9a-f]{1,64})/items/([0-9]{1,4})",
            "/v1/batches/{id}/items/{n}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              const auto n = std::stoll(req.matches[2]);
              if (!ctx.store.find_object("batch", id)) not_found("batch", id);
              for (const auto& c : ctx.store.children("batch_items", id)) {
                if (c.n != n) continue;
                auto doc = item_json(c);
                if (!c.object_id.empty()) {
                  if (auto o = ctx.store.find_object(c.kind, c.object_id))
                    doc["object"] = object_json(*o);
                }
                send_json(res, 200, doc);
                return;
              }
              fail(404, "not-found", "Not found", "the batch has no such item");
            });
}

}  // namespace pitwall::server
