#pragma once
// Table lookups for the sRGB transfer (IEC 61966-2-1) on 8-bit images, shared by the vision
// filters: decode through 256 entries, encode through 2^16 steps of linear light (the steepest
// part of the curve, 12.92 near black, moves an 8-bit code by at most 0.05 per step).
#include <array>
#include <cstdint>

namespace veritas::sim::detail {

struct SrgbTables {
  std::array<float, 256> decode{};
  std::array<std::uint8_t, 65536> encode{};
  static constexpr float kEncodeSteps = 65535.0f;
  std::uint8_t encode_clamped(float linear) const {
    const float x = linear < 0.0f ? 0.0f : (linear > 1.0f ? 1.0f : linear);
    return encode[static_cast<std::size_t>(x * kEncodeSteps + 0.5f)];
  }
};

/// Built once, on first use (thread-safe static).
const SrgbTables& srgb_tables();

}  // namespace veritas::sim::detail
