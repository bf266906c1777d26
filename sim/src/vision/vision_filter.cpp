#include "veritas/sim/vision_filter.hpp"

#include "veritas/sim/colour_deficiency.hpp"

#include "srgb_tables.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {


double smoothstep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Soft edges of the field filters (estimate): a tenth of the radius, at least 2 degrees.
double edge_width_deg(double radius_deg) { return std::max(2.0, 0.1 * radius_deg); }

/// A Gaussian blur of `sigma_px`, computed on the image shrunk so that the blur is about 2 pixels
/// there (the global filters need only the low spatial frequencies; a full-size Gaussian that wide
/// would cost most of the frame budget).
cv::Mat low_pass(const cv::Mat& image, double sigma_px) {
  const int shrink = std::clamp(static_cast<int>(sigma_px / 2.0), 1, 16);
  cv::Mat small;
  cv::resize(image, small, cv::Size(std::max(1, image.cols / shrink), std::max(1, image.rows / shrink)), 0, 0, cv::INTER_AREA);
  const double sigma = std::max(0.8, sigma_px / shrink);
  cv::GaussianBlur(small, small, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Mat up;
  cv::resize(small, up, image.size(), 0, 0, cv::INTER_LINEAR);
  return up;
}

/// Mixes every pixel of `bgr` toward `other` (same size) by weight(r_px), r_px its distance from
/// (cx, cy). Pixels nearer than `r_zero` keep their value (weight 0 there): each row skips them.
template <class Weight>
void radial_mix(cv::Mat& bgr, const cv::Mat& other, double cx, double cy, double r_zero, Weight weight) {
  for (int y = 0; y < bgr.rows; ++y) {
    std::uint8_t* row = bgr.ptr<std::uint8_t>(y);
    const std::uint8_t* other_row = other.ptr<std::uint8_t>(y);
    const double dy = y - cy;
    const double half_chord = r_zero * r_zero > dy * dy ? std::sqrt(r_zero * r_zero - dy * dy) : -1.0;
    const int skip_from = half_chord < 0.0 ? bgr.cols : std::max(0, static_cast<int>(std::ceil(cx - half_chord)));
    const int skip_to = half_chord < 0.0 ? bgr.cols : std::min(bgr.cols, static_cast<int>(std::floor(cx + half_chord)) + 1);
    for (int x = 0; x < bgr.cols; ++x) {
      if (x == skip_from) x = skip_to;
      if (x >= bgr.cols) break;
      const double dx = x - cx;
      const float w = static_cast<float>(weight(std::sqrt(dx * dx + dy * dy)));
      if (w <= 0.0f) continue;
      std::uint8_t* p = row + 3 * x;
      const std::uint8_t* q = other_row + 3 * x;
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(p[k] + w * (static_cast<float>(q[k]) - p[k]) + 0.5f);
    }
  }
}

void check_image(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3 || bgr.empty()) throw std::invalid_argument("the vision filters need a non-empty 8-bit BGR image (CV_8UC3)");
}

double parameter(const VisionImpairment& v, const char* name) {
  const auto it = v.parameters.find(name);
  if (it == v.parameters.end()) throw std::invalid_argument(v.type + " needs " + name);
  return it->second;
}

}  // namespace

double field_radius_px(double angle_deg, int width_px, const VisionView& view) {
  const double focal_px = 0.5 * width_px / std::tan(0.5 * view.horizontal_fov_deg * kPi / 180.0);
  // Beyond 90 degrees the pinhole view has no pixels: the whole image lies inside.
  if (angle_deg >= 89.9) return 1e9;
  return focal_px * std::tan(std::max(0.0, angle_deg) * kPi / 180.0);
}

void apply_glaucoma(cv::Mat& bgr, double remaining_field_deg, double severity, const VisionView& view) {
  check_image(bgr);
  // Lost field: black at severity 1. Full loss at the radius, full sight one edge width inside.
  const double inner = field_radius_px(std::max(0.0, remaining_field_deg - edge_width_deg(remaining_field_deg)), bgr.cols, view);
  const double outer = field_radius_px(remaining_field_deg, bgr.cols, view);
  const double cx = 0.5 * (bgr.cols - 1), cy = 0.5 * (bgr.rows - 1);
  const float keep = static_cast<float>(1.0 - severity);
  const auto darken = [keep](std::uint8_t* p, int count) {
    for (int i = 0; i < 3 * count; ++i) p[i] = static_cast<std::uint8_t>(keep * p[i] + 0.5f);
  };
  // Per row: darkened outside the outer chord, untouched inside the inner one, the soft edge between.
  for (int y = 0; y < bgr.rows; ++y) {
    std::uint8_t* row = bgr.ptr<std::uint8_t>(y);
    const double dy = y - cy;
    if (dy * dy >= outer * outer) {
      darken(row, bgr.cols);
      continue;
    }
    const double chord = std::sqrt(outer * outer - dy * dy);
    const int from = std::clamp(static_cast<int>(std::ceil(cx - chord)), 0, bgr.cols);
    const int to = std::clamp(static_cast<int>(std::floor(cx + chord)) + 1, from, bgr.cols);
    darken(row, from);
    darken(row + 3 * to, bgr.cols - to);
    const double inner_chord = inner * inner > dy * dy ? std::sqrt(inner * inner - dy * dy) : -1.0;
    for (int x = from; x < to; ++x) {
      const double dx = x - cx;
      if (std::fabs(dx) < inner_chord) continue;
      const float w = static_cast<float>(severity * smoothstep(inner, outer, std::sqrt(dx * dx + dy * dy)));
      std::uint8_t* p = row + 3 * x;
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((1.0f - w) * p[k] + 0.5f);
    }
  }
}

