// The eye views (issue 12 items 2 and 6): OSMesa renders what an eye sees where the pinhole
// projection says, depth-tested and lit, with an id buffer beside the colours; the avatar sees its
// own body; the same inputs give the same pixels; and the visibility measure tells a target lost to
// glaucoma from one in sight, and a red target that loses its contrast for a protanope.
#include "veritas/sim/eye_camera.hpp"
#include "veritas/sim/eye_scene.hpp"
#include "veritas/sim/eye_view.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/target_visibility.hpp"
#include "veritas/sim/vision_filter.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

using namespace veritas::sim;

namespace {

// Small images keep every test fast under the sanitizers too.
constexpr int kWidth = 160, kHeight = 120;

EyeCamera camera_along_x(double fov_deg = 60.0) {
  EyeCamera c;
  c.position_m = Vec3::Zero();
  c.look_direction = Vec3::UnitX();
  c.up = Vec3::UnitZ();
  c.horizontal_fov_deg = fov_deg;
  c.width_px = kWidth;
  c.height_px = kHeight;
  return c;
}

ObjectDescription box(const std::string& name, const Vec3& centre_m, const Vec3& size_m, std::array<double, 4> color,
                      const Quat& rotation = Quat::Identity()) {
  ObjectDescription o;
  o.name = name;
  o.shape = BoxShape{size_m};
  o.pose.position_m = centre_m;
  o.pose.rotation = rotation;
  o.color = color;
  return o;
}

std::vector<Pose3> poses_of(const SceneDescription& scene) {
  std::vector<Pose3> poses;
  for (const ObjectDescription& o : scene.objects) {
    Pose3 p = Pose3::Identity();
    p.translate(o.pose.position_m);
    p.rotate(o.pose.rotation.normalized());
    poses.push_back(p);
  }
  return poses;
}

/// A light from behind the eye (towards -x): faces turned to the eye show their document colour.
EyeSceneOptions light_from_eye() {
  EyeSceneOptions options;
  options.light.direction_to_light = -Vec3::UnitX();
  return options;
}

cv::Rect bounding_rect_of(const cv::Mat& ids, int id) {
  std::vector<cv::Point> points;
  cv::findNonZero(ids == id, points);
  return points.empty() ? cv::Rect() : cv::boundingRect(points);
}

VisionCapabilities vision_of(const std::string& type, double severity, std::map<std::string, double> parameters = {}) {
  VisionCapabilities v;
  v.impairments.push_back({type, severity, std::move(parameters)});
  return v;
}

bool identical(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0; }

}  // namespace

TEST(EyeView, RedBoxShowsWhereThePinholeProjectionPutsItsCorners) {
  SceneDescription scene;
  scene.objects.push_back(box("red_box", {1.2, 0.05, -0.03}, Vec3(0.4, 0.4, 0.4), {1.0, 0.0, 0.0, 1.0}));
  EyeRenderer renderer;
  const EyeCamera camera = camera_along_x();
  const EyeView view = renderer.render(camera, build_eye_scene(scene, nullptr, light_from_eye()), poses_of(scene));
  ASSERT_EQ(view.bgr.type(), CV_8UC3);
  ASSERT_EQ(view.object_ids.type(), CV_32SC1);
  ASSERT_EQ(view.bgr.size(), cv::Size(kWidth, kHeight));

  // The face towards the eye is the box's whole outline: the projection of its four corners.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const double dy : {-0.2, 0.2})
    for (const double dz : {-0.2, 0.2}) {
      const auto p = project_to_pixel(camera, Vec3(1.0, 0.05 + dy, -0.03 + dz));
      ASSERT_TRUE(p);
      x0 = std::min(x0, p->x()), x1 = std::max(x1, p->x()), y0 = std::min(y0, p->y()), y1 = std::max(y1, p->y());
    }
  const cv::Rect drawn = bounding_rect_of(view.object_ids, 0);
  // Pixels whose centres lie inside: the first column is about x0, the last about x1 - 1.
  EXPECT_NEAR(drawn.x, x0, 1.5);
  EXPECT_NEAR(drawn.x + drawn.width, x1, 1.5);
  EXPECT_NEAR(drawn.y, y0, 1.5);
  EXPECT_NEAR(drawn.y + drawn.height, y1, 1.5);
  // The box sits left of (+y) and below (-z) the line of sight, as the image shows it.
  EXPECT_LT(drawn.x + 0.5 * drawn.width, 0.5 * kWidth);
  EXPECT_GT(drawn.y + 0.5 * drawn.height, 0.5 * kHeight);

  const double projected_area = (x1 - x0) * (y1 - y0);
  EXPECT_NEAR(cv::countNonZero(view.object_ids == 0), projected_area, 0.03 * projected_area);
  EXPECT_EQ(cv::countNonZero(view.object_ids == 0) + cv::countNonZero(view.object_ids == kEyeViewBackgroundId), kWidth * kHeight);

  // Lit full face-on from the eye: the document's red, exactly.
  const cv::Vec3b centre = view.bgr.at<cv::Vec3b>(drawn.y + drawn.height / 2, drawn.x + drawn.width / 2);
  EXPECT_EQ(centre, cv::Vec3b(0, 0, 255));
  EXPECT_EQ(view.bgr.at<cv::Vec3b>(2, 2), cv::Vec3b(128, 128, 128));  // the background grey
}

