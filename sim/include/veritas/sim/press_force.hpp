#pragma once
// Level 2: what a hand presses a DoF-chain's object with while a push is in contact (force-controlled
// contact; seed §6.1.2.1: "if the body part is interacting with an object, extra torque is needed").
//
// A posture-driven arm cannot press: ODE's iterative solver carries only part of the arm's motor
// torque through the gram-light finger bodies to the contact (the index fingertip sank 4.5 mm into
// the automotive door and moved it 0 deg against its 0.3 N m spring, docs/physics.md "Pushing").
// So while the effector touches the object, the force the chain needs at its current value (its
// weight, resistance and springs as the rules left them, the level-1 load of Scene::dof_chain_effort)
// plus a margin acts on the object at the PoI, and its reaction on the effector's bone: the arm's
// motors must hold that reaction, so its joints carry tau = J^T F within their limits (Eq. 1 with the
// user's factors and the torque-velocity relation, humanoid_body.hpp), and a weak arm gives way.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/math.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/skeleton.hpp"

#include <string_view>
#include <vector>

namespace veritas::sim {

/// Estimate: the press exceeds the chain's static need by this share, so that the object moves
/// onto its path rather than being only held (20 %: the automotive door's 0.34 N m need then leaves
/// 0.07 N m to turn its 0.002 kg m^2 through the latch's 4 deg in about 0.07 s; no source gives how
/// much harder than needed people press).
inline constexpr double kPressMargin = 0.2;

/// One effector's press at a point of a chain's object.
struct PressDemand {
  Vec3 direction = Vec3::Zero();  ///< unit: the way the point moves from the chain's `from` towards `to`; zero if it does not
  double needed_n = 0.0;          ///< along `direction`, this effector's share of what the chain needs now (>= 0: a press only pushes)
};

/// What pressing the chain from its current values towards `to` (from `from`) takes at `at_m`, a
/// point on the moved object, shared by `effectors` (>= 1) pressing at once: the least force F with
/// J^T F = Q along the push direction (Q: Scene::dof_chain_effort's static part, the rates' signs
/// towards `to`; J: the point's Jacobian).
PressDemand press_demand(const Scene& scene, std::string_view chain, const std::vector<double>& from, const std::vector<double>& to,
                         const Vec3& at_m, int effectors);

/// The largest force along `direction` at `at_m` that the joints from `bone`'s joint to the root can
/// press with: over their motor axes e (world), max_torque_nm[j] / |(e x (at - joint centre)) . direction|
/// (configuration `c`, its frames `pose`), and the joint that bounds it (-1: none does). The arm's own
/// weight is left to its motors.
struct PressLimit {
  double force_n = 0.0;
  int joint = -1;
};
PressLimit press_force_limit(const Skeleton& skeleton, const Configuration& c, const BodyPose& pose, int bone, const std::vector<double>& max_torque_nm,
                             const Vec3& at_m, const Vec3& direction);

}  // namespace veritas::sim
