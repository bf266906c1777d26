// The humanoid in ODE (seed §3.2.1, §3.2.4). See humanoid_body.hpp for the design in brief.
//
// ODE conventions this file relies on (checked by humanoid_body_test):
//  - a body's origin is its centre of mass: body b sits at bone_frame_b * com_b with the bone's
//    axes, so bone_frame = (R, p - R com).
//  - ODE measures hinge, universal and AMotor angles and rates as body1 relative to body2 about
//    the axis (rate = axis · (w1 - w2)). Every axis is therefore given negated: ODE's angle about
//    -a of the child (body2) relative to the parent (body1) is then the skeleton's DoF angle about
//    a, and the ODE stops take the range of motion as it is.
//  - hinge and universal angles are relative to the poses at joint creation: joints are made with
//    every body in the zero posture, then the bodies are moved to the configuration.
#include "veritas/sim/humanoid_body.hpp"

#include "ode_conversions.hpp"

#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/joint_strength.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {

namespace {

using namespace ode_conversions;

int param(int base, int axis) { return base + dParamGroup * axis; }

// ODE's rotational stops are effective only within [-pi, pi].
double stop_value(double angle_rad) { return std::clamp(angle_rad, -kPi, kPi); }

// Range-of-motion stops are stiffer than the world's joints (ERP 0.2): a limb driven into its stop
// by a strong torque overshoots less.
constexpr double kStopErp = 0.8;
constexpr double kStopRelease_rad = 0.5 * kPi / 180.0;

bool finite3(const dReal* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

double clamp_speed(double v, double max) { return std::clamp(v, -max, max); }

}  // namespace

HumanoidBody::HumanoidBody(const Skeleton& skeleton, const Configuration& configuration, PhysicsWorld& world,
                           const HumanoidBodyOptions& options)
    : skeleton_(skeleton), world_(world), options_(options) {
  pelvis_bone_ = skeleton.find_bone("Pelvis");
  pelvis_joint_ = skeleton.find_joint("Pelvis_joint");
  lower_torso_joint_ = skeleton.find_joint("LowerTorso_joint");
  if (pelvis_bone_ < 0 || pelvis_joint_ < 0 || lower_torso_joint_ < 0)
    throw std::invalid_argument("HumanoidBody: the skeleton needs Pelvis, Pelvis_joint and LowerTorso_joint");
  if (static_cast<int>(configuration.dof_angles_rad.size()) != skeleton.dof_count)
    throw std::invalid_argument("HumanoidBody: configuration does not match the skeleton");
  for (const Joint& j : skeleton.joints) {
    if (j.parent_bone == skeleton.root_bone() && j.child_bone != pelvis_bone_ && &j != &skeleton.joints[static_cast<std::size_t>(lower_torso_joint_)])
      throw std::invalid_argument("HumanoidBody: only Pelvis_joint and LowerTorso_joint may sit on the root bone");
    if (j.dofs.size() == 3) (void)decompose_euler(Mat3::Identity(), j.dofs[0].axis, j.dofs[1].axis, j.dofs[2].axis);
    if (j.dofs.size() == 2 && std::abs(j.dofs[0].axis.dot(j.dofs[1].axis)) > 1e-9)
      throw std::invalid_argument("HumanoidBody: a 2-DoF joint needs perpendicular axes: " + j.name);
  }
  bones_.resize(skeleton.bones.size());
  body_origin_in_bone_m_.resize(skeleton.bones.size());
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) body_origin_in_bone_m_[b] = skeleton.bones[b].com_m;
  joints_.resize(skeleton.joints.size());
  max_torque_nm_.resize(skeleton.joints.size());
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) max_torque_nm_[j] = skeleton.joints[j].torque.max_nm();  // Eq. 1
  pelvis_angles_rad_.assign(skeleton.joints[static_cast<std::size_t>(pelvis_joint_)].dofs.size(), 0.0);

  Configuration zero = configuration;
  std::fill(zero.dof_angles_rad.begin(), zero.dof_angles_rad.end(), 0.0);
  build_bodies(zero);
  build_joints();
  exclude_pairs_touching_at_rest();
  init_welds();
  set_configuration(configuration);
  if (options_.fixed_root) fix_root();
  set_level(options_.level);
}

HumanoidBody::~HumanoidBody() {
  detach_all();
  release_root();
  for (JointBody& jb : joints_)
    for (dJointID id : {jb.main, jb.drive, jb.stops})
      if (id != nullptr) dJointDestroy(id);
  for (BoneBody& bb : bones_) {
    if (bb.geom != nullptr) dGeomDestroy(bb.geom);
    if (bb.body != nullptr) dBodyDestroy(bb.body);
  }
}

void HumanoidBody::build_bodies(const Configuration& zero) {
  const BodyPose pose = forward_kinematics(skeleton_, zero);
  for (std::size_t b = 0; b < skeleton_.bones.size(); ++b) {
    const Bone& bone = skeleton_.bones[b];
    if (static_cast<int>(b) == skeleton_.root_bone()) continue;  // RootBone: a massless point, folded
    if (!(bone.mass_kg > 0.0)) throw std::invalid_argument("HumanoidBody: bone without mass: " + bone.name);
    BoneBody& bb = bones_[b];
    bb.body = dBodyCreate(world_.world());
    // ODE wants the body origin at the centre of mass: inertia about the CoM, in the bone's axes.
    dMass m;
    Mat3 i = bone.inertia_kgm2;
    const double lowest = Eigen::SelfAdjointEigenSolver<Mat3>(i, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
    if (lowest < options_.min_principal_inertia_kgm2) i += (options_.min_principal_inertia_kgm2 - lowest) * Mat3::Identity();
    dMassSetParameters(&m, bone.mass_kg, 0, 0, 0, i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2));
    dBodySetMass(bb.body, &m);
    const Shape& s = bone.shape;
    switch (s.kind) {
      case Shape::Kind::Box: bb.geom = dCreateBox(world_.avatar_space(), s.box_size_m.x(), s.box_size_m.y(), s.box_size_m.z()); break;
      case Shape::Kind::Sphere: bb.geom = dCreateSphere(world_.avatar_space(), s.radius_m); break;
      case Shape::Kind::Capsule:  // ODE's length is the cylinder's, without the caps
        bb.geom = dCreateCapsule(world_.avatar_space(), s.radius_m, std::max(0.0, s.length_m - 2.0 * s.radius_m));
        break;
      case Shape::Kind::Point: break;
    }
    if (bb.geom != nullptr) {
      set_geom_offset(b);
      world_.set_group(bb.geom, collision_group_of(bone.group), owner_id(static_cast<int>(b)));
    }
  }
  frames_scratch_ = pose.bone_frames;
  set_pose_from_frames(frames_scratch_);
}

