// The Grasp Module (seed §3.3.3): rays from a sphere of influence meet the object's triangle mesh,
// the palm is placed by IK, the fingers close until they touch, and the best valid grasp is chosen.
// Checks of the grasps use the analytic shapes (a cylinder's axis, a sphere's centre), not the
// planner's own mesh distances.
#include "veritas/sim/collision_mesh.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/grasp_planner.hpp"
#include "veritas/sim/scene_grasp.hpp"
#include "veritas/sim/shape_tessellation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace veritas::sim;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}
const IkManager& ik() {
  static const IkManager m(skeleton());
  return m;
}

/// A horizontal bar of 3 cm diameter running left-right (world y) in front of the right shoulder,
/// at elbow height: the handle of a cupboard.
struct Bar {
  double radius_m = 0.015;
  double length_m = 0.40;
  Vec3 centre_m{0.40, -0.22, 1.05};
  Vec3 axis = Vec3::UnitY();
  Pose3 pose() const {
    Pose3 p = Pose3::Identity();
    p.linear() = Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX()).toRotationMatrix();  // local z -> world y
    p.translation() = centre_m;
    return p;
  }
};

/// Distance from a point to the bar's axis segment.
double distance_to_axis(const Bar& bar, const Vec3& p) {
  const double t = std::clamp((p - bar.centre_m).dot(bar.axis), -0.5 * bar.length_m, 0.5 * bar.length_m);
  return (bar.centre_m + t * bar.axis - p).norm();
}

/// Closest distance between a capsule's core segment and the bar's axis (sampled finely: both are
/// straight, so 200 samples along the core bound the error by its length / 400).
double capsule_to_axis(const Bar& bar, const Vec3& p0, const Vec3& p1) {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 200; ++i) d = std::min(d, distance_to_axis(bar, p0 + (p1 - p0) * (i / 200.0)));
  return d;
}

struct CapsuleCore { Vec3 p0, p1; double radius_m; };
CapsuleCore capsule_core(const Skeleton& s, const BodyPose& pose, int bone) {
  const Bone& b = s.bones[static_cast<std::size_t>(bone)];
  const Pose3 f = pose.bone_frames[static_cast<std::size_t>(bone)] * b.shape_pose;
  const double half = std::max(0.0, 0.5 * b.shape.length_m - b.shape.radius_m);
  return {f * Vec3(0, 0, -half), f * Vec3(0, 0, half), b.shape.radius_m};
}

GraspPlannerOptions only(const std::string& configuration) {
  GraspPlannerOptions o;
  std::vector<HandConfiguration> kept;
  for (const HandConfiguration& c : o.configurations)
    if (c.name == configuration) kept.push_back(c);
  o.configurations = kept;
  return o;
}

bool is_finger(const std::string& bone, const std::string& finger) { return bone.find(finger + "Finger") != std::string::npos; }

}  // namespace

TEST(RayTriangle, MollerTrumboreGivesTheDistanceToTheTriangleAndMissesOutsideIt) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const auto hit = intersect_ray_triangle({0.2, 0.3, 2.0}, -Vec3::UnitZ(), a, b, c);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, 2.0, 1e-12);
  EXPECT_TRUE(intersect_ray_triangle({0.2, 0.3, -1.0}, Vec3::UnitZ(), a, b, c));  // from behind too
  EXPECT_FALSE(intersect_ray_triangle({0.8, 0.8, 2.0}, -Vec3::UnitZ(), a, b, c));  // beyond the hypotenuse
  EXPECT_FALSE(intersect_ray_triangle({0.2, 0.3, 2.0}, Vec3::UnitZ(), a, b, c));   // pointing away
  EXPECT_FALSE(intersect_ray_triangle({0.2, 0.3, 2.0}, Vec3::UnitX(), a, b, c));   // parallel
}

