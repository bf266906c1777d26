#pragma once
// Dynamics trainer (seed §3.2.4.3): from strength statements ("this person can just hold this
// mass in this posture with this bone") to the torque factors f_tau of Eq. 1
// (tau_max = tau_min + f_tau * tau_base).
//
// For each statement the posture is applied by forward kinematics (no ODE), the point mass is put
// at its point on the bone, and every joint on the path from the root to the loaded bone gets the
// static holding torque: minus the gravity moment sum_i (c_i - p_j) x (m_i g) over the bones distal
// to the joint and the point mass.
//
// Per-axis decision (matches HumanoidBody's motors, humanoid_body.cpp): the ODE motors bound each
// motor axis separately by tau_max, so a statement holds exactly in simulation when
// tau_max = max over the motor axes of |holding torque component on that axis|, not the norm.
// The motor axes are:
//   - 1 DoF (dHinge): the DoF axis; the other two components are carried by the hinge constraint.
//   - 2 DoF (dUniversal): axis 1 = the first DoF axis fixed in the parent, axis 2 = the second DoF
//     axis fixed in the child; the component on axis1 x axis2 is carried by the constraint. The
//     components are the solution of tau = t1 a1 + t2 a2 + t3 (a1 x a2) (projections for
//     orthogonal axes).
//   - 3 DoF (dBall + user AMotor): the three axes of the parent bone's frame (the joint frame);
//     for joints on the massless root bone, HumanoidBody's parent body is the Pelvis, so its axes
//     are used (the Pelvis_joint itself has no motor in HumanoidBody: its root axes are used).
// The norm is reported too (norm >= per-axis maximum; using it would over-train multi-axis loads).
// Range-of-motion stops are assumed not engaged (the postures lie inside the range of motion).
// Statics only: the needs hold the posture at rest; accelerations need more. Every joint is set to
// exactly its need (no margin), so a statement holds in ODE with the exact LCP step; see
// TrainingScope for QuickStep.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/skeleton.hpp"

#include <span>
#include <string>
#include <vector>

namespace veritas::sim {

inline const Vec3 kDefaultTrainerGravity(0.0, 0.0, -9.81);

/// "This person can just hold `mass_kg` in `posture` with `bone`."
struct StrengthStatement {
  Configuration posture;
  double mass_kg = 0.0;
  int bone = -1;
  /// Where the mass sits: a PoI (index, must lie on `bone`), else `offset_m` in the bone frame when
  /// `use_offset`, else the bone's default PoI (default_load_poi), else the bone's centre of mass.
  int poi = -1;
  bool use_offset = false;
  Vec3 offset_m = Vec3::Zero();
  std::string label;
};

/// The PoI a load on `bone` sits at by default: the palm for a hand (RightPalm / LeftPalm), else
/// the first PoI on the bone, else -1.
int default_load_poi(const Skeleton& skeleton, int bone);

/// World position of a statement's point mass in its posture.
Vec3 load_point(const Skeleton& skeleton, const BodyPose& pose, const StrengthStatement& statement);

/// Gravity moment about `joint`'s centre: sum over the bones distal to the joint of
/// (c_i - p_j) x (m_i g), plus (load - p_j) x (mass g) when `load_distal`. World axes.
Vec3 gravity_moment(const Skeleton& skeleton, const BodyPose& pose, int joint, const Vec3& gravity,
                    const Vec3& load_position, double load_mass_kg, bool load_distal);

/// World axes of the joint's motors in this pose (1, 2 or 3 axes, see above).
std::vector<Vec3> motor_axes(const Skeleton& skeleton, const BodyPose& pose, int joint);
/// Components of a holding torque (world) on the joint's motor axes (constraint part removed).
std::vector<double> motor_axis_components(const Skeleton& skeleton, const BodyPose& pose, int joint,
                                          const Vec3& torque_world);

struct StatementTorques {
  std::vector<int> path_joints;            ///< root -> loaded bone
  std::vector<Vec3> holding_torque_nm;     ///< per joint (world); zero off the path
  std::vector<double> required_nm;         ///< per joint: max |motor-axis component|; 0 off the path
  std::vector<double> norm_nm;             ///< per joint: |holding torque|
};

/// Which joints on a statement's path the trainer sets.
enum class TrainingScope {
  /// Every joint from the root to the loaded bone (seed §3.2.4.3 as stated). Caveat: a torso joint
  /// trained to exactly its need holds the upper body above it as a saturated inverted pendulum, an
  /// unstable equilibrium. With the exact LCP step (PhysicsWorld::Stepper::Exact) the stated load is
  /// held; with QuickStep (50 iterations) the solver residual lets the torso fold (~27 deg in 1 s
  /// with 2 kg at the palm, arm forward) and a saturated shoulder creep (~6 deg/s).
  WholePath,
  /// Only the path joints whose child bone is not in the Torso group (the limb or the neck that
  /// carries the load); the torso joints keep their factor (their needs are still reported).
  LimbOnly,
};

struct DynamicsTrainingResult {
  std::vector<double> factors;             ///< per joint f_tau (unloaded joints: unchanged)
  std::vector<double> required_torque_nm;  ///< per joint: largest need over the statements (0 unloaded)
  std::vector<bool> loaded;                ///< per joint: on some statement's path
  std::vector<bool> trained;               ///< per joint: its factor was set (loaded and in scope)
  std::vector<int> deciding_statement;     ///< per joint: statement with the largest need, or -1
  std::vector<bool> unattainable;          ///< need > tau_min but tau_base <= 0 (factor unchanged)
  std::vector<StatementTorques> statements;
};

/// The static torques of one statement.
StatementTorques statement_torques(const Skeleton& skeleton, const StrengthStatement& statement,
                                   const Vec3& gravity = kDefaultTrainerGravity);

/// Trains the factors. A joint takes the largest factor any statement needs, never below 0
/// (a need below tau_min gives 0); joints no statement loads (or out of `scope`) keep their factor.
/// Throws std::invalid_argument for a bad bone, PoI, mass or posture size.
DynamicsTrainingResult train_dynamics(const Skeleton& skeleton, std::span<const StrengthStatement> statements,
                                      const Vec3& gravity = kDefaultTrainerGravity,
                                      TrainingScope scope = TrainingScope::WholePath);

/// A copy of `skeleton` with the trained factors written into every joint's torque.
Skeleton apply_dynamics_training(const Skeleton& skeleton, const DynamicsTrainingResult& result);

}  // namespace veritas::sim