void HumanoidBody::set_geom_offset(std::size_t b) {
  const Bone& bone = skeleton_.bones[b];
  BoneBody& bb = bones_[b];
  // Debian's ODE 0.16 does not free a geom's offset when dGeomSetBody moves it to another body:
  // clear it first (a no-op on a geom without one), or a split hand leaks its fingers' offsets.
  if (dGeomGetBody(bb.geom) != nullptr) dGeomClearOffset(bb.geom);
  dGeomSetBody(bb.geom, bb.body);
  const Vec3 offset = bone.shape_pose.translation() - body_origin_in_bone_m_[b];
  dGeomSetOffsetPosition(bb.geom, offset.x(), offset.y(), offset.z());
  dMatrix3 r;
  to_ode(bone.shape_pose.linear(), r);
  dGeomSetOffsetRotation(bb.geom, r);
}

void HumanoidBody::exclude_pairs_touching_at_rest() {
  // The primitives are fitted to segments, not to the skin: in the zero posture some bones of
  // different groups overlap without being joined (the neck's capsule and the upper arms, the
  // upper arms and the torso beside them). Those pairs are neighbours by construction; a
  // self-collision test between them would report the body's own build, so they never collide.
  for (std::size_t a = 0; a < bones_.size(); ++a) {
    for (std::size_t b = a + 1; b < bones_.size(); ++b) {
      if (bones_[a].geom == nullptr || bones_[b].geom == nullptr) continue;
      const BoneGroup ga = skeleton_.bones[a].group, gb = skeleton_.bones[b].group;
      if (ga == gb || dAreConnected(bones_[a].body, bones_[b].body)) continue;
      if (PhysicsWorld::touching(bones_[a].geom, bones_[b].geom))
        world_.exclude_pair(owner_id(static_cast<int>(a)), owner_id(static_cast<int>(b)));
    }
  }
}

void HumanoidBody::build_joints() {
  // Bodies are in the zero posture (joint frames = parent bone axes).
  for (std::size_t j = 0; j < skeleton_.joints.size(); ++j) {
    const Joint& joint = skeleton_.joints[j];
    JointBody& jb = joints_[j];
    jb.joint = static_cast<int>(j);
    jb.child_bone = joint.child_bone;
    if (static_cast<int>(j) == pelvis_joint_) {
      jb.kind = Kind::Root;
      continue;
    }
    jb.parent_bone = joint.parent_bone == skeleton_.root_bone() ? pelvis_bone_ : joint.parent_bone;
    jb.anchor_in_parent_m = joint.offset_m;
    dBodyID parent = body(jb.parent_bone), child = body(jb.child_bone);
    const Vec3 anchor = bone_frame(jb.child_bone).translation();
    const Mat3 rp = body_rotation(jb.parent_bone);
    const std::size_t n = joint.dofs.size();
    if (n == 1) {
      jb.kind = Kind::Hinge;
      jb.main = dJointCreateHinge(world_.world(), nullptr);
      dJointAttach(jb.main, parent, child);
      dJointSetHingeAnchor(jb.main, anchor.x(), anchor.y(), anchor.z());
      const Vec3 a = -(rp * joint.dofs[0].axis);
      dJointSetHingeAxis(jb.main, a.x(), a.y(), a.z());
    } else if (n == 2) {
      jb.kind = Kind::Universal;
      jb.main = dJointCreateUniversal(world_.world(), nullptr);
      dJointAttach(jb.main, parent, child);
      dJointSetUniversalAnchor(jb.main, anchor.x(), anchor.y(), anchor.z());
      const Vec3 a1 = -(rp * joint.dofs[0].axis), a2 = -(rp * joint.dofs[1].axis);
      // Each setter recomputes ODE's references with the other axis, whose default (body axes:
      // axis1 = x, axis2 = y) must not be parallel to the new one.
      const Vec3 b1 = joint.dofs[0].axis, b2 = joint.dofs[1].axis;  // in the bodies' own axes
      if (std::abs(b1.y()) < 0.5) {
        dJointSetUniversalAxis1(jb.main, a1.x(), a1.y(), a1.z());
        dJointSetUniversalAxis2(jb.main, a2.x(), a2.y(), a2.z());
      } else if (std::abs(b2.x()) < 0.5) {
        dJointSetUniversalAxis2(jb.main, a2.x(), a2.y(), a2.z());
        dJointSetUniversalAxis1(jb.main, a1.x(), a1.y(), a1.z());
      } else {  // axis1 along y, axis2 along x: go through a third direction
        const Vec3 c = rp * b1.cross(b2);
        dJointSetUniversalAxis1(jb.main, c.x(), c.y(), c.z());
        dJointSetUniversalAxis2(jb.main, a2.x(), a2.y(), a2.z());
        dJointSetUniversalAxis1(jb.main, a1.x(), a1.y(), a1.z());
      }
    } else {
      jb.kind = Kind::Ball;
      jb.main = dJointCreateBall(world_.world(), nullptr);
      dJointAttach(jb.main, parent, child);
      dJointSetBallAnchor(jb.main, anchor.x(), anchor.y(), anchor.z());
      // Drive: three orthonormal axes fixed in the parent (Eq. 33 sets their velocities).
      jb.drive = dJointCreateAMotor(world_.world(), nullptr);
      dJointAttach(jb.drive, parent, child);
      dJointSetAMotorMode(jb.drive, dAMotorUser);
      dJointSetAMotorNumAxes(jb.drive, 3);
      for (int d = 0; d < 3; ++d) {
        const Vec3 a = -rp.col(d);
        dJointSetAMotorAxis(jb.drive, d, 1, a.x(), a.y(), a.z());
      }
    }
    // Range-of-motion stops on a separate user-mode AMotor with no motor: ODE's own hinge and
    // universal stops turn a powered joint at its stop into an explicit fmax torque, which tips the
    // gram-light finger bones over. Axes: the first DoF fixed in the parent, the last in the child
    // (a 2-DoF joint's second axis is fixed in the child), the middle one of a 3-DoF joint global
    // and updated every step; angles are set before every step.
    jb.stops = dJointCreateAMotor(world_.world(), nullptr);
    dJointAttach(jb.stops, parent, child);
    dJointSetAMotorMode(jb.stops, dAMotorUser);
    dJointSetAMotorNumAxes(jb.stops, static_cast<int>(n));
    for (std::size_t d = 0; d < n; ++d) {
      const Vec3 a = -(rp * joint.dofs[d].axis);
      const int rel = d == 0 ? 1 : (d + 1 == n ? 2 : 0);
      dJointSetAMotorAxis(jb.stops, static_cast<int>(d), rel, a.x(), a.y(), a.z());
      dJointSetAMotorParam(jb.stops, param(dParamLoStop, static_cast<int>(d)), stop_value(joint.dofs[d].min_rad));
      dJointSetAMotorParam(jb.stops, param(dParamHiStop, static_cast<int>(d)), stop_value(joint.dofs[d].max_rad));
      dJointSetAMotorParam(jb.stops, param(dParamFMax, static_cast<int>(d)), 0.0);
      dJointSetAMotorParam(jb.stops, param(dParamStopERP, static_cast<int>(d)), kStopErp);
    }
    dJointSetFeedback(jb.main, &jb.feedback[0]);
    if (jb.drive != nullptr) dJointSetFeedback(jb.drive, &jb.feedback[1]);
    if (jb.stops != nullptr) dJointSetFeedback(jb.stops, &jb.feedback[2]);
    apply_motor_limits(jb);
  }
}

