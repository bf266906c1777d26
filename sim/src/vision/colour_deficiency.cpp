#include "veritas/sim/colour_deficiency.hpp"

#include "srgb_tables.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

#include "machado2009_table.inc"

constexpr ColourMatrix kIdentity = {1, 0, 0, 0, 1, 0, 0, 0, 1};
// Viénot, Brettel & Mollon 1999, linear RGB (../shared/REFERENCE.md).
constexpr ColourMatrix kVienotProtan = {0.11238, 0.88762, 0.0, 0.11238, 0.88762, 0.0, 0.00401, -0.00401, 1.0};
constexpr ColourMatrix kVienotDeutan = {0.29275, 0.70725, 0.0, 0.29275, 0.70725, 0.0, -0.02234, 0.02234, 1.0};
// Brettel, Viénot & Mollon 1997 for tritanopia, two half-planes, as computed by DaltonLens for sRGB
// primaries and Smith-Pokorny cone fundamentals (../shared/REFERENCE.md).
constexpr ColourMatrix kBrettelTritanPlane1 = {1.01277, 0.13548, -0.14826, -0.01243, 0.86812, 0.14431, 0.07589, 0.80500, 0.11911};
constexpr ColourMatrix kBrettelTritanPlane2 = {0.93678, 0.18979, -0.12657, 0.06154, 0.81526, 0.12320, -0.37562, 1.12767, 0.24796};
constexpr LinearRgb kBrettelTritanNormal = {0.03901, -0.02788, -0.01113};

void check_severity(double severity) {
  if (!(severity >= 0.0 && severity <= 1.0))
    throw std::invalid_argument("severity must be a number in [0, 1], got " + std::to_string(severity));
}

ColourMatrix blend(const ColourMatrix& a, const ColourMatrix& b, double t) {
  ColourMatrix m{};
  for (std::size_t i = 0; i < 9; ++i) m[i] = (1.0 - t) * a[i] + t * b[i];
  return m;
}

}  // namespace

std::optional<ColourDeficiency> colour_deficiency_from_name(std::string_view type) {
  if (type == "protanopia") return ColourDeficiency::Protanopia;
  if (type == "deuteranopia") return ColourDeficiency::Deuteranopia;
  if (type == "tritanopia") return ColourDeficiency::Tritanopia;
  if (type == "protanomaly") return ColourDeficiency::Protanomaly;
  if (type == "deuteranomaly") return ColourDeficiency::Deuteranomaly;
  if (type == "tritanomaly") return ColourDeficiency::Tritanomaly;
  return std::nullopt;
}

ColourMatrix machado_matrix(ColourDeficiency anomaly, double severity) {
  check_severity(severity);
  const std::array<ColourMatrix, 11>* table = nullptr;
  switch (anomaly) {
    case ColourDeficiency::Protanomaly: table = &kMachadoProtanomaly; break;
    case ColourDeficiency::Deuteranomaly: table = &kMachadoDeuteranomaly; break;
    case ColourDeficiency::Tritanomaly: table = &kMachadoTritanomaly; break;
    default: throw std::invalid_argument("Machado 2009 matrices are for protanomaly, deuteranomaly and tritanomaly");
  }
  // Neighbouring steps of 0.1 and the share between them.
  const double steps = severity * 10.0;
  const std::size_t lower = std::min<std::size_t>(static_cast<std::size_t>(std::floor(steps)), 9);
  return blend((*table)[lower], (*table)[lower + 1], steps - static_cast<double>(lower));
}

ColourDeficiencyModel colour_deficiency_model(ColourDeficiency deficiency, double severity) {
  check_severity(severity);
  ColourDeficiencyModel m;
  switch (deficiency) {
    case ColourDeficiency::Protanopia: m.plane_a = blend(kIdentity, kVienotProtan, severity); break;
    case ColourDeficiency::Deuteranopia: m.plane_a = blend(kIdentity, kVienotDeutan, severity); break;
    case ColourDeficiency::Tritanopia:
      m.plane_a = blend(kIdentity, kBrettelTritanPlane1, severity);
      m.plane_b = blend(kIdentity, kBrettelTritanPlane2, severity);
      m.separation_normal = kBrettelTritanNormal;
      m.two_planes = true;
      break;
    default: m.plane_a = machado_matrix(deficiency, severity); break;
  }
  return m;
}

