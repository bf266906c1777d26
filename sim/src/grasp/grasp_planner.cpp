#include "veritas/sim/grasp_planner.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace veritas::sim {
namespace {

constexpr std::array<const char*, 5> kFingerNames = {"Thumb", "Index", "Middle", "Ring", "Pinky"};

Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 a = std::abs(n.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  return n.cross(a).normalized();
}

/// A bone's capsule as its core segment and radius, in the world.
struct Segment {
  Vec3 p0, p1;
  double radius_m;
};
Segment capsule_segment(const Bone& bone, const Pose3& bone_frame) {
  const Pose3 s = bone_frame * bone.shape_pose;
  const double half = std::max(0.0, 0.5 * bone.shape.length_m - bone.shape.radius_m);
  const Vec3 axis = s.linear().col(2);
  return {s.translation() - half * axis, s.translation() + half * axis, bone.shape.radius_m};
}

/// The child bone's frame from its parent's (Eq. 2: T_child = T_parent · P_i · R_i(q_i)).
Pose3 child_frame(const Pose3& parent, const Joint& joint, const Configuration& q) {
  Pose3 child;
  child.translation() = parent * joint.offset_m;
  child.linear() = parent.linear() * joint_rotation(joint, q.joint_angles(joint));
  return child;
}

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " m";
  return s.str();
}

}  // namespace

// ---- The sphere of influence (Figure 36) ------------------------------------------------------

std::vector<SurfacePoint> sphere_of_influence_points(const CollisionMesh& mesh, const Vec3& centre_m, double radius_m,
                                                     int ray_count) {
  std::vector<SurfacePoint> out;
  // Fibonacci lattice: equal-area bands in z, successive points a golden angle apart around z.
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < ray_count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / ray_count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    const Vec3 direction(r * std::cos(phi), r * std::sin(phi), z);
    const std::optional<RayHit> hit = mesh.cast_ray(centre_m, direction, radius_m);
    if (!hit) continue;
    SurfacePoint p{hit->point_m, hit->normal, 0.0};
    // The object's thickness behind the point: the ray into it, from just inside, to where it leaves.
    constexpr double kInside_m = 1e-7;
    const std::optional<RayHit> back = mesh.cast_ray(p.point_m - kInside_m * p.normal, -p.normal,
                                                     std::numeric_limits<double>::infinity(), kInside_m);
    if (back) p.thickness_m = back->distance_m + kInside_m;
    out.push_back(p);
  }
  return out;
}

// ---- The planner -------------------------------------------------------------------------------

/// One palm placement: a surface point, a hand configuration and a turn about the palm normal.
struct GraspPlanner::Candidate {
  int configuration = 0;
  int point = 0;
  int roll = 0;
  double roll_rad = 0.0;
  Pose3 palm_target = Pose3::Identity();  // palm PoI position, the hand's axes
  double prescore = 0.0;
};

