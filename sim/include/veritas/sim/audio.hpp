#pragma once
// Sound as the Hearing Model (seed §3.5) reads and writes it: planar channels of samples in
// [-1, 1] (full scale) at one sample rate.
#include <vector>

namespace veritas::sim {

struct Audio {
  int sample_rate_hz = 44100;
  std::vector<std::vector<float>> channels;  ///< channels[c][i]; every channel the same length
  std::size_t frames() const { return channels.empty() ? 0 : channels.front().size(); }
};

}  // namespace veritas::sim