void apply_macular_degeneration(cv::Mat& bgr, double scotoma_deg, double severity, const VisionView& view) {
  check_image(bgr);
  const double edge = edge_width_deg(scotoma_deg);
  const double lost = field_radius_px(scotoma_deg, bgr.cols, view);
  const double lost_edge = field_radius_px(scotoma_deg + edge, bgr.cols, view);
  const double ring = field_radius_px(2.0 * scotoma_deg, bgr.cols, view);
  // Contrast loss around the scotoma: toward the local mean (estimate: 70 % lost at its border,
  // none at twice its radius); the scotoma itself: a dark blur (estimate: 25 % of the mean).
  // Only the disc out to twice the radius changes: the blur is computed on it (with a margin).
  const double cx = 0.5 * (bgr.cols - 1), cy = 0.5 * (bgr.rows - 1);
  const double reach = std::max(ring, lost_edge) + 0.05 * bgr.cols + 2.0;
  const cv::Rect disc = cv::Rect(static_cast<int>(std::floor(cx - reach)), static_cast<int>(std::floor(cy - reach)),
                                 static_cast<int>(2 * reach) + 2, static_cast<int>(2 * reach) + 2) &
                        cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat roi = bgr(disc);
  const double rx = cx - disc.x, ry = cy - disc.y;
  const cv::Mat mean = low_pass(roi, 0.05 * bgr.cols);  // estimate: a twentieth of the width
  radial_mix(roi, mean, rx, ry, 0.0, [&](double r) { return severity * 0.7 * (1.0 - smoothstep(lost, ring, r)); });
  cv::Mat dark;
  mean.convertTo(dark, CV_8UC3, 0.25);
  radial_mix(roi, dark, rx, ry, 0.0, [&](double r) { return severity * (1.0 - smoothstep(lost, lost_edge, r)); });
}

void apply_glare(cv::Mat& bgr, double severity) {
  check_image(bgr);
  if (severity <= 0.0) return;
  const detail::SrgbTables& t = detail::srgb_tables();
  const float* const decode = t.decode.data();
  // Both blurs work at a quarter of the resolution: the veil and the contour loss are low
  // spatial frequencies. The veil adds in linear light (scattered light sums).
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(std::max(1, bgr.cols / 4), std::max(1, bgr.rows / 4)), 0, 0, cv::INTER_AREA);
  constexpr float kThreshold = 0.5f;  // estimate: the luminance above which light scatters visibly
  cv::Mat bright(small.size(), CV_32FC1);
  for (int y = 0; y < small.rows; ++y) {
    const std::uint8_t* p = small.ptr<std::uint8_t>(y);
    float* b = bright.ptr<float>(y);
    for (int x = 0; x < small.cols; ++x, p += 3)
      b[x] = std::max(0.0f, 0.0722f * decode[p[0]] + 0.7152f * decode[p[1]] + 0.2126f * decode[p[2]] - kThreshold);  // Rec. 709
  }
  // The veil spreads over a tenth of the image width (estimate); the local blur takes contours.
  const double veil_sigma = std::max(0.8, 0.10 * small.cols);
  cv::GaussianBlur(bright, bright, cv::Size(0, 0), veil_sigma, veil_sigma, cv::BORDER_REPLICATE);
  const double local_sigma = std::max(0.8, 0.01 * small.cols);
  cv::GaussianBlur(small, small, cv::Size(0, 0), local_sigma, local_sigma, cv::BORDER_REPLICATE);
  cv::Mat veil, local;
  cv::resize(bright, veil, bgr.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(small, local, bgr.size(), 0, 0, cv::INTER_LINEAR);
  const float s = static_cast<float>(severity);
  const float keep_contrast = 1.0f - 0.5f * s;        // estimate: half the contrast lost at severity 1
  const float contour_loss = 0.5f * s;                // estimate
  // The veil saturates (estimate): a small light adds about its own blur, a wide bright area at
  // most 0.6 of full scale, so that large bright regions veil without washing out to white.
  const float veil_gain = 0.6f * s;                   // estimate
  constexpr float kVeilKnee = 0.05f;                  // estimate
  const float pivot[3] = {0.25f, 0.42f, 0.45f};       // BGR, linear: a yellowish grey (cataract)
  const float tint[3] = {0.80f, 0.95f, 1.0f};         // BGR: scattered light yellowed by the lens
  // out = pivot + keep (mix(sharp, local, loss) - pivot) + gain tint veil, per channel: one affine
  // map of the two decoded values plus the veil term.
  float offset[3], veil_weight[3];
  for (int k = 0; k < 3; ++k) {
    offset[k] = (1.0f - keep_contrast) * pivot[k];
    veil_weight[k] = veil_gain * tint[k];
  }
  const float w_sharp = keep_contrast * (1.0f - contour_loss), w_local = keep_contrast * contour_loss;
  for (int y = 0; y < bgr.rows; ++y) {
    std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    const std::uint8_t* m = local.ptr<std::uint8_t>(y);
    const float* v = veil.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3, m += 3) {
      const float veil_here = v[x] / (v[x] + kVeilKnee);
      const float c0 = offset[0] + w_sharp * decode[p[0]] + w_local * decode[m[0]] + veil_weight[0] * veil_here;
      const float c1 = offset[1] + w_sharp * decode[p[1]] + w_local * decode[m[1]] + veil_weight[1] * veil_here;
      const float c2 = offset[2] + w_sharp * decode[p[2]] + w_local * decode[m[2]] + veil_weight[2] * veil_here;
      p[0] = t.encode_clamped(c0);
      p[1] = t.encode_clamped(c1);
      p[2] = t.encode_clamped(c2);
    }
  }
}

