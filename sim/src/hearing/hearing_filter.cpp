#include "veritas/sim/hearing_filter.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {

double hearing_level_db(const std::map<int, double>& audiogram, double frequency_hz) {
  if (audiogram.empty()) return 0.0;
  if (frequency_hz <= audiogram.begin()->first) return audiogram.begin()->second;
  if (frequency_hz >= audiogram.rbegin()->first) return audiogram.rbegin()->second;
  const auto upper = audiogram.upper_bound(static_cast<int>(std::floor(frequency_hz)));
  const auto lower = std::prev(upper);
  if (lower->first == frequency_hz) return lower->second;
  const double t = std::log2(frequency_hz / lower->first) / std::log2(static_cast<double>(upper->first) / lower->first);
  return lower->second + t * (upper->second - lower->second);
}

namespace {

/// The gain of each bin of a real DFT of `size` points at `rate_hz`: 10^(-HL/20) (the hearing
/// level is a loss of level, so of amplitude by that many dB).
std::vector<float> bin_gains(const std::map<int, double>& audiogram, int size, int rate_hz) {
  std::vector<float> gains(static_cast<std::size_t>(size / 2 + 1), 1.0f);
  if (audiogram.empty()) return gains;
  // The level is piecewise linear in log2 f: walk the bins and the segments together.
  const double bin_hz = static_cast<double>(rate_hz) / size;
  for (std::size_t k = 0; k < gains.size(); ++k) {
    const double f = std::max(1.0, static_cast<double>(k) * bin_hz);
    gains[k] = static_cast<float>(std::exp(-hearing_level_db(audiogram, f) * (std::log(10.0) / 20.0)));
  }
  return gains;
}

/// CCS-packed spectrum of a real row (OpenCV's layout: Re0, Re1, Im1, ..., Re(N/2) for even N)
/// times real gains per bin, then back to samples.
std::vector<float> apply_gains(const cv::Mat& spectrum, const std::vector<float>& gains, std::size_t frames) {
  cv::Mat shaped = spectrum.clone();
  float* s = shaped.ptr<float>(0);
  const int n = shaped.cols;
  s[0] *= gains[0];
  for (int k = 1; 2 * k < n; ++k) {
    s[2 * k - 1] *= gains[static_cast<std::size_t>(k)];
    s[2 * k] *= gains[static_cast<std::size_t>(k)];
  }
  if (n % 2 == 0) s[n - 1] *= gains[static_cast<std::size_t>(n / 2)];
  cv::Mat samples;
  cv::dft(shaped, samples, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  const float* out = samples.ptr<float>(0);
  return {out, out + frames};
}

}  // namespace

Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing) {
  if (input.channels.empty() || input.channels.size() > 2)
    throw std::invalid_argument("the hearing filter takes a mono or stereo sound, got " + std::to_string(input.channels.size()) + " channels");
  if (input.sample_rate_hz <= 0) throw std::invalid_argument("the sample rate must be > 0 Hz");
  const std::size_t frames = input.frames();
  for (const auto& c : input.channels)
    if (c.size() != frames) throw std::invalid_argument("the channels of a sound must have the same length");
  Audio out;
  out.sample_rate_hz = input.sample_rate_hz;
  if (frames == 0) {
    out.channels.assign(2, {});
    return out;
  }
  // Zero padding of 0.1 s (at least 4096 samples) keeps the impulse response's tails, a few
  // milliseconds for audiograms that change by tens of dB per octave, from wrapping around.
  const std::size_t pad = std::max<std::size_t>(4096, static_cast<std::size_t>(input.sample_rate_hz / 10));
  const int size = cv::getOptimalDFTSize(static_cast<int>(frames + pad));
  const auto spectrum_of = [&](const std::vector<float>& samples) {
    cv::Mat row = cv::Mat::zeros(1, size, CV_32F);
    std::copy(samples.begin(), samples.end(), row.ptr<float>(0));
    cv::Mat spectrum;
    cv::dft(row, spectrum);
    return spectrum;
  };
  const cv::Mat left = spectrum_of(input.channels.front());
  const cv::Mat right = input.channels.size() == 2 ? spectrum_of(input.channels.back()) : left;
  out.channels.push_back(apply_gains(left, bin_gains(hearing.left_db_hl, size, input.sample_rate_hz), frames));
  out.channels.push_back(apply_gains(right, bin_gains(hearing.right_db_hl, size, input.sample_rate_hz), frames));
  return out;
}

}  // namespace veritas::sim
