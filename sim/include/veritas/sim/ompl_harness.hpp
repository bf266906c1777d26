#pragma once
// OMPL's own benchmark harness (ompl::tools::Benchmark) on one chain's planning problem, with the
// same state space (Eq. 40 metric, the user's ranges of motion), f_free and body-size motion
// validator (Eq. 43/44) that the MotionPlanner and the runs use (issue 11: "OMPL's own benchmark
// harness figures for the same problem"). Stock OMPL planners, as the harness runs them: each run
// clears the planner first, so PRM's figures are its roadmap's construction until the query is
// connected plus the query (OMPL's PRM::solve), not a query on a kept roadmap; the planners' own
// generators draw from OMPL's process-wide seed (the samplers from `seed`). For benchmarks only.
#include "veritas/sim/motion_planner.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace veritas::sim {

struct OmplHarnessOptions {
  std::string experiment = "veritas";  ///< the experiment's name in the log
  int runs = 20;                       ///< per planner
  double time_limit_s = 5.0;           ///< per run
  double memory_limit_mb = 4096.0;
  bool simplify = true;                ///< OMPL's SimpleSetup::simplifySolution after each solve
  double check_fraction = 0.5;         ///< the motion validator's, as MotionPlannerSettings
  std::uint64_t seed = 0;              ///< the state samplers' streams
  std::vector<PlannerKind> planners = {PlannerKind::RrtConnect, PlannerKind::Rrt, PlannerKind::Prm};
  std::string log_path;                ///< OMPL's .log (ompl_benchmark_statistics.py reads it); "" none
};

/// One planner's figures over the harness's runs (medians over the runs that found an exact path).
struct OmplHarnessFigures {
  std::string planner;          ///< OMPL's name, e.g. "geometric_RRTConnect"
  int runs = 0;
  int solved = 0;               ///< exact solutions (an approximate one counts as not solved)
  double median_time_s = 0.0;   ///< OMPL's "time": the solve, over all runs (a failed run takes its limit)
  double max_time_s = 0.0;
  double median_length = 0.0;   ///< path length (Eq. 40 units), simplified when asked; solved runs; 0 if none
  double median_simplify_time_s = 0.0;
};

struct OmplHarnessResult {
  std::vector<OmplHarnessFigures> planners;
  bool log_written = false;
};

/// Runs OMPL's Benchmark on start -> goal (chain DoFs). Throws std::invalid_argument for a bad
/// option (runs < 1, time limit <= 0, sizes that do not fit the space) naming it.
OmplHarnessResult run_ompl_harness(const PlanningSpace& space, const StateValidityFn& validity, std::span<const double> start,
                                   std::span<const double> goal, const OmplHarnessOptions& options);

}  // namespace veritas::sim
