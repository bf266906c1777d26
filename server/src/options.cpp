#include "options.hpp"

#include <cctype>
#include <cstdlib>
#include <functional>
#include <map>
#include <stdexcept>
#include <thread>

namespace veritas::server {

namespace {

long long to_integer(const std::string& flag, const std::string& v, long long lo, long long hi) {
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || x < lo || x > hi)
    throw std::invalid_argument("--" + flag + ": '" + v + "' is not an integer in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return x;
}

double to_number(const std::string& flag, const std::string& v, double lo, double hi) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || !(x >= lo && x <= hi))
    throw std::invalid_argument("--" + flag + ": '" + v + "' is not a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return x;
}

bool to_bool(const std::string& flag, const std::string& v) {
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw std::invalid_argument("--" + flag + ": '" + v + "' is not one of: true, false");
}

ConfiguredKey to_key(const std::string& v) {
  // NAME:SECRET[:admin]
  const auto a = v.find(':');
  if (a == std::string::npos || a == 0) throw std::invalid_argument("--api-key: '" + v + "' is not NAME:SECRET[:admin]");
  ConfiguredKey k;
  k.name = v.substr(0, a);
  std::string rest = v.substr(a + 1);
  const auto b = rest.rfind(':');
  if (b != std::string::npos && rest.substr(b + 1) == "admin") {
    k.admin = true;
    rest = rest.substr(0, b);
  }
  if (rest.size() < 8) throw std::invalid_argument("--api-key: the secret of '" + k.name + "' needs at least 8 characters");
  k.secret = rest;
  return k;
}

using Setter = std::function<void(ServerOptions&, const std::string& flag, const std::string& value)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> s = {
      {"listen",
       [](ServerOptions& o, const std::string& f, const std::string& v) {
         const auto c = v.rfind(':');
         if (c == std::string::npos) throw std::invalid_argument("--listen: '" + v + "' is not HOST:PORT");
         o.listen_host = v.substr(0, c);
         o.listen_port = static_cast<unsigned short>(to_integer(f, v.substr(c + 1), 0, 65535));
       }},
      {"data-dir", [](ServerOptions& o, const std::string&, const std::string& v) { o.data_dir = v; }},
      {"store",
       [](ServerOptions& o, const std::string&, const std::string& v) {
         if (v == "sqlite") {
           o.store.clear();
         } else if (v.rfind("postgresql://", 0) == 0 || v.rfind("postgres://", 0) == 0) {
           o.store = v;
         } else {
           // The value may hold a password: name its scheme only.
           const auto colon = v.find(':');
           throw std::invalid_argument("--store: '" + (colon == std::string::npos ? v : v.substr(0, colon) + ":…") +
                                       "' is not one of: sqlite (in --data-dir), postgresql://USER@HOST:PORT/DATABASE");
         }
       }},
      {"role",
       [](ServerOptions& o, const std::string&, const std::string& v) {
         if (v == "all") o.role = NodeRole::All;
         else if (v == "api") o.role = NodeRole::Api;
         else if (v == "worker") o.role = NodeRole::Worker;
         else throw std::invalid_argument("--role: '" + v + "' is not one of: api, worker, all");
       }},
      {"workers", [](ServerOptions& o, const std::string& f, const std::string& v) { o.workers = static_cast<int>(to_integer(f, v, 1, 256)); }},
      {"io-threads", [](ServerOptions& o, const std::string& f, const std::string& v) { o.io_threads = static_cast<int>(to_integer(f, v, 1, 256)); }},
      {"api-key", [](ServerOptions& o, const std::string&, const std::string& v) { o.api_keys.push_back(to_key(v)); }},
      {"max-queue", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_queue = static_cast<int>(to_integer(f, v, 1, 10000000)); }},
      {"max-body-bytes", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_body_bytes = static_cast<std::size_t>(to_integer(f, v, 1024, 1ll << 32)); }},
      {"max-asset-bytes", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_asset_bytes = static_cast<std::size_t>(to_integer(f, v, 1024, 1ll << 34)); }},
      {"static-dir", [](ServerOptions& o, const std::string&, const std::string& v) { o.static_dir = v; }},
      {"log-format",
       [](ServerOptions& o, const std::string&, const std::string& v) {
         if (v != "json" && v != "text") throw std::invalid_argument("--log-format: '" + v + "' is not one of: json, text");
         o.log_format = v;
       }},
      {"max-runs-per-job", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_runs_per_job = static_cast<int>(to_integer(f, v, 1, 1000000)); }},
      {"max-sim-time-s", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_sim_time_s = to_number(f, v, 0.001, 86400); }},
      {"max-frames-per-run", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_frames_per_run = static_cast<int>(to_integer(f, v, 0, 1000000)); }},
      {"max-assets-per-tenant", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_assets_per_tenant = static_cast<int>(to_integer(f, v, 0, 1000000)); }},
      {"rate-limit", [](ServerOptions& o, const std::string& f, const std::string& v) { o.rate_limit_per_s = to_number(f, v, 0.1, 1e6); }},
      {"max-json-depth", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_json_depth = static_cast<int>(to_integer(f, v, 4, 1000)); }},
      {"max-array-items", [](ServerOptions& o, const std::string& f, const std::string& v) { o.max_array_items = static_cast<std::size_t>(to_integer(f, v, 16, 100000000)); }},
      {"worker-memory-mb", [](ServerOptions& o, const std::string& f, const std::string& v) { o.worker_memory_mb = static_cast<std::size_t>(to_integer(f, v, 0, 1 << 20)); }},
      {"worker-nice", [](ServerOptions& o, const std::string& f, const std::string& v) { o.worker_nice = static_cast<int>(to_integer(f, v, 0, 19)); }},
      {"run-wall-limit-s", [](ServerOptions& o, const std::string& f, const std::string& v) { o.run_wall_limit_s = to_number(f, v, 0.1, 1e7); }},
      {"lease-s", [](ServerOptions& o, const std::string& f, const std::string& v) { o.lease_s = to_number(f, v, 0.3, 86400); }},
      {"drain-timeout-s", [](ServerOptions& o, const std::string& f, const std::string& v) { o.drain_timeout_s = to_number(f, v, 0, 3600); }},
      {"test-hooks", [](ServerOptions& o, const std::string& f, const std::string& v) { o.test_hooks = to_bool(f, v); }},
      {"metrics-public", [](ServerOptions& o, const std::string& f, const std::string& v) { o.metrics_public = to_bool(f, v); }},
      {"worker-executable", [](ServerOptions& o, const std::string&, const std::string& v) { o.worker_executable = v; }},
      {"print-routes", [](ServerOptions& o, const std::string& f, const std::string& v) { o.print_routes = to_bool(f, v); }},
  };
  return s;
}

