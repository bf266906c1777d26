// The sense filters through the real server (CONTRACT §2): a PNG in, the filtered PNG out; a WAV
// in, a WAV with one channel per ear out; and the bad inputs, each with its status and pointer.
#include "server_fixture.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <vector>

using namespace veritas::itest;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Red on the left half, green on the right, a white bar across the middle.
std::string red_green_png(int width = 96, int height = 64) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(0, 0, 220));
  image(cv::Rect(width / 2, 0, width - width / 2, height)).setTo(cv::Scalar(0, 180, 40));
  image(cv::Rect(0, height / 2 - 2, width, 4)).setTo(cv::Scalar(255, 255, 255));
  std::vector<uchar> png;
  EXPECT_TRUE(cv::imencode(".png", image, png));
  return {png.begin(), png.end()};
}

cv::Mat decode(const std::string& bytes) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), cv::IMREAD_COLOR);
}

void put(std::string& out, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint32_t get(const std::string& b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

/// A canonical 16-bit PCM mono WAV of a sine.
std::string sine_wav(double frequency_hz, double seconds = 0.5, int rate = 44100, int bits = 16) {
  const auto frames = static_cast<std::uint32_t>(seconds * rate);
  const std::uint32_t bytes = static_cast<std::uint32_t>(bits / 8);
  std::string w = "RIFF";
  put(w, 36 + frames * bytes, 4);
  w += "WAVEfmt ";
  put(w, 16, 4);
  put(w, 1, 2);
  put(w, 1, 2);
  put(w, static_cast<std::uint32_t>(rate), 4);
  put(w, static_cast<std::uint32_t>(rate) * bytes, 4);
  put(w, bytes, 2);
  put(w, static_cast<std::uint32_t>(bits), 2);
  w += "data";
  put(w, frames * bytes, 4);
  for (std::uint32_t i = 0; i < frames; ++i) {
    const double v = 0.5 * std::sin(2.0 * kPi * frequency_hz * i / rate);
    put(w, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(v * 32767.0 * (bits == 24 ? 256 : 1)))), static_cast<int>(bytes));
  }
  return w;
}

/// RMS of one channel of the middle half of a canonical 16-bit PCM WAV.
double middle_rms(const std::string& wav, int channel) {
  const std::uint32_t channels = get(wav, 22, 2);
  const std::size_t frames = (wav.size() - 44) / (2 * channels);
  double sum = 0.0;
  for (std::size_t i = frames / 4; i < 3 * frames / 4; ++i) {
    const double v = static_cast<std::int16_t>(get(wav, 44 + 2 * (i * channels + static_cast<std::size_t>(channel)), 2)) / 32768.0;
    sum += v * v;
  }
  return std::sqrt(sum / static_cast<double>(frames / 2));
}

bool has_pointer(const json& problem, const std::string& pointer) {
  for (const json& e : problem.value("errors", json::array()))
    if (e.value("pointer", "") == pointer) return true;
  return false;
}

class ServerSenses : public ::testing::Test {
 protected:
  void SetUp() override { server.start(); }
  ServerProcess server{ServerConfig{1, 1.0, {"--max-body-bytes", "1048576"}}};
};

}  // namespace

