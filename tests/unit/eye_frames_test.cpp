// Eye frames in a run (issue 12 item 5): every frames interval of simulated time each eye asked for
// is rendered from the run's body and scene, filtered through the user's vision and encoded as PNG;
// what a protanope sees of a red box differs from what a fully capable user sees.
#include "veritas/sim/eye_frames.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/image_codec.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

using namespace veritas::sim;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

/// A red box 1.5 m ahead of the standing avatar's eyes, on a floor.
SceneDescription red_box_ahead() {
  SceneDescription s;
  ObjectDescription floor;
  floor.name = "floor";
  floor.kind = ObjectKind::Floor;
  floor.shape = BoxShape{Vec3(6, 6, 0.1)};
  floor.pose.position_m = Vec3(0, 0, -0.05);
  s.objects.push_back(floor);
  ObjectDescription box;
  box.name = "red_box";
  box.kind = ObjectKind::Static;
  box.shape = BoxShape{Vec3(0.3, 0.6, 0.6)};
  box.pose.position_m = Vec3(1.5, 0, 1.6);
  box.color = {0.9, 0.1, 0.1, 1.0};
  s.objects.push_back(box);
  return s;
}

RunSetup waiting_run(double seconds) {
  HighLevelAction wait;
  wait.type = ActionType::Wait;
  wait.seconds = seconds;
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = red_box_ahead();
  r.scenario.root = expand_action("wait", wait, std::nullopt);
  r.avatar.fixed_root = true;
  r.params.level = 1;
  r.params.max_sim_time_s = 5.0;
  return r;
}

EyeFrameSettings small(double every_s) {
  EyeFrameSettings f;
  f.every_s = every_s;
  f.size.width_px = 96;
  f.size.height_px = 72;
  return f;
}

/// Every frame of a run, stepping it as the worker does (before the first step, after each).
std::vector<EyeFrame> record(EyeRenderer& renderer, const VisionCapabilities& vision, const EyeFrameSettings& settings, double seconds) {
  Simulation simulation(waiting_run(seconds));
  EyeFrameRecorder recorder(renderer, red_box_ahead(), skeleton(), vision, settings);
  std::vector<EyeFrame> frames = recorder.due(simulation);
  while (!simulation.finished()) {
    simulation.step();
    for (EyeFrame& f : recorder.due(simulation)) frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

TEST(EyeFrames, EachEyeIsRecordedEveryIntervalFromTheStartAsAPngOfTheAskedSize) {
  EyeRenderer renderer;
  const std::vector<EyeFrame> frames = record(renderer, {}, small(0.5), 1.2);
  // t = 0, 0.5, 1.0 (the run ends at about 1.2 s), both eyes each time, left first.
  ASSERT_EQ(frames.size(), 6u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frames[i].index, static_cast<int>(i));
    EXPECT_EQ(frames[i].eye, i % 2 == 0 ? Eye::Left : Eye::Right);
    EXPECT_NEAR(frames[i].t_s, 0.5 * static_cast<double>(i / 2), 0.006);
    const cv::Mat image = decode_image(frames[i].png);
    EXPECT_EQ(image.cols, 96);
    EXPECT_EQ(image.rows, 72);
    EXPECT_EQ(frames[i].width_px, 96);
    EXPECT_EQ(frames[i].height_px, 72);
  }
  // The box ahead fills the middle of the view: red there for normal vision.
  const cv::Mat first = decode_image(frames[0].png);
  const cv::Vec3b centre = first.at<cv::Vec3b>(36, 48);
  EXPECT_GT(centre[2], 2 * centre[1]) << "BGR " << int(centre[0]) << " " << int(centre[1]) << " " << int(centre[2]);
}

TEST(EyeFrames, OnlyTheEyesAskedForAreRecorded) {
  EyeRenderer renderer;
  EyeFrameSettings right_only = small(1.0);
  right_only.left = false;
  const std::vector<EyeFrame> frames = record(renderer, {}, right_only, 1.2);
  ASSERT_EQ(frames.size(), 2u);  // t = 0 and 1
  for (const EyeFrame& f : frames) EXPECT_EQ(f.eye, Eye::Right);
}

TEST(EyeFrames, AProtanopeSeesTheRedBoxDifferentlyFromAFullyCapableUser) {
  EyeRenderer renderer;
  VisionCapabilities protanope;
  protanope.impairments.push_back({"protanopia", 1.0, {}});
  const std::vector<EyeFrame> normal = record(renderer, {}, small(1.0), 0.2);
  const std::vector<EyeFrame> seen = record(renderer, protanope, small(1.0), 0.2);
  ASSERT_EQ(normal.size(), seen.size());
  ASSERT_FALSE(normal.empty());
  const cv::Mat a = decode_image(normal[0].png), b = decode_image(seen[0].png);
  EXPECT_NE(normal[0].png, seen[0].png);
  // The red centre loses its red-green difference for the protanope.
  const cv::Vec3b n = a.at<cv::Vec3b>(36, 48), p = b.at<cv::Vec3b>(36, 48);
  EXPECT_LT(std::abs(int(p[2]) - int(p[1])), std::abs(int(n[2]) - int(n[1])) / 2);
}

TEST(EyeFrames, BadSettingsAreRefusedNamingTheField) {
  EyeRenderer renderer;
  EyeFrameSettings never = small(0.0);
  try {
    EyeFrameRecorder(renderer, red_box_ahead(), skeleton(), {}, never);
    ADD_FAILURE() << "accepted every_s 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("every_s", 0), 0u) << e.what();
  }
}

TEST(EyeFrames, AWiderFieldOfViewShowsTheBoxSmaller) {
  EyeRenderer renderer;
  EyeFrameSettings narrow = small(1.0), wide = small(1.0);
  wide.size.horizontal_fov_deg = 120.0;
  const auto red_pixels = [](const EyeFrame& f) {
    const cv::Mat image = decode_image(f.png);
    int n = 0;
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
        n += p[2] > 2 * p[1] && p[2] > 2 * p[0];
      }
    return n;
  };
  const std::vector<EyeFrame> a = record(renderer, {}, narrow, 0.2), b = record(renderer, {}, wide, 0.2);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  // tan(30 deg) / tan(60 deg) = 1/3 of the width: about a ninth of the area.
  EXPECT_LT(red_pixels(b[0]) * 4, red_pixels(a[0]));
  EXPECT_GT(red_pixels(b[0]), 0);
}
