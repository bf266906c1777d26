// Resting limbs (docs/physics.md, "Resting limbs"): a sub-tree of the skeleton whose joints' targets
// do not change, which touches nothing and whose hold its motors can give is stepped as one rigid body
// with the bone it hangs on. The fingers of a hand that does not grasp, the legs of a seated driver,
// the arm that does not act, the head when nothing looks: their joints' constraint rows (about 6 per
// joint) leave QuickStep, whose time grows with its rows.
//
// The bookkeeping is one number per bone, its carrier: the bone whose ODE body carries it (itself
// while it has its own body in the solver). A carrier's body gets the masses and inertias of every
// bone it carries at their poses (dMassRotate, dMassTranslate, dMassAdd), its origin moves to their
// common centre of mass (ODE's bodies have their origin there), their geoms move onto it, the joints
// inside the cluster and the carried bodies are disabled, and the momentum of the bones is kept (the
// weld's forces are internal). The carried bodies are posed after every step, so every reader
// (angles, bone frames, collision owners) sees them where they are; a welded joint's measured wrench
// is what holds its distal part on the moving cluster (Newton-Euler of the rigid sub-tree). A split
// gives the bones back their own bodies, moving with the cluster's rigid velocities. A weld and a
// split are both the same operation: a new carrier per bone (apply_carriers).
#include "veritas/sim/humanoid_body.hpp"

#include "ode_conversions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {

namespace {

using namespace ode_conversions;

Mat3 inertia(const dMass& m) {  // ODE's I (about the reference point, body axes)
  Mat3 i;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) i(r, c) = m.I[r * 4 + c];
  return i;
}

// A sub-tree welds when none of its joints' targets changed for this many steps (50 ms at 5 ms) and
// every joint is on its target: within kWeldError_rad, turning relative to its parent slower than
// kWeldSpeed_rad_s. Jointed, the gram-light phalanges never settle at 20 QuickStep iterations: a
// finger held still jitters by 0.05-0.4 deg at 0.2-1 rad/s (measured on the seated reach, the
// solver's residual, not a motion), so the limits sit above that noise and well below a moving
// limb and the Motion Manager's 1.5 deg tolerance (estimates). The error at the weld is kept while
// welded.
constexpr int kWeldSettleSteps = 10;
// A bone that touched something stays jointed this long after its last contact (0.5 s at 5 ms): a
// hand at an object touches it again and again (a reach ending at a handle), and each weld would
// hold it rigidly for the one step that finds the next contact.
constexpr int kTouchedSettleSteps = 100;
constexpr double kWeldError_rad = 0.5 * kPi / 180.0;
constexpr double kWeldSpeed_rad_s = 2.0;
constexpr double kTargetChange_rad = 1e-9;
constexpr int kCountCap = 1 << 20;

}  // namespace

void HumanoidBody::init_welds() {
  const std::size_t nb = skeleton_.bones.size(), nj = skeleton_.joints.size();
  carrier_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) carrier_[b] = static_cast<int>(b);
  in_carrier_.assign(nb, Pose3::Identity());
  own_mass_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    dMassSetZero(&own_mass_[b]);
    if (bones_[b].body != nullptr) dBodyGetMass(bones_[b].body, &own_mass_[b]);
  }
  child_joints_.assign(nb, {});
  for (const JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    child_joints_[static_cast<std::size_t>(jb.parent_bone)].push_back(jb.joint);
  }
  // The sub-tree passes run over the joints backwards: a joint must come after the joint above it.
  for (const JointBody& jb : joints_)
    for (int k : jb.kind == Kind::Root ? std::vector<int>{} : child_joints_[static_cast<std::size_t>(jb.child_bone)])
      if (k < jb.joint) throw std::invalid_argument("HumanoidBody: joints must be listed parents first: " + skeleton_.joints[static_cast<std::size_t>(k)].name);
  still_steps_.assign(nj, 0);
  last_targets_rad_.assign(static_cast<std::size_t>(skeleton_.dof_count), HUGE_VAL);  // the first check counts as a change
  untouched_steps_.assign(nb, kTouchedSettleSteps);
  hold_off_.assign(nj, 0);
  resting_.assign(nj, 0);
  wanted_.assign(nb, 0);
  marked_.assign(nb, 0);
  attached_.assign(nb, 0);
  frame_.assign(nb, Pose3::Identity());
  com_.assign(nb, Vec3::Zero());
  velocity_.assign(nb, Vec3::Zero());
  angular_.assign(nb, Vec3::Zero());
  force_.assign(nb, Vec3::Zero());
  torque_.assign(nb, Vec3::Zero());
  velocity_before_.assign(nb, Vec3::Zero());
  angular_before_.assign(nb, Vec3::Zero());
  wrench_force_.assign(nj, Vec3::Zero());
  wrench_torque_.assign(nj, Vec3::Zero());
}

