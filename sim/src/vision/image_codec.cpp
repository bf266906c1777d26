#include "veritas/sim/image_codec.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <vector>

namespace veritas::sim {

namespace {

using Kind = ImageError::Kind;

std::uint32_t big_endian(std::string_view b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

cv::Size png_size(std::string_view b) {
  // Signature (8), IHDR length (4) and type (4), then width and height (4 each).
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") throw ImageError(Kind::NotAnImage, "the PNG has no IHDR header");
  return {static_cast<int>(std::min<std::uint32_t>(big_endian(b, 16, 4), 1u << 30)),
          static_cast<int>(std::min<std::uint32_t>(big_endian(b, 20, 4), 1u << 30))};
}

cv::Size jpeg_size(std::string_view b) {
  // Markers after SOI: FF xx, then a 2-byte length; a start-of-frame (C0-CF but C4, C8, CC)
  // holds precision (1), height (2) and width (2).
  std::size_t i = 2;
  while (i + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[i]) != 0xFF) throw ImageError(Kind::NotAnImage, "the JPEG's markers are broken");
    const unsigned marker = static_cast<unsigned char>(b[i + 1]);
    if (marker == 0xFF) {
      ++i;
      continue;
    }
    const std::uint32_t length = big_endian(b, i + 2, 2);
    const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (i + 9 > b.size()) break;
      return {static_cast<int>(big_endian(b, i + 7, 2)), static_cast<int>(big_endian(b, i + 5, 2))};
    }
    if (length < 2) throw ImageError(Kind::NotAnImage, "the JPEG's markers are broken");
    i += 2 + length;
  }
  throw ImageError(Kind::NotAnImage, "the JPEG has no frame header");
}

}  // namespace

cv::Size image_header_size(std::string_view b) {
  if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) return png_size(b);
  if (b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8 &&
      static_cast<unsigned char>(b[2]) == 0xFF)
    return jpeg_size(b);
  throw ImageError(Kind::NotAnImage, "the body is neither a PNG nor a JPEG image (no PNG signature, no JPEG start-of-image marker)");
}

cv::Mat decode_image(std::string_view bytes, const ImageLimits& limits) {
  const cv::Size size = image_header_size(bytes);
  if (size.width <= 0 || size.height <= 0) throw ImageError(Kind::NotAnImage, "the image header states an empty image");
  if (size.width > limits.max_side_px || size.height > limits.max_side_px ||
      static_cast<std::size_t>(size.width) * static_cast<std::size_t>(size.height) > limits.max_pixels)
    throw ImageError(Kind::TooLarge, "the image is " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                                         " px; the limit is " + std::to_string(limits.max_side_px) + " px a side and " +
                                         std::to_string(limits.max_pixels) + " pixels");
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(raw, cv::IMREAD_COLOR);  // grey and alpha become BGR, 16 bits become 8
  } catch (const cv::Exception& e) {
    throw ImageError(Kind::NotAnImage, std::string("the image could not be decoded: ") + e.what());
  }
  if (image.empty() || image.type() != CV_8UC3) throw ImageError(Kind::NotAnImage, "the image could not be decoded (truncated or corrupt data)");
  return image;
}

std::string encode_png(const cv::Mat& bgr) {
  std::vector<unsigned char> out;
  // Level 1: the endpoint answers fast; the image is already lossy-free either way.
  if (!cv::imencode(".png", bgr, out, {cv::IMWRITE_PNG_COMPRESSION, 1})) throw std::runtime_error("PNG encoding failed");
  return {out.begin(), out.end()};
}

}  // namespace veritas::sim