TEST_F(ServerSenses, APngComesBackFilteredAndAProtanopeSeesTheRedGreenPairDifferently) {
  HttpClient c = server.client();
  const std::string png = red_green_png();
  const HttpReply r = c.request("POST", "/api/v1/vision/filter?profile=protanopia", png, {}, "image/png");
  ASSERT_EQ(r.status, 200u) << r.body.substr(0, 400);
  EXPECT_EQ(r.header("content-type"), "image/png");
  const cv::Mat in = decode(png), out = decode(r.body);
  ASSERT_EQ(out.size(), in.size());
  EXPECT_GT(cv::norm(in, out, cv::NORM_INF), 40.0);
  EXPECT_LT(cv::norm(out.at<cv::Vec3b>(32, 90), out.at<cv::Vec3b>(10, 5)), cv::norm(in.at<cv::Vec3b>(32, 90), in.at<cv::Vec3b>(10, 5)));
  // The white bar stays white.
  EXPECT_LE(cv::norm(out.at<cv::Vec3b>(32, 48), cv::Vec3b(255, 255, 255), cv::NORM_INF), 2.0);
  // The profile as the user model's vision object in the header, with the view's field of view.
  const json glaucoma = {{"impairments", {{{"type", "glaucoma"}, {"remaining_field_deg", 10}}}}};
  const HttpReply g = c.request("POST", "/api/v1/vision/filter?fov_deg=90", png, {{"X-Vision-Profile", glaucoma.dump()}}, "image/png");
  ASSERT_EQ(g.status, 200u) << g.body.substr(0, 400);
  const cv::Mat field = decode(g.body);
  EXPECT_EQ(field.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));            // the periphery is lost
  EXPECT_EQ(field.at<cv::Vec3b>(32, 48), in.at<cv::Vec3b>(32, 48));    // the centre kept
  // A JPEG body is accepted too; a preset without vision impairments changes nothing.
  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", in, jpeg));
  const HttpReply j = c.request("POST", "/api/v1/vision/filter?profile=preset:fully-capable", std::string(jpeg.begin(), jpeg.end()), {}, "image/jpeg");
  ASSERT_EQ(j.status, 200u) << j.body.substr(0, 400);
  EXPECT_EQ(decode(j.body).size(), in.size());
}

TEST_F(ServerSenses, TheVisionFilterRefusesBadInputsWithTheirStatusAndPointer) {
  HttpClient c = server.client();
  const std::string png = red_green_png();
  const auto header = [](const json& vision) { return std::map<std::string, std::string>{{"X-Vision-Profile", vision.dump()}}; };
  // Not an image.
  HttpReply r = c.request("POST", "/api/v1/vision/filter?profile=protanopia", "this is not an image", {}, "image/png");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json");
  r = c.request("POST", "/api/v1/vision/filter?profile=protanopia", png, {}, "text/plain");
  EXPECT_EQ(r.status, 415u) << r.body;
  EXPECT_TRUE(has_pointer(r.json(), "/headers/Content-Type")) << r.body;
  // An unknown impairment type, with the valid ones.
  r = c.request("POST", "/api/v1/vision/filter", png, header({{"impairments", {{{"type", "achromatopsia"}}}}}), "image/png");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_TRUE(has_pointer(r.json(), "/headers/X-Vision-Profile/impairments/0/type")) << r.body;
  EXPECT_NE(r.body.find("protanopia"), std::string::npos);
  // A severity outside [0, 1].
  r = c.request("POST", "/api/v1/vision/filter", png, header({{"impairments", {{{"type", "protanopia"}, {"severity", 1.5}}}}}), "image/png");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_TRUE(has_pointer(r.json(), "/headers/X-Vision-Profile/impairments/0/severity")) << r.body;
  // Glaucoma without its field.
  r = c.request("POST", "/api/v1/vision/filter", png, header({{"impairments", {{{"type", "glaucoma"}}}}}), "image/png");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_TRUE(has_pointer(r.json(), "/headers/X-Vision-Profile/impairments/0/remaining_field_deg")) << r.body;
  // Profiles and queries.
  r = c.request("POST", "/api/v1/vision/filter?profile=astronaut", png, {}, "image/png");
  EXPECT_EQ(r.status, 422u);
  EXPECT_TRUE(has_pointer(r.json(), "/query/profile")) << r.body;
  EXPECT_NE(r.body.find("protanopia"), std::string::npos);
  r = c.request("POST", "/api/v1/vision/filter", png, {}, "image/png");
  EXPECT_EQ(r.status, 422u);
  EXPECT_TRUE(has_pointer(r.json(), "/query/profile")) << r.body;
  r = c.request("POST", "/api/v1/vision/filter?profile=protanopia&fov_deg=200", png, {}, "image/png");
  EXPECT_EQ(r.status, 422u);
  EXPECT_TRUE(has_pointer(r.json(), "/query/fov_deg")) << r.body;
  r = c.request("POST", "/api/v1/vision/filter", png, {{"X-Vision-Profile", "{not json"}}, "image/png");
  EXPECT_EQ(r.status, 400u) << r.body;
  // Too large: a body over the server's limit, and a small PNG that claims a huge image.
  r = c.request("POST", "/api/v1/vision/filter?profile=protanopia", png + std::string(1100000, '\0'), {}, "image/png");
  EXPECT_EQ(r.status, 413u) << r.body.substr(0, 300);
  std::string bomb = png;
  for (const std::size_t at : {16u, 20u}) bomb.replace(at, 4, std::string("\x00\x01\x86\xA0", 4));  // 100000 px a side
  r = c.request("POST", "/api/v1/vision/filter?profile=protanopia", bomb, {}, "image/png");
  EXPECT_EQ(r.status, 413u) << r.body.substr(0, 300);
  // Without a key.
  HttpClient anonymous = server.client("");
  EXPECT_EQ(anonymous.request("POST", "/api/v1/vision/filter?profile=protanopia", png, {}, "image/png").status, 401u);
  EXPECT_EQ(server.client().get("/healthz").status, 200u);
}

