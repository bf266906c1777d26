// The Vision Model (seed §3.4.2): the colour filters reproduce the published matrices on 8-bit
// images, white stays white, a protanope loses a red/green difference, glaucoma keeps the centre
// and loses the periphery, macular degeneration the reverse; bad profiles and bad images are
// refused with their field.
#include "colour_difference.hpp"
#include "veritas/sim/colour_deficiency.hpp"
#include "veritas/sim/image_codec.hpp"
#include "veritas/sim/vision_filter.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

using namespace veritas::sim;

namespace {

// The matrices as ../shared/REFERENCE.md prints them (linear RGB, row-major), kept apart from the
// library's tables so that a typo there fails here.
struct Published {
  const char* type;
  double severity;
  ColourMatrix m;
};
const std::vector<Published>& published() {
  static const std::vector<Published> p = {
      {"protanomaly", 0.5, {0.458064, 0.679578, -0.137642, 0.092785, 0.846313, 0.060902, -0.007494, -0.016807, 1.024301}},
      {"protanomaly", 1.0, {0.152286, 1.052583, -0.204868, 0.114503, 0.786281, 0.099216, -0.003882, -0.048116, 1.051998}},
      {"deuteranomaly", 0.5, {0.547494, 0.607765, -0.155259, 0.181692, 0.781742, 0.036566, -0.010410, 0.027275, 0.983136}},
      {"deuteranomaly", 1.0, {0.367322, 0.860646, -0.227968, 0.280085, 0.672501, 0.047413, -0.011820, 0.042940, 0.968881}},
      {"tritanomaly", 0.5, {1.017277, 0.027029, -0.044306, -0.006113, 0.958479, 0.047634, 0.006379, 0.248708, 0.744913}},
      {"tritanomaly", 1.0, {1.255528, -0.076749, -0.178779, -0.078411, 0.930809, 0.147602, 0.004733, 0.691367, 0.303900}},
      {"protanopia", 1.0, {0.11238, 0.88762, 0, 0.11238, 0.88762, 0, 0.00401, -0.00401, 1}},
      {"deuteranopia", 1.0, {0.29275, 0.70725, 0, 0.29275, 0.70725, 0, -0.02234, 0.02234, 1}},
  };
  return p;
}
constexpr ColourMatrix kBrettelPlane1 = {1.01277, 0.13548, -0.14826, -0.01243, 0.86812, 0.14431, 0.07589, 0.80500, 0.11911};
constexpr ColourMatrix kBrettelPlane2 = {0.93678, 0.18979, -0.12657, 0.06154, 0.81526, 0.12320, -0.37562, 1.12767, 0.24796};
constexpr LinearRgb kBrettelNormal = {0.03901, -0.02788, -0.01113};

/// Every 8-bit colour on a lattice of 17 steps per channel (0, 16, ..., 255), one per pixel.
cv::Mat colour_lattice() {
  cv::Mat image(17, 17 * 17, CV_8UC3);
  for (int r = 0; r < 17; ++r)
    for (int g = 0; g < 17; ++g)
      for (int b = 0; b < 17; ++b) image.at<cv::Vec3b>(r, g * 17 + b) = cv::Vec3b(static_cast<uchar>(std::min(255, 16 * b)),
                                                                                 static_cast<uchar>(std::min(255, 16 * g)),
                                                                                 static_cast<uchar>(std::min(255, 16 * r)));
  return image;
}

/// The expected 8-bit output of `m` on an 8-bit BGR pixel, computed in double from the transfer.
cv::Vec3b expected(const ColourMatrix& m, const cv::Vec3b& bgr) {
  const double r = srgb_decode(bgr[2] / 255.0), g = srgb_decode(bgr[1] / 255.0), b = srgb_decode(bgr[0] / 255.0);
  const auto row = [&](int i) {
    const double v = std::clamp(m[3 * i] * r + m[3 * i + 1] * g + m[3 * i + 2] * b, 0.0, 1.0);
    return static_cast<uchar>(std::lround(255.0 * srgb_encode(v)));
  };
  return {row(2), row(1), row(0)};
}

int max_channel_difference(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

VisionCapabilities profile(const std::string& type, double severity = 1.0, std::map<std::string, double> parameters = {}) {
  VisionCapabilities v;
  v.impairments.push_back({type, severity, std::move(parameters)});
  return v;
}

double fov_radius_px(double angle_deg, int width) { return field_radius_px(angle_deg, width, VisionView{60.0}); }

/// A mid-grey checkerboard of 8-pixel squares (dark 64, light 192).
cv::Mat checkerboard(int width = 640, int height = 480) {
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const uchar v = ((x / 8 + y / 8) % 2) ? 192 : 64;
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
    }
  return image;
}

/// Standard deviation of the grey level in a square of `half` pixels around (x, y).
double local_sd(const cv::Mat& image, int x, int y, int half = 12) {
  cv::Scalar mean, sd;
  cv::meanStdDev(image(cv::Rect(x - half, y - half, 2 * half, 2 * half)), mean, sd);
  return sd[1];
}

}  // namespace