double srgb_decode(double v) { return v < 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double srgb_encode(double v) { return v < 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

LinearRgb simulate_colour_deficiency(const ColourDeficiencyModel& model, const LinearRgb& rgb) {
  const bool first = !model.two_planes || rgb[0] * model.separation_normal[0] + rgb[1] * model.separation_normal[1] +
                                                  rgb[2] * model.separation_normal[2] >= 0.0;
  const ColourMatrix& m = first ? model.plane_a : model.plane_b;
  LinearRgb out{};
  for (std::size_t r = 0; r < 3; ++r)
    out[r] = std::clamp(m[3 * r] * rgb[0] + m[3 * r + 1] * rgb[1] + m[3 * r + 2] * rgb[2], 0.0, 1.0);
  return out;
}

namespace detail {
const SrgbTables& srgb_tables() {
  static const SrgbTables tables = [] {
    SrgbTables t;
    for (std::size_t i = 0; i < t.decode.size(); ++i) t.decode[i] = static_cast<float>(srgb_decode(static_cast<double>(i) / 255.0));
    for (std::size_t i = 0; i < t.encode.size(); ++i)
      t.encode[i] = static_cast<std::uint8_t>(std::lround(255.0 * srgb_encode(static_cast<double>(i) / SrgbTables::kEncodeSteps)));
    return t;
  }();
  return tables;
}
}  // namespace detail

namespace {

/// One pass over the pixels. The matrices and tables are held in locals: the 8-bit stores may
/// alias anything, and reloading them after every store cost a factor of several.
template <bool kTwoPlanes>
void colour_pass(cv::Mat& bgr, const ColourDeficiencyModel& model) {
  const detail::SrgbTables& t = detail::srgb_tables();
  const float* const decode = t.decode.data();
  const std::uint8_t* const encode = t.encode.data();
  const auto f = [](double v) { return static_cast<float>(v); };
  const ColourMatrix& a = model.plane_a;
  const ColourMatrix& b = kTwoPlanes ? model.plane_b : model.plane_a;
  const float a0 = f(a[0]), a1 = f(a[1]), a2 = f(a[2]), a3 = f(a[3]), a4 = f(a[4]), a5 = f(a[5]), a6 = f(a[6]), a7 = f(a[7]), a8 = f(a[8]);
  const float b0 = f(b[0]), b1 = f(b[1]), b2 = f(b[2]), b3 = f(b[3]), b4 = f(b[4]), b5 = f(b[5]), b6 = f(b[6]), b7 = f(b[7]), b8 = f(b[8]);
  const float nr = f(model.separation_normal[0]), ng = f(model.separation_normal[1]), nb = f(model.separation_normal[2]);
  const auto code = [encode](float linear) {
    const float x = std::min(1.0f, std::max(0.0f, linear));
    return encode[static_cast<int>(x * detail::SrgbTables::kEncodeSteps + 0.5f)];
  };
  const int rows = bgr.isContinuous() ? 1 : bgr.rows;
  const int cols = bgr.isContinuous() ? bgr.rows * bgr.cols : bgr.cols;
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x, p += 3) {
      const float lb = decode[p[0]], lg = decode[p[1]], lr = decode[p[2]];
      float r, g, bl;
      if (!kTwoPlanes || lr * nr + lg * ng + lb * nb >= 0.0f) {
        r = a0 * lr + a1 * lg + a2 * lb;
        g = a3 * lr + a4 * lg + a5 * lb;
        bl = a6 * lr + a7 * lg + a8 * lb;
      } else {
        r = b0 * lr + b1 * lg + b2 * lb;
        g = b3 * lr + b4 * lg + b5 * lb;
        bl = b6 * lr + b7 * lg + b8 * lb;
      }
      const std::uint8_t cr = code(r), cg = code(g), cb = code(bl);
      p[0] = cb;
      p[1] = cg;
      p[2] = cr;
    }
  }
}

}  // namespace

void apply_colour_deficiency(cv::Mat& bgr, const ColourDeficiencyModel& model) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("apply_colour_deficiency needs an 8-bit BGR image (CV_8UC3)");
  if (model.two_planes) colour_pass<true>(bgr, model);
  else colour_pass<false>(bgr, model);
}

}  // namespace veritas::sim