TEST(GraspMesh, RaysFromInsideAndOutsideABoxMeetItsFacesWithOutwardNormals) {
  const Vec3 size(0.2, 0.4, 0.6);
  Pose3 pose = Pose3::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Vec3(1.0, -0.5, 0.8);
  const CollisionMesh mesh(tessellate_object_shape(BoxShape{size}), pose);
  ASSERT_EQ(mesh.triangle_count(), 12);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      const Vec3 out = sign * (pose.linear() * Vec3::Unit(axis));
      // From the centre: the exit through the face, its normal pointing out.
      const auto inside = mesh.cast_ray(pose.translation(), out, 10.0);
      ASSERT_TRUE(inside);
      EXPECT_NEAR(inside->distance_m, 0.5 * size(axis), 1e-12);
      EXPECT_NEAR(inside->normal.dot(out), 1.0, 1e-12);
      // From 1 m outside, towards the centre: the same point, the same normal.
      const Vec3 from = pose.translation() + (0.5 * size(axis) + 1.0) * out;
      const auto outside = mesh.cast_ray(from, -out, 10.0);
      ASSERT_TRUE(outside);
      EXPECT_NEAR(outside->distance_m, 1.0, 1e-12);
      EXPECT_LT((outside->point_m - inside->point_m).norm(), 1e-12);
      EXPECT_NEAR(outside->normal.dot(out), 1.0, 1e-12);
    }
  // Every point of the sphere of influence lies on a face, the normal being that face's.
  const auto points = sphere_of_influence_points(mesh, pose.translation(), 1.0, 200);
  ASSERT_EQ(points.size(), 200u);  // the box is inside the sphere: every ray leaves through a face
  for (const SurfacePoint& p : points) {
    const Vec3 local = pose.inverse() * p.point_m;
    const Vec3 normal_local = pose.linear().transpose() * p.normal;
    int face = -1;
    for (int k = 0; k < 3; ++k)
      if (std::abs(std::abs(local(k)) - 0.5 * size(k)) < 1e-9) face = k;
    ASSERT_GE(face, 0) << local.transpose();
    EXPECT_NEAR(normal_local(face), local(face) > 0 ? 1.0 : -1.0, 1e-9);
    EXPECT_NEAR(p.thickness_m, size(face), 1e-6);  // straight through to the opposite face
  }
}

TEST(GraspMesh, TessellatedPrimitivesAreClosedAndWoundOutward) {
  // The divergence theorem: the signed tetrahedra from the origin add up to the volume only for a
  // closed mesh whose faces all point out.
  auto volume = [](const TriangleMesh& m) {
    double v = 0.0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) {
        const std::size_t i = 3 * m.indices[3 * t + static_cast<std::size_t>(k)];
        p[k] = Vec3(m.vertices_m[i], m.vertices_m[i + 1], m.vertices_m[i + 2]);
      }
      v += p[0].dot(p[1].cross(p[2])) / 6.0;
    }
    return v;
  };
  EXPECT_NEAR(volume(tessellate_object_shape(BoxShape{{0.1, 0.2, 0.3}})), 0.006, 1e-12);
  const double r = 0.05;
  EXPECT_NEAR(volume(tessellate_object_shape(CylinderShape{r, 0.3}, 64)), kPi * r * r * 0.3, 0.01 * kPi * r * r * 0.3);
  EXPECT_NEAR(volume(tessellate_object_shape(SphereShape{r}, 64)), 4.0 / 3.0 * kPi * r * r * r, 0.01 * kPi * r * r * r * 4 / 3);
  const double capsule = kPi * r * r * 0.2 + 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(volume(tessellate_object_shape(CapsuleShape{r, 0.3}, 64)), capsule, 0.01 * capsule);
  EXPECT_THROW(tessellate_object_shape(SphereShape{r}, 2), std::invalid_argument);
}