bool HumanoidBody::joint_welded(int joint) const { return joints_[static_cast<std::size_t>(joint)].welded; }

int HumanoidBody::welded_joint_count() const {
  return static_cast<int>(std::count_if(joints_.begin(), joints_.end(), [](const JointBody& jb) { return jb.welded; }));
}

bool HumanoidBody::fingers_welded(int hand_bone) const {
  const std::string& name = skeleton_.bones[static_cast<std::size_t>(hand_bone)].name;
  if (name != "RightHand" && name != "LeftHand") return false;
  const auto& fingers = child_joints_[static_cast<std::size_t>(hand_bone)];
  return !fingers.empty() && std::all_of(fingers.begin(), fingers.end(), [&](int j) { return joints_[static_cast<std::size_t>(j)].welded; });
}

void HumanoidBody::wanted_from_resting() {
  // resting_ holds, per joint, whether the joint itself may be welded; a joint welds only with its
  // whole sub-tree (backwards: children first), and its child then rides on its parent's carrier.
  for (auto j = joints_.size(); j-- > 0;) {
    if (!resting_[j]) continue;
    for (int k : child_joints_[static_cast<std::size_t>(joints_[j].child_bone)])
      if (!resting_[static_cast<std::size_t>(k)]) {
        resting_[j] = 0;
        break;
      }
  }
  for (std::size_t b = 0; b < wanted_.size(); ++b) wanted_[b] = static_cast<int>(b);
  for (const JointBody& jb : joints_)
    if (jb.kind != Kind::Root && resting_[static_cast<std::size_t>(jb.joint)])
      wanted_[static_cast<std::size_t>(jb.child_bone)] = wanted_[static_cast<std::size_t>(jb.parent_bone)];
}

void HumanoidBody::update_welds() {
  // The joints' targets as the motion left them this step, and the contacts of the last step.
  for (const JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    const Joint& j = skeleton_.joints[static_cast<std::size_t>(jb.joint)];
    bool changed = false;
    for (std::size_t d = 0; d < j.dofs.size(); ++d) {
      const std::size_t k = static_cast<std::size_t>(j.first_dof) + d;
      const double now = target_.dof_angles_rad[k];
      if (std::abs(now - last_targets_rad_[k]) > kTargetChange_rad) changed = true;
      last_targets_rad_[k] = now;
    }
    int& still = still_steps_[static_cast<std::size_t>(jb.joint)];
    still = changed ? 0 : std::min(still + 1, kCountCap);
  }
  for (int& u : untouched_steps_) u = std::min(u + 1, kCountCap);
  for (const CollisionPair& p : world_.contact_pairs_last_step())
    for (int owner : {p.owner_a, p.owner_b}) {
      const int bone = owner - options_.owner_id_base;
      if (bone >= 0 && bone < static_cast<int>(untouched_steps_.size())) untouched_steps_[static_cast<std::size_t>(bone)] = 0;
    }
  // Self-collision is left jointed: welded, a limb would be joined to what it hangs on, and joined
  // bodies never collide (PhysicsWorld::candidate). A walk (driven root) is left jointed too: with
  // welded hands the feet of WalkLevel2's corridor walk sank 15.0 mm into the floor instead of
  // 10.6 mm and the lower foot rose 28 mm instead of 17 (not understood yet).
  const bool allowed = options_.weld_resting_limbs && level_ == SimulationLevel::Dynamic && !world_.collision.groups.avatar_self && !root_driven_;
  std::fill(attached_.begin(), attached_.end(), 0);
  for (const auto& a : attachments_) attached_[static_cast<std::size_t>(a->bone)] = 1;
  for (const JointBody& jb : joints_) {
    const auto j = static_cast<std::size_t>(jb.joint);
    resting_[j] = 0;
    if (!allowed || jb.kind == Kind::Root) continue;
    const auto child = static_cast<std::size_t>(jb.child_bone), parent = static_cast<std::size_t>(jb.parent_bone);
    // An attachment's joint is on the bone's own body, whose origin must stay where it was made.
    if (still_steps_[j] < kWeldSettleSteps || hold_off_[j] || jb.limp || untouched_steps_[child] < kTouchedSettleSteps || attached_[child] ||
        attached_[parent])
      continue;
    if (!jb.welded) {
      const Vec3 w = vec(dBodyGetAngularVel(body(jb.child_bone))) - vec(dBodyGetAngularVel(body(jb.parent_bone)));
      if (w.norm() > kWeldSpeed_rad_s || clamped_joint_error_rad(jb, target_) > kWeldError_rad) continue;
    }
    resting_[j] = 1;
  }
  wanted_from_resting();
  if (wanted_ != carrier_) apply_carriers();
  for (std::size_t b = 0; b < bones_.size(); ++b) {  // the clusters' velocities before the step
    if (bones_[b].body == nullptr || carrier_[b] != static_cast<int>(b)) continue;
    velocity_before_[b] = vec(dBodyGetLinearVel(bones_[b].body));
    angular_before_[b] = vec(dBodyGetAngularVel(bones_[b].body));
  }
}

