#pragma once
// The bundled examples' reaches as planning problems (bench/bench_reach_scenes.cpp), for
// bench_planning's main: OMPL's own benchmark harness on them (--ompl-harness=PREFIX).
#include <string>

namespace veritas::bench {

/// Runs ompl::tools::Benchmark (RRT-Connect, RRT, PRM; `runs` each, `time_limit_s` per run) on the
/// automotive reach and the wheel reach, writes OMPL's log of each to `log_prefix` + "-<example>.log"
/// and prints a summary table. Returns 0, or 1 when a problem could not be set up or a log written.
int run_example_ompl_harness(const std::string& log_prefix, int runs, double time_limit_s);

}  // namespace veritas::bench
