// OMPL's own benchmark harness on the planners' problem (ompl_harness.hpp): on the arm-box reach
// (tests/unit/arm_box_scene.hpp) it solves with the runs' space, f_free and motion validator and
// writes OMPL's log, which names each planner and its runs.
#include "arm_box_scene.hpp"
#include "veritas/sim/ompl_harness.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace veritas::sim;

TEST(OmplHarness, RrtConnectAndPrmSolveTheArmBoxReachAndTheLogNamesThem) {
  const test_scene::ArmModel m = test_scene::reach_scene();
  OmplHarnessOptions o;
  o.experiment = "arm-box";
  o.runs = 2;
  o.time_limit_s = 30.0;  // far above what they need: every run ends with its path
  o.planners = {PlannerKind::RrtConnect, PlannerKind::Prm};
  o.log_path = (std::filesystem::temp_directory_path() / "veritas_ompl_harness_test.log").string();
  const OmplHarnessResult r = run_ompl_harness(m.space, m.validity(), test_scene::zeros(), test_scene::forward_reach(), o);
  ASSERT_EQ(r.planners.size(), 2u);
  EXPECT_EQ(r.planners[0].planner, "geometric_RRTConnect");
  EXPECT_EQ(r.planners[1].planner, "geometric_PRM");
  for (const OmplHarnessFigures& f : r.planners) {
    EXPECT_EQ(f.runs, 2) << f.planner;
    EXPECT_EQ(f.solved, 2) << f.planner;
    EXPECT_GT(f.median_time_s, 0.0) << f.planner;
    // The box blocks the straight swing: a free path is longer than the straight one (Eq. 40).
    EXPECT_GT(f.median_length, m.space.distance(test_scene::zeros(), test_scene::forward_reach())) << f.planner;
  }
  ASSERT_TRUE(r.log_written);
  std::ifstream in(o.log_path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("Experiment arm-box"), std::string::npos);
  EXPECT_NE(text.str().find("geometric_RRTConnect"), std::string::npos);
  EXPECT_NE(text.str().find("2 runs"), std::string::npos) << text.str().substr(0, 2000);
  std::remove(o.log_path.c_str());
}

TEST(OmplHarness, BadOptionsNameTheOption) {
  const test_scene::ArmModel m = test_scene::reach_scene();
  OmplHarnessOptions o;
  o.runs = 0;
  try {
    (void)run_ompl_harness(m.space, m.validity(), test_scene::zeros(), test_scene::forward_reach(), o);
    FAIL() << "runs = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("runs"), std::string::npos) << e.what();
  }
  o.runs = 1;
  EXPECT_THROW((void)run_ompl_harness(m.space, m.validity(), std::vector<double>(3, 0.0), test_scene::forward_reach(), o), std::invalid_argument);
}
