// The OpenAPI document describes exactly the routes the server has (veritas-server
// --print-routes), every operation with its responses.
#include "server_fixture.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>

using namespace veritas::itest;
using nlohmann::json;

namespace {
std::set<std::string> server_routes() {
  FILE* p = ::popen((std::string(VERITAS_SERVER_EXE) + " --print-routes").c_str(), "r");
  std::set<std::string> routes;
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    for (std::size_t i = 0; i < s.find(' '); ++i) s[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[i])));
    routes.insert(s);
  }
  ::pclose(p);
  return routes;
}
}  // namespace

TEST(ServerOpenApi, TheDocumentListsExactlyTheServersRoutes) {
  ServerProcess server;
  server.start();
  HttpClient c = server.client();
  const HttpReply r = c.get("/api/v1/openapi.json");
  ASSERT_EQ(r.status, 200u);
  const json doc = r.json();
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.1", 0), 0u);
  std::set<std::string> documented;
  for (const auto& [path, item] : doc["paths"].items())
    for (const auto& [method, op] : item.items()) {
      if (method == "parameters" || method == "summary" || method == "description") continue;
      documented.insert(method + " " + path);
      EXPECT_TRUE(op.contains("responses") && !op["responses"].empty()) << method << " " << path;
    }
  const std::set<std::string> routes = server_routes();
  ASSERT_GT(routes.size(), 30u);
  for (const auto& route : routes) EXPECT_TRUE(documented.count(route)) << "undocumented route: " << route;
  for (const auto& d : documented) EXPECT_TRUE(routes.count(d)) << "documented but not served: " << d;
}
