// Dynamics trainer (seed §3.2.4.3): see dynamics_trainer.hpp for the model and the per-axis choice.
#include "veritas/sim/dynamics_trainer.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

void validate(const Skeleton& skeleton, const StrengthStatement& s) {
  const std::string who = s.label.empty() ? std::string("strength statement") : "strength statement '" + s.label + "'";
  if (s.bone < 0 || idx(s.bone) >= skeleton.bones.size()) throw std::invalid_argument(who + ": bad bone index");
  if (!(s.mass_kg >= 0.0) || !std::isfinite(s.mass_kg)) throw std::invalid_argument(who + ": mass must be finite and >= 0");
  if (s.posture.dof_angles_rad.size() != idx(skeleton.dof_count)) throw std::invalid_argument(who + ": posture has the wrong DoF count");
  if (s.poi >= 0) {
    if (idx(s.poi) >= skeleton.pois.size()) throw std::invalid_argument(who + ": bad PoI index");
    if (skeleton.pois[idx(s.poi)].bone != s.bone) throw std::invalid_argument(who + ": the PoI is not on the loaded bone");
  }
}

// The bone whose axes HumanoidBody's 3-DoF drive uses for `joint` (its ODE parent body).
int drive_frame_bone(const Skeleton& skeleton, int joint) {
  const Joint& j = skeleton.joints[idx(joint)];
  if (j.parent_bone != skeleton.root_bone()) return j.parent_bone;
  const int pelvis = skeleton.find_bone("Pelvis");
  if (pelvis < 0 || skeleton.joint_of_bone(pelvis) == joint) return j.parent_bone;
  return pelvis;  // root folding: LowerTorso_joint hangs on the Pelvis body
}

}  // namespace

int default_load_poi(const Skeleton& skeleton, int bone) {
  const std::string& name = skeleton.bones[idx(bone)].name;
  if (name == "RightHand" || name == "LeftHand") {
    const int palm = skeleton.find_poi(name.substr(0, name.size() - 4) + "Palm");
    if (palm >= 0 && skeleton.pois[idx(palm)].bone == bone) return palm;
  }
  for (std::size_t p = 0; p < skeleton.pois.size(); ++p)
    if (skeleton.pois[p].bone == bone) return static_cast<int>(p);
  return -1;
}

Vec3 load_point(const Skeleton& skeleton, const BodyPose& pose, const StrengthStatement& s) {
  if (s.poi >= 0) return pose.poi_position(skeleton, s.poi);
  if (s.use_offset) return pose.bone_frames[idx(s.bone)] * s.offset_m;
  const int poi = default_load_poi(skeleton, s.bone);
  if (poi >= 0) return pose.poi_position(skeleton, poi);
  return pose.bone_com(skeleton, s.bone);
}

Vec3 gravity_moment(const Skeleton& skeleton, const BodyPose& pose, int joint, const Vec3& gravity,
                    const Vec3& load_position, double load_mass_kg, bool load_distal) {
  const Vec3 centre = pose.joint_position(skeleton, joint);
  Vec3 m = Vec3::Zero();
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    const int jb = skeleton.bones[b].parent_joint;
    if (jb < 0 || !skeleton.joint_is_ancestor(joint, jb)) continue;
    m += (pose.bone_com(skeleton, static_cast<int>(b)) - centre).cross(skeleton.bones[b].mass_kg * gravity);
  }
  if (load_distal) m += (load_position - centre).cross(load_mass_kg * gravity);
  return m;
}

std::vector<Vec3> motor_axes(const Skeleton& skeleton, const BodyPose& pose, int joint) {
  const Joint& j = skeleton.joints[idx(joint)];
  const Mat3 parent = pose.bone_frames[idx(j.parent_bone)].linear();
  const Mat3 child = pose.bone_frames[idx(j.child_bone)].linear();
  std::vector<Vec3> axes;
  if (j.dofs.size() == 1) {
    axes.push_back((parent * j.dofs[0].axis).normalized());
  } else if (j.dofs.size() == 2) {
    axes.push_back((parent * j.dofs[0].axis).normalized());  // ODE axis 1: fixed in the parent
    axes.push_back((child * j.dofs[1].axis).normalized());   // ODE axis 2: fixed in the child
  } else {
    const Mat3 frame = pose.bone_frames[idx(drive_frame_bone(skeleton, joint))].linear();
    for (int d = 0; d < 3; ++d) axes.push_back(frame.col(d));
  }
  return axes;
}

