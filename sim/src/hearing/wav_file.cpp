#include "veritas/sim/wav_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace veritas::sim {

namespace {

constexpr std::uint16_t kFormatPcm = 1;
constexpr std::uint16_t kFormatFloat = 3;
constexpr std::uint16_t kFormatExtensible = 0xFFFE;
const char* const kSupported = "supported: 16-bit PCM or 32-bit float, mono or stereo, 8000-192000 Hz";

std::uint32_t le(std::string_view b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

void put(std::string& out, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

}  // namespace

WavFile read_wav(std::string_view b, std::size_t max_frames) {
  if (b.size() < 12 || b.substr(0, 4) != "RIFF" || b.substr(8, 4) != "WAVE")
    throw WavError("the body is not a WAV file (no RIFF/WAVE header)");
  std::uint16_t format = 0, channels = 0, bits = 0, block = 0;
  std::uint32_t rate = 0;
  bool have_fmt = false;
  std::string_view data;
  bool have_data = false;
  for (std::size_t at = 12; at + 8 <= b.size();) {
    const std::string_view id = b.substr(at, 4);
    const std::size_t length = le(b, at + 4, 4);
    const std::size_t body = at + 8;
    const std::size_t available = std::min(length, b.size() - body);
    if (id == "fmt ") {
      if (available < 16) throw WavError("the WAV file's fmt chunk is shorter than 16 bytes");
      format = static_cast<std::uint16_t>(le(b, body, 2));
      channels = static_cast<std::uint16_t>(le(b, body + 2, 2));
      rate = le(b, body + 4, 4);
      block = static_cast<std::uint16_t>(le(b, body + 12, 2));
      bits = static_cast<std::uint16_t>(le(b, body + 14, 2));
      if (format == kFormatExtensible) {
        if (available < 26) throw WavError("the WAV file's extensible fmt chunk is too short");
        format = static_cast<std::uint16_t>(le(b, body + 24, 2));  // the subformat GUID's first two bytes
      }
      have_fmt = true;
    } else if (id == "data") {
      data = b.substr(body, available);  // a truncated last chunk: what is there
      have_data = true;
      break;
    }
    at = body + length + (length % 2);  // chunks are padded to even sizes
  }
  if (!have_fmt) throw WavError("the WAV file has no fmt chunk");
  if (!have_data) throw WavError("the WAV file has no data chunk");
  const bool pcm16 = format == kFormatPcm && bits == 16;
  const bool float32 = format == kFormatFloat && bits == 32;
  if (!pcm16 && !float32)
    throw WavError("the WAV file holds format " + std::to_string(format) + " with " + std::to_string(bits) + " bits per sample; " + kSupported);
  if (channels != 1 && channels != 2) throw WavError("the WAV file has " + std::to_string(channels) + " channels; " + kSupported);
  if (rate < 8000 || rate > 192000) throw WavError("the WAV file's sample rate is " + std::to_string(rate) + " Hz; " + kSupported);
  const std::size_t bytes_per_sample = bits / 8;
  if (block != channels * bytes_per_sample) throw WavError("the WAV file's block align " + std::to_string(block) + " does not match its channels and bits");
  const std::size_t frames = data.size() / block;
  if (frames == 0) throw WavError("the WAV file has no samples");
  if (frames > max_frames)
    throw WavError("the WAV file has " + std::to_string(frames) + " frames per channel; the limit is " + std::to_string(max_frames));
  WavFile f;
  f.format = pcm16 ? WavSampleFormat::Pcm16 : WavSampleFormat::Float32;
  f.audio.sample_rate_hz = static_cast<int>(rate);
  f.audio.channels.assign(channels, std::vector<float>(frames));
  for (std::size_t i = 0; i < frames; ++i)
    for (std::size_t c = 0; c < channels; ++c) {
      const std::size_t at = i * block + c * bytes_per_sample;
      if (pcm16) {
        f.audio.channels[c][i] = static_cast<float>(static_cast<std::int16_t>(le(data, at, 2))) / 32768.0f;
      } else {
        const std::uint32_t raw = le(data, at, 4);
        float v = 0.0f;
        std::memcpy(&v, &raw, sizeof v);
        if (!std::isfinite(v)) throw WavError("the WAV file holds a sample that is not a finite number (frame " + std::to_string(i) + ")");
        f.audio.channels[c][i] = v;
      }
    }
  return f;
}

std::string write_wav(const Audio& audio, WavSampleFormat format) {
  const std::size_t channels = audio.channels.size();
  const std::size_t frames = audio.frames();
  const std::size_t bytes_per_sample = format == WavSampleFormat::Pcm16 ? 2 : 4;
  const std::size_t data_bytes = frames * channels * bytes_per_sample;
  std::string out;
  out.reserve(44 + data_bytes);
  out += "RIFF";
  put(out, static_cast<std::uint32_t>(36 + data_bytes), 4);
  out += "WAVEfmt ";
  put(out, 16, 4);
  put(out, format == WavSampleFormat::Pcm16 ? kFormatPcm : kFormatFloat, 2);
  put(out, static_cast<std::uint32_t>(channels), 2);
  put(out, static_cast<std::uint32_t>(audio.sample_rate_hz), 4);
  put(out, static_cast<std::uint32_t>(audio.sample_rate_hz * channels * bytes_per_sample), 4);
  put(out, static_cast<std::uint32_t>(channels * bytes_per_sample), 2);
  put(out, static_cast<std::uint32_t>(8 * bytes_per_sample), 2);
  out += "data";
  put(out, static_cast<std::uint32_t>(data_bytes), 4);
  for (std::size_t i = 0; i < frames; ++i)
    for (std::size_t c = 0; c < channels; ++c) {
      const float v = audio.channels[c][i];
      if (format == WavSampleFormat::Pcm16) {
        const long s = std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f);
        put(out, static_cast<std::uint32_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(s))), 2);
      } else {
        std::uint32_t raw = 0;
        std::memcpy(&raw, &v, sizeof v);
        put(out, raw, 4);
      }
    }
  return out;
}

}  // namespace veritas::sim