TEST_F(ServerSenses, AMonoWavComesBackWithOneChannelPerEarAttenuatedByTheAudiogram) {
  HttpClient c = server.client();
  const std::string wav = sine_wav(1000.0);
  const HttpReply r = c.request("POST", "/api/v1/hearing/filter?profile=presbycusis-moderate", wav, {}, "audio/wav");
  ASSERT_EQ(r.status, 200u) << r.body.substr(0, 400);
  EXPECT_EQ(r.header("content-type"), "audio/wav");
  ASSERT_GE(r.body.size(), 44u);
  EXPECT_EQ(r.body.substr(0, 4), "RIFF");
  EXPECT_EQ(get(r.body, 22, 2), 2u);      // one channel per ear
  EXPECT_EQ(get(r.body, 24, 4), 44100u);  // the input's rate
  const double in = middle_rms(wav, 0);
  // ISO 7029, men aged 80, 1 kHz: 0.004 * 62^2 = 15.4 dB HL in both ears.
  EXPECT_NEAR(20.0 * std::log10(middle_rms(r.body, 0) / in), -15.4, 1.0);
  EXPECT_NEAR(20.0 * std::log10(middle_rms(r.body, 1) / in), -15.4, 1.0);
  // The user model's hearing object in the header: one ear only.
  const json hearing = {{"audiogram_db_hl", {{"left", {{"1000", 40}}}}}};
  const HttpReply h = c.request("POST", "/api/v1/hearing/filter", wav, {{"X-Hearing-Profile", hearing.dump()}}, "audio/wav");
  ASSERT_EQ(h.status, 200u) << h.body.substr(0, 400);
  EXPECT_NEAR(20.0 * std::log10(middle_rms(h.body, 0) / in), -40.0, 1.0);
  EXPECT_NEAR(20.0 * std::log10(middle_rms(h.body, 1) / in), 0.0, 0.2);
}

TEST_F(ServerSenses, TheHearingFilterRefusesBadInputsWithTheirStatusAndPointer) {
  HttpClient c = server.client();
  HttpReply r = c.request("POST", "/api/v1/hearing/filter?profile=otitis", "not a wav at all", {}, "audio/wav");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_NE(r.body.find("not a WAV file"), std::string::npos) << r.body;
  r = c.request("POST", "/api/v1/hearing/filter?profile=otitis", sine_wav(1000.0, 0.1, 44100, 24), {}, "audio/wav");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_NE(r.body.find("16-bit PCM or 32-bit float"), std::string::npos) << r.body;
  r = c.request("POST", "/api/v1/hearing/filter?profile=otitis", sine_wav(1000.0, 0.1), {}, "image/png");
  EXPECT_EQ(r.status, 415u) << r.body;
  const json bad = {{"audiogram_db_hl", {{"left", {{"1000", 150}}}}}};
  r = c.request("POST", "/api/v1/hearing/filter", sine_wav(1000.0, 0.1), {{"X-Hearing-Profile", bad.dump()}}, "audio/wav");
  EXPECT_EQ(r.status, 422u) << r.body;
  EXPECT_TRUE(has_pointer(r.json(), "/headers/X-Hearing-Profile/audiogram_db_hl/left/1000")) << r.body;
  r = c.request("POST", "/api/v1/hearing/filter?profile=elderly", sine_wav(1000.0, 13.0), {}, "audio/wav");  // 1.1 MB
  EXPECT_EQ(r.status, 413u) << r.body.substr(0, 300);
}