void HumanoidBody::split_welds_at(std::span<const int> joints, std::span<const int> bones) {
  if (!any_welded_) return;
  for (const JointBody& jb : joints_) resting_[static_cast<std::size_t>(jb.joint)] = jb.welded ? 1 : 0;
  for (int j : joints) resting_[static_cast<std::size_t>(j)] = 0;
  for (int b : bones) {  // the bone on its own body, carrying nothing
    for (const JointBody& jb : joints_)
      if (jb.kind != Kind::Root && (jb.child_bone == b || jb.parent_bone == b)) resting_[static_cast<std::size_t>(jb.joint)] = 0;
  }
  wanted_from_resting();
  if (wanted_ != carrier_) apply_carriers();
}

void HumanoidBody::unweld_all() {
  if (!any_welded_) return;
  for (std::size_t b = 0; b < wanted_.size(); ++b) wanted_[b] = static_cast<int>(b);
  apply_carriers();
}

void HumanoidBody::apply_carriers() {
  const std::size_t nb = bones_.size();
  carry_welded_bones();  // the carried bodies where their carriers are now, moving with them
  // The clusters that change: the old and the new carrier of every bone that moves to another.
  std::fill(marked_.begin(), marked_.end(), 0);
  for (std::size_t b = 0; b < nb; ++b)
    if (bones_[b].body != nullptr && wanted_[b] != carrier_[b]) {
      marked_[static_cast<std::size_t>(carrier_[b])] = 1;
      marked_[static_cast<std::size_t>(wanted_[b])] = 1;
    }
  auto involved = [&](std::size_t b) {
    return bones_[b].body != nullptr && (marked_[static_cast<std::size_t>(carrier_[b])] || marked_[static_cast<std::size_t>(wanted_[b])]);
  };
  // Each involved bone's pose and velocity (its own centre of mass) as its present carrier moves it.
  for (std::size_t b = 0; b < nb; ++b) {
    if (!involved(b)) continue;
    dBodyID c = bones_[static_cast<std::size_t>(carrier_[b])].body;
    frame_[b] = bone_frame(static_cast<int>(b));
    com_[b] = frame_[b] * skeleton_.bones[b].com_m;
    angular_[b] = vec(dBodyGetAngularVel(c));
    velocity_[b] = vec(dBodyGetLinearVel(c)) + angular_[b].cross(com_[b] - vec(dBodyGetPosition(c)));
  }
  // The new clusters: mass, origin and the velocities that keep their bones' momentum.
  for (std::size_t c = 0; c < nb; ++c) {
    if (!marked_[c] || wanted_[c] != static_cast<int>(c) || bones_[c].body == nullptr) continue;
    const Pose3 to_c = frame_[c].inverse();
    dMass total;
    dMassSetZero(&total);
    Vec3 p = Vec3::Zero(), l = Vec3::Zero();  // about the world origin
    for (std::size_t b = 0; b < nb; ++b) {
      if (bones_[b].body == nullptr || wanted_[b] != static_cast<int>(c)) continue;
      in_carrier_[b] = to_c * frame_[b];
      dMass m = own_mass_[b];
      dMatrix3 r;
      to_ode(in_carrier_[b].linear(), r);
      dMassRotate(&m, r);
      const Vec3 at = in_carrier_[b] * skeleton_.bones[b].com_m;
      dMassTranslate(&m, at.x(), at.y(), at.z());
      dMassAdd(&total, &m);
      const Mat3 rb = frame_[b].linear();
      p += own_mass_[b].mass * velocity_[b];
      l += rb * inertia(own_mass_[b]) * rb.transpose() * angular_[b] + com_[b].cross(own_mass_[b].mass * velocity_[b]);
    }
    const Vec3 origin(total.c[0], total.c[1], total.c[2]);  // ODE wants the body's origin at its centre of mass
    dMassTranslate(&total, -origin.x(), -origin.y(), -origin.z());
    body_origin_in_bone_m_[c] = origin;  // bone axes are the body's
    const Vec3 x = frame_[c] * origin;
    const Mat3 rc = frame_[c].linear();
    const Vec3 v = p / total.mass;
    const Vec3 w = (rc * inertia(total) * rc.transpose()).ldlt().solve(l - x.cross(p));
    dBodyID id = bones_[c].body;
    dBodyEnable(id);
    dBodySetPosition(id, x.x(), x.y(), x.z());
    dBodySetMass(id, &total);
    dBodySetLinearVel(id, v.x(), v.y(), v.z());
    dBodySetAngularVel(id, w.x(), w.y(), w.z());
  }
  for (std::size_t b = 0; b < nb; ++b) {
    if (!involved(b)) continue;
    if (wanted_[b] != static_cast<int>(b)) {  // carried: its own body leaves the solver
      body_origin_in_bone_m_[b] = skeleton_.bones[b].com_m;
      dBodySetMass(bones_[b].body, &own_mass_[b]);
      dBodyDisable(bones_[b].body);
    }
    dGeomID g = bones_[b].geom;
    if (g == nullptr) continue;
    // Debian's ODE 0.16 leaks a geom's offset when dGeomSetBody moves it to another body: clear it first.
    if (dGeomGetBody(g) != nullptr) dGeomClearOffset(g);
    const auto c = static_cast<std::size_t>(wanted_[b]);
    dGeomSetBody(g, bones_[c].body);
    const Pose3& in_c = wanted_[b] == static_cast<int>(b) ? Pose3::Identity() : in_carrier_[b];
    const Pose3& shape = skeleton_.bones[b].shape_pose;
    const Vec3 offset = in_c * shape.translation() - body_origin_in_bone_m_[c];
    dMatrix3 r;
    to_ode(in_c.linear() * shape.linear(), r);
    dGeomSetOffsetPosition(g, offset.x(), offset.y(), offset.z());
    dGeomSetOffsetRotation(g, r);
  }
  for (std::size_t b = 0; b < nb; ++b)
    if (involved(b)) carrier_[b] = wanted_[b];
  any_welded_ = false;
  for (JointBody& jb : joints_) {
    if (jb.kind == Kind::Root) continue;
    const bool welded = carrier_[static_cast<std::size_t>(jb.child_bone)] == carrier_[static_cast<std::size_t>(jb.parent_bone)];
    any_welded_ = any_welded_ || welded;
    const bool changed = welded != jb.welded;
    jb.welded = welded;
    if (changed && level_ == SimulationLevel::Dynamic)
      for (dJointID id : {jb.main, jb.drive, jb.stops})
        if (id != nullptr) {
          if (welded) dJointDisable(id);
          else dJointEnable(id);
        }
    if (!welded && (changed || marked_[static_cast<std::size_t>(jb.parent_bone)] || marked_[static_cast<std::size_t>(jb.child_bone)])) reanchor(jb);
  }
  if (marked_[static_cast<std::size_t>(pelvis_bone_)]) {
    update_pelvis_root_offset();
    if (root_joint_ != nullptr) dJointSetFixed(root_joint_);
  }
  for (std::size_t c = 0; c < nb; ++c) {  // a split between before_step and the step: its new clusters' start
    if (!marked_[c] || bones_[c].body == nullptr || carrier_[c] != static_cast<int>(c)) continue;
    velocity_before_[c] = vec(dBodyGetLinearVel(bones_[c].body));
    angular_before_[c] = vec(dBodyGetAngularVel(bones_[c].body));
  }
}