int HumanoidBody::body_count() const {
  return static_cast<int>(std::count_if(bones_.begin(), bones_.end(), [](const BoneBody& b) { return b.body != nullptr; }));
}

double HumanoidBody::total_mass_kg() const {
  double sum = 0.0;
  for (const BoneBody& bb : bones_) {
    if (bb.body == nullptr || !dBodyIsEnabled(bb.body)) continue;  // a carried bone's mass is in its carrier's body
    dMass m;
    dBodyGetMass(bb.body, &m);
    sum += m.mass;
  }
  return sum;
}

Mat3 HumanoidBody::body_rotation(int bone) const { return to_mat3(dBodyGetRotation(body(bone))); }

Pose3 HumanoidBody::bone_frame(int bone) const {
  if (bone == skeleton_.root_bone()) {
    // The root: Pelvis frame · (Pelvis_joint)^-1.
    const Joint& pj = skeleton_.joints[static_cast<std::size_t>(pelvis_joint_)];
    const Pose3 pelvis = bone_frame(pelvis_bone_);
    Pose3 root = Pose3::Identity();
    root.linear() = pelvis.linear() * joint_rotation(pj, pelvis_angles_rad_).transpose();
    root.translation() = pelvis.translation() - root.linear() * pj.offset_m;
    return root;
  }
  const Mat3 r = body_rotation(bone);
  Pose3 f = Pose3::Identity();
  f.linear() = r;
  f.translation() = vec(dBodyGetPosition(body(bone))) - r * body_origin_in_bone_m_[static_cast<std::size_t>(bone)];
  return f;
}

