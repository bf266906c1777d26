#pragma once
// The Vision Model (seed §3.4.2): a user model's `vision.impairments` applied to an image in the
// order listed, as OpenCV filters. The colour deficiencies are per-pixel filters
// (colour_deficiency.hpp); glaucoma, macular degeneration and glare are global ones:
//
// - glaucoma, `remaining_field_deg`: the radius of the field that remains around the line of
//   sight (the image centre); beyond it the image is lost (darkened by `severity`, 1 = black),
//   with a soft edge inside the radius;
// - macular_degeneration, `scotoma_deg`: the radius of the central scotoma, lost (by `severity`)
//   to a dark blur, with contrast lost around it out to twice that radius;
// - glare, `severity`: veiling glare spreading from bright areas (light scatter in the eye, as in
//   cataract), contrast lost toward a yellowish pivot and contours lost to a local blur.
//
// Field angles become pixels through the view's horizontal field of view (a pinhole view whose
// centre is the line of sight): r_px = f tan(angle), f = (width / 2) / tan(fov / 2).
// The numbers of the global filters (edge widths, pivot, glare threshold and spread) are
// estimates (no standard exists; see docs/senses.md and ../shared/REFERENCE.md "Field loss").
#include "veritas/sim/user_model.hpp"

#include <opencv2/core/mat.hpp>

namespace veritas::sim {

/// The view an image was taken with: its horizontal field of view (degrees, in (0, 180)).
struct VisionView {
  double horizontal_fov_deg = 60.0;
};

/// The image as the user sees it: `bgr` is 8-bit BGR (CV_8UC3); the impairments of `vision` in
/// order. Throws std::invalid_argument for another image type, a field of view outside (0, 180)
/// or an impairment the user-model validation refuses (user_model_errors).
cv::Mat filter_vision(const cv::Mat& bgr, const VisionCapabilities& vision, const VisionView& view = {});

/// The filters one by one, in place on CV_8UC3 BGR images.
void apply_glaucoma(cv::Mat& bgr, double remaining_field_deg, double severity, const VisionView& view);
void apply_macular_degeneration(cv::Mat& bgr, double scotoma_deg, double severity, const VisionView& view);
void apply_glare(cv::Mat& bgr, double severity);

/// What the field filters leave of each pixel (CV_32FC1 of `size`): 1 where the field is intact,
/// 1 - severity where glaucoma's field is lost or macular degeneration's scotoma lies, the soft
/// edges between, the impairments' weights multiplied (the colour deficiencies and glare lose no
/// field: 1). The same radii and edges as apply_glaucoma and apply_macular_degeneration (the
/// scotoma's dark blur; the contrast loss around it loses no field). Same errors as filter_vision.
cv::Mat vision_field_mask(const VisionCapabilities& vision, cv::Size size, const VisionView& view = {});
/// A pixel whose field mask is below this has lost its field (less than half its light is left).
inline constexpr double kFieldLostBelow = 0.5;

/// The pixel radius of a field angle (degrees from the line of sight) in an image `width_px` wide.
double field_radius_px(double angle_deg, int width_px, const VisionView& view);

}  // namespace veritas::sim
