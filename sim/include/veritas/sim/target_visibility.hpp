#pragma once
// How well the user sees the target in one eye's view (issue 12 item 6, beyond the seed): the
// share of the target's pixels the field filters leave, and its luminance contrast against its
// surroundings in the filtered image.
//
// - Target pixels: those of the unfiltered id buffer that carry the target's id (eye_view.hpp).
// - Visible: a target pixel whose field mask (vision_field_mask) is at least kFieldLostBelow: the
//   filter left at least half its light (glaucoma's lost periphery and the scotoma fall below).
//   visible_share = visible pixels / target pixels (0 when the target is not in the view at all).
// - Contrast: of mean relative luminance Y (linear sRGB, Rec. 709 weights, IEC 61966-2-1) over
//   the visible target pixels, Y_t, against the mean over a ring of visible pixels around the
//   target that are not the target, Y_s. Weber contrast (Y_t - Y_s) / Y_s, the measure for a
//   target on a uniform background (Peli 1990, "Contrast in complex images", JOSA A 7(10)), with
//   Y_s floored at 0.001 (estimate: a black surround still scatters some light); and Michelson
//   contrast |Y_t - Y_s| / (Y_t + Y_s), bounded in [0, 1]. Both 0 when no target pixel is
//   visible or no surround pixel is.
// - The ring: every pixel within surround_px of the target; by default half the side of a square
//   of the target's visible area, at least 2 px (an estimate: wide enough to hold its background,
//   narrow enough to stay near it).
#include "veritas/sim/eye_view.hpp"
#include "veritas/sim/user_model.hpp"

#include <opencv2/core/mat.hpp>

namespace veritas::sim {

struct TargetVisibility {
  int target_pixels = 0;       ///< in the unfiltered id buffer
  int visible_pixels = 0;      ///< of those, not lost to field loss or a scotoma
  double visible_share = 0.0;  ///< visible_pixels / target_pixels
  int surround_pixels = 0;     ///< visible pixels of the ring
  double target_luminance = 0.0;    ///< mean relative luminance Y in [0, 1], filtered image
  double surround_luminance = 0.0;  ///< the ring's
  double weber_contrast = 0.0;      ///< (Y_t - Y_s) / max(Y_s, 0.001)
  double michelson_contrast = 0.0;  ///< |Y_t - Y_s| / (Y_t + Y_s)
};

/// From an id buffer (CV_32SC1), the filtered image (CV_8UC3 BGR of the same size) and the field
/// mask (CV_32FC1 of the same size). surround_px 0: the default ring. Throws std::invalid_argument
/// for other types or sizes, or a negative surround_px.
TargetVisibility measure_target_visibility(const cv::Mat& object_ids, int target_id, const cv::Mat& filtered_bgr, const cv::Mat& field_mask,
                                           int surround_px = 0);

/// The same for an eye view and the user's vision, `filtered_bgr` being filter_vision(view.bgr,
/// vision, {view.camera.horizontal_fov_deg}) (the frame a run stores anyway).
TargetVisibility measure_target_visibility(const EyeView& view, int target_id, const cv::Mat& filtered_bgr, const VisionCapabilities& vision);

}  // namespace veritas::sim