TEST_F(ServerSenses, AJobWithVisionStoresStreamsAndServesEachEyesFilteredFrames) {
  HttpClient c = server.client();
  json spec = small_example("workplace-drawer-above", 1);
  spec["user_models"] = json::array({"preset:fully-capable", "preset:protanopia"});
  spec["params"]["vision"] = {{"frames_every_s", 1.0}, {"width", 80}, {"height", 60}, {"eyes", "both"}};
  const HttpReply submitted = c.post("/api/v1/jobs", spec.dump());
  ASSERT_EQ(submitted.status, 202u) << submitted.body;
  const std::string id = submitted.json().at("id");
  StreamClient stream(server.port(), id, ServerProcess::kAliceKey);
  const std::vector<json> messages = stream.read_all();
  EXPECT_EQ(stream.first_not_type_first(), "") << "every stream message has \"type\" first (CONTRACT §3)";
  const json job = wait_for_job(c, id);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();

  std::map<int, std::vector<json>> streamed;  // by run
  for (const json& m : messages)
    if (m["type"] == "frame") streamed[m["run"].get<int>()].push_back(m);
  std::map<int, cv::Mat> first_left;
  const HttpReply runs = c.get("/api/v1/jobs/" + id + "/runs");
  ASSERT_EQ(runs.status, 200u) << runs.body;
  std::map<int, double> duration_s;
  for (const json& r : runs.json()) duration_s[r.at("run").get<int>()] = r.at("duration_s").get<double>();
  for (int run : {0, 1}) {
    SCOPED_TRACE(run);
    const HttpReply listed = c.get("/api/v1/jobs/" + id + "/runs/" + std::to_string(run) + "/frames");
    ASSERT_EQ(listed.status, 200u) << listed.body;
    const json frames = listed.json();
    // A frame per eye at t = 0, 1, 2, ... s, up to the run's end (about 4 s: the drawer's reach
    // and pull at level 2, whose settling moves the end by some milliseconds).
    ASSERT_GT(duration_s[run], 2.0);
    const int per_eye = static_cast<int>(std::floor(duration_s[run] + 1e-9)) + 1;
    ASSERT_EQ(frames.size(), 2u * static_cast<std::size_t>(per_eye)) << "run of " << duration_s[run] << " s: " << frames.dump();
    int left = 0, right = 0;
    for (const json& f : frames) {
      left += f["eye"] == "left";
      right += f["eye"] == "right";
      EXPECT_EQ(f["width"], 80);
      EXPECT_EQ(f["height"], 60);
      EXPECT_EQ(f["filtered"], true);
    }
    EXPECT_EQ(left, per_eye);
    EXPECT_EQ(right, per_eye);
    EXPECT_DOUBLE_EQ(frames.back()["t"].get<double>(), per_eye - 1.0);
    // Each went out on the stream as a frame message pointing at what the list serves.
    ASSERT_EQ(streamed[run].size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_TRUE(std::any_of(streamed[run].begin(), streamed[run].end(), [&](const json& m) { return m["frame_id"] == frames[i]["id"] && m["url"] == frames[i]["url"]; }))
          << frames[i].dump();
    }
    const HttpReply png = c.get(frames[0]["url"].get<std::string>());
    ASSERT_EQ(png.status, 200u);
    EXPECT_EQ(png.header("content-type"), "image/png");
    first_left[run] = decode(png.body);
    ASSERT_EQ(first_left[run].cols, 80);
    EXPECT_EQ(frames[0]["eye"], "left");
    EXPECT_EQ(frames[0]["t"], 0.0);
  }
  // The protanope saw the same view (same scene, same start) through other eyes.
  EXPECT_GT(cv::norm(first_left[0], first_left[1], cv::NORM_INF), 10.0);
  // A frame of another tenant's job is not found.
  HttpClient bob = server.client(ServerProcess::kBobKey);
  EXPECT_EQ(bob.get("/api/v1/frames/" + id + "-r0-f0").status, 404u);
}