void HumanoidBody::pose_body(std::size_t b, const Pose3& frame) {
  dBodyID id = bones_[b].body;
  if (id == nullptr) return;
  const Vec3 com = frame * body_origin_in_bone_m_[b];
  // A quaternion: ODE re-orthogonalises a rotation matrix it is given (a sixth of a level-1 step).
  const Quat q(frame.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(id, com.x(), com.y(), com.z());
  dBodySetQuaternion(id, dq);
  dBodySetLinearVel(id, 0, 0, 0);
  dBodySetAngularVel(id, 0, 0, 0);
}

void HumanoidBody::set_pose_from_frames(const std::vector<Pose3>& frames) {
  ++pose_stamp_;
  for (std::size_t b = 0; b < bones_.size(); ++b) pose_body(b, frames[b]);
}

bool HumanoidBody::pose_bones(std::span<const int> bones, const std::vector<Pose3>& frames) {
  if (level_ != SimulationLevel::Kinematic || !attachments_.empty() || frames.size() != bones_.size()) return false;
  ++pose_stamp_;
  for (int b : bones) pose_body(static_cast<std::size_t>(b), frames[static_cast<std::size_t>(b)]);
  return true;
}

void HumanoidBody::set_configuration(const Configuration& configuration) {
  if (static_cast<int>(configuration.dof_angles_rad.size()) != skeleton_.dof_count)
    throw std::invalid_argument("HumanoidBody::set_configuration: configuration does not match the skeleton");
  BodyPose pose;
  pose.bone_frames.swap(frames_scratch_);
  forward_kinematics(skeleton_, configuration, pose);
  frames_scratch_.swap(pose.bone_frames);
  apply_configuration(configuration);
}

void HumanoidBody::set_configuration(const Configuration& configuration, const BodyPose& pose) {
  if (static_cast<int>(configuration.dof_angles_rad.size()) != skeleton_.dof_count || pose.bone_frames.size() != skeleton_.bones.size())
    throw std::invalid_argument("HumanoidBody::set_configuration: configuration or pose does not match the skeleton");
  frames_scratch_.assign(pose.bone_frames.begin(), pose.bone_frames.end());
  apply_configuration(configuration);
}

void HumanoidBody::apply_configuration(const Configuration& configuration) {
  unweld_all();  // every bone takes its own pose
  const Joint& pj = skeleton_.joints[static_cast<std::size_t>(pelvis_joint_)];
  const auto qp = configuration.joint_angles(pj);
  std::copy(qp.begin(), qp.end(), pelvis_angles_rad_.begin());
  set_pose_from_frames(frames_scratch_);

  // The folded joint: its DoF frame is the root's, fixed in the Pelvis by R_Pelvis_joint(q_p).
  JointBody& lt = joints_[static_cast<std::size_t>(lower_torso_joint_)];
  lt.prefix = joint_rotation(pj, pelvis_angles_rad_);
  // Root point in the Pelvis body's axes, from its centre of mass.
  update_pelvis_root_offset();
  lt.anchor_in_parent_m = frames_scratch_[static_cast<std::size_t>(pelvis_bone_)].inverse() *
                          frames_scratch_[static_cast<std::size_t>(lt.child_bone)].translation();
  {
    const Joint& joint = skeleton_.joints[static_cast<std::size_t>(lower_torso_joint_)];
    const Vec3 a0 = -(body_rotation(pelvis_bone_) * lt.prefix.transpose() * joint.dofs[0].axis);
    dJointSetAMotorAxis(lt.stops, 0, 1, a0.x(), a0.y(), a0.z());
  }
  for (JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    const auto a = configuration.joint_angles(skeleton_.joints[static_cast<std::size_t>(jb.joint)]);
    std::copy(a.begin(), a.end(), jb.angles.begin());
    jb.stop_latch = {};
  }
  target_ = configuration;
  clamp_to_range_of_motion(skeleton_, target_);
  if (root_joint_ != nullptr) dJointSetFixed(root_joint_);
  if (root_driven_) {  // it holds the new pose until driven elsewhere
    driven_com_m_ = vec(dBodyGetPosition(body(pelvis_bone_)));
    driven_orientation_ = Quat(body_rotation(pelvis_bone_)).normalized();
  }
  place_attachments();
  status_ = BodyStatus::Ok;
  instability_detail_.clear();
}

void HumanoidBody::update_pelvis_root_offset() {
  const Joint& pj = skeleton_.joints[static_cast<std::size_t>(pelvis_joint_)];
  const JointBody& lt = joints_[static_cast<std::size_t>(lower_torso_joint_)];
  pelvis_root_offset_m_ = lt.prefix.transpose() * (-pj.offset_m) - body_origin_in_bone_m_[static_cast<std::size_t>(pelvis_bone_)];
}

Mat3 HumanoidBody::dof_rotation(const JointBody& jb) const {
  return jb.prefix * body_rotation(jb.parent_bone).transpose() * body_rotation(jb.child_bone);
}

void HumanoidBody::decompose_joint(const JointBody& jb, const Mat3& r, std::array<double, 3>& io) const {
  const Joint& joint = skeleton_.joints[static_cast<std::size_t>(jb.joint)];
  switch (joint.dofs.size()) {
    case 1: {
      const Quat q(r);
      io[0] = wrap_angle(2.0 * std::atan2(q.vec().dot(joint.dofs[0].axis), q.w()));
      break;
    }
    case 2: {
      const auto t = decompose_two_axes(r, joint.dofs[0].axis, joint.dofs[1].axis);
      io[0] = t[0];
      io[1] = t[1];
      break;
    }
    default: {
      const EulerSolutions s = decompose_euler(r, joint.dofs[0].axis, joint.dofs[1].axis, joint.dofs[2].axis);
      auto distance = [&](const std::array<double, 3>& t) {
        double d = 0.0;
        for (int k = 0; k < 3; ++k) d += std::abs(wrap_angle(t[static_cast<std::size_t>(k)] - io[static_cast<std::size_t>(k)]));
        return d;
      };
      const std::array<double, 3>& best = distance(s.first) <= distance(s.second) ? s.first : s.second;
      for (int k = 0; k < 3; ++k) {
        const auto i = static_cast<std::size_t>(k);
        io[i] = io[i] + wrap_angle(best[i] - io[i]);  // continuous with the previous angle
      }
      break;
    }
  }
}

void HumanoidBody::read_configuration(Configuration& out) const {
  out.dof_angles_rad.resize(static_cast<std::size_t>(skeleton_.dof_count));
  const Pose3 root = bone_frame(skeleton_.root_bone());
  out.root_position_m = root.translation();
  out.root_orientation = Quat(root.linear()).normalized();
  const Joint& pj = skeleton_.joints[static_cast<std::size_t>(pelvis_joint_)];
  std::copy(pelvis_angles_rad_.begin(), pelvis_angles_rad_.end(), out.joint_angles(pj).begin());
  for (const JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    std::array<double, 3> a = jb.angles;
    decompose_joint(jb, dof_rotation(jb), a);
    auto dst = out.joint_angles(skeleton_.joints[static_cast<std::size_t>(jb.joint)]);
    std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(dst.size()), dst.begin());
  }
}

Configuration HumanoidBody::configuration() const {
  Configuration c;
  read_configuration(c);
  return c;
}

// --- root ---

void HumanoidBody::fix_root() {
  if (root_joint_ != nullptr) return;
  root_joint_ = dJointCreateFixed(world_.world(), nullptr);
  dJointAttach(root_joint_, body(pelvis_bone_), nullptr);
  dJointSetFixed(root_joint_);
  dJointSetFeedback(root_joint_, &root_feedback_);
  if (level_ == SimulationLevel::Kinematic) dJointDisable(root_joint_);
}

void HumanoidBody::release_root() {
  if (root_joint_ == nullptr) return;
  dJointDestroy(root_joint_);
  root_joint_ = nullptr;
  root_feedback_ = {};
}

void HumanoidBody::drive_root(const Vec3& root_position_m, const Quat& root_orientation) {
  if (!root_driven_) unweld_all();  // walks keep every joint (update_welds)
  dBodyID pelvis = body(pelvis_bone_);
  if (!root_driven_) {
    release_root();
    root_driven_ = true;
    dBodySetKinematic(pelvis);  // infinite mass for the joints and contacts of the step
  }
  // The Pelvis frame of that root pose: root · Pelvis_joint(q_p), as forward kinematics places it.
  const Joint& pj = skeleton_.joints[static_cast<std::size_t>(pelvis_joint_)];
  const Mat3 root = root_orientation.normalized().toRotationMatrix();
  const Mat3 r = root * joint_rotation(pj, pelvis_angles_rad_);
  const Vec3 origin = root_position_m + root * pj.offset_m;
  driven_com_m_ = origin + r * skeleton_.bones[static_cast<std::size_t>(pelvis_bone_)].com_m;
  driven_orientation_ = Quat(r).normalized();
  const double dt = world_.time_step_s();
  const Vec3 v = (driven_com_m_ - vec(dBodyGetPosition(pelvis))) / dt;
  Quat delta = driven_orientation_ * Quat(body_rotation(pelvis_bone_)).conjugate();
  if (delta.w() < 0) delta.coeffs() = -delta.coeffs();
  const Eigen::AngleAxisd turn(delta);
  const Vec3 w = turn.axis() * (turn.angle() / dt);
  dBodySetLinearVel(pelvis, v.x(), v.y(), v.z());
  dBodySetAngularVel(pelvis, w.x(), w.y(), w.z());
}

// --- levels ---

