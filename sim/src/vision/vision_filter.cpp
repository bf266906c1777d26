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

/// A blur of the image over about `sigma_fraction` of its width, computed at a quarter of the
/// resolution (the global filters need only the low spatial frequencies; a full-size Gaussian of
/// that width would cost most of the frame budget).
cv::Mat low_pass(const cv::Mat& image, double sigma_fraction) {
  cv::Mat small;
  const cv::Size size(std::max(1, image.cols / 4), std::max(1, image.rows / 4));
  cv::resize(image, small, size, 0, 0, cv::INTER_AREA);
  const double sigma = std::max(0.8, sigma_fraction * small.cols);
  cv::GaussianBlur(small, small, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Mat up;
  cv::resize(small, up, image.size(), 0, 0, cv::INTER_LINEAR);
  return up;
}

/// Mixes every pixel toward `other` by weight(r_px), r_px its distance from the image centre.
template <class Weight>
void radial_mix(cv::Mat& bgr, const cv::Mat& other, Weight weight) {
  const double cx = 0.5 * (bgr.cols - 1);
  const double cy = 0.5 * (bgr.rows - 1);
  for (int y = 0; y < bgr.rows; ++y) {
    std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    const std::uint8_t* q = other.ptr<std::uint8_t>(y);
    const double dy = y - cy;
    for (int x = 0; x < bgr.cols; ++x, p += 3, q += 3) {
      const double dx = x - cx;
      const float w = static_cast<float>(weight(std::sqrt(dx * dx + dy * dy)));
      if (w <= 0.0f) continue;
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
  const cv::Mat black = cv::Mat::zeros(bgr.size(), bgr.type());
  radial_mix(bgr, black, [&](double r) { return severity * smoothstep(inner, outer, r); });
}

void apply_macular_degeneration(cv::Mat& bgr, double scotoma_deg, double severity, const VisionView& view) {
  check_image(bgr);
  const double edge = edge_width_deg(scotoma_deg);
  const double lost = field_radius_px(scotoma_deg, bgr.cols, view);
  const double lost_edge = field_radius_px(scotoma_deg + edge, bgr.cols, view);
  const double ring = field_radius_px(2.0 * scotoma_deg, bgr.cols, view);
  // Contrast loss around the scotoma: toward the local mean (estimate: 70 % lost at its border,
  // none at twice its radius); the scotoma itself: a dark blur (estimate: 25 % of the mean).
  const cv::Mat mean = low_pass(bgr, 0.05);
  radial_mix(bgr, mean, [&](double r) { return severity * 0.7 * (1.0 - smoothstep(lost, ring, r)); });
  cv::Mat dark;
  mean.convertTo(dark, CV_8UC3, 0.25);
  radial_mix(bgr, dark, [&](double r) { return severity * (1.0 - smoothstep(lost, lost_edge, r)); });
}

void apply_glare(cv::Mat& bgr, double severity) {
  check_image(bgr);
  if (severity <= 0.0) return;
  const detail::SrgbTables& t = detail::srgb_tables();
  // In linear light: scattered light adds, so glare is a sum of the image and its veil.
  cv::Mat linear(bgr.size(), CV_32FC3);
  cv::Mat bright(bgr.size(), CV_32FC1);
  constexpr float kThreshold = 0.5f;  // estimate: the luminance above which light scatters visibly
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    float* l = linear.ptr<float>(y);
    float* b = bright.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3, l += 3) {
      l[0] = t.decode[p[0]];
      l[1] = t.decode[p[1]];
      l[2] = t.decode[p[2]];
      const float luminance = 0.0722f * l[0] + 0.7152f * l[1] + 0.2126f * l[2];  // Rec. 709 weights
      b[x] = std::max(0.0f, luminance - kThreshold);
    }
  }
  // The veil spreads over a tenth of the image width (estimate); the local blur takes contours.
  const cv::Mat veil = low_pass(bright, 0.10);
  const cv::Mat local = low_pass(linear, 0.01);
  const float s = static_cast<float>(severity);
  const float keep_contrast = 1.0f - 0.5f * s;        // estimate: half the contrast lost at severity 1
  const float contour_loss = 0.5f * s;                // estimate
  const float veil_gain = 12.0f * s;                  // estimate
  const float pivot[3] = {0.25f, 0.42f, 0.45f};       // BGR, linear: a yellowish grey (cataract)
  const float tint[3] = {0.80f, 0.95f, 1.0f};         // BGR: scattered light yellowed by the lens
  for (int y = 0; y < bgr.rows; ++y) {
    std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    const float* l = linear.ptr<float>(y);
    const float* m = local.ptr<float>(y);
    const float* v = veil.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3, l += 3, m += 3) {
      for (int k = 0; k < 3; ++k) {
        const float sharp = l[k] + contour_loss * (m[k] - l[k]);
        p[k] = t.encode_clamped(pivot[k] + keep_contrast * (sharp - pivot[k]) + veil_gain * tint[k] * v[x]);
      }
    }
  }
}

cv::Mat filter_vision(const cv::Mat& bgr, const VisionCapabilities& vision, const VisionView& view) {
  check_image(bgr);
  if (!(view.horizontal_fov_deg > 0.0 && view.horizontal_fov_deg < 180.0))
    throw std::invalid_argument("the horizontal field of view must be in (0, 180) deg, got " + std::to_string(view.horizontal_fov_deg));
  if (const auto errors = vision_capability_errors(vision); !errors.empty()) throw errors.front();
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
