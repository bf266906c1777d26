#include "veritas/sim/press_force.hpp"

#include "veritas/sim/joint_strength.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace veritas::sim {

PressDemand press_demand(const Scene& scene, std::string_view chain, const std::vector<double>& from, const std::vector<double>& to,
                         const Vec3& at_m, int effectors) {
  PressDemand out;
  const std::vector<double> values = scene.dof_values(chain);
  if (values.size() != from.size() || values.size() != to.size() || effectors < 1) return out;
  // Which way the chain is pressed: only the rates' signs count in the static effort (resistance
  // opposes the motion, a spring pushes towards its velocity).
  std::vector<double> rates(values.size(), 0.0), accelerations(values.size(), 0.0);
  for (std::size_t k = 0; k < values.size(); ++k) rates[k] = to[k] > from[k] ? 1.0 : to[k] < from[k] ? -1.0 : 0.0;
  const std::vector<Vec3> jacobian = scene.chain_point_jacobian(chain, values, at_m);
  Vec3 direction = Vec3::Zero();
  for (std::size_t k = 0; k < jacobian.size(); ++k) direction += jacobian[k] * (to[k] - from[k]);
  if (!(direction.norm() > 1e-12)) return out;
  out.direction = direction.normalized();
  // F = f d with J^T (f d) = Q in the least-squares sense: f = sum_k (J_k . d) Q_k / sum_k (J_k . d)^2.
  const Scene::DofChainEffort effort = scene.dof_chain_effort(chain, values, rates, accelerations);
  double along = 0.0, q = 0.0;
  for (std::size_t k = 0; k < jacobian.size(); ++k) {
    const double jd = jacobian[k].dot(out.direction);
    along += jd * jd;
    q += jd * effort.static_effort[k];
  }
  if (along > 1e-18) out.needed_n = std::max(0.0, q / along) / static_cast<double>(effectors);
  return out;
}

PressLimit press_force_limit(const Skeleton& skeleton, const Configuration& c, const BodyPose& pose, int bone, const std::vector<double>& max_torque_nm,
                             const Vec3& at_m, const Vec3& direction) {
  PressLimit limit{std::numeric_limits<double>::infinity(), -1};
  for (int j = skeleton.joint_of_bone(bone); j >= 0; j = skeleton.joints[static_cast<std::size_t>(j)].parent_joint) {
    const Joint& joint = skeleton.joints[static_cast<std::size_t>(j)];
    if (joint.parent_joint < 0) break;  // the root's joint: the fixed or driven root carries it
    const Mat3 frame = pose.bone_frames[static_cast<std::size_t>(joint.parent_bone)].linear();
    const Vec3 lever = at_m - pose.bone_frames[static_cast<std::size_t>(joint.child_bone)].translation();
    std::array<Vec3, 3> axes;
    const int count = motor_axes(joint, c.joint_angles(joint), axes);
    const double tau_max = std::max(0.0, max_torque_nm[static_cast<std::size_t>(j)]);
    for (int a = 0; a < count; ++a) {
      const double per_newton = std::abs((frame * axes[static_cast<std::size_t>(a)]).cross(lever).dot(direction));
      if (per_newton > 1e-9 && tau_max / per_newton < limit.force_n) limit = {tau_max / per_newton, j};
    }
  }
  return limit;
}

}  // namespace veritas::sim