TEST(GraspMesh, SegmentDistanceToABoxMatchesTheAnalyticDistance) {
  const Vec3 half(0.05, 0.10, 0.15);
  const CollisionMesh mesh(tessellate_object_shape(BoxShape{2.0 * half}), Pose3::Identity());
  auto box_distance = [&](const Vec3& p) { return (p.cwiseAbs() - half).cwiseMax(0.0).norm(); };
  Rng rng(3);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p0(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    const Vec3 p1 = p0 + Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    double sampled = std::numeric_limits<double>::infinity();
    bool inside = false;
    for (int k = 0; k <= 1000; ++k) {
      const Vec3 p = p0 + (p1 - p0) * (k / 1000.0);
      inside = inside || (p.cwiseAbs() - half).maxCoeff() < 0.0;
      sampled = std::min(sampled, box_distance(p));
    }
    if (inside) continue;  // the surface distance of an inner point is not the solid's
    const auto d = mesh.segment_distance(p0, p1, 1.0);
    ASSERT_TRUE(d);
    EXPECT_LE(d->distance_m, sampled + 1e-12);
    EXPECT_GE(d->distance_m, sampled - 2e-4);  // the samples are 0.17 mm apart at most
    EXPECT_NEAR(box_distance(d->mesh_point_m), 0.0, 1e-12);  // the point is on the box
    EXPECT_NEAR((d->mesh_point_m - d->segment_point_m).norm(), d->distance_m, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  // Culled: farther than the cull distance is "none".
  EXPECT_FALSE(mesh.segment_distance({1, 0, 0}, {1, 0.1, 0}, 0.5));
}

TEST(GraspMesh, BoxOverlapSeesContactAndGapsAndAContainedBox) {
  const CollisionMesh mesh(tessellate_object_shape(BoxShape{{0.2, 0.2, 0.2}}), Pose3::Identity());
  Pose3 box = Pose3::Identity();
  const Vec3 half(0.02, 0.02, 0.02);
  box.translation() = Vec3(0.119, 0, 0);  // 1 mm into the face x = 0.1
  EXPECT_TRUE(mesh.box_overlaps(box, half));
  box.translation() = Vec3(0.121, 0, 0);  // 1 mm off it
  EXPECT_FALSE(mesh.box_overlaps(box, half));
  // Turned 45° about z, a face towards the edge x = y = 0.1 (no face of the mesh separates them: the
  // box's own axis does), 1 mm off it and 1 mm into it.
  box.linear() = Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ()).toRotationMatrix();
  box.translation() = Vec3(0.1, 0.1, 0) + (0.02 + 0.001) * Vec3(1, 1, 0).normalized();
  EXPECT_FALSE(mesh.box_overlaps(box, half));
  box.translation() = Vec3(0.1, 0.1, 0) + (0.02 - 0.001) * Vec3(1, 1, 0).normalized();
  EXPECT_TRUE(mesh.box_overlaps(box, half));
  box = Pose3::Identity();  // wholly inside: no face crossed, still overlapping
  EXPECT_TRUE(mesh.box_overlaps(box, half));
  EXPECT_TRUE(mesh.contains(Vec3(0.05, -0.02, 0.03)));
  EXPECT_FALSE(mesh.contains(Vec3(0.15, 0.0, 0.0)));
}

TEST(GraspPlanner, PowerGraspWrapsTheFingersAroundABarWithoutEnteringIt) {
  const Bar bar;
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, rng, only("power"));
  ASSERT_TRUE(plan.grasp) << plan.failure;
  const Grasp& g = *plan.grasp;
  EXPECT_EQ(g.type, GraspType::Power);
  EXPECT_TRUE(within_range_of_motion(skeleton(), g.configuration));

  const BodyPose pose = forward_kinematics(skeleton(), g.configuration);
  const Pose3 hand = pose.bone_frames[static_cast<std::size_t>(skeleton().find_bone("RightHand"))];
  const Vec3 palm_normal = hand.linear() * Vec3::UnitY();  // the right palm faces +y of the hand
  const Vec3 palm = pose.poi_position(skeleton(), skeleton().find_poi("RightPalm"));
  // The palm against the bar, facing it, the fingers' flexion axis along the bar.
  const double gap = palm_normal.dot(bar.centre_m - palm) - bar.radius_m;  // palm surface to the bar, along the normal
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, 0.015);
  ASSERT_TRUE(g.score.wrap_axis_alignment);
  EXPECT_GT(*g.score.wrap_axis_alignment, 0.95);

  // Several phalanges touch the bar, some of them on its far side from the palm: the fingers wrap it.
  int far_side = 0;
  for (const FingerContact& c : g.contacts) {
    const Vec3 axis_point = bar.centre_m + (c.point_m - bar.centre_m).dot(bar.axis) * bar.axis;
    if ((c.point_m - axis_point).dot(palm_normal) > 0.0) ++far_side;
  }
  EXPECT_GE(g.contacts.size(), 5u);
  EXPECT_GE(far_side, 3);
  EXPECT_TRUE(std::any_of(g.contacts.begin(), g.contacts.end(), [](const FingerContact& c) { return is_finger(c.bone, "Thumb"); }));
  EXPECT_EQ(g.score.finger_contacts, static_cast<int>(g.contacts.size()));  // every finger grasps in a power grasp

  // No finger body inside the bar (the analytic cylinder, 0.5 mm tolerance).
  for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
    for (char letter : {'A', 'B', 'C'}) {
      const std::string name = std::string("Right") + finger + "Finger" + letter;
      const CapsuleCore c = capsule_core(skeleton(), pose, skeleton().find_bone(name));
      EXPECT_GE(capsule_to_axis(bar, c.p0, c.p1), bar.radius_m + c.radius_m - 0.0005) << name;
    }
}

