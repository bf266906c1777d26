#include "router.hpp"

namespace veritas::server {

namespace {
std::vector<std::string_view> segments(std::string_view path) {
  std::vector<std::string_view> s;
  std::size_t start = 1;
  if (path.empty() || path[0] != '/') return s;
  while (start <= path.size()) {
    const auto end = path.find('/', start);
    s.push_back(path.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return s;
}

bool is_parameter(std::string_view segment) { return segment.size() > 2 && segment.front() == '{' && segment.back() == '}'; }

bool matches(const std::vector<std::string>& pattern, const std::vector<std::string_view>& path) {
  if (pattern.size() != path.size()) return false;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (is_parameter(pattern[i])) {
      if (path[i].empty()) return false;
    } else if (pattern[i] != path[i]) {
      return false;
    }
  }
  return true;
}
}  // namespace

namespace {
std::vector<std::string> split_pattern(const std::string& pattern) {
  std::vector<std::string> out;
  for (std::string_view s : segments(pattern)) out.emplace_back(s);
  return out;
}
}  // namespace

void Router::add(http::verb method, std::string pattern, Access access, Handler handler, Work work) {
  auto split = split_pattern(pattern);
  routes_.push_back({method, std::move(pattern), access, std::move(handler), false, std::move(split), work});
}

void Router::add_websocket(std::string pattern) {
  auto split = split_pattern(pattern);
  routes_.push_back({http::verb::get, std::move(pattern), Access::Key, {}, true, std::move(split)});
}

Router::Match Router::match(http::verb method, std::string_view path) const {
  Match m;
  const auto parts = segments(path);
  for (const Route& r : routes_) {
    if (!matches(r.segments, parts)) continue;
    m.path_known = true;
    m.allowed.emplace_back(http::to_string(r.method));
    if (!m.route && (r.method == method || (method == http::verb::head && r.method == http::verb::get))) {
      m.route = &r;
      for (std::size_t i = 0; i < parts.size(); ++i)
        if (is_parameter(r.segments[i])) m.params[r.segments[i].substr(1, r.segments[i].size() - 2)] = url_decode(parts[i]);
    }
  }
  return m;
}

}  // namespace veritas::server