namespace {

void check_view_and_vision(const VisionCapabilities& vision, const VisionView& view) {
  if (!(view.horizontal_fov_deg > 0.0 && view.horizontal_fov_deg < 180.0))
    throw std::invalid_argument("the horizontal field of view must be in (0, 180) deg, got " + std::to_string(view.horizontal_fov_deg));
  if (const auto errors = vision_capability_errors(vision); !errors.empty()) throw errors.front();
}

/// Multiplies every pixel of the mask by keep(r_px), r_px its distance from the image centre.
template <class Keep>
void scale_mask(cv::Mat& mask, Keep keep) {
  const double cx = 0.5 * (mask.cols - 1), cy = 0.5 * (mask.rows - 1);
  for (int y = 0; y < mask.rows; ++y) {
    float* row = mask.ptr<float>(y);
    const double dy = y - cy;
    for (int x = 0; x < mask.cols; ++x) {
      const double dx = x - cx;
      row[x] *= static_cast<float>(keep(std::sqrt(dx * dx + dy * dy)));
    }
  }
}

}  // namespace

cv::Mat vision_field_mask(const VisionCapabilities& vision, cv::Size size, const VisionView& view) {
  check_view_and_vision(vision, view);
  if (size.width <= 0 || size.height <= 0) throw std::invalid_argument("the field mask needs a non-empty image size");
  cv::Mat mask(size, CV_32FC1, cv::Scalar(1.0));
  for (const VisionImpairment& v : vision.impairments) {
    if (v.type == "glaucoma") {
      // As apply_glaucoma: full loss (by severity) beyond the radius, full sight one edge inside.
      const double field = parameter(v, "remaining_field_deg");
      const double inner = field_radius_px(std::max(0.0, field - edge_width_deg(field)), size.width, view);
      const double outer = field_radius_px(field, size.width, view);
      scale_mask(mask, [&](double r) { return 1.0 - v.severity * smoothstep(inner, outer, r); });
    } else if (v.type == "macular_degeneration") {
      // As apply_macular_degeneration's dark blur over the scotoma.
      const double scotoma = parameter(v, "scotoma_deg");
      const double lost = field_radius_px(scotoma, size.width, view);
      const double lost_edge = field_radius_px(scotoma + edge_width_deg(scotoma), size.width, view);
      scale_mask(mask, [&](double r) { return 1.0 - v.severity * (1.0 - smoothstep(lost, lost_edge, r)); });
    }
  }
  return mask;
}

cv::Mat filter_vision(const cv::Mat& bgr, const VisionCapabilities& vision, const VisionView& view) {
  check_image(bgr);
  check_view_and_vision(vision, view);
  cv::Mat out = bgr.clone();
  for (const VisionImpairment& v : vision.impairments) {
    if (const auto colour = colour_deficiency_from_name(v.type)) apply_colour_deficiency(out, colour_deficiency_model(*colour, v.severity));
    else if (v.type == "glaucoma") apply_glaucoma(out, parameter(v, "remaining_field_deg"), v.severity, view);
    else if (v.type == "macular_degeneration") apply_macular_degeneration(out, parameter(v, "scotoma_deg"), v.severity, view);
    else if (v.type == "glare") apply_glare(out, v.severity);
    else throw std::invalid_argument("unknown vision impairment \"" + v.type + "\"");
  }
  return out;
}

}  // namespace veritas::sim