TEST(EyeView, FaceTowardTheLightIsBrighterThanTheFaceAway) {
  SceneDescription scene;
  // Turned 45 degrees about z: two vertical faces towards the eye, the left one (+y) facing the light.
  scene.objects.push_back(box("red_box", {1.5, 0.0, 0.0}, Vec3(0.4, 0.4, 0.4), {1.0, 0.0, 0.0, 1.0}, Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ()))));
  EyeSceneOptions options;
  options.light.direction_to_light = Vec3(-1.0, 1.0, 0.0).normalized();
  EyeRenderer renderer;
  const EyeView view = renderer.render(camera_along_x(), build_eye_scene(scene, nullptr, options), poses_of(scene));
  const cv::Rect drawn = bounding_rect_of(view.object_ids, 0);
  const int row = drawn.y + drawn.height / 2;
  const cv::Vec3b left = view.bgr.at<cv::Vec3b>(row, drawn.x + drawn.width / 4);
  const cv::Vec3b right = view.bgr.at<cv::Vec3b>(row, drawn.x + 3 * drawn.width / 4);
  EXPECT_GT(left[2], right[2] + 60);                 // lit against ambient only
  EXPECT_GT(right[2], 0);                            // ambient still shows the face
  for (const cv::Vec3b& p : {left, right}) {
    EXPECT_EQ(p[0], 0);  // red: no blue, no green
    EXPECT_EQ(p[1], 0);
  }
}

TEST(EyeView, NearerBoxHidesFartherOneInBothBuffers) {
  SceneDescription scene;
  scene.objects.push_back(box("near", {1.0, 0.0, 0.0}, Vec3(0.2, 0.2, 0.2), {0.0, 1.0, 0.0, 1.0}));
  scene.objects.push_back(box("far", {2.0, 0.0, 0.0}, Vec3(0.6, 0.6, 0.6), {0.0, 0.0, 1.0, 1.0}));  // drawn last
  EyeRenderer renderer;
  const EyeView view = renderer.render(camera_along_x(), build_eye_scene(scene, nullptr, light_from_eye()), poses_of(scene));
  EXPECT_EQ(view.object_ids.at<int>(kHeight / 2, kWidth / 2), 0);
  EXPECT_EQ(view.bgr.at<cv::Vec3b>(kHeight / 2, kWidth / 2), cv::Vec3b(0, 255, 0));
  // The far box shows around the near one: its outline is wider than the near box's.
  const cv::Rect near = bounding_rect_of(view.object_ids, 0), far = bounding_rect_of(view.object_ids, 1);
  EXPECT_GT(far.width, near.width);
  EXPECT_EQ(view.object_ids.at<int>(kHeight / 2, far.x + 1), 1);
  EXPECT_EQ(view.bgr.at<cv::Vec3b>(kHeight / 2, far.x + 1), cv::Vec3b(255, 0, 0));
}

