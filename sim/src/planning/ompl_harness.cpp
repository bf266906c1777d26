#include "veritas/sim/ompl_harness.hpp"

#include "chain_space.hpp"

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace veritas::sim {

using namespace planning_detail;
namespace og = ompl::geometric;

namespace {

double number(const ompl::tools::Benchmark::RunProperties& run, const std::string& key) {
  const auto it = run.find(key);
  if (it == run.end() || it->second.empty()) return 0.0;
  if (it->second == "true") return 1.0;
  if (it->second == "false") return 0.0;
  return std::stod(it->second);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

OmplHarnessResult run_ompl_harness(const PlanningSpace& space, const StateValidityFn& validity, std::span<const double> start,
                                   std::span<const double> goal, const OmplHarnessOptions& options) {
  if (options.runs < 1) throw std::invalid_argument("ompl harness: runs must be >= 1");
  if (!(options.time_limit_s > 0.0)) throw std::invalid_argument("ompl harness: time_limit_s must be > 0");
  if (!(options.check_fraction > 0.0 && options.check_fraction <= 1.0)) throw std::invalid_argument("ompl harness: check_fraction must be in (0, 1]");
  const auto dim = static_cast<unsigned int>(space.dimension());
  if (start.size() != dim || goal.size() != dim)
    throw std::invalid_argument("ompl harness: start and goal need " + std::to_string(dim) + " values (chain '" + space.chain_name + "')");
  if (!validity) throw std::invalid_argument("ompl harness: no state validity callback");

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // the harness's per-planner INFO lines
  auto state_space = std::make_shared<ChainStateSpace>(space);
  std::uint64_t streams = 0;
  const std::uint64_t seed = options.seed;
  state_space->setStateSamplerAllocator([&streams, seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededStateSampler>(s, derive_seed(seed, streams++));
  });
  og::SimpleSetup setup(state_space);
  const ob::SpaceInformationPtr si = setup.getSpaceInformation();
  si->setStateValidityChecker(std::make_shared<CallbackValidityChecker>(si, validity, dim));
  si->setMotionValidator(std::make_shared<BodySizeMotionValidator>(si, space, options.check_fraction));
  ob::ScopedState<> s(state_space), g(state_space);
  for (unsigned int d = 0; d < dim; ++d) {
    s[d] = start[d];
    g[d] = goal[d];
  }
  setup.setStartAndGoalStates(s, g);

  ompl::tools::Benchmark benchmark(setup, options.experiment);
  for (PlannerKind kind : options.planners) {
    switch (kind) {
      case PlannerKind::RrtConnect: benchmark.addPlanner(std::make_shared<og::RRTConnect>(si)); break;
      case PlannerKind::Rrt: benchmark.addPlanner(std::make_shared<og::RRT>(si)); break;
      case PlannerKind::Prm: benchmark.addPlanner(std::make_shared<og::PRM>(si)); break;
    }
  }
  // No progress bar, no console log file; the time-varying progress sampled every 50 ms (OMPL's default).
  const ompl::tools::Benchmark::Request request(options.time_limit_s, options.memory_limit_mb, static_cast<unsigned int>(options.runs), 0.05,
                                                false, false, options.simplify);
  benchmark.benchmark(request);

  OmplHarnessResult result;
  if (!options.log_path.empty()) result.log_written = benchmark.saveResultsToFile(options.log_path.c_str());
  for (const auto& p : benchmark.getRecordedExperimentData().planners) {
    OmplHarnessFigures f;
    f.planner = p.name;
    std::vector<double> times, lengths, simplify;
    for (const auto& run : p.runs) {
      ++f.runs;
      times.push_back(number(run, "time REAL"));
      const bool exact = number(run, "solved BOOLEAN") > 0.5 && number(run, "approximate solution BOOLEAN") < 0.5;
      if (!exact) continue;
      ++f.solved;
      lengths.push_back(number(run, options.simplify ? "simplified solution length REAL" : "solution length REAL"));
      simplify.push_back(number(run, "simplification time REAL"));
    }
    f.median_time_s = median(times);
    f.max_time_s = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
    f.median_length = median(lengths);
    f.median_simplify_time_s = median(simplify);
    result.planners.push_back(f);
  }
  return result;
}

}  // namespace veritas::sim