void HumanoidBody::set_level(SimulationLevel level) {
  unweld_all();
  level_ = level;
  const bool kinematic = level == SimulationLevel::Kinematic;
  for (BoneBody& bb : bones_) {
    if (bb.body == nullptr) continue;
    if (kinematic || (root_driven_ && bb.body == body(pelvis_bone_))) {
      dBodySetKinematic(bb.body);  // mass ignored (§3.2.1.1), moved only by set_configuration
      dBodySetLinearVel(bb.body, 0, 0, 0);
      dBodySetAngularVel(bb.body, 0, 0, 0);
    } else {
      dBodySetDynamic(bb.body);
    }
  }
  auto enable = [&](dJointID id) {
    if (id == nullptr) return;
    if (kinematic) dJointDisable(id);
    else dJointEnable(id);
  };
  for (JointBody& jb : joints_) {
    enable(jb.main);
    enable(jb.drive);
    enable(jb.stops);
  }
  enable(root_joint_);
}

// --- torque limits (Eq. 1) ---

void HumanoidBody::apply_motor_limits(JointBody& jb) {
  const double fmax = jb.limp ? 0.0 : std::max(0.0, max_torque_nm_[static_cast<std::size_t>(jb.joint)]);
  jb.motor_fmax_nm.fill(fmax);
  switch (jb.kind) {
    case Kind::Root: break;
    case Kind::Hinge: dJointSetHingeParam(jb.main, dParamFMax, fmax); break;
    case Kind::Universal:
      dJointSetUniversalParam(jb.main, dParamFMax1, fmax);
      dJointSetUniversalParam(jb.main, dParamFMax2, fmax);
      break;
    case Kind::Ball:
      for (int d = 0; d < 3; ++d) dJointSetAMotorParam(jb.drive, param(dParamFMax, d), fmax);
      break;
  }
  if (jb.limp) {  // no stale motor velocity either
    switch (jb.kind) {
      case Kind::Root: break;
      case Kind::Hinge: dJointSetHingeParam(jb.main, dParamVel, 0.0); break;
      case Kind::Universal:
        dJointSetUniversalParam(jb.main, dParamVel1, 0.0);
        dJointSetUniversalParam(jb.main, dParamVel2, 0.0);
        break;
      case Kind::Ball:
        for (int d = 0; d < 3; ++d) dJointSetAMotorParam(jb.drive, param(dParamVel, d), 0.0);
        break;
    }
  }
}

void HumanoidBody::set_max_torque_nm(int joint, double torque_nm) {
  max_torque_nm_[static_cast<std::size_t>(joint)] = torque_nm;
  apply_motor_limits(joints_[static_cast<std::size_t>(joint)]);
}

void HumanoidBody::set_limp(int joint, bool limp) {
  JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  if (limp && jb.welded) {  // a limp joint hangs
    const int joints[] = {joint};
    split_welds_at(joints, {});
  }
  jb.limp = limp;
  apply_motor_limits(jb);
}

void HumanoidBody::set_all_limp(bool limp) {
  for (std::size_t j = 0; j < joints_.size(); ++j) set_limp(static_cast<int>(j), limp);
}

// --- inverse dynamics (Eq. 29-33) ---

void HumanoidBody::set_target(const Configuration& next) {
  if (next.dof_angles_rad.size() != target_.dof_angles_rad.size())
    throw std::invalid_argument("HumanoidBody::set_target: configuration does not match the skeleton");
  target_.root_position_m = next.root_position_m;
  target_.root_orientation = next.root_orientation;
  std::copy(next.dof_angles_rad.begin(), next.dof_angles_rad.end(), target_.dof_angles_rad.begin());
  clamp_to_range_of_motion(skeleton_, target_);
}

namespace {
// The target DoF rotation of a joint in its DoF frame. For the folded joint the trunk's rotation
// relative to the pelvis is what the target prescribes: prefix · R_P(q_p*)^T · R_L(q_l*).
Mat3 target_rotation(const Skeleton& s, int joint, int pelvis_joint, int lower_torso_joint, const Mat3& prefix,
                     const Configuration& goal) {
  const Joint& j = s.joints[static_cast<std::size_t>(joint)];
  if (joint != lower_torso_joint) return joint_rotation(j, goal.joint_angles(j));
  const Joint& pj = s.joints[static_cast<std::size_t>(pelvis_joint)];
  return prefix * joint_rotation(pj, goal.joint_angles(pj)).transpose() * joint_rotation(j, goal.joint_angles(j));
}
}  // namespace

double HumanoidBody::joint_error_rad(int joint, const Configuration& goal) const {
  Configuration clamped_goal = goal;  // not on the step path
  clamp_to_range_of_motion(skeleton_, clamped_goal);
  return clamped_joint_error_rad(joints_[static_cast<std::size_t>(joint)], clamped_goal);
}

double HumanoidBody::clamped_joint_error_rad(const JointBody& jb, const Configuration& clamped_goal) const {
  if (jb.kind == Kind::Root) return 0.0;
  const Mat3 t = target_rotation(skeleton_, jb.joint, pelvis_joint_, lower_torso_joint_, jb.prefix, clamped_goal);
  return Eigen::AngleAxisd(dof_rotation(jb).transpose() * t).angle();
}

double HumanoidBody::max_joint_error_rad(const Configuration& goal, int* worst_joint) const {
  Configuration clamped_goal = goal;
  clamp_to_range_of_motion(skeleton_, clamped_goal);
  double worst = 0.0;
  int which = -1;
  for (const JointBody& jb : joints_) {
    const double e = clamped_joint_error_rad(jb, clamped_goal);
    if (e > worst) {
      worst = e;
      which = jb.joint;
    }
  }
  if (worst_joint != nullptr) *worst_joint = which;
  return worst;
}

// ODE engages a stop only while the angle is past it, and its error correction brings the angle
// back to exactly the stop, where the next step runs free for one step (a limb pressed against its
// stop chatters by alpha dt^2 each time). A stop that was crossed therefore stays engaged (with an
// error of zero) until the joint leaves it by kStopRelease_rad; being one-sided, it never holds
// the joint back from leaving.
// The stop also engages when the angle would cross it within two steps at the current rate (the
// step's own acceleration is not known yet), so a fast limb stops at its stop, not past it.
void HumanoidBody::set_stop_angle(JointBody& jb, int dof, double angle_rad, double rate_rad_s) {
  const Dof& d = skeleton_.joints[static_cast<std::size_t>(jb.joint)].dofs[static_cast<std::size_t>(dof)];
  auto& latch = jb.stop_latch[static_cast<std::size_t>(dof)];
  const double next = angle_rad + 2.0 * rate_rad_s * world_.time_step_s();
  if (angle_rad > d.max_rad || next > d.max_rad) latch = 1;
  else if (angle_rad < d.min_rad || next < d.min_rad) latch = -1;
  else if ((latch == 1 && angle_rad < d.max_rad - kStopRelease_rad) || (latch == -1 && angle_rad > d.min_rad + kStopRelease_rad)) latch = 0;
  double reported = angle_rad;
  if (latch == 1) reported = std::max(angle_rad, d.max_rad + 1e-12);
  if (latch == -1) reported = std::min(angle_rad, d.min_rad - 1e-12);
  dJointSetAMotorAngle(jb.stops, dof, reported);
}