TEST(EyeView, SeatedAvatarLookingDownSeesItsKneesWithTheAvatarsId) {
  const Skeleton skeleton = build_skeleton();
  const Configuration seated = Configuration::seated(skeleton);
  // The LookAt module turns the head, neck and eyes toward a point between the knees.
  const BodyPose body = forward_kinematics(skeleton, seated);
  const Vec3 knee = body.joint_position(skeleton, skeleton.find_joint("LeftKnee_joint"));
  const Vec3 between_knees = 0.5 * (knee + body.joint_position(skeleton, skeleton.find_joint("RightKnee_joint")));
  const LookAtResult look = look_at(skeleton, seated, {}, between_knees, 1.0, LookAtParameters{});
  const std::array<EyeCamera, 2> cameras = eye_cameras(skeleton, look.final_configuration, look.final_eyes, {kWidth, kHeight, 60.0});
  const EyeScene scene = build_eye_scene({}, &skeleton);
  EyeRenderer renderer;
  for (const EyeCamera& camera : cameras) {
    const EyeView view = renderer.render(camera, scene, {}, &look.final_configuration);
    EXPECT_GT(cv::countNonZero(view.object_ids == kEyeViewAvatarId), kWidth * kHeight / 20);
    if (const char* out = std::getenv("VERITAS_EYE_VIEW_PNG")) cv::imwrite(out, view.bgr);
    const auto p = project_to_pixel(camera, knee);
    ASSERT_TRUE(p);
    ASSERT_TRUE(p->x() >= 0 && p->x() < kWidth && p->y() >= 0 && p->y() < kHeight) << p->transpose();
    EXPECT_EQ(view.object_ids.at<int>(static_cast<int>(p->y()), static_cast<int>(p->x())), kEyeViewAvatarId);
    // Without the configuration the body is not drawn.
    EXPECT_EQ(cv::countNonZero(renderer.render(camera, scene, {}).object_ids != kEyeViewBackgroundId), 0);
  }
}

TEST(EyeView, SameInputsGiveIdenticalBuffersAndNoObjectsGiveAllBackground) {
  SceneDescription scene;
  scene.objects.push_back(box("a", {1.5, 0.2, 0.1}, Vec3(0.3, 0.5, 0.2), {0.9, 0.6, 0.1, 1.0}, Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()))));
  ObjectDescription ball;
  ball.name = "ball";
  ball.shape = SphereShape{0.15};
  ball.pose.position_m = {1.2, -0.3, 0.0};
  ball.color = {0.2, 0.4, 0.9, 1.0};
  scene.objects.push_back(ball);
  const EyeScene eye_scene = build_eye_scene(scene);
  EyeRenderer first;
  const EyeView a = first.render(camera_along_x(), eye_scene, poses_of(scene));
  const EyeView b = first.render(camera_along_x(), eye_scene, poses_of(scene));
  EyeRenderer second;
  const EyeView c = second.render(camera_along_x(), eye_scene, poses_of(scene));
  EXPECT_GT(cv::countNonZero(a.object_ids == 1), 100);
  for (const EyeView* other : {&b, &c}) {
    EXPECT_TRUE(identical(a.bgr, other->bgr));
    EXPECT_TRUE(identical(a.object_ids, other->object_ids));
  }

  const EyeView empty = first.render(camera_along_x(), build_eye_scene({}), {});
  EXPECT_EQ(cv::countNonZero(empty.object_ids != kEyeViewBackgroundId), 0);
  EXPECT_EQ(cv::norm(empty.bgr, cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128)), cv::NORM_INF), 0.0);
}

