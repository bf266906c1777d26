// The Hearing Model (seed §3.5): a tone at each audiogram frequency loses its hearing level, the
// level in between is interpolated in log2 of the frequency, a mono sound comes back for both
// ears; WAV files in and out with clear errors; whether a chime is audible, ear by ear.
#include "veritas/sim/audibility.hpp"
#include "veritas/sim/hearing_filter.hpp"
#include "veritas/sim/wav_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace veritas::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

Audio sine(double frequency_hz, double seconds = 0.5, int rate_hz = 44100, double amplitude = 0.5) {
  Audio a;
  a.sample_rate_hz = rate_hz;
  a.channels.emplace_back(static_cast<std::size_t>(seconds * rate_hz));
  for (std::size_t i = 0; i < a.channels[0].size(); ++i)
    a.channels[0][i] = static_cast<float>(amplitude * std::sin(2.0 * kPi * frequency_hz * static_cast<double>(i) / rate_hz));
  return a;
}

/// RMS over the middle half (away from the ends, where a zero-phase filter's response is cut).
double middle_rms(const std::vector<float>& x) {
  double sum = 0.0;
  const std::size_t from = x.size() / 4, to = 3 * x.size() / 4;
  for (std::size_t i = from; i < to; ++i) sum += double(x[i]) * x[i];
  return std::sqrt(sum / static_cast<double>(to - from));
}

double gain_db(const std::vector<float>& out, const std::vector<float>& in) { return 20.0 * std::log10(middle_rms(out) / middle_rms(in)); }

HearingCapabilities sloping_loss() {
  HearingCapabilities h;
  h.left_db_hl = {{125, 5}, {250, 10}, {500, 15}, {750, 18}, {1000, 20}, {1500, 25}, {2000, 30}, {3000, 40}, {4000, 55}, {6000, 60}, {8000, 70}};
  h.right_db_hl = {{125, 40}, {250, 35}, {500, 30}, {750, 25}, {1000, 20}, {1500, 15}, {2000, 10}, {3000, 8}, {4000, 5}, {6000, 0}, {8000, 0}};
  return h;
}

}  // namespace

TEST(HearingFilter, ASineAtEachAudiogramFrequencyLosesItsHearingLevelWithinOneDecibel) {
  const HearingCapabilities h = sloping_loss();
  for (const int hz : audiogram_frequencies_hz()) {
    const Audio in = sine(hz);
    const Audio out = filter_hearing(in, h);
    ASSERT_EQ(out.channels.size(), 2u);  // mono in: one channel per ear
    EXPECT_NEAR(gain_db(out.channels[0], in.channels[0]), -h.left_db_hl.at(hz), 1.0) << hz << " Hz, left";
    EXPECT_NEAR(gain_db(out.channels[1], in.channels[0]), -h.right_db_hl.at(hz), 1.0) << hz << " Hz, right";
  }
}

TEST(HearingFilter, BetweenAudiogramFrequenciesTheLevelIsLinearInLog2OfTheFrequencyAndFlatBeyond) {
  const std::map<int, double> a = {{500, 10}, {1000, 30}, {4000, 60}};
  EXPECT_NEAR(hearing_level_db(a, std::sqrt(500.0 * 1000.0)), 20.0, 1e-9);  // half an octave up
  EXPECT_NEAR(hearing_level_db(a, 2000.0), 45.0, 1e-9);
  EXPECT_EQ(hearing_level_db(a, 60.0), 10.0);
  EXPECT_EQ(hearing_level_db(a, 12000.0), 60.0);
  EXPECT_EQ(hearing_level_db({}, 1000.0), 0.0);
  // And the filter follows it between the listed frequencies.
  HearingCapabilities h;
  h.left_db_hl = a;
  const Audio in = sine(2000.0);
  EXPECT_NEAR(gain_db(filter_hearing(in, h).channels[0], in.channels[0]), -45.0, 1.0);
  EXPECT_NEAR(gain_db(filter_hearing(in, h).channels[1], in.channels[0]), 0.0, 0.1);  // the right ear hears normally
}

