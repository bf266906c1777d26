#include "veritas/sim/target_visibility.hpp"

#include "veritas/sim/vision_filter.hpp"

#include "../vision/srgb_tables.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

constexpr double kSurroundFloor = 0.001;  // estimate (target_visibility.hpp)

double relative_luminance(const detail::SrgbTables& t, const std::uint8_t* bgr) {
  return 0.0722 * t.decode[bgr[0]] + 0.7152 * t.decode[bgr[1]] + 0.2126 * t.decode[bgr[2]];
}

}  // namespace

TargetVisibility measure_target_visibility(const cv::Mat& object_ids, int target_id, const cv::Mat& filtered_bgr, const cv::Mat& field_mask,
                                           int surround_px) {
  if (object_ids.type() != CV_32SC1 || object_ids.empty()) throw std::invalid_argument("target visibility: the id buffer must be CV_32SC1");
  if (filtered_bgr.type() != CV_8UC3 || filtered_bgr.size() != object_ids.size())
    throw std::invalid_argument("target visibility: the filtered image must be CV_8UC3 of the id buffer's size");
  if (field_mask.type() != CV_32FC1 || field_mask.size() != object_ids.size())
    throw std::invalid_argument("target visibility: the field mask must be CV_32FC1 of the id buffer's size");
  if (surround_px < 0) throw std::invalid_argument("target visibility: surround_px must be >= 0, got " + std::to_string(surround_px));

  TargetVisibility out;
  const cv::Mat target = object_ids == target_id;  // CV_8U, 255 on the target
  const cv::Mat visible = field_mask >= kFieldLostBelow;
  out.target_pixels = cv::countNonZero(target);
  if (out.target_pixels == 0) return out;
  const cv::Mat target_visible = target & visible;
  out.visible_pixels = cv::countNonZero(target_visible);
  out.visible_share = static_cast<double>(out.visible_pixels) / out.target_pixels;
  if (out.visible_pixels == 0) return out;

  const int ring = surround_px > 0 ? surround_px : std::max(2, static_cast<int>(std::lround(0.5 * std::sqrt(out.visible_pixels))));
  cv::Mat around;
  cv::dilate(target, around, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * ring + 1, 2 * ring + 1)));
  const cv::Mat surround = around & ~target & visible;

  const detail::SrgbTables& t = detail::srgb_tables();
  double sum_target = 0.0, sum_surround = 0.0;
  for (int y = 0; y < object_ids.rows; ++y) {
    const std::uint8_t* tv = target_visible.ptr<std::uint8_t>(y);
    const std::uint8_t* s = surround.ptr<std::uint8_t>(y);
    const std::uint8_t* p = filtered_bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < object_ids.cols; ++x) {
      if (tv[x]) sum_target += relative_luminance(t, p + 3 * x);
      else if (s[x]) {
        sum_surround += relative_luminance(t, p + 3 * x);
        ++out.surround_pixels;
      }
    }
  }
  out.target_luminance = sum_target / out.visible_pixels;
  if (out.surround_pixels == 0) return out;
  out.surround_luminance = sum_surround / out.surround_pixels;
  const double yt = out.target_luminance, ys = out.surround_luminance;
  out.weber_contrast = (yt - ys) / std::max(ys, kSurroundFloor);
  out.michelson_contrast = yt + ys > 0.0 ? std::fabs(yt - ys) / (yt + ys) : 0.0;
  return out;
}

TargetVisibility measure_target_visibility(const EyeView& view, int target_id, const cv::Mat& filtered_bgr, const VisionCapabilities& vision) {
  const cv::Mat mask = vision_field_mask(vision, view.object_ids.size(), VisionView{view.camera.horizontal_fov_deg});
  return measure_target_visibility(view.object_ids, target_id, filtered_bgr, mask);
}

}  // namespace veritas::sim