void HumanoidBody::carry_welded_bones() {
  if (!any_welded_) return;
  const double dt = world_.time_step_s();
  dVector3 g;
  dWorldGetGravity(world_.world(), g);
  const Vec3 gravity = options_.anti_gravity ? Vec3::Zero() : vec(g);  // Eq. 28 cancels it on every body
  const std::size_t nb = bones_.size();
  for (std::size_t b = 0; b < nb; ++b) {  // the carriers first
    if (bones_[b].body == nullptr || carrier_[b] != static_cast<int>(b)) continue;
    frame_[b] = bone_frame(static_cast<int>(b));
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const auto ci = static_cast<std::size_t>(carrier_[b]);
    if (bones_[b].body == nullptr || ci == b) continue;
    dBodyID c = bones_[ci].body;
    const Vec3 xo = vec(dBodyGetPosition(c)), vo = vec(dBodyGetLinearVel(c)), w = vec(dBodyGetAngularVel(c));
    const Vec3 ao = (vo - velocity_before_[ci]) / dt, alpha = (w - angular_before_[ci]) / dt;
    frame_[b] = frame_[ci] * in_carrier_[b];
    com_[b] = frame_[b] * skeleton_.bones[b].com_m;
    const Vec3 r = com_[b] - xo;
    const Vec3 v = vo + w.cross(r);
    const Quat q(frame_[b].linear());
    const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
    dBodyID id = bones_[b].body;
    dBodySetPosition(id, com_[b].x(), com_[b].y(), com_[b].z());
    dBodySetQuaternion(id, dq);
    dBodySetLinearVel(id, v.x(), v.y(), v.z());
    dBodySetAngularVel(id, w.x(), w.y(), w.z());
    // What moves the bone with its carrier (Newton-Euler in the world: m (a - g), and about its
    // centre of mass I alpha + w x I w).
    const Vec3 a = ao + alpha.cross(r) + w.cross(w.cross(r));
    force_[b] = own_mass_[b].mass * (a - gravity);
    const Mat3 iw = frame_[b].linear() * inertia(own_mass_[b]) * frame_[b].linear().transpose();
    torque_[b] = iw * alpha + w.cross(iw * w);
  }
  // Each welded joint holds what it carries: the rigid sub-tree below it, about the joint centre
  // (children first), written into its feedback as ODE would (body 2 the child, torque about its CoM).
  for (auto j = joints_.size(); j-- > 0;) {
    JointBody& jb = joints_[j];
    if (!jb.welded) continue;
    const auto child = static_cast<std::size_t>(jb.child_bone);
    const Vec3 centre = frame_[child].translation();
    Vec3 f = force_[child];
    Vec3 t = (com_[child] - centre).cross(force_[child]) + torque_[child];
    for (int k : child_joints_[child]) {
      const auto ku = static_cast<std::size_t>(k);
      f += wrench_force_[ku];
      t += wrench_torque_[ku] + (frame_[static_cast<std::size_t>(joints_[ku].child_bone)].translation() - centre).cross(wrench_force_[ku]);
    }
    wrench_force_[j] = f;
    wrench_torque_[j] = t;
    jb.lever_m = centre - com_[child];
    jb.feedback = {};
    for (int d = 0; d < 3; ++d) {
      jb.feedback[0].f2[d] = f[d];
      jb.feedback[0].t2[d] = t[d] + jb.lever_m.cross(f)[d];
    }
  }
}

