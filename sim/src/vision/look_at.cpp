#include "veritas/sim/look_at.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace veritas::sim {

namespace {

/// Fixed-point iterations of the head's share; each removes most of what the eyes cannot take.
constexpr int kHeadIterations = 40;
/// Samples of the progress s in [0, 1] at which the head's DoF rates dtheta/ds are judged.
constexpr int kTravelSamples = 256;

/// The DoFs of the neck and head joints a look moves, by the skeleton's names.
struct GazeDofs {
  int flexion = -1, lateral = -1, rotation = -1;  // indices into the joint's dofs
};
GazeDofs gaze_dofs(const Joint& joint) {
  GazeDofs g;
  for (std::size_t d = 0; d < joint.dofs.size(); ++d) {
    if (joint.dofs[d].name == "flexion") g.flexion = static_cast<int>(d);
    if (joint.dofs[d].name == "lateral_flexion_left") g.lateral = static_cast<int>(d);
    if (joint.dofs[d].name == "rotation_left") g.rotation = static_cast<int>(d);
  }
  if (g.flexion < 0 || g.rotation < 0) throw std::invalid_argument(joint.name + " needs the DoFs flexion and rotation_left for the LookAt module");
  return g;
}

const Dof& dof_of(const Joint& j, int d) { return j.dofs[static_cast<std::size_t>(d)]; }

/// The head-and-neck share of a turn `demand` (rad), in proportion to each joint's range on that
/// side, each clamped to its range; what one joint cannot take the other takes if it can.
void split(double demand, const Dof& neck, const Dof& head, double& neck_rad, double& head_rad) {
  const double neck_side = std::max(0.0, demand >= 0.0 ? neck.max_rad : -neck.min_rad);
  const double head_side = std::max(0.0, demand >= 0.0 ? head.max_rad : -head.min_rad);
  const double share = neck_side + head_side > 0.0 ? neck_side / (neck_side + head_side) : 0.5;
  neck_rad = std::clamp(demand * share, neck.min_rad, neck.max_rad);
  head_rad = std::clamp(demand - neck_rad, head.min_rad, head.max_rad);
  neck_rad = std::clamp(demand - head_rad, neck.min_rad, neck.max_rad);
}

/// The eye's resting axes in the head's frame: x along the PoI's look_at, z along its up.
Mat3 eye_base(const Poi& poi) {
  const Vec3 x = poi.look_at.value_or(Vec3::UnitX()).normalized();
  Vec3 z = poi.up.value_or(Vec3::UnitZ());
  z = (z - z.dot(x) * x).normalized();
  Mat3 b;
  b.col(0) = x;
  b.col(1) = z.cross(x);
  b.col(2) = z;
  return b;
}

/// Fick angles of a direction in the eye's resting axes: yaw about z (left +), then pitch (down +).
EyeAngles fick_angles(const Vec3& d) { return {std::atan2(d.y(), d.x()), std::atan2(-d.z(), std::hypot(d.x(), d.y()))}; }
Mat3 fick_rotation(const EyeAngles& a) {
  return (Eigen::AngleAxisd(a.yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(a.pitch_rad, Vec3::UnitY())).toRotationMatrix();
}

}  // namespace

VisualField visual_field_of(const VisionCapabilities& vision) {
  VisualField f;
  for (const VisionImpairment& v : vision.impairments) {
    if (v.type != "glaucoma") continue;
    const auto it = v.parameters.find("remaining_field_deg");
    if (it == v.parameters.end()) continue;  // user_model_errors() refuses it; nothing to narrow
    f.remaining_field_deg = f.remaining_field_deg ? std::min(*f.remaining_field_deg, it->second) : it->second;
  }
  return f;
}

EyeGeometry EyeGeometry::of(const Skeleton& s) {
  EyeGeometry g;
  g.head_bone = s.find_bone("Head");
  g.neck_joint = s.find_joint("Neck_joint");
  g.head_joint = s.find_joint("Head_joint");
  g.eye_poi = {s.find_poi("LeftEye"), s.find_poi("RightEye")};
  if (g.head_bone < 0 || g.neck_joint < 0 || g.head_joint < 0 || g.eye_poi[0] < 0 || g.eye_poi[1] < 0)
    throw std::invalid_argument("the LookAt module needs the skeleton's Head bone, Neck_joint, Head_joint and the LeftEye and RightEye PoIs");
  for (int p : g.eye_poi)
    if (s.pois[static_cast<std::size_t>(p)].bone != g.head_bone) throw std::invalid_argument("the eye PoIs must be on the Head bone");
  return g;
}

LineOfSight line_of_sight(const Skeleton& skeleton, const EyeGeometry& eyes, const Configuration& configuration, Eye eye, const EyeAngles& angles) {
  const Poi& poi = skeleton.pois[static_cast<std::size_t>(eyes.eye_poi[static_cast<std::size_t>(eye)])];
  const Pose3 head = bone_frame(skeleton, configuration, eyes.head_bone);
  LineOfSight s;
  s.origin_m = head * poi.offset_m;
  const Mat3 axes = head.linear() * eye_base(poi) * fick_rotation(angles);
  s.orientation = Quat(axes).normalized();
  s.direction = axes.col(0).normalized();
  return s;
}

double angle_off_line_of_sight_rad(const LineOfSight& sight, const Vec3& target_m) {
  const Vec3 to = target_m - sight.origin_m;
  if (to.norm() < 1e-9) return 0.0;  // the target at the eye: no direction to miss
  return std::acos(std::clamp(sight.direction.dot(to.normalized()), -1.0, 1.0));
}

bool in_visual_field(const LineOfSight& sight, Eye eye, const Vec3& target_m, const VisualField& field) {
  const Vec3 to = target_m - sight.origin_m;
  if (to.norm() < 1e-9) return true;
  const Vec3 v = sight.orientation.conjugate() * to.normalized();  // in the eye's axes
  const double eccentricity_deg = rad_to_deg(std::acos(std::clamp(v.x(), -1.0, 1.0)));
  if (field.remaining_field_deg && eccentricity_deg > *field.remaining_field_deg) return false;
  const double across = std::hypot(v.y(), v.z());
  if (across < 1e-12) return v.x() > 0.0;  // on the axis: ahead is seen, straight behind is not
  // The eye's left is temporal for the left eye, nasal for the right.
  const bool temporal = eye == Eye::Left ? v.y() > 0.0 : v.y() < 0.0;
  const double a = temporal ? field.temporal_deg : field.nasal_deg;
  const double b = v.z() > 0.0 ? field.up_deg : field.down_deg;
  const double c = v.y() / across, s = v.z() / across;  // the meridian's direction
  const double limit_deg = 1.0 / std::sqrt(c * c / (a * a) + s * s / (b * b));
  return eccentricity_deg <= limit_deg;
}

LookAtResult look_at(const Skeleton& skeleton, const Configuration& start, const std::array<EyeAngles, 2>& start_eyes, const Vec3& target_m,
                     double target_time_s, const LookAtParameters& p) {
  if (!target_m.allFinite()) throw std::invalid_argument("look_at: the target must be a finite point");
  if (!(target_time_s >= 0.0) || !std::isfinite(target_time_s)) throw std::invalid_argument("look_at: the target time must be a finite number >= 0");
  const EyeGeometry eyes = EyeGeometry::of(skeleton);
  const Joint& neck = skeleton.joints[static_cast<std::size_t>(eyes.neck_joint)];
  const Joint& head = skeleton.joints[static_cast<std::size_t>(eyes.head_joint)];
  const GazeDofs nd = gaze_dofs(neck), hd = gaze_dofs(head);

  LookAtResult r;
  r.target_m = target_m;
  r.joints = {eyes.neck_joint, eyes.head_joint};
  r.start_eyes = start_eyes;
  Configuration c = start;
  auto apply = [&](double yaw_rad, double pitch_rad) {
    auto n = c.joint_angles(neck);
    auto h = c.joint_angles(head);
    split(yaw_rad, dof_of(neck, nd.rotation), dof_of(head, hd.rotation), n[static_cast<std::size_t>(nd.rotation)], h[static_cast<std::size_t>(hd.rotation)]);
    split(pitch_rad, dof_of(neck, nd.flexion), dof_of(head, hd.flexion), n[static_cast<std::size_t>(nd.flexion)], h[static_cast<std::size_t>(hd.flexion)]);
    // A look holds the head upright: lateral flexion back to neutral, within the range.
    if (nd.lateral >= 0) n[static_cast<std::size_t>(nd.lateral)] = std::clamp(0.0, dof_of(neck, nd.lateral).min_rad, dof_of(neck, nd.lateral).max_rad);
    if (hd.lateral >= 0) h[static_cast<std::size_t>(hd.lateral)] = std::clamp(0.0, dof_of(head, hd.lateral).min_rad, dof_of(head, hd.lateral).max_rad);
  };
  // The head's demand: whatever of the target's direction (from between the eyes, in the head's
  // resting eye axes) lies beyond the eye-only range. Bounded by what neck and head can turn together.
  const Poi& left_poi = skeleton.pois[static_cast<std::size_t>(eyes.eye_poi[0])];
  const Poi& right_poi = skeleton.pois[static_cast<std::size_t>(eyes.eye_poi[1])];
  const Vec3 between_eyes = 0.5 * (left_poi.offset_m + right_poi.offset_m);
  const Mat3 base = eye_base(left_poi);
  auto bounds = [](const Dof& a, const Dof& b) { return std::pair<double, double>(std::min(0.0, a.min_rad + b.min_rad), std::max(0.0, a.max_rad + b.max_rad)); };
  const auto [yaw_lo, yaw_hi] = bounds(dof_of(neck, nd.rotation), dof_of(head, hd.rotation));
  const auto [pitch_lo, pitch_hi] = bounds(dof_of(neck, nd.flexion), dof_of(head, hd.flexion));
  double head_yaw = 0.0, head_pitch = 0.0;
  for (int i = 0; i < kHeadIterations; ++i) {
    apply(head_yaw, head_pitch);
    const Pose3 frame = bone_frame(skeleton, c, eyes.head_bone);
    const Vec3 to = target_m - frame * between_eyes;
    if (to.norm() < 1e-9) break;
    const EyeAngles seen = fick_angles(base.transpose() * (frame.linear().transpose() * to));
    const double excess_yaw = seen.yaw_rad - std::clamp(seen.yaw_rad, -kEyeOnlyRangeRad, kEyeOnlyRangeRad);
    const double excess_pitch = seen.pitch_rad - std::clamp(seen.pitch_rad, -kEyeOnlyRangeRad, kEyeOnlyRangeRad);
    const double next_yaw = std::clamp(head_yaw + excess_yaw, yaw_lo, yaw_hi);
    const double next_pitch = std::clamp(head_pitch + excess_pitch, pitch_lo, pitch_hi);
    if (std::abs(next_yaw - head_yaw) < 1e-9 && std::abs(next_pitch - head_pitch) < 1e-9) break;
    head_yaw = next_yaw;
    head_pitch = next_pitch;
  }
  apply(head_yaw, head_pitch);
  r.final_configuration = c;

  // Each eye onto the target within its range; what it cannot turn stays off its line of sight.
  const Pose3 frame = bone_frame(skeleton, c, eyes.head_bone);
  r.target_in_sight = true;
  for (int e = 0; e < 2; ++e) {
    const Poi& poi = skeleton.pois[static_cast<std::size_t>(eyes.eye_poi[static_cast<std::size_t>(e)])];
    const Vec3 to = target_m - frame * poi.offset_m;
    EyeAngles a = to.norm() < 1e-9 ? EyeAngles{} : fick_angles(eye_base(poi).transpose() * (frame.linear().transpose() * to));
    a.yaw_rad = std::clamp(a.yaw_rad, -kEyeRangeRad, kEyeRangeRad);
    a.pitch_rad = std::clamp(a.pitch_rad, -kEyeRangeRad, kEyeRangeRad);
    const std::size_t k = static_cast<std::size_t>(e);
    r.final_eyes[k] = a;
    r.final_sight[k] = line_of_sight(skeleton, eyes, c, static_cast<Eye>(e), a);
    r.angle_off_rad[k] = angle_off_line_of_sight_rad(r.final_sight[k], target_m);
    r.in_field[k] = in_visual_field(r.final_sight[k], static_cast<Eye>(e), target_m, p.field);
    r.residual_angle_rad = std::max(r.residual_angle_rad, r.angle_off_rad[k]);
    if (r.angle_off_rad[k] > kLineOfSightToleranceRad) r.target_in_sight = false;
  }
  if (r.target_in_sight) r.residual_angle_rad = 0.0;

  // The fastest DoF along the interpolation the Motion Manager will follow (SLERP written back as
  // DoF angles is not linear in s: sample it), and the eyes' turn in the head (Fick angles move
  // linearly in s; |omega| = hypot of the two rates).
  std::vector<double> last, now;
  for (const Joint* j : {&neck, &head}) {
    const std::span<const double> ja = start.joint_angles(*j), jb = std::as_const(c).joint_angles(*j);
    last.assign(ja.begin(), ja.end());
    now.resize(last.size());
    for (int i = 1; i <= kTravelSamples; ++i) {
      const double s = static_cast<double>(i) / kTravelSamples;
      interpolate_joint(*j, ja, jb, s, p.interpolation, now);
      for (std::size_t d = 0; d < now.size(); ++d) r.head_travel_rad = std::max(r.head_travel_rad, std::abs(now[d] - last[d]) * kTravelSamples);
      std::swap(last, now);
    }
  }
  for (std::size_t e = 0; e < 2; ++e)
    r.eye_travel_rad = std::max(r.eye_travel_rad, std::hypot(r.final_eyes[e].yaw_rad - start_eyes[e].yaw_rad, r.final_eyes[e].pitch_rad - start_eyes[e].pitch_rad));
  const double peak = warp_peak_rate(p.warp);
  r.min_duration_s = peak * std::max(r.head_travel_rad / p.capabilities.max_head_velocity_rad_s, r.eye_travel_rad / p.capabilities.max_eye_velocity_rad_s);
  r.duration_s = std::max(target_time_s, r.min_duration_s);
  return r;
}

std::array<EyeAngles, 2> eye_angles_at(const LookAtResult& look, double s) {
  s = std::clamp(s, 0.0, 1.0);
  std::array<EyeAngles, 2> out{};
  for (std::size_t e = 0; e < 2; ++e) {
    out[e].yaw_rad = look.start_eyes[e].yaw_rad + s * (look.final_eyes[e].yaw_rad - look.start_eyes[e].yaw_rad);
    out[e].pitch_rad = look.start_eyes[e].pitch_rad + s * (look.final_eyes[e].pitch_rad - look.start_eyes[e].pitch_rad);
  }
  return out;
}

}  // namespace veritas::sim
