#pragma once
// The route groups of the service, one file each (server/routes_*.cpp).
#include <httplib.h>

#include "server/context.hpp"

namespace pitwall::server {

void register_ops_routes(httplib::Server& http, Context& ctx);      // healthz, readyz, ...
void register_catalog_routes(httplib::Server& http, Context& ctx);  // tracks, cars, rules
void register_lap_routes(httplib::Server& http, Context& ctx);
void register_map_routes(httplib::Server& http, Context& ctx);
void register_race_routes(httplib::Server& http, Context& ctx);  // plans, sweeps
void register_mpc_routes(httplib::Server& http, Context& ctx);
void register_batch_routes(httplib::Server& http, Context& ctx);
void register_job_routes(httplib::Server& http, Context& ctx);          // jobs, SSE
void register_car_fit_routes(httplib::Server& http, Context& ctx);      // car fits (jobs)
void register_race_direct_routes(httplib::Server& http, Context& ctx);  // full-race solves (jobs)

}  // namespace pitwall::server