void HumanoidBody::update_ball_angles(JointBody& jb, const Mat3& r) {
  const std::array<double, 3> previous = jb.angles;
  decompose_joint(jb, r, jb.angles);
  const Joint& joint = skeleton_.joints[static_cast<std::size_t>(jb.joint)];
  const double dt = world_.time_step_s();
  for (int d = 0; d < 3; ++d) {
    const auto i = static_cast<std::size_t>(d);
    set_stop_angle(jb, d, wrap_angle(jb.angles[i]), (jb.angles[i] - previous[i]) / dt);
  }
  // The middle DoF axis after the first rotation (Eq. 4), in world axes.
  const Mat3 frame = body_rotation(jb.parent_bone) * jb.prefix.transpose();
  const Vec3 a1 = -(frame * axis_rotation(joint.dofs[0].axis, jb.angles[0]) * joint.dofs[1].axis);
  dJointSetAMotorAxis(jb.stops, 1, 0, a1.x(), a1.y(), a1.z());
}

void HumanoidBody::before_step() {
  if (status_ != BodyStatus::Ok || level_ == SimulationLevel::Kinematic) return;
  for (std::size_t b = 0; b < bones_.size(); ++b) {  // never hand ODE a non-finite state
    dBodyID id = bones_[b].body;
    if (id == nullptr) continue;
    if (!finite3(dBodyGetPosition(id)) || !finite3(dBodyGetLinearVel(id)) || !finite3(dBodyGetAngularVel(id))) {
      flag_instability("non-finite state of " + skeleton_.bones[b].name);
      return;
    }
  }
  update_welds();
  if (options_.anti_gravity) {  // Eq. 28: f = -gamma * m on every body
    dVector3 g;
    dWorldGetGravity(world_.world(), g);
    for (BoneBody& bb : bones_) {
      if (bb.body == nullptr || !dBodyIsEnabled(bb.body)) continue;  // a carrier holds its carried bones' mass
      dMass m;
      dBodyGetMass(bb.body, &m);
      dBodyAddForce(bb.body, -m.mass * g[0], -m.mass * g[1], -m.mass * g[2]);
    }
  }
  const double dt = world_.time_step_s();
  const double vmax = options_.max_target_speed_rad_s;
  for (JointBody& jb : joints_) {
    if (jb.welded) continue;  // disabled; limb_weld.cpp fills its feedback
    const Joint& joint = skeleton_.joints[static_cast<std::size_t>(jb.joint)];
    if (options_.torque_velocity && jb.kind != Kind::Root && !jb.limp) apply_torque_velocity(jb);  // before lever_m moves on
    // The lever arm ODE's joint rows use this step (CoM -> joint centre), for measured_wrench.
    jb.lever_m = body_rotation(jb.child_bone) * (jb.kind == Kind::Root ? pelvis_root_offset_m_ : Vec3(-body_origin_in_bone_m_[static_cast<std::size_t>(jb.child_bone)]));
    switch (jb.kind) {
      case Kind::Root: break;
      case Kind::Hinge: {
        const double now = dJointGetHingeAngle(jb.main);
        set_stop_angle(jb, 0, now, dJointGetHingeAngleRate(jb.main));
        if (jb.limp) break;
        const double goal = target_.joint_angles(joint)[0];
        dJointSetHingeParam(jb.main, dParamVel, clamp_speed(wrap_angle(goal - now) / dt, vmax));  // Eq. 30
        break;
      }
      case Kind::Universal: {
        dReal a1 = 0, a2 = 0;
        dJointGetUniversalAngles(jb.main, &a1, &a2);
        set_stop_angle(jb, 0, a1, dJointGetUniversalAngle1Rate(jb.main));
        set_stop_angle(jb, 1, a2, dJointGetUniversalAngle2Rate(jb.main));
        if (jb.limp) break;
        const auto goal = target_.joint_angles(joint);
        dJointSetUniversalParam(jb.main, dParamVel1, clamp_speed(wrap_angle(goal[0] - a1) / dt, vmax));  // Eq. 30
        dJointSetUniversalParam(jb.main, dParamVel2, clamp_speed(wrap_angle(goal[1] - a2) / dt, vmax));
        break;
      }
      case Kind::Ball: {
        const Mat3 now = dof_rotation(jb);
        update_ball_angles(jb, now);
        if (jb.limp) break;
        // Eq. 31-33: q_delta = q(t+1) q(t)^-1 -> axis r, angle dw -> v = dw r / dt (DoF frame).
        const Mat3 goal = target_rotation(skeleton_, jb.joint, pelvis_joint_, lower_torso_joint_, jb.prefix, target_);
        Quat delta(goal * now.transpose());
        if (delta.w() < 0) delta.coeffs() = -delta.coeffs();
        const double s = delta.vec().norm();
        Vec3 w = s > 1e-12 ? Vec3(delta.vec() * (2.0 * std::atan2(s, delta.w()) / (s * dt))) : Vec3(2.0 * delta.vec() / dt);
        if (w.norm() > vmax) w *= vmax / w.norm();
        const Vec3 w_parent = jb.prefix.transpose() * w;  // the drive's axes are the parent's
        for (int d = 0; d < 3; ++d) dJointSetAMotorParam(jb.drive, param(dParamVel, d), w_parent[d]);
        break;
      }
    }
  }
}

