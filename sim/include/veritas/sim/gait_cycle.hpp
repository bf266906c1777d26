#pragma once
// Gait cycles (seed §3.3.2.2, Figure 31): the sagittal angles of hip, knee and ankle over the
// cycle-normalised time t in [0, 1] (one stride, right heel strike to right heel strike), the
// heel-strike and toe-off times of both feet, the cadence and each leg's step length, all from
// the user model's GaitCapabilities.
//
// Angles follow the normative curves of normal walking (data/table in gait_cycle.cpp: a table at
// 5 % of the cycle shaped after Perry & Burnfield, "Gait Analysis", 2nd ed. 2010, and Winter, "The
// Biomechanics and Motor Control of Human Gait", 1991; an estimate read off their published
// curves, its peaks those of REFERENCE.md). The table's stance is 60 % of the cycle; a user's
// stance fraction s time-warps it: the table's stance [0, 0.6] maps onto [0, s] and its swing onto
// [s, 1], so that heel strike and toe-off land where the user's timing puts them.
// Signs: hip flexion +, knee flexion +, ankle dorsiflexion + (plantarflexion -); the skeleton's
// UpperLeg_joint "flexion", Knee_joint "flexion" and Ankle_joint "dorsiflexion" DoFs.
#include "veritas/sim/user_model.hpp"

namespace veritas::sim {

enum class Foot { Left, Right };
std::string_view foot_name(Foot foot);  ///< "left", "right"

/// One leg's sagittal angles (rad).
struct LegAngles {
  double hip_flexion_rad = 0.0;
  double knee_flexion_rad = 0.0;
  double ankle_dorsiflexion_rad = 0.0;
};

/// The normative curves at the table's own timing (stance 60 %), t in [0, 1] (wrapped).
LegAngles normative_leg_angles(double t);

class GaitCycle {
 public:
  /// Throws std::invalid_argument naming the field (/gait/cadence_steps_per_min, ...) when a value
  /// is out of the ranges of GaitCapabilities.
  explicit GaitCycle(const GaitCapabilities& gait);

  const GaitCapabilities& capabilities() const { return gait_; }
  /// One stride, two steps: 2 * 60 / cadence (s).
  double cycle_duration_s() const { return 120.0 / gait_.cadence_steps_per_min; }
  double step_duration_s() const { return 60.0 / gait_.cadence_steps_per_min; }
  double step_length_m(Foot foot) const { return foot == Foot::Left ? gait_.step_length_left_m : gait_.step_length_right_m; }
  /// Left and right step: the stride (m).
  double stride_length_m() const { return gait_.step_length_left_m + gait_.step_length_right_m; }
  /// Normalised times: the right heel strikes at 0, the left at 0.5; each foot lifts off
  /// stance_fraction after its own heel strike (wrapped into [0, 1)).
  double heel_strike_time(Foot foot) const { return foot == Foot::Right ? 0.0 : 0.5; }
  double toe_off_time(Foot foot) const;
  /// Both feet on the ground, per cycle: 2 (stance_fraction - 0.5) (0 when running-like timing).
  double double_support_fraction() const;
  /// The leg's angles at cycle time t (the right foot's cycle; the left leg runs half a cycle
  /// behind), with the user's stance fraction.
  LegAngles leg_angles(Foot foot, double t) const;

 private:
  GaitCapabilities gait_;
};

}  // namespace veritas::sim