GraspPlanner::GraspPlanner(const Skeleton& skeleton, const IkManager& ik, Side side)
    : skeleton_(&skeleton), ik_(&ik), side_(side) {
  if (side == Side::Center) throw std::invalid_argument("side: a grasping hand is Left or Right");
  prefix_ = side == Side::Left ? "Left" : "Right";
  arm_chain_ = side == Side::Left ? "left_arm" : "right_arm";
  if (!ik.has_chain(arm_chain_)) throw std::invalid_argument("the IK manager has no chain \"" + arm_chain_ + "\"");
  hand_bone_ = skeleton.find_bone(prefix_ + "Hand");
  lower_arm_bone_ = skeleton.find_bone(prefix_ + "LowerArm");
  palm_poi_ = skeleton.find_poi(prefix_ + "Palm");
  if (hand_bone_ < 0 || lower_arm_bone_ < 0 || palm_poi_ < 0)
    throw std::invalid_argument("the skeleton lacks " + prefix_ + "Hand, " + prefix_ + "LowerArm or the " + prefix_ + "Palm PoI");
  const Poi& palm = skeleton.pois[static_cast<std::size_t>(palm_poi_)];
  if (palm.look_at) palm_normal_hand_ = palm.look_at->normalized();
  if (palm.up) finger_dir_hand_ = palm.up->normalized();
  for (const char* name : kFingerNames) {
    Finger f{name, {}};
    for (char letter : {'A', 'B', 'C'}) {
      const int bone = skeleton.find_bone(prefix_ + name + "Finger" + letter);
      if (bone < 0) throw std::invalid_argument("the skeleton lacks " + prefix_ + name + "Finger" + letter);
      f.phalanges.push_back({bone, skeleton.joint_of_bone(bone)});
    }
    fingers_.push_back(f);
  }
  const int wrist = skeleton.joint_of_bone(hand_bone_);
  const int middle_base = fingers_[2].phalanges[0].joint;
  hand_length_m_ = (skeleton.zero_pose_joint_position(middle_base) - skeleton.zero_pose_joint_position(wrist)).norm();
  // How far the straight fingers stand out of the palm's surface: the palm keeps that much more off
  // the object, so that the open hand does not start inside it.
  const Configuration zero = Configuration::standing(skeleton);
  const Pose3 hand = bone_frame(skeleton, zero, hand_bone_);
  const Vec3 palm_point = hand * palm.offset_m;
  const Vec3 normal = hand.linear() * palm_normal_hand_;
  for (std::size_t f = 1; f < fingers_.size(); ++f) {
    Pose3 frame = hand;
    for (const Phalanx& ph : fingers_[f].phalanges) {
      frame = child_frame(frame, skeleton.joints[static_cast<std::size_t>(ph.joint)], zero);
      const Segment s = capsule_segment(skeleton.bones[static_cast<std::size_t>(ph.bone)], frame);
      for (const Vec3& end : {s.p0, s.p1})
        finger_protrusion_m_ = std::max(finger_protrusion_m_, (end - palm_point).dot(normal) + s.radius_m);
    }
  }
}

std::vector<int> GraspPlanner::grasp_joints() const {
  std::vector<int> joints = ik_->chain(arm_chain_).joints;
  for (const Finger& f : fingers_)
    for (const Phalanx& ph : f.phalanges) joints.push_back(ph.joint);
  return joints;
}

double GraspPlanner::clearance(const CollisionMesh& mesh, const Pose3& frame, int bone, double cull_m,
                               MeshDistance* closest) const {
  const Segment s = capsule_segment(skeleton_->bones[static_cast<std::size_t>(bone)], frame);
  const std::optional<MeshDistance> d = mesh.segment_distance(s.p0, s.p1, cull_m + s.radius_m);
  if (!d) return cull_m;
  if (closest) *closest = *d;
  return d->distance_m - s.radius_m;
}

bool GraspPlanner::penetrates(const CollisionMesh& mesh, const Configuration& q, double tolerance_m) const {
  const Pose3 hand = bone_frame(*skeleton_, q, hand_bone_);
  const Bone& hand_bone = skeleton_->bones[static_cast<std::size_t>(hand_bone_)];
  if (hand_bone.shape.kind == Shape::Kind::Box) {
    const Vec3 half = (0.5 * hand_bone.shape.box_size_m.array() - tolerance_m).max(0.0).matrix();
    if (mesh.box_overlaps(hand * hand_bone.shape_pose, half)) return true;
  }
  auto capsule_inside = [&](const Pose3& frame, int bone) {
    if (clearance(mesh, frame, bone, 0.0, nullptr) < -tolerance_m) return true;
    const Segment s = capsule_segment(skeleton_->bones[static_cast<std::size_t>(bone)], frame);
    return mesh.contains(0.5 * (s.p0 + s.p1));
  };
  const Pose3 forearm = bone_frame(*skeleton_, q, lower_arm_bone_);
  if (capsule_inside(forearm, lower_arm_bone_)) return true;
  for (const Finger& f : fingers_) {
    Pose3 frame = hand;
    for (const Phalanx& ph : f.phalanges) {
      frame = child_frame(frame, skeleton_->joints[static_cast<std::size_t>(ph.joint)], q);
      if (capsule_inside(frame, ph.bone)) return true;
    }
  }
  return false;
}