TEST(EyeView, OneRendererRendersViewsOfDifferentSizes) {
  SceneDescription scene;
  scene.objects.push_back(box("red_box", {1.2, 0.0, 0.0}, Vec3(0.4, 0.4, 0.4), {1.0, 0.0, 0.0, 1.0}));
  const EyeScene eye_scene = build_eye_scene(scene, nullptr, light_from_eye());
  EyeRenderer renderer;
  EyeCamera small = camera_along_x();
  small.width_px = kWidth / 2;
  small.height_px = kHeight / 2;
  const EyeView full = renderer.render(camera_along_x(), eye_scene, poses_of(scene));
  const EyeView half = renderer.render(small, eye_scene, poses_of(scene));
  const EyeView again = renderer.render(camera_along_x(), eye_scene, poses_of(scene));
  ASSERT_EQ(half.object_ids.size(), cv::Size(kWidth / 2, kHeight / 2));
  // The same field of view on half the pixels: the box's outline at half the size.
  const cv::Rect f = bounding_rect_of(full.object_ids, 0), h = bounding_rect_of(half.object_ids, 0);
  EXPECT_NEAR(h.width, 0.5 * f.width, 1.0);
  EXPECT_NEAR(h.x + 0.5 * h.width, 0.5 * (f.x + 0.5 * f.width), 1.0);
  EXPECT_TRUE(identical(full.bgr, again.bgr));
  EXPECT_TRUE(identical(full.object_ids, again.object_ids));
}

TEST(EyeView, BadCameraOrPoseCountIsRefusedNamingTheField) {
  EyeRenderer renderer;
  const EyeScene scene = build_eye_scene({});
  EyeCamera camera = camera_along_x();
  camera.horizontal_fov_deg = 180.0;
  try {
    renderer.render(camera, scene, {});
    FAIL() << "a 180 degree field of view was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("horizontal_fov_deg"), std::string::npos) << e.what();
  }
  camera = camera_along_x();
  camera.up = Vec3::UnitX();
  EXPECT_THROW(renderer.render(camera, scene, {}), std::invalid_argument);
  const std::vector<Pose3> one_pose{Pose3::Identity()};
  EXPECT_THROW(renderer.render(camera_along_x(), scene, one_pose), std::invalid_argument);
  const Skeleton skeleton = build_skeleton();
  const Configuration wrong;  // no DoF angles
  EXPECT_THROW(renderer.render(camera_along_x(), build_eye_scene({}, &skeleton), {}, &wrong), std::invalid_argument);
}

TEST(TargetVisibility, GlaucomaLosesATarget40DegreesOffTheLineOfSightFullVisionKeepsIt) {
  // A 100 degree view, so that a target 40 degrees off the line of sight is in the image.
  const EyeCamera camera = camera_along_x(100.0);
  const double off = deg_to_rad(40.0);
  SceneDescription scene;
  scene.objects.push_back(box("target", 2.0 * Vec3(std::cos(off), std::sin(off), 0.0), Vec3(0.3, 0.3, 0.3), {1.0, 0.8, 0.0, 1.0}));
  scene.objects.push_back(box("ahead", {2.0, 0.0, 0.0}, Vec3(0.3, 0.3, 0.3), {0.0, 0.6, 1.0, 1.0}));
  EyeRenderer renderer;
  const EyeView view = renderer.render(camera, build_eye_scene(scene), poses_of(scene));
  const VisionView vision_view{camera.horizontal_fov_deg};

  const VisionCapabilities full;
  const TargetVisibility seen = measure_target_visibility(view, 0, filter_vision(view.bgr, full, vision_view), full);
  EXPECT_GT(seen.target_pixels, 100);
  EXPECT_EQ(seen.visible_pixels, seen.target_pixels);
  EXPECT_DOUBLE_EQ(seen.visible_share, 1.0);

  const VisionCapabilities glaucoma = vision_of("glaucoma", 1.0, {{"remaining_field_deg", 10.0}});
  const cv::Mat filtered = filter_vision(view.bgr, glaucoma, vision_view);
  const TargetVisibility lost = measure_target_visibility(view, 0, filtered, glaucoma);
  EXPECT_EQ(lost.target_pixels, seen.target_pixels);  // counted in the unfiltered id buffer
  EXPECT_LT(lost.visible_share, 0.02);
  EXPECT_EQ(lost.michelson_contrast, 0.0);
  // The target straight ahead stays in the remaining field.
  EXPECT_DOUBLE_EQ(measure_target_visibility(view, 1, filtered, glaucoma).visible_share, 1.0);
}