TEST(HearingFilter, AStereoSoundIsHeardChannelByChannelAndNormalHearingChangesNothing) {
  Audio stereo = sine(1000.0, 0.25);
  stereo.channels.push_back(sine(4000.0, 0.25).channels[0]);
  const Audio out = filter_hearing(stereo, sloping_loss());
  EXPECT_NEAR(gain_db(out.channels[0], stereo.channels[0]), -20.0, 1.0);
  EXPECT_NEAR(gain_db(out.channels[1], stereo.channels[1]), -5.0, 1.0);
  const Audio same = filter_hearing(stereo, HearingCapabilities{});
  for (std::size_t i = 0; i < stereo.frames(); i += 97) EXPECT_NEAR(same.channels[1][i], stereo.channels[1][i], 1e-4);
  Audio three = stereo;
  three.channels.push_back(stereo.channels[0]);
  EXPECT_THROW(filter_hearing(three, HearingCapabilities{}), std::invalid_argument);
}

TEST(HearingFilter, WithRecruitmentALoudToneLosesLessThanAQuietOne) {
  HearingCapabilities h;
  h.left_db_hl = {{1000, 50}};
  h.right_db_hl = {{1000, 50}};
  HearingFilterOptions recruit;
  recruit.loudness_recruitment = true;  // a full-scale sine is 100 dB SPL, UCL 100 dB HL (the defaults)
  const Audio loud = sine(1000.0, 0.5, 44100, 0.5);     // 94.0 dB SPL
  const Audio quiet = sine(1000.0, 0.5, 44100, 0.005);  // 54.0 dB SPL, 1.6 dB above the ear's 52.4 dB SPL threshold
  const double loud_db = gain_db(filter_hearing(loud, h, recruit).channels[0], loud.channels[0]);
  const double quiet_db = gain_db(filter_hearing(quiet, h, recruit).channels[0], quiet.channels[0]);
  EXPECT_GT(loud_db, quiet_db + 30.0);
  EXPECT_NEAR(loud_db, -recruited_attenuation_db(50.0, 1000.0, 94.0), 1.0);   // -8.4 dB
  EXPECT_NEAR(quiet_db, -recruited_attenuation_db(50.0, 1000.0, 54.0), 1.0);  // -48.4 dB
  // The level comes from the calibration: the same samples called 40 dB quieter lose nearly all 50 dB.
  recruit.full_scale_db_spl = 60.0;
  EXPECT_NEAR(gain_db(filter_hearing(loud, h, recruit).channels[0], loud.channels[0]), -48.4, 1.0);
}

TEST(HearingFilter, WithoutRecruitmentTheFilterIsExactlyAsBefore) {
  const HearingCapabilities h = sloping_loss();
  for (double amplitude : {0.5, 0.005}) {
    const Audio in = sine(1500.0, 0.25, 44100, amplitude);
    const Audio plain = filter_hearing(in, h);
    const Audio off = filter_hearing(in, h, HearingFilterOptions{});
    EXPECT_EQ(plain.channels, off.channels);
    EXPECT_NEAR(gain_db(off.channels[0], in.channels[0]), -25.0, 1.0);  // whatever the level
  }
  // Recruitment leaves a normal ear alone.
  HearingFilterOptions recruit;
  recruit.loudness_recruitment = true;
  const Audio in = sine(1000.0, 0.25);
  EXPECT_EQ(filter_hearing(in, HearingCapabilities{}, recruit).channels[0], in.channels[0]);
}