void HumanoidBody::split_touched_and_overloaded() {
  std::fill(hold_off_.begin(), hold_off_.end(), 0);
  if (!any_welded_) return;
  std::fill(marked_.begin(), marked_.end(), 0);  // bones touched in this step
  bool any = false;
  for (const CollisionPair& p : world_.contact_pairs_last_step())
    for (int owner : {p.owner_a, p.owner_b}) {
      const int bone = owner - options_.owner_id_base;
      if (bone >= 0 && bone < static_cast<int>(marked_.size())) marked_[static_cast<std::size_t>(bone)] = 1;
    }
  for (JointBody& jb : joints_) {
    const auto j = static_cast<std::size_t>(jb.joint);
    resting_[j] = jb.welded ? 1 : 0;
    if (!jb.welded) continue;
    bool split = marked_[static_cast<std::size_t>(jb.child_bone)] != 0;  // it touched something
    std::array<Vec3, 3> axes;
    const int n = motor_axes(jb, axes);
    const Vec3 tau = measured_wrench(jb.joint).torque_nm;
    for (int d = 0; d < n && !split; ++d)  // a hold beyond the joint's strength (Eq. 1)
      if (std::abs(tau.dot(axes[static_cast<std::size_t>(d)])) > max_torque_nm_[j]) {
        split = true;
        still_steps_[j] = 0;  // it settles jointed before it may weld again
      }
    if (split) {
      resting_[j] = 0;
      any = true;
    }
  }
  if (!any) return;
  wanted_from_resting();
  if (wanted_ != carrier_) apply_carriers();
}