TEST(TargetVisibility, RedTargetOnDarkGreyLosesItsContrastForAProtanope) {
  // Protanopes see long wavelengths darker (Viénot, Brettel & Mollon 1999: red keeps about half its
  // luminance): a red target on a grey of about that luminance stands out for normal vision and
  // hardly at all for a protanope (the red-on-dark signage problem).
  SceneDescription scene;
  scene.objects.push_back(box("wall", {3.0, 0.0, 0.0}, Vec3(0.1, 4.0, 3.0), {0.36, 0.36, 0.36, 1.0}));
  scene.objects.push_back(box("target", {2.0, 0.0, 0.0}, Vec3(0.1, 0.4, 0.4), {1.0, 0.0, 0.0, 1.0}));
  EyeRenderer renderer;
  const EyeCamera camera = camera_along_x();
  const EyeView view = renderer.render(camera, build_eye_scene(scene, nullptr, light_from_eye()), poses_of(scene));
  const VisionView vision_view{camera.horizontal_fov_deg};
  const VisionCapabilities normal, protanope = vision_of("protanopia", 1.0);
  const TargetVisibility n = measure_target_visibility(view, 1, filter_vision(view.bgr, normal, vision_view), normal);
  const TargetVisibility p = measure_target_visibility(view, 1, filter_vision(view.bgr, protanope, vision_view), protanope);
  ASSERT_GT(n.surround_pixels, 100);
  EXPECT_NEAR(n.target_luminance, 0.2126, 0.01);  // Rec. 709 luminance of full red
  EXPECT_GT(n.weber_contrast, 0.8);
  EXPECT_GT(n.michelson_contrast, 0.3);
  EXPECT_DOUBLE_EQ(p.visible_share, 1.0);
  EXPECT_LT(p.michelson_contrast, 0.1);
  EXPECT_LT(std::fabs(p.weber_contrast), 0.2);
}

TEST(TargetVisibility, FieldMaskFollowsTheFieldFilters) {
  const cv::Size size(kWidth, kHeight);
  const VisionView view{60.0};
  EXPECT_EQ(cv::countNonZero(vision_field_mask({}, size, view) != 1.0f), 0);
  EXPECT_EQ(cv::countNonZero(vision_field_mask(vision_of("protanopia", 1.0), size, view) != 1.0f), 0);
  const cv::Mat glaucoma = vision_field_mask(vision_of("glaucoma", 1.0, {{"remaining_field_deg", 10.0}}), size, view);
  EXPECT_FLOAT_EQ(glaucoma.at<float>(kHeight / 2, kWidth / 2), 1.0f);
  EXPECT_FLOAT_EQ(glaucoma.at<float>(0, 0), 0.0f);
  const cv::Mat scotoma = vision_field_mask(vision_of("macular_degeneration", 1.0, {{"scotoma_deg", 10.0}}), size, view);
  EXPECT_FLOAT_EQ(scotoma.at<float>(kHeight / 2, kWidth / 2), 0.0f);
  EXPECT_FLOAT_EQ(scotoma.at<float>(0, 0), 1.0f);
  // Glaucoma at half severity darkens the periphery by half: no pixel falls below the threshold.
  const cv::Mat mild = vision_field_mask(vision_of("glaucoma", 0.5, {{"remaining_field_deg", 10.0}}), size, view);
  EXPECT_EQ(cv::countNonZero(mild < kFieldLostBelow), 0);
  // Where the mask is 0 the filter leaves black, where it is 1 the image untouched.
  const cv::Mat white(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Mat filtered = filter_vision(white, vision_of("glaucoma", 1.0, {{"remaining_field_deg", 10.0}}), view);
  EXPECT_EQ(filtered.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(filtered.at<cv::Vec3b>(kHeight / 2, kWidth / 2), cv::Vec3b(255, 255, 255));
}