TEST(ColourDeficiencyFilter, MachadoVienotAndBrettelMatricesAreReproducedWithinTwoLevelsAfterEncoding) {
  const cv::Mat lattice = colour_lattice();
  for (const Published& p : published()) {
    cv::Mat out = filter_vision(lattice, profile(p.type, p.severity));
    int worst = 0;
    for (int y = 0; y < lattice.rows; ++y)
      for (int x = 0; x < lattice.cols; ++x)
        worst = std::max(worst, max_channel_difference(out.at<cv::Vec3b>(y, x), expected(p.m, lattice.at<cv::Vec3b>(y, x))));
    EXPECT_LE(worst, 2) << p.type << " at severity " << p.severity;
  }
  // Tritanopia: Brettel's two half-planes, chosen by the side of the separating plane.
  const cv::Mat out = filter_vision(lattice, profile("tritanopia"));
  int worst = 0;
  int on_plane2 = 0;
  for (int y = 0; y < lattice.rows; ++y)
    for (int x = 0; x < lattice.cols; ++x) {
      const cv::Vec3b in = lattice.at<cv::Vec3b>(y, x);
      const double side = kBrettelNormal[0] * srgb_decode(in[2] / 255.0) + kBrettelNormal[1] * srgb_decode(in[1] / 255.0) +
                          kBrettelNormal[2] * srgb_decode(in[0] / 255.0);
      on_plane2 += side < 0.0;
      worst = std::max(worst, max_channel_difference(out.at<cv::Vec3b>(y, x), expected(side >= 0.0 ? kBrettelPlane1 : kBrettelPlane2, in)));
    }
  EXPECT_LE(worst, 2);
  EXPECT_GT(on_plane2, 100);  // both planes were exercised
}

TEST(ColourDeficiencyFilter, SeveritiesBetweenTableStepsInterpolateTheNeighbouringMatrices) {
  const ColourMatrix m50 = machado_matrix(ColourDeficiency::Deuteranomaly, 0.5);
  const ColourMatrix m60 = machado_matrix(ColourDeficiency::Deuteranomaly, 0.6);
  const ColourMatrix m55 = machado_matrix(ColourDeficiency::Deuteranomaly, 0.55);
  const ColourMatrix m52 = machado_matrix(ColourDeficiency::Deuteranomaly, 0.52);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_NEAR(m55[i], 0.5 * (m50[i] + m60[i]), 1e-12);
    EXPECT_NEAR(m52[i], 0.8 * m50[i] + 0.2 * m60[i], 1e-12);
  }
  const ColourMatrix zero = machado_matrix(ColourDeficiency::Protanomaly, 0.0);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(zero[i], (i % 4 == 0) ? 1.0 : 0.0);
  EXPECT_THROW(machado_matrix(ColourDeficiency::Protanopia, 0.5), std::invalid_argument);
  EXPECT_THROW(machado_matrix(ColourDeficiency::Tritanomaly, 1.2), std::invalid_argument);
}

