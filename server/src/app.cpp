#include "app.hpp"

#include "crypto.hpp"

#include "veritas/sim/skeleton.hpp"

#include <chrono>
#include <ctime>

namespace veritas::server {

App::App(ServerOptions opts) : options(std::move(opts)), limiter(options.rate_limit_per_s) {
  const sim::Skeleton skeleton = sim::build_skeleton(sim::Anthropometry{});
  for (const auto& b : skeleton.bones) bone_names.push_back(b.name);
  for (const auto& j : skeleton.joints) joint_names.push_back(j.name);
}

std::optional<Principal> App::authenticate(const std::string& secret) {
  const std::string hash = sha256_hex(secret);
  {
    std::lock_guard lock(auth_mutex_);
    if (const auto it = auth_cache_.find(hash); it != auth_cache_.end()) return it->second;
  }
  std::optional<Principal> p;
  if (const auto key = store->find_api_key(hash)) p = Principal{key->tenant_id, key->name, key->key_hash, key->admin};
  std::lock_guard lock(auth_mutex_);
  if (auth_cache_.size() > 10000) auth_cache_.clear();  // a flood of bad keys cannot grow it without bound
  auth_cache_[hash] = p;
  return p;
}

std::optional<std::string> App::cached_job(const Principal& who, const std::string& job_id) {
  std::lock_guard lock(job_cache_mutex_);
  const auto it = job_cache_.find(job_id);
  if (it == job_cache_.end() || (!who.admin && it->second.tenant_id != who.tenant_id)) return std::nullopt;
  return *it->second.body;
}

void App::cache_job(const std::string& job_id, const std::string& tenant_id, std::string body) {
  std::lock_guard lock(job_cache_mutex_);
  if (job_cache_.size() >= 10000) job_cache_.clear();  // bounded; refilled on the next reads
  job_cache_[job_id] = {tenant_id, std::make_shared<const std::string>(std::move(body))};
}

void App::forget_job(const std::string& job_id) {
  std::lock_guard lock(job_cache_mutex_);
  job_cache_.erase(job_id);
}

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string iso_time(std::int64_t ms) {
  const std::time_t t = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

}  // namespace veritas::server
