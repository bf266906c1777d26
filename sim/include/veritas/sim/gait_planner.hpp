#pragma once
// Avatar locomotion (seed §3.3.2.3, Eq. 45-48, Figures 32-33): the avatar advances step by step
// along the gait path. From the current ground point p (the avatar's centre projected onto the
// floor) the step-progress vector v_p = (p, v) (Eq. 45) has the stepping leg's step length
// (|v| = s_LR, Eq. 46) and ends on the path (p + v in T, Eq. 47), ahead of where the avatar is. If
// the deviation surface S(v_p, T) (the area between the chord p -> p + v and the path) exceeds
// max_deviation_area_m2, or the heading change from the previous step exceeds the user's
// max_turn_rad, the step is shortened, |v| = a s_LR (Eq. 48), a in (0, 1), and tried again, down
// to min_step_fraction of the leg's step. A start heading more than max_turn_rad away from the
// path's first step is first turned on the spot, one step of at most max_turn_rad at a time.
//
// Timing: one step per step_duration_s (the cadence); shortened steps keep the cadence. The foot
// lands half the step width beside the end point of its step (left foot to the left). The root
// trajectory is sampled every sample_period_s: the ground point moves along the step's chord,
// the heading turns linearly over the step; the legs' angles follow the gait cycle (the right
// heel strikes at the end of every right step), faded in over the first step and out over the
// last from the standing posture (zero angles), as the cycle does not model starting and stopping.
#include "veritas/sim/floor_graph.hpp"
#include "veritas/sim/gait_cycle.hpp"
#include "veritas/sim/gait_path.hpp"

#include <optional>
#include <string>
#include <vector>

namespace veritas::sim {

struct WalkParameters {
  FloorGraphParameters floor;
  GaitPathParameters path;
  double max_deviation_area_m2 = 0.01;  ///< S threshold of Step 3, > 0 (estimate: the seed gives no value)
  double step_shortening_factor = 0.8;  ///< a of Eq. 48, in (0, 1) (estimate)
  double min_step_fraction = 0.2;       ///< shortest step, of the leg's, in (0, 1] (estimate)
  double step_width_m = 0.1;            ///< feet apart sideways, >= 0 (estimate: 8-10 cm in adults)
  double sample_period_s = 1.0 / 30.0;  ///< root trajectory sampling, > 0
  Foot first_foot = Foot::Right;        ///< the foot that steps first
};

struct Footstep {
  Foot foot = Foot::Right;
  Vec3 position_m = Vec3::Zero();  ///< where the foot lands (floor point)
  double heading_rad = 0.0;        ///< about z, 0 = +x
  double toe_off_time_s = 0.0;     ///< when the foot lifted off for this step
  double heel_strike_time_s = 0.0; ///< when it lands
  double step_length_m = 0.0;      ///< |v| of Eq. 46/48 (0 for a turn on the spot)
  bool shortened = false;          ///< Eq. 48 applied (deviation or turn threshold)
};

struct WalkSample {
  double time_s = 0.0;
  Vec3 ground_point_m = Vec3::Zero();  ///< the avatar's centre projected onto the floor
  double heading_rad = 0.0;
  LegAngles left;
  LegAngles right;
};

struct WalkPlan {
  GaitPath path;
  std::vector<Footstep> footsteps;
  std::vector<WalkSample> samples;  ///< from 0 to duration_s inclusive
  double duration_s = 0.0;
  int step_count() const { return static_cast<int>(footsteps.size()); }
};

struct WalkRequest {
  Vec3 start_m = Vec3::Zero();  ///< a floor point (z: floor height)
  double start_heading_rad = 0.0;
  Vec3 goal_m = Vec3::Zero();
  std::string goal_name = "goal";  ///< named in the no_path reason
};

struct WalkResult {
  std::optional<WalkPlan> plan;
  std::string no_path;  ///< why not (names the goal); empty when there is a plan
};

/// Step progress along an existing path (Eq. 45-48) and the sampled trajectory.
WalkPlan plan_steps(const GaitPath& path, double start_heading_rad, const GaitCycle& cycle, const WalkParameters& parameters = {});

/// Path-finding on `graph` then plan_steps. Deterministic: the same inputs give the same plan.
WalkResult plan_walk(const FloorGraph& graph, const WalkRequest& request, const GaitCycle& cycle, const WalkParameters& parameters = {});

}  // namespace veritas::sim