bool is_switch(const std::string& flag) { return flag == "test-hooks" || flag == "metrics-public" || flag == "print-routes"; }

std::string env_name(const std::string& flag) {
  std::string n = "VERITAS_";
  for (char c : flag) n += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return n;
}

}  // namespace

std::string_view role_name(NodeRole role) {
  switch (role) {
    case NodeRole::Api: return "api";
    case NodeRole::Worker: return "worker";
    case NodeRole::All: break;
  }
  return "all";
}

std::string usage() {
  std::string u = "usage: veritas-server [--FLAG VALUE]... (each flag also as VERITAS_<FLAG> in the environment)\nflags:";
  for (const auto& [name, _] : setters()) u += " --" + name;
  return u + "\n";
}

ServerOptions parse_options(int argc, char** argv) {
  ServerOptions o;
  // Environment first, the command line over it.
  for (const auto& [flag, set] : setters()) {
    if (const char* v = std::getenv(env_name(flag).c_str()); v && *v) {
      if (flag == "api-key") {
        std::string all = v;  // several keys separated by commas
        std::size_t start = 0;
        while (start <= all.size()) {
          const auto end = all.find(',', start);
          const std::string one = all.substr(start, end == std::string::npos ? std::string::npos : end - start);
          if (!one.empty()) set(o, flag, one);
          if (end == std::string::npos) break;
          start = end + 1;
        }
      } else {
        set(o, flag, v);
      }
    }
  }
  bool keys_from_cli = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") throw std::invalid_argument(usage());
    if (a.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + a + "'\n" + usage());
    std::string flag = a.substr(2), value;
    if (const auto eq = flag.find('='); eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    } else if (is_switch(flag) && (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0)) {
      value = "true";
    } else {
      if (i + 1 >= argc) throw std::invalid_argument("--" + flag + " needs a value");
      value = argv[++i];
    }
    const auto it = setters().find(flag);
    if (it == setters().end()) throw std::invalid_argument("unknown flag --" + flag + "\n" + usage());
    if (flag == "api-key" && !keys_from_cli) {
      o.api_keys.clear();  // keys on the command line replace those of the environment
      keys_from_cli = true;
    }
    it->second(o, flag, value);
  }
  // Split roles need one store that every node shares. The SQLite store has a single writer
  // thread in one process and no way to tell another process that events arrived
  // (docs/storage.md), so api and worker nodes could not stream to each other through it.
  if (o.role != NodeRole::All && o.store.empty())
    throw std::invalid_argument("--role " + std::string(role_name(o.role)) +
                                ": needs a store shared by every node, --store postgresql://USER@HOST:PORT/DATABASE; the SQLite "
                                "store (the default) serves one process only, so use --role all with it");
  if (o.workers == 0) o.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return o;
}

}  // namespace veritas::server