std::vector<double> motor_axis_components(const Skeleton& skeleton, const BodyPose& pose, int joint,
                                          const Vec3& torque_world) {
  const std::vector<Vec3> axes = motor_axes(skeleton, pose, joint);
  std::vector<double> out;
  if (axes.size() == 1) {
    out.push_back(torque_world.dot(axes[0]));
  } else if (axes.size() == 2) {
    // tau = t1 a1 + t2 a2 + t3 (a1 x a2): the constraint carries t3.
    Mat3 a;
    a.col(0) = axes[0];
    a.col(1) = axes[1];
    a.col(2) = axes[0].cross(axes[1]);
    const Vec3 t = a.colPivHouseholderQr().solve(torque_world);
    out = {t[0], t[1]};
  } else {
    for (const Vec3& ax : axes) out.push_back(torque_world.dot(ax));
  }
  return out;
}

StatementTorques statement_torques(const Skeleton& skeleton, const StrengthStatement& statement, const Vec3& gravity) {
  validate(skeleton, statement);
  const std::size_t n = skeleton.joints.size();
  StatementTorques out;
  out.holding_torque_nm.assign(n, Vec3::Zero());
  out.required_nm.assign(n, 0.0);
  out.norm_nm.assign(n, 0.0);
  for (int j = skeleton.joint_of_bone(statement.bone); j >= 0; j = skeleton.joints[idx(j)].parent_joint) out.path_joints.push_back(j);
  std::reverse(out.path_joints.begin(), out.path_joints.end());
  if (out.path_joints.empty()) return out;
  const BodyPose pose = forward_kinematics(skeleton, statement.posture);
  const Vec3 load = load_point(skeleton, pose, statement);
  for (int j : out.path_joints) {
    // What the joint must apply to its child to cancel the gravity moment of everything distal.
    const Vec3 hold = -gravity_moment(skeleton, pose, j, gravity, load, statement.mass_kg, true);
    double need = 0.0;
    for (double c : motor_axis_components(skeleton, pose, j, hold)) need = std::max(need, std::abs(c));
    out.holding_torque_nm[idx(j)] = hold;
    out.required_nm[idx(j)] = need;
    out.norm_nm[idx(j)] = hold.norm();
  }
  return out;
}

DynamicsTrainingResult train_dynamics(const Skeleton& skeleton, std::span<const StrengthStatement> statements,
                                      const Vec3& gravity, TrainingScope scope) {
  const std::size_t n = skeleton.joints.size();
  DynamicsTrainingResult r;
  r.factors.resize(n);
  for (std::size_t j = 0; j < n; ++j) r.factors[j] = skeleton.joints[j].torque.factor;
  r.required_torque_nm.assign(n, 0.0);
  r.loaded.assign(n, false);
  r.trained.assign(n, false);
  r.deciding_statement.assign(n, -1);
  r.unattainable.assign(n, false);
  for (const StrengthStatement& s : statements) r.statements.push_back(statement_torques(skeleton, s, gravity));
  for (std::size_t si = 0; si < r.statements.size(); ++si) {
    for (int j : r.statements[si].path_joints) {
      const double need = r.statements[si].required_nm[idx(j)];
      if (!r.loaded[idx(j)] || need > r.required_torque_nm[idx(j)]) {
        r.required_torque_nm[idx(j)] = need;
        r.deciding_statement[idx(j)] = static_cast<int>(si);
      }
      r.loaded[idx(j)] = true;
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (!r.loaded[j]) continue;
    if (scope == TrainingScope::LimbOnly && skeleton.bones[idx(skeleton.joints[j].child_bone)].group == BoneGroup::Torso) continue;
    r.trained[j] = true;
    const JointTorque& t = skeleton.joints[j].torque;
    const double excess = r.required_torque_nm[j] - t.min_nm;
    if (excess <= 0.0) {
      r.factors[j] = 0.0;  // tau_min alone holds it
    } else if (t.base_nm > 0.0) {
      r.factors[j] = excess / t.base_nm;
    } else {
      r.unattainable[j] = true;  // no base torque to scale: keep the factor
    }
  }
  return r;
}

Skeleton apply_dynamics_training(const Skeleton& skeleton, const DynamicsTrainingResult& result) {
  if (result.factors.size() != skeleton.joints.size()) throw std::invalid_argument("dynamics training result does not match the skeleton");
  Skeleton out = skeleton;
  for (std::size_t j = 0; j < out.joints.size(); ++j) out.joints[j].torque.factor = result.factors[j];
  return out;
}

}  // namespace veritas::sim