TEST(ColourDeficiencyFilter, WhiteStaysWhiteAndBlackStaysBlackForEveryDeficiency) {
  cv::Mat image(1, 2, CV_8UC3);
  image.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 255, 255);
  image.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 0);
  for (const char* type : {"protanopia", "deuteranopia", "tritanopia", "protanomaly", "deuteranomaly", "tritanomaly"})
    for (const double severity : {0.3, 0.5, 1.0}) {
      const cv::Mat out = filter_vision(image, profile(type, severity));
      EXPECT_LE(max_channel_difference(out.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255)), 2) << type << " " << severity;
      EXPECT_EQ(out.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0)) << type;
    }
}

TEST(ColourDeficiencyFilter, ARedGreenPairClearForNormalVisionFallsUnderCiede2000ThreeForAProtanope) {
  // Sharma, Wu & Dalal 2005 test data first: the helper itself must be right.
  EXPECT_NEAR(veritas::test::ciede2000({50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}), 2.0425, 1e-4);
  EXPECT_NEAR(veritas::test::ciede2000({50.0, 0.0, 0.0}, {50.0, -1.0, 2.0}), 2.3669, 1e-4);
  EXPECT_NEAR(veritas::test::ciede2000({60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}), 1.2644, 1e-4);
  // An orange-red and a green on one protan confusion line (same 0.11238 R + 0.88762 G, same B).
  const LinearRgb red = {0.8, 0.2, 0.1};
  const double green_g = (0.11238 * 0.8 + 0.88762 * 0.2 - 0.11238 * 0.1) / 0.88762;
  const LinearRgb green = {0.1, green_g, 0.1};
  const auto to8 = [](const LinearRgb& c) {
    return cv::Vec3b(static_cast<uchar>(std::lround(255 * srgb_encode(c[2]))), static_cast<uchar>(std::lround(255 * srgb_encode(c[1]))),
                     static_cast<uchar>(std::lround(255 * srgb_encode(c[0]))));
  };
  cv::Mat pair(1, 2, CV_8UC3);
  pair.at<cv::Vec3b>(0, 0) = to8(red);
  pair.at<cv::Vec3b>(0, 1) = to8(green);
  const auto de = [](const cv::Mat& m) {
    const cv::Vec3b a = m.at<cv::Vec3b>(0, 0), b = m.at<cv::Vec3b>(0, 1);
    return veritas::test::ciede2000(veritas::test::srgb8_to_lab(a[2], a[1], a[0]), veritas::test::srgb8_to_lab(b[2], b[1], b[0]));
  };
  EXPECT_GT(de(pair), 30.0);  // clearly different for normal vision
  EXPECT_LT(de(filter_vision(pair, profile("protanopia"))), 3.0);
  EXPECT_GT(de(filter_vision(pair, profile("tritanopia"))), 10.0);  // a tritanope still tells them apart
}

