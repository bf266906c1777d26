#pragma once
// veritas-server's flags (CONTRACT §1), each also as an environment variable VERITAS_<NAME>
// (--max-queue -> VERITAS_MAX_QUEUE); a flag on the command line wins over the environment.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::server {

struct ConfiguredKey {
  std::string name;  ///< the tenant
  std::string secret;
  bool admin = false;
};

/// What a node does (CONTRACT §1 --role, docs/scale-out.md): `all` accepts, streams and runs;
/// `api` accepts, serves and streams but runs and claims nothing; `worker` claims and runs, and
/// serves /healthz, /readyz and /metrics only.
enum class NodeRole { All, Api, Worker };

struct ServerOptions {
  std::string listen_host = "127.0.0.1";
  unsigned short listen_port = 8080;  ///< 0: an ephemeral port (printed at start, written to data-dir/port)
  std::string data_dir = "./data";
  /// The job store: empty (the default) SQLite in data_dir/veritas.db; postgresql://… (or
  /// postgres://…) a PostgreSQL database that several servers may share (docs/storage.md).
  std::string store;
  NodeRole role = NodeRole::All;
  bool runs_workers() const { return role != NodeRole::Api; }
  bool serves_api() const { return role != NodeRole::Worker; }
  int workers = 0;     ///< 0: the number of cores
  int io_threads = 2;
  std::vector<ConfiguredKey> api_keys;
  int max_queue = 1000;                       ///< jobs queued or running, all tenants
  std::size_t max_body_bytes = 8u << 20;      ///< requests (assets may be larger: max_asset_bytes)
  std::size_t max_asset_bytes = 64u << 20;
  std::string static_dir;                     ///< empty: the built dashboard, BIN_DIR/../web-static
  std::string log_format = "json";            ///< json | text
  // Limits of CONTRACT / the issue, each refusal a problem+json.
  int max_runs_per_job = 1000;
  double max_sim_time_s = 3600;               ///< params.max_sim_time_s above this is refused
  int max_frames_per_run = 2000;
  int max_assets_per_tenant = 100;
  double rate_limit_per_s = 50;               ///< requests per key per second (burst = 2 s worth)
  int max_json_depth = 64;
  std::size_t max_array_items = 10000;
  // Workers and the queue.
  std::size_t worker_memory_mb = 2048;
  int worker_nice = 10;  ///< added to the server's niceness in each worker: the API and a local browser stay first
  double run_wall_limit_s = 1800;
  double lease_s = 30;                        ///< a run's lease; renewed every lease_s / 3
  double drain_timeout_s = 20;
  bool test_hooks = false;                    ///< honour X-Veritas-Test-Hook (tests only)
  bool metrics_public = false;                ///< /metrics from other hosts than loopback
  std::string worker_executable;              ///< default: veritas-worker beside this binary
  bool print_routes = false;                  ///< print the route table and exit (the OpenAPI test)
};

std::string_view role_name(NodeRole role);  ///< "all", "api", "worker"

/// Throws std::invalid_argument naming the flag and what it takes.
ServerOptions parse_options(int argc, char** argv);
std::string usage();

}  // namespace veritas::server
