// The senses (issue 12): each vision filter at 640x480 and the whole stack, against a bare
// cv::transform with a 3x3 matrix in the same run (8-bit, and float on linear RGB), and the
// hearing filter on a 10 s mono 44.1 kHz clip. Goals: colour filter <= 1.5x the bare transform,
// whole stack <= 5 ms, hearing <= 20 ms (bench/README.md). And the two-eye render at 320x240 of
// the automotive example's scene with the avatar at its seat (goal <= 15 ms).
#include "veritas/api/examples.hpp"
#include "veritas/api/job_document.hpp"
#include "veritas/sim/colour_deficiency.hpp"
#include "veritas/sim/eye_camera.hpp"
#include "veritas/sim/eye_scene.hpp"
#include "veritas/sim/eye_view.hpp"
#include "veritas/sim/simulation.hpp"
#include "veritas/sim/study.hpp"
#include "veritas/sim/hearing_filter.hpp"
#include "veritas/sim/vision_filter.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>

using namespace veritas::sim;

namespace {

/// A 640x480 photograph-like test image: smooth gradients with seeded noise and a bright patch.
const cv::Mat& frame() {
  static const cv::Mat image = [] {
    cv::Mat m(480, 640, CV_8UC3);
    std::mt19937 rng(12);
    std::uniform_int_distribution<int> noise(-20, 20);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(x * 255 / 640 + noise(rng)), cv::saturate_cast<uchar>(y * 255 / 480 + noise(rng)),
                                          cv::saturate_cast<uchar>(128 + noise(rng)));
    m(cv::Rect(300, 200, 40, 40)).setTo(cv::Scalar(255, 255, 255));
    return m;
  }();
  return image;
}

VisionCapabilities one(const std::string& type, double severity = 1.0, std::map<std::string, double> p = {}) {
  VisionCapabilities v;
  v.impairments.push_back({type, severity, std::move(p)});
  return v;
}

const cv::Matx33f kProtan(0.11238f, 0.88762f, 0.0f, 0.11238f, 0.88762f, 0.0f, 0.00401f, -0.00401f, 1.0f);

void BM_BareTransform8u(benchmark::State& state) {
  cv::Mat out;
  for (auto _ : state) {
    cv::transform(frame(), out, kProtan);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_BareTransform8u)->Unit(benchmark::kMillisecond);

void BM_BareTransform32f(benchmark::State& state) {
  cv::Mat linear;
  frame().convertTo(linear, CV_32FC3, 1.0 / 255.0);
  cv::Mat out;
  for (auto _ : state) {
    cv::transform(linear, out, kProtan);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_BareTransform32f)->Unit(benchmark::kMillisecond);

void BM_ColourDeficiency(benchmark::State& state, const char* type) {
  const ColourDeficiencyModel model = colour_deficiency_model(*colour_deficiency_from_name(type), 0.7);
  cv::Mat out;
  for (auto _ : state) {
    frame().copyTo(out);
    apply_colour_deficiency(out, model);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK_CAPTURE(BM_ColourDeficiency, protanopia, "protanopia")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColourDeficiency, tritanopia, "tritanopia")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ColourDeficiency, deuteranomaly, "deuteranomaly")->Unit(benchmark::kMillisecond);

void BM_Filter(benchmark::State& state, VisionCapabilities vision) {
  for (auto _ : state) {
    cv::Mat out = filter_vision(frame(), vision);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK_CAPTURE(BM_Filter, glaucoma, one("glaucoma", 1.0, {{"remaining_field_deg", 15}}))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Filter, macular_degeneration, one("macular_degeneration", 1.0, {{"scotoma_deg", 5}}))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Filter, glare, one("glare", 0.7))->Unit(benchmark::kMillisecond);
VisionCapabilities whole_stack() {
  VisionCapabilities v = one("deuteranomaly", 0.6);
  v.impairments.push_back({"glare", 0.5, {}});
  v.impairments.push_back({"macular_degeneration", 1.0, {{"scotoma_deg", 5}}});
  v.impairments.push_back({"glaucoma", 1.0, {{"remaining_field_deg", 20}}});
  return v;
}
BENCHMARK_CAPTURE(BM_Filter, whole_stack, whole_stack())->Unit(benchmark::kMillisecond);

Audio noise_clip() {
  Audio clip;
  clip.sample_rate_hz = 44100;
  clip.channels.emplace_back(441000);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.1f);
  for (float& s : clip.channels[0]) s = noise(rng);
  return clip;
}

// Two different ears: one forward and two inverse transforms.
void BM_HearingFilter10sMono(benchmark::State& state) {
  const Audio clip = noise_clip();
  HearingCapabilities h;
  h.left_db_hl = {{125, 10}, {250, 10}, {500, 15}, {1000, 20}, {2000, 30}, {4000, 60}, {8000, 70}};
  h.right_db_hl = {{125, 20}, {1000, 30}, {8000, 40}};
  for (auto _ : state) {
    Audio out = filter_hearing(clip, h);
    benchmark::DoNotOptimize(out.channels[0].data());
  }
}
BENCHMARK(BM_HearingFilter10sMono)->Unit(benchmark::kMillisecond);

// Both ears alike (every hearing preset): one forward and one inverse transform.
void BM_HearingFilter10sMonoSymmetric(benchmark::State& state) {
  const Audio clip = noise_clip();
  HearingCapabilities h;
  h.left_db_hl = {{125, 11.5}, {250, 11.5}, {500, 13.5}, {1000, 15.4}, {2000, 26.9}, {3000, 44.2}, {4000, 61.5}, {6000, 69.2}, {8000, 84.6}};
  h.right_db_hl = h.left_db_hl;
  for (auto _ : state) {
    Audio out = filter_hearing(clip, h);
    benchmark::DoNotOptimize(out.channels[0].data());
  }
}
BENCHMARK(BM_HearingFilter10sMonoSymmetric)->Unit(benchmark::kMillisecond);

// Both eyes of the automotive-handle example at its start (the avatar seated at the door, looking
// ahead), 320x240, 60 degrees: the colour and id passes of each eye, read back into cv::Mats.
void BM_EyeViewsAutomotive320x240(benchmark::State& state) {
  const veritas::sim::StudySpec spec = veritas::api::validate_job(nlohmann::json::parse(veritas::api::example_json("automotive-handle")), {});
  const Skeleton& skeleton = spec.users.front().skeleton;
  const Configuration start = initial_configuration(skeleton, spec.users.front().avatar.value_or(spec.avatar));
  const EyeScene scene = build_eye_scene(spec.scene, &skeleton);
  std::vector<Pose3> poses;
  for (const ObjectDescription& o : spec.scene.objects) {
    Pose3 p = Pose3::Identity();
    p.translate(o.pose.position_m);
    p.rotate(o.pose.rotation.normalized());
    poses.push_back(p);
  }
  const std::array<EyeCamera, 2> cameras = eye_cameras(skeleton, start, {}, {320, 240, 60.0});
  EyeRenderer renderer;
  long pixels_seen = 0;
  for (auto _ : state) {
    for (const EyeCamera& camera : cameras) {
      const EyeView view = renderer.render(camera, scene, poses, &start);
      pixels_seen += cv::countNonZero(view.object_ids != kEyeViewBackgroundId);
      benchmark::DoNotOptimize(view.bgr.data);
    }
  }
  state.counters["drawn_share"] = static_cast<double>(pixels_seen) / (2.0 * 320 * 240 * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_EyeViewsAutomotive320x240)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