void HumanoidBody::reanchor(const JointBody& jb) {
  // A joint's anchors are kept in its bodies' frames, whose origins may have moved. ODE's setters
  // recompute both anchors and the hinge and universal angle references from the bodies' poses, so
  // the child is posed for the call as the joints were made (Eq. 2 zero posture: the child's axes the
  // parent's, its joint centre on the parent's anchor) and then put back. The anchor is the joint
  // centre as the parent bone holds it (its frame and the joint's offset).
  if (jb.main == nullptr || jb.kind == Kind::Root) return;
  dBodyID child = body(jb.child_bone);
  const Vec3 saved_x = vec(dBodyGetPosition(child));
  const dReal* sq = dBodyGetQuaternion(child);
  const dQuaternion saved_q = {sq[0], sq[1], sq[2], sq[3]};
  const Vec3 p1 = bone_frame(jb.parent_bone) * jb.anchor_in_parent_m;
  const Mat3 rp = body_rotation(jb.parent_bone) * jb.prefix.transpose();  // the child's axes at zero
  const Vec3 x = p1 + rp * body_origin_in_bone_m_[static_cast<std::size_t>(jb.child_bone)];
  const Quat q(rp);
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetPosition(child, x.x(), x.y(), x.z());
  dBodySetQuaternion(child, dq);
  switch (jb.kind) {
    case Kind::Root: break;
    case Kind::Hinge: dJointSetHingeAnchor(jb.main, p1.x(), p1.y(), p1.z()); break;
    case Kind::Universal: dJointSetUniversalAnchor(jb.main, p1.x(), p1.y(), p1.z()); break;
    case Kind::Ball: dJointSetBallAnchor(jb.main, p1.x(), p1.y(), p1.z()); break;
  }
  dBodySetPosition(child, saved_x.x(), saved_x.y(), saved_x.z());
  dBodySetQuaternion(child, saved_q);
}

int HumanoidBody::solver_rows() const {
  if (level_ == SimulationLevel::Kinematic) return 0;
  int rows = root_joint_ != nullptr ? 6 : 0;
  for (const auto& a : attachments_) rows += dJointGetType(a->joint) == dJointTypeFixed ? 6 : 3;
  for (const JointBody& jb : joints_) {
    if (jb.kind == Kind::Root || jb.welded) continue;
    const int n = static_cast<int>(skeleton_.joints[static_cast<std::size_t>(jb.joint)].dofs.size());
    const int base = jb.kind == Kind::Hinge ? 5 : jb.kind == Kind::Universal ? 4 : 3;
    int motors = 0;
    for (int d = 0; d < n; ++d) motors += jb.motor_fmax_nm[static_cast<std::size_t>(d)] > 0.0 ? 1 : 0;
    const int stops = static_cast<int>(std::count_if(jb.stop_latch.begin(), jb.stop_latch.end(), [](int l) { return l != 0; }));
    rows += base + motors + stops;
  }
  return rows;
}

}  // namespace veritas::sim
