#pragma once
// Colour vision deficiencies (seed §3.4.2, the per-pixel filters): protanopia and deuteranopia
// (Viénot, Brettel & Mollon 1999, one matrix), tritanopia (Brettel, Viénot & Mollon 1997, two
// half-planes), and protanomaly, deuteranomaly and tritanomaly at any severity in [0, 1] (Machado,
// Oliveira & Fernandes 2009: the published table at steps of 0.1, interpolated linearly between
// neighbouring steps). Every matrix acts on linear RGB, between the sRGB decode and encode of
// IEC 61966-2-1 (../shared/REFERENCE.md "Colour vision").
//
// A dichromacy with severity s < 1 is the blend (1 - s) I + s M of the identity and its matrix
// (DaltonLens' convention); severity 1 (the default) is the published matrix itself.
#include <opencv2/core/mat.hpp>

#include <array>
#include <optional>
#include <string_view>

namespace veritas::sim {

/// 3x3, row-major, rgb_out = M * rgb_in on linear RGB.
using ColourMatrix = std::array<double, 9>;
using LinearRgb = std::array<double, 3>;

enum class ColourDeficiency { Protanopia, Deuteranopia, Tritanopia, Protanomaly, Deuteranomaly, Tritanomaly };

/// The user model's type name ("protanopia", ...) or nullopt for a type that is no colour deficiency.
std::optional<ColourDeficiency> colour_deficiency_from_name(std::string_view type);

/// One deficiency at one severity: a single matrix (`plane_a`), or Brettel's two half-planes:
/// `plane_a` where dot(rgb, separation_normal) >= 0, else `plane_b`.
struct ColourDeficiencyModel {
  ColourMatrix plane_a{};
  ColourMatrix plane_b{};
  LinearRgb separation_normal{};
  bool two_planes = false;
};

/// Throws std::invalid_argument for a severity outside [0, 1].
ColourDeficiencyModel colour_deficiency_model(ColourDeficiency deficiency, double severity);

/// Machado 2009 for the anomalous trichromacies (protanomaly, deuteranomaly, tritanomaly), linearly
/// interpolated between the table's steps of 0.1; throws std::invalid_argument for a dichromacy
/// or a severity outside [0, 1].
ColourMatrix machado_matrix(ColourDeficiency anomaly, double severity);

/// IEC 61966-2-1, per channel in [0, 1].
double srgb_decode(double encoded);
double srgb_encode(double linear);

/// The model on one linear-RGB colour (clamped to [0, 1]).
LinearRgb simulate_colour_deficiency(const ColourDeficiencyModel& model, const LinearRgb& rgb);

/// In place on an 8-bit BGR image (CV_8UC3, OpenCV's channel order): sRGB decode, the model,
/// clamp, encode, in one pass over the pixels. Throws std::invalid_argument for another type.
void apply_colour_deficiency(cv::Mat& bgr, const ColourDeficiencyModel& model);

}  // namespace veritas::sim
