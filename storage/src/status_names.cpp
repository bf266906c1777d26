// The names of job and run states: what the API answers and what the store's status columns hold.
#include <array>
#include <utility>

#include "veritas/storage/store.hpp"

namespace veritas::storage {
namespace {

constexpr std::array<std::pair<JobStatus, std::string_view>, 5> kJobNames = {{
    {JobStatus::Queued, "queued"},
    {JobStatus::Running, "running"},
    {JobStatus::Succeeded, "succeeded"},
    {JobStatus::Failed, "failed"},
    {JobStatus::Cancelled, "cancelled"},
}};

}  // namespace

std::string_view job_status_name(JobStatus status) {
  for (const auto& [value, name] : kJobNames) {
    if (value == status) return name;
  }
  return "unknown";
}

std::optional<JobStatus> job_status_from_name(std::string_view name) {
  for (const auto& [value, known] : kJobNames) {
    if (known == name) return value;
  }
  return std::nullopt;
}

std::string_view run_status_name(RunStatus status) {
  switch (status) {
    case RunStatus::Queued: return "queued";
    case RunStatus::Running: return "running";
    case RunStatus::Finished: return "finished";
    case RunStatus::Failed: return "failed";
    case RunStatus::Cancelled: return "cancelled";
  }
  return "unknown";
}

bool is_terminal(JobStatus status) {
  return status == JobStatus::Succeeded || status == JobStatus::Failed || status == JobStatus::Cancelled;
}

}  // namespace veritas::storage