TEST(GraspPlanner, TheWholeSearchChoosesAPowerGraspForABarHandle) {
  const Bar bar;
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, rng);
  ASSERT_TRUE(plan.grasp) << plan.failure;
  EXPECT_EQ(plan.grasp->configuration_name, "power");
  // Every configuration was tried: the hook and the pinch scored lower.
  EXPECT_EQ(plan.stats.closed, 3 * GraspPlannerOptions{}.closed_candidates_per_configuration);
  EXPECT_GT(plan.grasp->score.finger_contacts, 0);
}

TEST(GraspPlanner, TheLeftHandGraspsTheMirroredBarAsTheRightHandDoes) {
  const Bar right;
  Bar left = right;
  left.centre_m.y() = -right.centre_m.y();
  const CollisionMesh right_mesh(tessellate_object_shape(CylinderShape{right.radius_m, right.length_m}), right.pose());
  const CollisionMesh left_mesh(tessellate_object_shape(CylinderShape{left.radius_m, left.length_m}), left.pose());
  Rng a(1), b(1);
  const GraspPlan r = GraspPlanner(skeleton(), ik(), Side::Right)
                          .plan(Configuration::standing(skeleton()), {"bar", "handle", &right_mesh, right.centre_m}, a, only("power"));
  const GraspPlan l = GraspPlanner(skeleton(), ik(), Side::Left)
                          .plan(Configuration::standing(skeleton()), {"bar", "handle", &left_mesh, left.centre_m}, b, only("power"));
  ASSERT_TRUE(r.grasp) << r.failure;
  ASSERT_TRUE(l.grasp) << l.failure;
  EXPECT_NEAR(l.grasp->score.total, r.grasp->score.total, 1e-6);
  ASSERT_EQ(l.grasp->contacts.size(), r.grasp->contacts.size());
  // Around the bar the contacts are mirror images; along it the hand may sit a few millimetres
  // apart (the Fibonacci lattice is not mirror-symmetric, so the chosen surface points differ).
  for (std::size_t i = 0; i < r.grasp->contacts.size(); ++i) {
    EXPECT_EQ(l.grasp->contacts[i].bone, "Left" + r.grasp->contacts[i].bone.substr(5));
    const Vec3 d = l.grasp->contacts[i].point_m - r.grasp->contacts[i].point_m;
    EXPECT_LT(std::hypot(d.x(), d.z()), 1e-4);
  }
}

