#pragma once
// The service's configuration: `pitwall serve` flags, with environment variables as defaults
// (cli/cmd_serve.cpp reads both).
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace pitwall::server {

struct RequestLimits {
  std::size_t max_body_bytes = 8u << 20;     // 413 above
  std::size_t max_header_count = 64;         // 431 above
  std::size_t max_header_bytes = 16u << 10;  // all names and values together; 431 above
  // A JSON body is scanned against these before any handler parses it (check_json_body in
  // server/request_limits.hpp): nlohmann's copy and destructor recurse, so depth is what a
  // hostile body uses to exhaust the stack. The values and items limits are far above any
  // request the API defines (its longest list: 10 000 map evaluation points), the string limit
  // is a car fit's telemetry CSV (4 MiB); 400 body-too-complex above.
  std::size_t max_json_depth = 64;               // nested arrays and objects
  std::size_t max_json_values = 100000;          // every value, containers included
  std::size_t max_json_array_items = 10000;      // items of any one array
  std::size_t max_json_string_bytes = 4u << 20;  // any one string or key, decoded
  // A stored track, car, regulation set or grid file, checked before it is written: a track's
  // racing line is tens of kB (the longest public one 32 kB), so this is a bound, not a
  // constraint; 413 above.
  std::size_t max_stored_file_bytes = 2u << 20;
};

// Connections, enforced before httplib reads a request (server/connection_manager.hpp): a
// request's headers and body are read without a thread, under one deadline for the whole
// request, so slow clients hold a socket and a buffer, never an HTTP thread.
struct ConnectionLimits {
  std::size_t max_connections = 1024;            // open at once; 503 too-many-connections above
  std::size_t max_connections_per_client = 128;  // per client address; 429 above
  double request_deadline_s = 10.0;  // from a request's first byte (or the accept) to its last
  double idle_timeout_s = 5.0;       // a keep-alive connection waiting for its next request
  double answer_deadline_s = 60.0;   // writing one answer, from its first byte
  std::size_t max_requests_per_connection = 1000;
  // Request bytes read ahead of the HTTP threads, all connections together: above it a
  // request is handed to a thread as soon as its headers are complete and the thread reads
  // the rest of its body (under the same deadline).
  std::size_t max_buffered_bytes = 64u << 20;
};

struct ServerConfig {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: an ephemeral port (tests); Server::port() tells which
  std::string db_path = "pitwall.db";
  // Beside the database: stored track/car/rules/grid files and map build databases. Empty:
  // <db_path>.files
  std::string files_dir;
  std::vector<std::string> worker_argv;  // {"/path/pitwall", "worker"}
  std::size_t workers = 0;               // solver worker processes; 0: available_cpus()
  std::size_t queue_limit = 16;          // compute tasks that may wait
  std::size_t http_threads = 0;          // 0: workers + queue_limit + 64 (server.cpp says why)
  std::size_t job_threads = 1;           // durable jobs run at once (each holds a compute slot)
  double lap_time_limit_default_s = 30.0;
  double lap_time_limit_max_s = 120.0;
  double sync_time_limit_s = 120.0;  // plans, sweeps, MPC steps, map evaluations
  int retry_after_s = 5;             // Retry-After when overloaded
  std::string token;                 // non-empty: writes need "Authorization: Bearer <token>"
  // Host header names answered (against DNS rebinding; server/request_policy.hpp): empty: the
  // loopback names and `host` itself, or any Host when `host` is a wildcard (0.0.0.0, ::);
  // "*": any. Named hosts are allowed beside the loopback names and `host`.
  std::vector<std::string> allowed_hosts;
  // Origins given cross-origin access (CORS), each exactly as a browser sends it
  // ("https://pit.example:8443"); empty: none.
  std::vector<std::string> cors_origins;
  // How long a database write waits for another process's lock before the answer is 503.
  int storage_busy_timeout_ms = 10'000;
  std::string openapi_path;  // empty: the shipped openapi.yaml (api::resource_dir())
  RequestLimits limits;
  ConnectionLimits connections;
  // Serialised answers of stored plans and sweeps kept in memory (server/response_cache.hpp);
  // 0: none.
  std::size_t response_cache_bytes = 32u << 20;
  std::ostream* log = nullptr;  // JSON log lines; nullptr: none
};

}  // namespace pitwall::server
