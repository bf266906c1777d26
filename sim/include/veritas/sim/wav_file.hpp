#pragma once
// RIFF/WAVE in and out of the Hearing Model: 16-bit PCM or 32-bit IEEE float, mono or stereo
// (WAVE_FORMAT_EXTENSIBLE with either subformat too), 8 to 192 kHz.
#include "veritas/sim/audio.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace veritas::sim {

enum class WavSampleFormat { Pcm16, Float32 };

/// A file that is no WAV we read, with what is wrong and what is supported.
class WavError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct WavFile {
  Audio audio;
  WavSampleFormat format = WavSampleFormat::Pcm16;
};

/// Throws WavError; `max_frames` bounds the sample frames per channel.
WavFile read_wav(std::string_view bytes, std::size_t max_frames = 48000u * 600u);
/// 16-bit PCM rounds and clips to full scale; float keeps the samples.
std::string write_wav(const Audio& audio, WavSampleFormat format);

}  // namespace veritas::sim