TEST(FieldLossFilter, GlaucomaKeepsTheCentreAndLosesThePeripheryBeyondTheRemainingField) {
  const cv::Mat image = checkerboard();
  const cv::Mat out = filter_vision(image, profile("glaucoma", 1.0, {{"remaining_field_deg", 15.0}}), VisionView{60.0});
  const int cx = 320, cy = 240;
  // Inside the field (under 15 deg minus the 2 deg edge): untouched.
  const int inside = static_cast<int>(fov_radius_px(12.0, 640));
  for (const int dx : {0, inside / 2, inside})
    EXPECT_EQ(out.at<cv::Vec3b>(cy, cx + dx), image.at<cv::Vec3b>(cy, cx + dx)) << dx;
  // Beyond 15 deg: black everywhere (the corners and the sides).
  const int outside = static_cast<int>(std::ceil(fov_radius_px(15.0, 640))) + 1;
  EXPECT_EQ(out.at<cv::Vec3b>(cy, cx + outside), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(out.at<cv::Vec3b>(479, 639), cv::Vec3b(0, 0, 0));
  // The same angle covers fewer pixels in a wider view.
  const cv::Mat wide = filter_vision(image, profile("glaucoma", 1.0, {{"remaining_field_deg", 15.0}}), VisionView{90.0});
  EXPECT_EQ(wide.at<cv::Vec3b>(cy, cx + static_cast<int>(std::ceil(field_radius_px(15.0, 640, VisionView{90.0}))) + 1), cv::Vec3b(0, 0, 0));
  EXPECT_LT(field_radius_px(15.0, 640, VisionView{90.0}), fov_radius_px(15.0, 640));
  // Half severity darkens the lost field by half.
  const cv::Mat half = filter_vision(image, profile("glaucoma", 0.5, {{"remaining_field_deg", 15.0}}));
  EXPECT_NEAR(half.at<cv::Vec3b>(0, 0)[0], 0.5 * image.at<cv::Vec3b>(0, 0)[0], 1.0);
}

TEST(FieldLossFilter, MacularDegenerationLosesTheCentreAndKeepsThePeriphery) {
  const cv::Mat image = checkerboard();
  const cv::Mat out = filter_vision(image, profile("macular_degeneration", 1.0, {{"scotoma_deg", 8.0}}));
  const int cx = 320, cy = 240;
  // The centre: no pattern left, and dark.
  EXPECT_GT(local_sd(image, cx, cy), 50.0);
  EXPECT_LT(local_sd(out, cx, cy), 2.0);
  EXPECT_LT(out.at<cv::Vec3b>(cy, cx)[1], 60);
  // Just outside the scotoma the contrast is reduced, far outside (beyond twice its radius) intact.
  const int ring = static_cast<int>(fov_radius_px(11.0, 640));
  EXPECT_LT(local_sd(out, cx + ring, cy, 4), 0.9 * local_sd(image, cx + ring, cy, 4));
  const int far = static_cast<int>(fov_radius_px(17.0, 640)) + 8;
  EXPECT_EQ(out.at<cv::Vec3b>(cy, cx + far), image.at<cv::Vec3b>(cy, cx + far));
  EXPECT_EQ(out.at<cv::Vec3b>(10, 10), image.at<cv::Vec3b>(10, 10));
}

TEST(GlareFilter, BrightLightVeilsItsSurroundingsAndContrastIsLost) {
  cv::Mat image = checkerboard();
  cv::circle(image, {320, 240}, 20, cv::Scalar(255, 255, 255), -1);
  const cv::Mat out = filter_vision(image, profile("glare", 1.0));
  // Near the light, the dark squares are lifted much more than far from it.
  const auto lift = [&](int x, int y) { return double(out.at<cv::Vec3b>(y, x)[1]) - image.at<cv::Vec3b>(y, x)[1]; };
  const int dark_near_x = 320 + 36, dark_y = 244;  // a dark square near the light
  ASSERT_EQ(image.at<cv::Vec3b>(dark_y, dark_near_x)[1], 64);
  ASSERT_EQ(image.at<cv::Vec3b>(4, 4)[1], 64);
  EXPECT_GT(lift(dark_near_x, dark_y), lift(4, 4) + 20.0) << lift(dark_near_x, dark_y) << " " << lift(4, 4);
  EXPECT_LT(local_sd(out, 100, 100), 0.7 * local_sd(image, 100, 100));
  // Severity 0 changes nothing.
  EXPECT_EQ(cv::norm(filter_vision(image, profile("glare", 0.0)), image, cv::NORM_INF), 0.0);
}

TEST(VisionFilterStack, ImpairmentsApplyInTheOrderListed) {
  const cv::Mat image = checkerboard(320, 240);
  VisionCapabilities both = profile("protanopia");
  both.impairments.push_back({"glaucoma", 1.0, {{"remaining_field_deg", 10.0}}});
  cv::Mat step = filter_vision(image, profile("protanopia"));
  step = filter_vision(step, profile("glaucoma", 1.0, {{"remaining_field_deg", 10.0}}));
  EXPECT_EQ(cv::norm(filter_vision(image, both), step, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(filter_vision(image, VisionCapabilities{}), image, cv::NORM_INF), 0.0);  // normal vision
}

TEST(VisionFilterStack, ABadProfileIsRefusedNamingItsField) {
  const cv::Mat image = checkerboard(64, 48);
  const auto field_of = [&](const VisionCapabilities& v) {
    try {
      filter_vision(image, v);
    } catch (const veritas::sim::UserModelError& e) {
      return e.field() + " " + e.message();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(profile("protanopia", 1.5)).rfind("/vision/impairments/0/severity must be a number >= 0 and <= 1", 0), 0u);
  const std::string unknown = field_of(profile("achromatopsia"));
  EXPECT_EQ(unknown.rfind("/vision/impairments/0/type", 0), 0u);
  EXPECT_NE(unknown.find("protanopia, deuteranopia, tritanopia"), std::string::npos) << unknown;
  EXPECT_EQ(field_of(profile("glaucoma")).rfind("/vision/impairments/0/remaining_field_deg is required", 0), 0u);
  EXPECT_EQ(field_of(profile("glaucoma", 1.0, {{"field_deg", 10}})).rfind("/vision/impairments/0/field_deg unknown parameter", 0), 0u);
  EXPECT_EQ(field_of(profile("macular_degeneration", 1.0, {{"scotoma_deg", -3}})).rfind("/vision/impairments/0/scotoma_deg must be", 0), 0u);
  EXPECT_THROW(filter_vision(image, VisionCapabilities{}, VisionView{180.0}), std::invalid_argument);
  EXPECT_THROW(filter_vision(cv::Mat(4, 4, CV_32FC3), VisionCapabilities{}), std::invalid_argument);
}

TEST(ImageCodec, PngAndJpegDecodeAndAPngRoundTripsExactly) {
  const cv::Mat image = colour_lattice();
  const std::string png = encode_png(image);
  EXPECT_EQ(image_header_size(png), image.size());
  EXPECT_EQ(cv::norm(decode_image(png), image, cv::NORM_INF), 0.0);
  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", checkerboard(64, 48), jpeg));
  const std::string jpeg_bytes(jpeg.begin(), jpeg.end());
  EXPECT_EQ(image_header_size(jpeg_bytes), cv::Size(64, 48));
  EXPECT_EQ(decode_image(jpeg_bytes).size(), cv::Size(64, 48));
  // A grey PNG comes back as BGR.
  std::vector<uchar> grey;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(5, 7, CV_8UC1, cv::Scalar(100)), grey));
  EXPECT_EQ(decode_image(std::string(grey.begin(), grey.end())).type(), CV_8UC3);
}

TEST(ImageCodec, BadImagesGiveClearErrors) {
  const auto kind_of = [](const std::string& bytes, const ImageLimits& limits = {}) {
    try {
      decode_image(bytes, limits);
    } catch (const ImageError& e) {
      EXPECT_GT(std::string(e.what()).size(), 10u);
      return e.kind();
    }
    ADD_FAILURE() << "accepted";
    return ImageError::Kind::NotAnImage;
  };
  EXPECT_EQ(kind_of("hello, this is text"), ImageError::Kind::NotAnImage);
  EXPECT_EQ(kind_of(""), ImageError::Kind::NotAnImage);
  EXPECT_EQ(kind_of("GIF89a........"), ImageError::Kind::NotAnImage);
  const std::string png = encode_png(checkerboard(64, 48));
  EXPECT_EQ(kind_of(png.substr(0, 20)), ImageError::Kind::NotAnImage);          // header cut short
  EXPECT_EQ(kind_of(png.substr(0, png.size() / 2)), ImageError::Kind::NotAnImage);  // data cut short
  EXPECT_EQ(kind_of(png, ImageLimits{32, 1u << 20}), ImageError::Kind::TooLarge);
  EXPECT_EQ(kind_of(png, ImageLimits{8192, 1000}), ImageError::Kind::TooLarge);
  // A PNG header that claims 100000 x 100000 is refused before decoding.
  std::string bomb = png;
  for (const int at : {16, 20}) {
    bomb[static_cast<std::size_t>(at) + 0] = 0;
    bomb[static_cast<std::size_t>(at) + 1] = 1;
    bomb[static_cast<std::size_t>(at) + 2] = static_cast<char>(0x86);
    bomb[static_cast<std::size_t>(at) + 3] = static_cast<char>(0xA0);
  }
  EXPECT_EQ(kind_of(bomb), ImageError::Kind::TooLarge);
}