int HumanoidBody::motor_axes(const JointBody& jb, std::array<Vec3, 3>& axes) const {
  dVector3 a;
  switch (jb.kind) {
    case Kind::Root: return 0;
    case Kind::Hinge:
      dJointGetHingeAxis(jb.main, a);
      axes[0] = vec(a);
      return 1;
    case Kind::Universal:
      dJointGetUniversalAxis1(jb.main, a);
      axes[0] = vec(a);
      dJointGetUniversalAxis2(jb.main, a);
      axes[1] = vec(a);
      return 2;
    case Kind::Ball:
      for (int d = 0; d < 3; ++d) {
        dJointGetAMotorAxis(jb.drive, d, a);
        axes[static_cast<std::size_t>(d)] = vec(a);
      }
      return 3;
  }
  return 0;
}

void HumanoidBody::apply_torque_velocity(JointBody& jb) {
  // Per motor axis: concentric when the joint's torque on the child (last step's feedback) and the
  // child's rotation relative to the parent agree along the axis (positive power; the axis's sign
  // cancels), then tau_max f(|w|) (joint_strength.hpp); tau_max otherwise.
  const JointTorque& torque = skeleton_.joints[static_cast<std::size_t>(jb.joint)].torque;
  const Vec3 tau = measured_wrench(jb.joint).torque_nm;
  const Vec3 w = vec(dBodyGetAngularVel(bones_[static_cast<std::size_t>(jb.child_bone)].body)) -
                 vec(dBodyGetAngularVel(bones_[static_cast<std::size_t>(jb.parent_bone)].body));
  std::array<Vec3, 3> axes;
  const int n = motor_axes(jb, axes);
  const double tau_max = std::max(0.0, max_torque_nm_[static_cast<std::size_t>(jb.joint)]);
  for (int d = 0; d < n; ++d) {
    const double along_tau = tau.dot(axes[static_cast<std::size_t>(d)]), along_w = w.dot(axes[static_cast<std::size_t>(d)]);
    const double f = along_tau * along_w > 0.0 ? torque_velocity_factor(torque, std::abs(along_w)) : 1.0;
    const double fmax = tau_max * f;
    jb.motor_fmax_nm[static_cast<std::size_t>(d)] = fmax;
    switch (jb.kind) {
      case Kind::Root: break;
      case Kind::Hinge: dJointSetHingeParam(jb.main, dParamFMax, fmax); break;
      case Kind::Universal: dJointSetUniversalParam(jb.main, d == 0 ? dParamFMax1 : dParamFMax2, fmax); break;
      case Kind::Ball: dJointSetAMotorParam(jb.drive, param(dParamFMax, d), fmax); break;
    }
  }
}

bool HumanoidBody::at_stop(int joint) const {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  return std::any_of(jb.stop_latch.begin(), jb.stop_latch.end(), [](int latch) { return latch != 0; });
}

double HumanoidBody::motor_load_ratio(int joint) const {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  if (jb.kind == Kind::Root || jb.limp) return 0.0;
  const Vec3 tau = measured_wrench(joint).torque_nm;
  std::array<Vec3, 3> axes;
  const int n = motor_axes(jb, axes);
  double worst = 0.0;
  for (int d = 0; d < n; ++d) {
    const double fmax = jb.motor_fmax_nm[static_cast<std::size_t>(d)];
    const double along = std::abs(tau.dot(axes[static_cast<std::size_t>(d)]));
    worst = std::max(worst, fmax > 0.0 ? along / fmax : (along > 1e-9 ? HUGE_VAL : 0.0));
  }
  return worst;
}

void HumanoidBody::flag_instability(std::string detail) {
  status_ = BodyStatus::PhysicsInstability;
  instability_detail_ = std::move(detail);
}

BodyStatus HumanoidBody::after_step() {
  ++pose_stamp_;  // the bodies moved (level 2) or may have
  if (status_ != BodyStatus::Ok) return status_;
  if (root_driven_ && level_ == SimulationLevel::Dynamic) {  // exactly where it was driven to
    dBodyID pelvis = body(pelvis_bone_);
    const dQuaternion q = {driven_orientation_.w(), driven_orientation_.x(), driven_orientation_.y(), driven_orientation_.z()};
    dBodySetPosition(pelvis, driven_com_m_.x(), driven_com_m_.y(), driven_com_m_.z());
    dBodySetQuaternion(pelvis, q);
  }
  carry_welded_bones();
  for (std::size_t b = 0; b < bones_.size(); ++b) {
    dBodyID id = bones_[b].body;
    if (id == nullptr) continue;
    const dReal* p = dBodyGetPosition(id);
    const dReal* q = dBodyGetQuaternion(id);
    const dReal* v = dBodyGetLinearVel(id);
    const dReal* w = dBodyGetAngularVel(id);
    if (!finite3(p) || !finite3(v) || !finite3(w) || !std::isfinite(q[0]) || !finite3(q + 1)) {
      flag_instability("non-finite state of " + skeleton_.bones[b].name);
      return status_;
    }
    if (vec(v).norm() > options_.max_linear_speed_m_s) {
      flag_instability("linear speed of " + skeleton_.bones[b].name + " above the limit");
      return status_;
    }
    if (vec(w).norm() > options_.max_angular_speed_rad_s) {
      flag_instability("angular speed of " + skeleton_.bones[b].name + " above the limit");
      return status_;
    }
  }
  if (level_ == SimulationLevel::Kinematic) return status_;
  for (const JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    const Vec3 pc = jb.anchor_in_parent_m - body_origin_in_bone_m_[static_cast<std::size_t>(jb.parent_bone)];
    const Vec3 cc = -body_origin_in_bone_m_[static_cast<std::size_t>(jb.child_bone)];
    dVector3 a, b;
    dBodyGetRelPointPos(body(jb.parent_bone), pc.x(), pc.y(), pc.z(), a);
    dBodyGetRelPointPos(body(jb.child_bone), cc.x(), cc.y(), cc.z(), b);
    if ((vec(a) - vec(b)).norm() > options_.max_joint_separation_m) {
      flag_instability(skeleton_.joints[static_cast<std::size_t>(jb.joint)].name + " torn apart");
      return status_;
    }
  }
  split_touched_and_overloaded();
  return status_;
}

BodyStatus HumanoidBody::step() {
  if (status_ != BodyStatus::Ok) return status_;
  before_step();
  if (status_ != BodyStatus::Ok) return status_;
  if (!world_.step()) {
    flag_instability("ODE step failed");
    return status_;
  }
  return after_step();
}

std::optional<std::string> HumanoidBody::failure() const {
  if (status_ == BodyStatus::PhysicsInstability) return std::string(kPhysicsInstability);
  return std::nullopt;
}

// --- forward dynamics (Eq. 26-27) ---

