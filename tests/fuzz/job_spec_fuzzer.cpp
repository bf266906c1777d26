// libFuzzer target: a POST /api/v1/jobs body through what the server does with it before the 202
// (the bounded JSON parser, then the whole job validation). The documented refusals are
// JsonSyntaxError (400), DocumentError (422) and sim::SimulationError; anything else escaping, a
// crash, a leak or undefined behaviour is a bug. Build and run: scripts/fuzz.sh; see README.md.
#include "veritas/api/json_limits.hpp"
#include "veritas/api/job_document.hpp"
#include "veritas/sim/simulation.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace {

// One asset the fuzzer may name, mapping to a file that does not exist: the mesh loaders' error
// paths run, and no fuzz input reads the disk otherwise.
std::optional<std::string> resolve_asset(const std::string& asset) {
  if (asset == "fuzz-asset") return std::string("/nonexistent/veritas-fuzz/fuzz-asset.obj");
  return std::nullopt;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace veritas;
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json document = api::parse_limited_json(body, api::JsonLimits{});
    (void)api::validate_job(document, resolve_asset);
  } catch (const api::JsonSyntaxError&) {
  } catch (const api::DocumentError&) {
  } catch (const sim::SimulationError&) {
  }
  return 0;
}
