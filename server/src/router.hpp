#pragma once
// The route table: method + path pattern ("/api/v1/jobs/{id}/runs/{run}") -> handler. The same
// table answers requests, names the route in /metrics and logs, and is printed by
// `veritas-server --print-routes` for the test that holds it equal to the OpenAPI document.
#include "http_common.hpp"

#include <functional>
#include <string>
#include <vector>

namespace veritas::server {

enum class Access { Public, Key };
/// Where a handler runs: on the I/O thread (quick: store reads, small documents) or on the CPU
/// pool (validating a job, importing a mesh, rebuilding a study from stored results), so that
/// I/O threads keep answering while it works.
enum class Work { Io, Cpu };

using Handler = std::function<Response(RequestContext&)>;

struct Route {
  http::verb method;
  std::string pattern;
  Access access = Access::Key;
  Handler handler;
  bool websocket = false;  ///< answered by an upgrade, not by the handler
  std::vector<std::string> segments;  ///< the pattern split once ("{id}" for a parameter)
  Work work = Work::Io;
};

class Router {
 public:
  void add(http::verb method, std::string pattern, Access access, Handler handler, Work work = Work::Io);
  void add_websocket(std::string pattern);

  struct Match {
    const Route* route = nullptr;
    std::map<std::string, std::string> params;
    bool path_known = false;  ///< some route has this path (for 405 rather than 404)
    std::vector<std::string> allowed;
  };
  Match match(http::verb method, std::string_view path) const;
  const std::vector<Route>& routes() const { return routes_; }

 private:
  std::vector<Route> routes_;
};

}  // namespace veritas::server
