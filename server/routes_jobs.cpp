// Jobs: get, list with filters, cancel, and progress as server-sent events.
#include <thread>

#include "server/http_util.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

const std::set<std::string> kStates = {"queued", "running", "succeeded", "failed", "cancelled"};
const std::set<std::string> kKinds = {"map_build", "post_evaluation", "batch", "car_fit",
                                      "race_direct"};

std::string checked_filter(const httplib::Request& req, const std::string& name,
                           const std::set<std::string>& allowed) {
  auto v = query_text(req, name);
  if (!v.empty() && !allowed.count(v)) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
    Problem p = make_problem(400, "invalid-field", "Invalid query parameter",
                             "query parameter " + name + " must be one of " + list);
    p.errors = json::array(
        {{{"path", ""}, {"field", "?" + name}, {"message", "unknown value"}, {"limit", list}}});
    throw HttpError(p);
  }
  return v;
}

}  // namespace

void register_job_routes(httplib::Server& http, Context& ctx) {
  add_route(http, ctx, Method::kGet, "/v1/jobs", "/v1/jobs",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              storage::JobFilter f;
              f.state = checked_filter(req, "state", kStates);
              f.kind = checked_filter(req, "kind", kKinds);
              const auto page = query_page(req, 100);
              if (page.offset > 0) {
                Problem p = make_problem(400, "invalid-field", "Invalid query parameter",
                                         "jobs are paged by cursor: follow next");
                p.errors = json::array({{{"path", ""},
                                         {"field", "?offset"},
                                         {"message", "is not a parameter of the job list"},
                                         {"limit", "cursor"}}});
                throw HttpError(p);
              }
              f.limit = page.limit + 1;  // one more tells whether a next page exists
              f.after = page.after;
              auto jobs = ctx.store.list_jobs(f);
              const bool more = static_cast<std::int64_t>(jobs.size()) > page.limit;
              if (more) jobs.pop_back();
              json items = json::array();
              for (const auto& j : jobs) items.push_back(job_json(j));
              const auto last = jobs.empty()
                                    ? storage::ListCursor{}
                                    : storage::ListCursor{jobs.back().created_at, jobs.back().id};
              send_json(
                  res, 200,
                  {{"items", items},
                   {"limit", page.limit},
                   {"next", next_link(req, "/v1/jobs", {"state", "kind"}, page, more, last)}});
            });
  add_route(http, ctx, Method::kGet, "/v1/jobs/([0-9a-f]{1,64})", "/v1/jobs/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto j = ctx.store.find_job(id);
              if (!j) not_found("job", id);
              send_json(res, 200, job_json(*j));
            });
  add_route(http, ctx, Method::kPost, "/v1/jobs/([0-9a-f]{1,64})/cancel", "/v1/jobs/{id}/cancel",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto j = ctx.store.find_job(id);
              if (!j) not_found("job", id);
              if (!ctx.jobs->cancel(id)) {
                fail(409, "conflict", "The job has already ended",
                     "job " + id + " is " + ctx.store.find_job(id)->state);
              }
              send_json(res, 202, job_json(*ctx.store.find_job(id)));
            });
  add_route(http, ctx, Method::kGet, "/v1/jobs/([0-9a-f]{1,64})/events", "/v1/jobs/{id}/events",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (!ctx.store.find_job(id)) not_found("job", id);
              res.set_header("Cache-Control", "no-cache");
              res.set_chunked_content_provider(
                  "text/event-stream",
                  [&ctx, id, last = std::string()](std::size_t, httplib::DataSink& sink) mutable {
                    // One event per change of the job row, polled; "done" ends the stream.
                    for (int i = 0; i < 600 && ctx.accepting; ++i) {
                      const auto j = ctx.store.find_job(id);
                      if (!j) {
                        sink.done();
                        return true;
                      }
                      const auto doc = job_json(*j).dump();
                      if (doc != last) {
                        last = doc;
                        const bool finished = job_finished(j->state);
                        const std::string event = std::string("event: ") +
                                                  (finished ? "done" : "progress") +
                                                  "\ndata: " + doc + "\n\n";
                        if (!sink.write(event.data(), event.size())) return false;
                        if (finished) {
                          sink.done();
                          return true;
                        }
                        return true;  // called again for the next event
                      }
                      std::this_thread::sleep_for(std::chrono::milliseconds(200));
                    }
                    const std::string keep = ": keep-alive\n\n";
                    return sink.write(keep.data(), keep.size());
                  });
            });
}

}  // namespace pitwall::server