GraspPlan GraspPlanner::plan(const Configuration& start, const GraspTarget& target, Rng& rng,
                             const GraspPlannerOptions& options) const {
  if (target.mesh == nullptr) throw std::invalid_argument("/mesh: the grasp target has no mesh");
  if (options.ray_count < 1) throw std::invalid_argument("/ray_count: must be at least 1");
  if (options.roll_count < 1) throw std::invalid_argument("/roll_count: must be at least 1");
  if (options.sphere_radius_m < 0.0) throw std::invalid_argument("/sphere_radius_m: must be >= 0 (0: one hand length)");
  if (options.closing_step_rad <= 0.0) throw std::invalid_argument("/closing_step_rad: must be > 0");
  if (options.contact_tolerance_m <= 0.0 || options.penetration_tolerance_m < 0.0)
    throw std::invalid_argument("/contact_tolerance_m, /penetration_tolerance_m: must be > 0 and >= 0");
  if (options.closed_candidates_per_configuration < 1)
    throw std::invalid_argument("/closed_candidates_per_configuration: must be at least 1");
  if (options.configurations.empty()) throw std::invalid_argument("/configurations: give at least one hand configuration");

  const CollisionMesh& mesh = *target.mesh;
  const Skeleton& sk = *skeleton_;
  const double radius_m = options.sphere_radius_m > 0.0 ? options.sphere_radius_m : hand_length_m_;
  const std::string where = "no_grasp: object \"" + target.object + "\" at PoI \"" + target.poi + "\": ";
  GraspPlan plan;

  const std::vector<SurfacePoint> points = sphere_of_influence_points(mesh, target.poi_m, radius_m, options.ray_count);
  plan.stats.surface_points = static_cast<int>(points.size());
  if (points.empty()) {
    plan.failure = where + "none of the " + std::to_string(options.ray_count) + " rays of the sphere of influence (radius " +
                   metres(radius_m) + ") meets the object's mesh";
    return plan;
  }

  // The object's long axis near the PoI: the direction every surface normal there is perpendicular
  // to (a handle's axis, a box's edge), when the normals span a plane and not only a line (a flat
  // face) or all of space (a ball).
  std::optional<Vec3> long_axis;
  {
    Mat3 spread = Mat3::Zero();
    for (const SurfacePoint& p : points) spread += p.normal * p.normal.transpose();
    spread /= static_cast<double>(points.size());
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(spread);  // eigenvalues ascending
    if (eig.eigenvalues()(0) < 0.1 * eig.eigenvalues()(1)) long_axis = eig.eigenvectors().col(0).normalized();
  }

  // Per configuration: the hand's DoFs (index into dof_angles_rad, closed value, closes?) by finger and
  // phalanx, and for pinches where the grasping fingertips meet (hand frame, from the palm PoI).
  struct DofTarget { int dof = 0; double angle_rad = 0.0; bool closes = true; };
  struct Resolved {
    std::vector<std::array<std::vector<DofTarget>, 3>> fingers;  // per finger, per phalanx
    Vec3 fingertip_meet_hand = Vec3::Zero();
    int grasping_phalanges = 0;
    std::vector<bool> grasping;
  };
  const Poi& palm = sk.pois[static_cast<std::size_t>(palm_poi_)];
  std::vector<Resolved> resolved;
  for (std::size_t c = 0; c < options.configurations.size(); ++c) {
    const HandConfiguration& hc = options.configurations[c];
    const std::string field = "/configurations/" + std::to_string(c);
    Resolved r;
    r.fingers.resize(fingers_.size());
    r.grasping.assign(fingers_.size(), false);
    for (std::size_t k = 0; k < hc.dofs.size(); ++k) {
      const FingerDofTarget& t = hc.dofs[k];
      const auto f = std::find(kFingerNames.begin(), kFingerNames.end(), t.finger);
      if (f == kFingerNames.end() || t.phalanx < 'A' || t.phalanx > 'C')
        throw std::invalid_argument(field + "/dofs/" + std::to_string(k) +
                                    ": finger must be Thumb, Index, Middle, Ring or Pinky and phalanx A, B or C");
      const auto fi = static_cast<std::size_t>(f - kFingerNames.begin());
      const auto pi = static_cast<std::size_t>(t.phalanx - 'A');
      const Joint& joint = sk.joints[static_cast<std::size_t>(fingers_[fi].phalanges[pi].joint)];
      int dof = -1;
      for (std::size_t d = 0; d < joint.dofs.size(); ++d)
        if (joint.dofs[d].name == t.dof) dof = joint.first_dof + static_cast<int>(d);
      if (dof < 0) throw std::invalid_argument(field + "/dofs/" + std::to_string(k) + "/dof: " + joint.name + " has no DoF \"" + t.dof + "\"");
      r.fingers[fi][pi].push_back({dof, t.angle_rad, t.closes});
    }
    for (std::size_t g = 0; g < hc.grasping_fingers.size(); ++g) {
      const auto f = std::find(kFingerNames.begin(), kFingerNames.end(), hc.grasping_fingers[g]);
      if (f == kFingerNames.end())
        throw std::invalid_argument(field + "/grasping_fingers/" + std::to_string(g) + ": must be Thumb, Index, Middle, Ring or Pinky");
      r.grasping[static_cast<std::size_t>(f - kFingerNames.begin())] = true;
    }
    for (bool g : r.grasping) r.grasping_phalanges += g ? 3 : 0;
    if (hc.object_at_fingertips) {
      if (r.grasping_phalanges == 0) throw std::invalid_argument(field + "/grasping_fingers: a fingertip grasp needs grasping fingers");
      Configuration closed = start;
      for (const auto& finger : r.fingers)
        for (const auto& phalanx : finger)
          for (const DofTarget& d : phalanx) closed.dof_angles_rad[static_cast<std::size_t>(d.dof)] = d.angle_rad;
      Vec3 sum = Vec3::Zero();
      int n = 0;
      for (std::size_t fi = 0; fi < fingers_.size(); ++fi) {
        if (!r.grasping[fi]) continue;
        Pose3 frame = Pose3::Identity();  // the hand's frame
        for (const Phalanx& ph : fingers_[fi].phalanges) frame = child_frame(frame, sk.joints[static_cast<std::size_t>(ph.joint)], closed);
        const int tip = sk.find_poi(prefix_ + kFingerNames[fi] + "Fingertip");
        sum += tip >= 0 ? Vec3(frame * sk.pois[static_cast<std::size_t>(tip)].offset_m) : frame.translation();
        ++n;
      }
      r.fingertip_meet_hand = sum / n - palm.offset_m;
    }
    resolved.push_back(r);
  }

  // Every placement, scored before IK by what it aims at (placement and orientation).
  const Vec3 wrap_hand = palm_normal_hand_.cross(finger_dir_hand_).normalized();  // the fingers' flexion axis
  Mat3 hand_basis;
  hand_basis << palm_normal_hand_, finger_dir_hand_, wrap_hand;
  auto placement_score = [&](const Vec3& palm_m) { return std::max(0.0, 1.0 - (palm_m - target.poi_m).norm() / (radius_m + hand_length_m_)); };
  auto wrap_alignment = [&](const Mat3& hand_rotation, GraspType type) -> std::optional<double> {
    if (!long_axis || type == GraspType::Pinch) return std::nullopt;
    return std::abs((hand_rotation * wrap_hand).dot(*long_axis));
  };
  std::vector<Candidate> candidates;
  for (std::size_t c = 0; c < options.configurations.size(); ++c) {
    const HandConfiguration& hc = options.configurations[c];
    for (std::size_t i = 0; i < points.size(); ++i) {
      const SurfacePoint& sp = points[i];
      const Vec3 n = sp.normal;
      const Vec3 palm_normal = -n;  // the palm faces the surface
      Vec3 f0 = long_axis ? Vec3(long_axis->cross(palm_normal)) : Vec3::Zero();
      f0 = f0.norm() > 0.1 ? Vec3(f0.normalized()) : any_perpendicular(palm_normal);
      for (int k = 0; k < options.roll_count; ++k) {
        Candidate cand;
        cand.configuration = static_cast<int>(c);
        cand.point = static_cast<int>(i);
        cand.roll = k;
        cand.roll_rad = 2.0 * kPi * k / options.roll_count;
        const Vec3 fingers = std::cos(cand.roll_rad) * f0 + std::sin(cand.roll_rad) * palm_normal.cross(f0);
        Mat3 world_basis;
        world_basis << palm_normal, fingers, palm_normal.cross(fingers);
        const Mat3 rotation = world_basis * hand_basis.transpose();
        const Vec3 centre = sp.point_m - 0.5 * sp.thickness_m * n;  // the object's middle behind the point
        Vec3 palm_m;
        if (hc.object_at_fingertips)
          palm_m = centre - rotation * resolved[c].fingertip_meet_hand;
        else
          palm_m = sp.point_m + (options.standoff_m + finger_protrusion_m_) * n -
                   hc.offset_towards_fingers_hand_lengths * hand_length_m_ * fingers;
        cand.palm_target.linear() = rotation;
        cand.palm_target.translation() = palm_m;
        const std::optional<double> wrap = wrap_alignment(rotation, hc.type);
        cand.prescore = options.weights.placement * placement_score(palm_m) + options.weights.orientation * (wrap ? 0.5 * (1.0 + *wrap) : 1.0);
        candidates.push_back(cand);
      }
    }
  }
  plan.stats.candidates = static_cast<int>(candidates.size());
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.configuration != b.configuration) return a.configuration < b.configuration;
    return a.prescore > b.prescore;
  });

  const double contact_tol = options.contact_tolerance_m, pen_tol = options.penetration_tolerance_m;
  const double cull_m = 2.0 * contact_tol;
  std::vector<int> closed_per_configuration(options.configurations.size(), 0);
  for (const Candidate& cand : candidates) {
    const auto ci = static_cast<std::size_t>(cand.configuration);
    if (closed_per_configuration[ci] >= options.closed_candidates_per_configuration) continue;
    const HandConfiguration& hc = options.configurations[ci];
    const Resolved& rc = resolved[ci];

    Configuration q = start;
    IkGoal goal;
    goal.pose = cand.palm_target;
    if (!ik_->solve(arm_chain_, q, goal, rng).reached) {
      ++plan.stats.unreachable;
      continue;
    }
    // The open hand: straight fingers with the configuration's pre-shape.
    for (const Finger& f : fingers_)
      for (const Phalanx& ph : f.phalanges) {
        const Joint& j = sk.joints[static_cast<std::size_t>(ph.joint)];
        for (double& a : q.joint_angles(j)) a = 0.0;
      }
    for (const auto& finger : rc.fingers)
      for (const auto& phalanx : finger)
        for (const DofTarget& d : phalanx)
          if (!d.closes) q.dof_angles_rad[static_cast<std::size_t>(d.dof)] = d.angle_rad;
    if (penetrates(mesh, q, pen_tol)) {
      ++plan.stats.penetrating;
      continue;
    }

    // Close each finger (after GraspIt's auto-grasp, Miller & Allen 2004): its closing joints turn
    // together from open towards the configuration; where a phalanx comes within the contact tolerance
    // of the surface (the step bisected so that it stays outside), that phalanx's joint and every
    // joint before it stop, and the joints beyond it go on closing. Each phalanx ends touching the
    // object or at the configuration's angles.
    const Pose3 hand = bone_frame(sk, q, hand_bone_);
    for (std::size_t fi = 0; fi < fingers_.size(); ++fi) {
      const Finger& f = fingers_[fi];
      const std::size_t n = f.phalanges.size();
      std::vector<std::vector<DofTarget>> closing(n);
      std::vector<double> s(n, 0.0), step(n, 0.0);
      std::vector<bool> active(n, false);
      for (std::size_t k = 0; k < n; ++k) {
        double span = 0.0;
        for (const DofTarget& d : rc.fingers[fi][k])
          if (d.closes) {
            closing[k].push_back(d);
            span = std::max(span, std::abs(d.angle_rad));
          }
        active[k] = span > 0.0;
        step[k] = span > 0.0 ? std::min(1.0, options.closing_step_rad / span) : 0.0;
      }
      auto apply = [&](const std::vector<double>& at) {
        for (std::size_t k = 0; k < n; ++k)
          for (const DofTarget& d : closing[k]) q.dof_angles_rad[static_cast<std::size_t>(d.dof)] = at[k] * d.angle_rad;
      };
      std::vector<double> c(n);
      auto clearances = [&] {
        Pose3 frame = hand;
        for (std::size_t k = 0; k < n; ++k) {
          frame = child_frame(frame, sk.joints[static_cast<std::size_t>(f.phalanges[k].joint)], q);
          c[k] = clearance(mesh, frame, f.phalanges[k].bone, cull_m, nullptr);
        }
        return *std::min_element(c.begin(), c.end());
      };
      auto stop_touching = [&] {  // freeze every joint up to the last phalanx that touches
        for (std::size_t j = 0; j < n; ++j)
          if (c[j] <= contact_tol)
            for (std::size_t k = 0; k <= j; ++k) active[k] = false;
      };
      apply(s);
      clearances();
      stop_touching();
      while (std::find(active.begin(), active.end(), true) != active.end()) {
        std::vector<double> next = s;
        for (std::size_t k = 0; k < n; ++k)
          if (active[k]) next[k] = std::min(1.0, s[k] + step[k]);
        apply(next);
        if (clearances() > contact_tol) {
          s = next;
          for (std::size_t k = 0; k < n; ++k)
            if (s[k] >= 1.0) active[k] = false;
          continue;
        }
        double lo = 0.0, hi = 1.0;  // along the step: lo clear of the surface, hi touching or inside
        std::vector<double> at = s;
        for (int b = 0; b < 16; ++b) {
          const double mid = 0.5 * (lo + hi);
          for (std::size_t k = 0; k < n; ++k) at[k] = s[k] + mid * (next[k] - s[k]);
          apply(at);
          const double m = clearances();
          if (m > contact_tol) lo = mid;
          else if (m < 0.0) hi = mid;
          else { lo = mid; break; }
        }
        for (std::size_t k = 0; k < n; ++k) s[k] = s[k] + lo * (next[k] - s[k]);
        apply(s);
        const double m = clearances();
        if (m > contact_tol) {  // the bisection ended short of the window: treat the nearest phalanx as touching
          const auto j = static_cast<std::size_t>(std::min_element(c.begin(), c.end()) - c.begin());
          for (std::size_t k = 0; k <= j; ++k) active[k] = false;
        }
        stop_touching();
      }
    }
    clamp_to_range_of_motion(sk, q);
    if (penetrates(mesh, q, pen_tol)) {
      ++plan.stats.penetrating;
      continue;
    }
    ++closed_per_configuration[ci];
    ++plan.stats.closed;

    Grasp grasp;
    grasp.configuration_name = hc.name;
    grasp.type = hc.type;
    grasp.palm_target = cand.palm_target;
    grasp.surface_point = points[static_cast<std::size_t>(cand.point)];
    grasp.roll_rad = cand.roll_rad;
    for (std::size_t fi = 0; fi < fingers_.size(); ++fi) {
      Pose3 frame = hand;
      for (const Phalanx& ph : fingers_[fi].phalanges) {
        frame = child_frame(frame, sk.joints[static_cast<std::size_t>(ph.joint)], q);
        MeshDistance closest;
        const double c = clearance(mesh, frame, ph.bone, cull_m, &closest);
        if (c > contact_tol) continue;
        grasp.contacts.push_back({sk.bones[static_cast<std::size_t>(ph.bone)].name, closest.mesh_point_m, closest.normal, c});
        if (rc.grasping[fi]) ++grasp.score.finger_contacts;
      }
    }
    const Pose3 palm_frame = bone_frame(sk, q, hand_bone_);
    const Vec3 palm_m = palm_frame * palm.offset_m;
    GraspScore& s = grasp.score;
    s.palm_distance_m = (palm_m - target.poi_m).norm();
    s.placement = placement_score(palm_m);
    s.palm_normal_alignment = -(palm_frame.linear() * palm_normal_hand_).dot(grasp.surface_point.normal);
    s.wrap_axis_alignment = wrap_alignment(palm_frame.linear(), hc.type);
    const double facing = 0.5 * (1.0 + s.palm_normal_alignment);
    s.orientation = s.wrap_axis_alignment ? 0.5 * (facing + *s.wrap_axis_alignment) : facing;
    s.contacts = rc.grasping_phalanges > 0 ? static_cast<double>(s.finger_contacts) / rc.grasping_phalanges : 0.0;
    s.total = options.weights.placement * s.placement + options.weights.orientation * s.orientation + options.weights.contacts * s.contacts;
    grasp.configuration = std::move(q);
    if (!plan.grasp || s.total > plan.grasp->score.total) plan.grasp = std::move(grasp);
  }

  if (!plan.grasp) {
    const GraspSearchStats& st = plan.stats;
    if (st.unreachable == st.candidates)
      plan.failure = where + "none of the " + std::to_string(st.candidates) + " palm placements at " +
                     std::to_string(st.surface_points) + " surface points is reachable by " + arm_chain_;
    else
      plan.failure = where + "every reachable palm placement puts a hand body inside the object (" +
                     std::to_string(st.penetrating) + " rejected, tolerance " + metres(pen_tol) + ")";
  }
  return plan;
}

}  // namespace veritas::sim