void HumanoidBody::add_joint_torque(int joint, const Vec3& torque_nm_joint_frame) {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  if (jb.kind != Kind::Root) {
    hold_off_[static_cast<std::size_t>(joint)] = 1;  // the torque turns the joint: jointed for the coming step
    if (jb.welded) {
      const int joints[] = {joint};
      split_welds_at(joints, {});
    }
  }
  Mat3 frame;
  if (jb.kind == Kind::Root) frame = bone_frame(skeleton_.root_bone()).linear();
  else frame = body_rotation(jb.parent_bone) * jb.prefix.transpose();
  const Vec3 t = frame * torque_nm_joint_frame;
  // The joint's torque acts on the child and, reacting, on the parent (Eq. 26: I a_r = tau).
  dBodyAddTorque(body(jb.child_bone), t.x(), t.y(), t.z());
  if (jb.kind != Kind::Root) dBodyAddTorque(body(jb.parent_bone), -t.x(), -t.y(), -t.z());
}

void HumanoidBody::add_dof_torque(int joint, int dof, double torque_nm) {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  const Joint& j = skeleton_.joints[static_cast<std::size_t>(joint)];
  std::array<double, 3> a = jb.angles;
  if (jb.kind == Kind::Root) std::copy(pelvis_angles_rad_.begin(), pelvis_angles_rad_.end(), a.begin());
  else decompose_joint(jb, dof_rotation(jb), a);
  Mat3 r = Mat3::Identity();  // rotations of the DoFs before this one (Eq. 4)
  for (int d = 0; d < dof; ++d) r *= axis_rotation(j.dofs[static_cast<std::size_t>(d)].axis, a[static_cast<std::size_t>(d)]);
  add_joint_torque(joint, torque_nm * (r * j.dofs[static_cast<std::size_t>(dof)].axis));
}

// --- measured torques ---

JointWrench HumanoidBody::measured_wrench(int joint) const {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  JointWrench w;
  // ODE reports forces and torques about the child's centre of mass; the torque about the joint
  // centre removes the force's moment, with the lever arm of the step that produced them.
  if (jb.kind == Kind::Root) {
    if (root_joint_ == nullptr) return w;
    w.force_n = vec(root_feedback_.f1);  // the Pelvis is the fixed joint's body 1
    w.torque_nm = vec(root_feedback_.t1) - jb.lever_m.cross(w.force_n);
    return w;
  }
  for (const dJointFeedback& fb : jb.feedback) {  // body 2 is the child
    w.force_n += vec(fb.f2);
    w.torque_nm += vec(fb.t2);
  }
  w.torque_nm -= jb.lever_m.cross(w.force_n);
  return w;
}

Vec3 HumanoidBody::measured_torque_joint_frame_nm(int joint) const {
  const JointBody& jb = joints_[static_cast<std::size_t>(joint)];
  const Mat3 frame = jb.kind == Kind::Root ? bone_frame(skeleton_.root_bone()).linear()
                                           : Mat3(body_rotation(jb.parent_bone) * jb.prefix.transpose());
  return frame.transpose() * measured_wrench(joint).torque_nm;
}

// --- attachments ---

void HumanoidBody::attach_bone_to(int bone, dBodyID object, std::optional<Vec3> anchor_m, AttachmentKind kind) {
  if (bone == skeleton_.root_bone()) bone = pelvis_bone_;
  if (object == nullptr || body(bone) == nullptr) throw std::invalid_argument("HumanoidBody::attach_bone_to: no body");
  {  // the joint is made on the bone's own body, carrying nothing: a held object, the limb takes part
    const int bones[] = {bone};
    split_welds_at({}, bones);
  }
  auto a = std::make_unique<Attachment>();
  a->bone = bone;
  a->object = object;
  // §5.2.2 AttachBoneToMoveable: the link keeps the relative translation, "however, the relative
  // orientation can be changed": a ball joint, not a weld (a weld would lock the wrist to a
  // drawer that only slides).
  if (kind == AttachmentKind::Weld) {
    a->joint = dJointCreateFixed(world_.world(), nullptr);
    dJointAttach(a->joint, body(bone), object);
    dJointSetFixed(a->joint);  // keeps the current relative transform
  } else {
    a->joint = dJointCreateBall(world_.world(), nullptr);
    dJointAttach(a->joint, body(bone), object);
    const Vec3 at = anchor_m ? *anchor_m : vec(dBodyGetPosition(object));
    dJointSetBallAnchor(a->joint, at.x(), at.y(), at.z());
    a->anchor_in_bone_m = bone_frame(bone).inverse() * at;
  }
  Pose3 obj = Pose3::Identity();
  obj.linear() = to_mat3(dBodyGetRotation(object));
  obj.translation() = vec(dBodyGetPosition(object));
  a->object_in_bone = bone_frame(bone).inverse() * obj;
  attachments_.push_back(std::move(a));
}

void HumanoidBody::detach_bone(int bone) {
  if (bone == skeleton_.root_bone()) bone = pelvis_bone_;
  std::erase_if(attachments_, [&](const std::unique_ptr<Attachment>& a) {
    if (a->bone != bone) return false;
    dJointDestroy(a->joint);
    return true;
  });
}

void HumanoidBody::detach_all() {
  for (auto& a : attachments_) dJointDestroy(a->joint);
  attachments_.clear();
}

bool HumanoidBody::is_attached(int bone) const {
  if (bone == skeleton_.root_bone()) bone = pelvis_bone_;
  return std::any_of(attachments_.begin(), attachments_.end(), [&](const auto& a) { return a->bone == bone; });
}

void HumanoidBody::place_attachments() {
  for (auto& a : attachments_) {
    const Pose3 obj = bone_frame(a->bone) * a->object_in_bone;
    dMatrix3 r;
    to_ode(obj.linear(), r);
    dBodySetPosition(a->object, obj.translation().x(), obj.translation().y(), obj.translation().z());
    dBodySetRotation(a->object, r);
    dBodySetLinearVel(a->object, 0, 0, 0);
    dBodySetAngularVel(a->object, 0, 0, 0);
    if (dJointGetType(a->joint) == dJointTypeFixed) {
      dJointSetFixed(a->joint);
    } else {  // a ball keeps its anchor on the bone
      const Vec3 at = bone_frame(a->bone) * a->anchor_in_bone_m;
      dJointSetBallAnchor(a->joint, at.x(), at.y(), at.z());
    }
  }
}

}  // namespace veritas::sim