TEST(HearingFilter, RecruitedAttenuationRunsFromTheHearingLevelAtThresholdToNothingAtTheUncomfortableLevel) {
  // 1 kHz: normal threshold 2.4 dB SPL (ISO 389-7); 40 dB HL: threshold 42.4, UCL 102.4 dB SPL.
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(40.0, 1000.0, 42.4), 40.0);
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(40.0, 1000.0, 20.0), 40.0);  // below threshold: the whole loss
  EXPECT_NEAR(recruited_attenuation_db(40.0, 1000.0, 72.4), 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(40.0, 1000.0, 102.4), 0.0);
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(40.0, 1000.0, 120.0), 0.0);
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(0.0, 1000.0, 60.0), 0.0);
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(-5.0, 1000.0, 60.0), -5.0);  // better than normal: as without recruitment
  EXPECT_DOUBLE_EQ(recruited_attenuation_db(110.0, 1000.0, 120.0), 110.0);  // beyond the UCL: no range to recruit in
}

TEST(WavFile, SixteenBitAndFloatFilesRoundTrip) {
  Audio stereo = sine(440.0, 0.05, 22050);
  stereo.channels.push_back(sine(880.0, 0.05, 22050, 0.25).channels[0]);
  const WavFile f = read_wav(write_wav(stereo, WavSampleFormat::Float32));
  EXPECT_EQ(f.format, WavSampleFormat::Float32);
  EXPECT_EQ(f.audio.sample_rate_hz, 22050);
  EXPECT_EQ(f.audio.channels, stereo.channels);
  const WavFile p = read_wav(write_wav(stereo, WavSampleFormat::Pcm16));
  EXPECT_EQ(p.format, WavSampleFormat::Pcm16);
  ASSERT_EQ(p.audio.channels.size(), 2u);
  for (std::size_t i = 0; i < stereo.frames(); ++i) EXPECT_NEAR(p.audio.channels[1][i], stereo.channels[1][i], 1.0 / 16384);
}

TEST(WavFile, BadFilesGiveClearErrors) {
  const auto error_of = [](const std::string& bytes) {
    try {
      read_wav(bytes);
    } catch (const WavError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string good = write_wav(sine(440.0, 0.01), WavSampleFormat::Pcm16);
  EXPECT_NE(error_of("hello there, not a wav").find("not a WAV file"), std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 36)).find("no data chunk"), std::string::npos);
  std::string bits24 = good;
  bits24[34] = 24;  // bits per sample
  EXPECT_NE(error_of(bits24).find("supported: 16-bit PCM or 32-bit float"), std::string::npos) << error_of(bits24);
  std::string six = good;
  six[22] = 6;  // channels
  EXPECT_NE(error_of(six).find("6 channels"), std::string::npos) << error_of(six);
  std::string slow = good;
  slow[24] = 100, slow[25] = 0, slow[26] = 0, slow[27] = 0;  // 100 Hz
  EXPECT_NE(error_of(slow).find("100 Hz"), std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 44)).find("no samples"), std::string::npos);
  EXPECT_THROW(read_wav(good, 10), WavError);  // over the frame limit
}

TEST(Audibility, AOneKilohertzChimeAtSixtyDecibelsIsHeardEarByEar) {
  const ToneAudibility normal = tone_audibility(HearingCapabilities{}, 1000.0, 60.0);
  EXPECT_TRUE(normal.left.audible && normal.right.audible);
  EXPECT_NEAR(normal.left.sensation_level_db, 60.0 - 2.4, 1e-9);  // ISO 389-7 at 1 kHz
  HearingCapabilities h;
  h.left_db_hl = {{500, 50}, {1000, 70}, {2000, 75}};  // severe loss on the left
  h.right_db_hl = {{1000, 30}};
  const ToneAudibility t = tone_audibility(h, 1000.0, 60.0);
  EXPECT_FALSE(t.left.audible);
  EXPECT_TRUE(t.right.audible);
  EXPECT_TRUE(t.either());
  EXPECT_LT(t.left.sensation_level_db, 0.0);
  EXPECT_FALSE(tone_audibility(h, 1000.0, 20.0).either());
}