TEST(GraspPlanner, ObjectOutOfReachGivesNoGraspNamingTheObjectAndPoi) {
  Bar bar;
  bar.centre_m = Vec3(1.5, -0.22, 1.05);  // 1.5 m in front: beyond the arm
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"far_bar", "handle", &mesh, bar.centre_m}, rng);
  EXPECT_FALSE(plan.grasp);
  EXPECT_EQ(plan.failure.rfind("no_grasp: ", 0), 0u) << plan.failure;
  EXPECT_NE(plan.failure.find("far_bar"), std::string::npos);
  EXPECT_NE(plan.failure.find("handle"), std::string::npos);
  EXPECT_NE(plan.failure.find("reachable"), std::string::npos);
  EXPECT_GT(plan.stats.surface_points, 0);
  EXPECT_EQ(plan.stats.unreachable, plan.stats.candidates);
}

TEST(GraspPlanner, PoiAwayFromTheObjectGivesNoGrasp) {
  const Bar bar;
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m + Vec3(0, 0, 0.5)}, rng);
  EXPECT_FALSE(plan.grasp);
  EXPECT_NE(plan.failure.find("rays of the sphere of influence"), std::string::npos) << plan.failure;
}

TEST(GraspPlanner, PinchOfASmallSphereUsesThumbAndIndex) {
  const double radius = 0.012;
  const Vec3 centre(0.40, -0.22, 1.05);
  Pose3 pose = Pose3::Identity();
  pose.translation() = centre;
  const CollisionMesh mesh(tessellate_object_shape(SphereShape{radius}), pose);
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"marble", "centre", &mesh, centre}, rng, only("pinch"));
  ASSERT_TRUE(plan.grasp) << plan.failure;
  const Grasp& g = *plan.grasp;
  EXPECT_EQ(g.type, GraspType::Pinch);
  bool thumb = false, index = false;
  for (const FingerContact& c : g.contacts) {
    thumb = thumb || is_finger(c.bone, "Thumb");
    index = index || is_finger(c.bone, "Index");
  }
  EXPECT_TRUE(thumb);
  EXPECT_TRUE(index);
  // Every hand capsule outside the ball (analytic sphere, 0.5 mm tolerance).
  const BodyPose body = forward_kinematics(skeleton(), g.configuration);
  for (std::size_t b = 0; b < skeleton().bones.size(); ++b) {
    const Bone& bone = skeleton().bones[b];
    if (bone.group != BoneGroup::RightHand || bone.shape.kind != Shape::Kind::Capsule) continue;
    const CapsuleCore c = capsule_core(skeleton(), body, static_cast<int>(b));
    double d = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 200; ++i) d = std::min(d, (c.p0 + (c.p1 - c.p0) * (i / 200.0) - centre).norm());
    EXPECT_GE(d, radius + c.radius_m - 0.0005) << bone.name;
  }
}

TEST(GraspPlanner, PlacementsThatPutTheHandInsideTheObjectAreRejected) {
  // A pinch of a 16 cm ball: its centre where the thumb and index tips meet puts the palm inside it.
  const double radius = 0.08;
  const Vec3 centre(0.45, -0.22, 1.05);
  Pose3 pose = Pose3::Identity();
  pose.translation() = centre;
  const CollisionMesh mesh(tessellate_object_shape(SphereShape{radius}), pose);
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  GraspPlannerOptions options = only("pinch");
  options.sphere_radius_m = 0.12;
  const GraspPlan plan = planner.plan(Configuration::standing(skeleton()), {"ball", "centre", &mesh, centre}, rng, options);
  EXPECT_FALSE(plan.grasp);
  EXPECT_GT(plan.stats.penetrating, 0);
  EXPECT_NE(plan.failure.find("inside the object"), std::string::npos) << plan.failure;
}

