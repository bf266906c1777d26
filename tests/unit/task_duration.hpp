#pragma once
// How long a task of a finished run took (its end minus its start), for the run tests.
#include "veritas/sim/simulation.hpp"

#include <string_view>

namespace veritas::sim::test {

/// The task at `path` ("open-drawer/reach"): end_s - start_s, or -1 when it never started or ended.
inline double task_duration_s(const RunResult& r, std::string_view path) {
  for (const TaskStatus& t : r.tasks)
    if (t.path == path && t.start_s && t.end_s) return *t.end_s - *t.start_s;
  return -1.0;
}

}  // namespace veritas::sim::test
