#include "veritas/sim/hearing_filter.hpp"

#include "veritas/sim/audibility.hpp"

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

double recruited_attenuation_db(double hearing_level_db, double frequency_hz, double level_db_spl, double uncomfortable_level_db_hl) {
  if (hearing_level_db <= 0.0 || hearing_level_db >= uncomfortable_level_db_hl) return hearing_level_db;
  const double above_threshold_db = level_db_spl - (free_field_threshold_db_spl(frequency_hz) + hearing_level_db);
  const double share = 1.0 - above_threshold_db / (uncomfortable_level_db_hl - hearing_level_db);
  return hearing_level_db * std::clamp(share, 0.0, 1.0);
}

namespace {

/// The gain of each bin of a real DFT of `size` points at `rate_hz`: 10^(-HL/20) (the hearing
/// level is a loss of level, so of amplitude by that many dB).
std::vector<float> bin_gains(const std::map<int, double>& audiogram, int size, int rate_hz) {
  std::vector<float> gains(static_cast<std::size_t>(size / 2 + 1), 1.0f);
  if (audiogram.empty()) return gains;
  // Exact at every bin up to 250 Hz (where a bin is a large share of the frequency), then every
  // 16th bin with linear interpolation between: the gain is smooth there, and exp per bin of a
  // 10 s sound would cost more than the transforms.
  const double bin_hz = static_cast<double>(rate_hz) / size;
  const auto exact = [&](std::size_t k) {
    const double f = std::max(1.0, static_cast<double>(k) * bin_hz);
    return static_cast<float>(std::exp(-hearing_level_db(audiogram, f) * (std::log(10.0) / 20.0)));
  };
  const std::size_t dense = std::min(gains.size(), static_cast<std::size_t>(250.0 / bin_hz) + 1);
  for (std::size_t k = 0; k < dense; ++k) gains[k] = exact(k);
  constexpr std::size_t kStep = 16;
  for (std::size_t k = dense; k < gains.size(); k += kStep) {
    const std::size_t end = std::min(gains.size() - 1, k + kStep);
    const float g0 = exact(k), g1 = exact(end);
    for (std::size_t j = k; j < end; ++j) gains[j] = g0 + (g1 - g0) * static_cast<float>(j - k) / static_cast<float>(end - k);
    gains[end] = g1;
  }
  return gains;
}

/// With recruitment: each bin's gain from the level (dB SPL) of the sound in the third octave
/// centred on it, from the spectrum's power (Parseval: the mean power over the sound's frames is
/// sum_k w_k |X_k|^2 / (N frames), w_k = 2 for the bins that stand for two, 1 for DC and Nyquist);
/// a full-scale sine (mean power 1/2) is options.full_scale_db_spl.
std::vector<float> recruited_gains(const cv::Mat& spectrum, const std::map<int, double>& audiogram, int size, int rate_hz,
                                   std::size_t frames, const HearingFilterOptions& options) {
  const float* s = spectrum.ptr<float>(0);
  const std::size_t bins = static_cast<std::size_t>(size / 2 + 1);
  std::vector<double> cumulative(bins + 1, 0.0);  // cumulative[k]: power of bins 0..k-1
  for (std::size_t k = 0; k < bins; ++k) {
    double power = 0.0;
    if (k == 0) power = double(s[0]) * s[0];
    else if (2 * k == static_cast<std::size_t>(size)) power = double(s[size - 1]) * s[size - 1];
    else power = 2.0 * (double(s[2 * k - 1]) * s[2 * k - 1] + double(s[2 * k]) * s[2 * k]);
    cumulative[k + 1] = cumulative[k] + power;
  }
  const double norm = static_cast<double>(size) * static_cast<double>(frames);
  const double bin_hz = static_cast<double>(rate_hz) / size;
  const double sixth_octave = std::pow(2.0, 1.0 / 6.0);
  std::vector<float> gains(bins, 1.0f);
  for (std::size_t k = 0; k < bins; ++k) {
    const std::size_t from = std::min(k, static_cast<std::size_t>(std::ceil(static_cast<double>(k) / sixth_octave)));
    const std::size_t to = std::clamp(static_cast<std::size_t>(std::floor(static_cast<double>(k) * sixth_octave)), k, bins - 1);
    const double band_power = (cumulative[to + 1] - cumulative[from]) / norm;
    const double level_db_spl = options.full_scale_db_spl + 10.0 * std::log10(std::max(2.0 * band_power, 1e-30));
    const double f = std::max(1.0, static_cast<double>(k) * bin_hz);
    const double attenuation = recruited_attenuation_db(hearing_level_db(audiogram, f), f, level_db_spl, options.uncomfortable_level_db_hl);
    gains[k] = static_cast<float>(std::pow(10.0, -attenuation / 20.0));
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

Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing) { return filter_hearing(input, hearing, HearingFilterOptions{}); }

Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing, const HearingFilterOptions& options) {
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
  const cv::Mat left = hearing.left_db_hl.empty() ? cv::Mat() : spectrum_of(input.channels.front());
  const cv::Mat right = hearing.right_db_hl.empty() ? cv::Mat()
                        : input.channels.size() == 2 || left.empty() ? spectrum_of(input.channels.back())
                                                                     : left;
  // An ear with no audiogram hears the input as it is; a mono sound heard by two equal ears needs
  // one inverse transform, not two.
  const auto heard = [&](const cv::Mat& spectrum, const std::map<int, double>& audiogram, std::size_t channel) {
    if (audiogram.empty()) return input.channels[channel];
    return apply_gains(spectrum,
                       options.loudness_recruitment ? recruited_gains(spectrum, audiogram, size, input.sample_rate_hz, frames, options)
                                                    : bin_gains(audiogram, size, input.sample_rate_hz),
                       frames);
  };
  out.channels.push_back(heard(left, hearing.left_db_hl, 0));
  if (input.channels.size() == 1 && hearing.right_db_hl == hearing.left_db_hl) out.channels.push_back(out.channels.front());
  else out.channels.push_back(heard(right, hearing.right_db_hl, input.channels.size() - 1));
  return out;
}

}  // namespace veritas::sim