TEST(GraspPlanner, SameInputsGiveTheSameGrasp) {
  const Bar bar;
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  GraspPlannerOptions options;
  options.ray_count = 32;
  options.closed_candidates_per_configuration = 4;
  Rng a(5), b(5);
  const GraspPlan first = planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, a, options);
  const GraspPlan second = planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, b, options);
  ASSERT_TRUE(first.grasp) << first.failure;
  ASSERT_TRUE(second.grasp);
  EXPECT_EQ(first.grasp->configuration_name, second.grasp->configuration_name);
  EXPECT_EQ(first.grasp->configuration.dof_angles_rad, second.grasp->configuration.dof_angles_rad);
  EXPECT_EQ(first.grasp->score.total, second.grasp->score.total);
  EXPECT_EQ(first.grasp->contacts.size(), second.grasp->contacts.size());
}

TEST(GraspPlanner, PlansAtAScenePoiWhereTheObjectIsNow) {
  // The bar as a scene object, 5 cm higher than the unit tests' bar, with a PoI at its middle: the
  // planner must grasp it where the scene has it.
  const Bar bar;
  SceneDescription d;
  ObjectDescription o;
  o.name = "drawer_handle";
  o.kind = ObjectKind::Static;
  o.shape = CylinderShape{bar.radius_m, bar.length_m};
  o.pose.position_m = bar.centre_m + Vec3(0, 0, 0.05);
  o.pose.rotation = Quat(bar.pose().linear());
  o.pois.push_back({"grip", Vec3::Zero(), std::nullopt, std::nullopt});
  d.objects.push_back(o);
  PhysicsWorld world(d.gravity_m_s2, 0.01);
  const Scene scene(d, world);
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  const GraspPlan plan = plan_grasp_at_poi(planner, scene, "drawer_handle/grip", Configuration::standing(skeleton()), rng);
  ASSERT_TRUE(plan.grasp) << plan.failure;
  EXPECT_EQ(plan.grasp->configuration_name, "power");
  Bar moved = bar;
  moved.centre_m = o.pose.position_m;
  for (const FingerContact& c : plan.grasp->contacts) EXPECT_NEAR(distance_to_axis(moved, c.point_m), bar.radius_m, 0.001) << c.bone;
  // The joints a grasp moves: the arm's 7 DoF in 3 joints and the 15 finger joints; as a pose.
  EXPECT_EQ(planner.grasp_joints().size(), 3u + 15u);
  const PoseDescription fingers = grasp_pose(skeleton(), planner, *plan.grasp, false);
  EXPECT_EQ(fingers.size(), 15u);
  EXPECT_EQ(fingers.count("RightShoulder_joint"), 0u);
  const Joint& index_b = skeleton().joints[static_cast<std::size_t>(skeleton().find_joint("RightIndexB_joint"))];
  EXPECT_EQ(fingers.at("RightIndexB_joint")[0], plan.grasp->configuration.joint_angles(index_b)[0]);
  EXPECT_GT(fingers.at("RightIndexB_joint")[0], deg_to_rad(10));  // the finger closed on the bar
  const PoseDescription whole = grasp_pose(skeleton(), planner, *plan.grasp, true);
  EXPECT_EQ(whole.size(), 18u);
  EXPECT_EQ(whole.at("RightShoulder_joint").size(), 3u);
  EXPECT_THROW(plan_grasp_at_poi(planner, scene, "drawer_handle", Configuration::standing(skeleton()), rng), std::out_of_range);
  EXPECT_THROW(plan_grasp_at_poi(planner, scene, "door/grip", Configuration::standing(skeleton()), rng), std::out_of_range);
}

TEST(GraspPlanner, BadOptionsNameTheField) {
  const Bar bar;
  const CollisionMesh mesh(tessellate_object_shape(CylinderShape{bar.radius_m, bar.length_m}), bar.pose());
  const GraspPlanner planner(skeleton(), ik());
  Rng rng(1);
  GraspPlannerOptions options;
  options.ray_count = 0;
  try {
    planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, rng, options);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/ray_count"), std::string::npos) << e.what();
  }
  options = GraspPlannerOptions{};
  options.configurations[0].dofs[0].dof = "twist";
  EXPECT_THROW(planner.plan(Configuration::standing(skeleton()), {"bar", "handle", &mesh, bar.centre_m}, rng, options),
               std::invalid_argument);
}
