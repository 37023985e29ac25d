// `video` and `worst-frames`: the video plays (ffprobe: H.264 yuv420p, frame
// count, duration, audio as long as the video) and its frames are the renders
// (PSNR of the decoded panels against renders made here); bad options and
// inputs fail with the right exit code, a message naming the culprit and no
// output; the gallery shows the N largest per-frame errors.
#include "pipeline/reports/video_job.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/reports/worst_frames_job.h"
#include "pipeline/scoring/score_job.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "tests/pipeline/cli_run.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string Demo(const std::string& rel) { return std::string(AE_ASSET_DIR) + "/demo/" + rel; }
std::string Gt() { return Demo("gt/amara_descriptive.npy"); }
std::string Pred() { return Demo("predictions/delay_80ms/amara_descriptive.npy"); }
std::string Audio() { return Demo("audio/amara_descriptive.wav"); }

// stdout of a shell command; `code` receives its exit status.
std::string Run(const std::string& cmd, int* code = nullptr) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[1 << 16];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (code) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

Json Probe(const std::string& path) {
  int code = -1;
  const std::string text = Run(
      "ffprobe -v error -count_frames -show_streams -show_format -of json '" + path + "'", &code);
  EXPECT_EQ(code, 0) << text;
  return Json::parse(text);
}

const Json* Stream(const Json& probe, const std::string& type) {
  for (const Json& s : probe["streams"])
    if (s.value("codec_type", "") == type) return &s;
  return nullptr;
}

double Number(const Json& j, const char* key) { return std::stod(j.at(key).get<std::string>()); }

// Video frame `k` decoded to rgb24 by ffmpeg (selected by index, so no seek
// rounding is involved).
std::vector<uint8_t> DecodeFrame(const std::string& path, long k, int width, int height) {
  const std::string text = Run("ffmpeg -v error -i '" + path + "' -vf 'select=eq(n\\," +
                               std::to_string(k) + ")' -frames:v 1 -f rawvideo -pix_fmt rgb24 -");
  EXPECT_EQ(text.size(), static_cast<size_t>(width) * height * 3);
  return std::vector<uint8_t>(text.begin(), text.end());
}

// The render of frame `t` of `seq` as the video's panel should show it
// without overlay: 960x640, 1 spp, 2x2 box average, 8-bit sRGB.
std::vector<uint8_t> ExpectedPanel(const std::string& seq, long t, int* w, int* h) {
  const Avatar avatar = LoadAvatar(ResolveAvatar("amara"));
  const NpyArray a = ReadCoefficientSequence(seq);
  Decoder decoder(avatar);
  Frame frame;
  decoder.Decode(a.data.data() + t * a.cols(), a.cols(), &frame, seq, t);
  RenderOptions ro;
  ro.aovs = false;
  Renderer renderer(avatar, ro);
  Image img;
  renderer.Render(frame, &img);
  *w = img.width / 2;
  *h = img.height / 2;
  std::vector<uint8_t> out(static_cast<size_t>(*w) * *h * 3);
  for (int y = 0; y < *h; ++y)
    for (int x = 0; x < *w; ++x)
      for (int c = 0; c < 3; ++c) {
        float sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            sum += img.rgb[((static_cast<size_t>(2 * y + dy)) * img.width + 2 * x + dx) * 3 + c];
        out[(static_cast<size_t>(y) * *w + x) * 3 + c] = LinearToSrgb8(sum / 4);
      }
  return out;
}

double PanelPsnr(const std::vector<uint8_t>& frame, int frame_width, const VideoPanelRect& r,
                 const std::vector<uint8_t>& expected) {
  double se = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = frame[((static_cast<size_t>(r.y) + y) * frame_width + r.x + x) * 3 + c] -
                         expected[(static_cast<size_t>(y) * r.width + x) * 3 + c];
        se += d * d;
      }
  const double mse = se / (3.0 * r.width * r.height);
  return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

bool EmptyFolder(const std::string& dir) { return fs::is_empty(dir); }

TEST(VideoTest, PlaysAndShowsTheRenders) {
  const std::string dir = test::FreshTmpDir("video_plays");
  VideoJobOptions o;
  o.gt = Gt();
  o.preds = {Pred()};
  o.audio = Audio();
  o.frames = "0:100";
  o.overlay = false;
  o.threads = 2;
  o.out = dir + "/clip.mp4";
  const VideoJobResult r = RunVideoJob(o);

  // 100 input frames at 100 Hz -> 50 frames at 50 fps, 1 s.
  EXPECT_EQ(r.frames, 50);
  EXPECT_DOUBLE_EQ(r.duration, 1.0);
  EXPECT_EQ(r.width, 960);
  EXPECT_EQ(r.height, kVideoBandHeight + 320 + kVideoStripHeight);
  ASSERT_EQ(r.panels.size(), 2u);
  EXPECT_EQ(r.panels[0].x, 0);
  EXPECT_EQ(r.panels[1].x, 480);
  EXPECT_EQ(r.panels[0].y, kVideoBandHeight);
  EXPECT_EQ(r.panels[0].width, 480);
  EXPECT_EQ(r.panels[0].height, 320);
  ASSERT_EQ(r.labels.size(), 2u);
  EXPECT_EQ(r.labels[0], "GT");
  EXPECT_EQ(r.labels[1], "delay_80ms");  // the folder: the stem equals the GT's
  EXPECT_EQ(r.strip_region, "mouth");
  ASSERT_EQ(r.strip_rmse_px.size(), 1u);
  EXPECT_EQ(r.strip_rmse_px[0].size(), 100u);
  EXPECT_EQ(fs::directory_iterator(dir)->path().filename(), "clip.mp4");  // no temporary left

  const Json probe = Probe(o.out);
  const Json* v = Stream(probe, "video");
  const Json* a = Stream(probe, "audio");
  ASSERT_TRUE(v && a) << probe.dump();
  EXPECT_EQ(v->at("codec_name"), "h264");
  EXPECT_EQ(v->at("pix_fmt"), "yuv420p");
  EXPECT_EQ(v->at("width"), 960);
  EXPECT_EQ(v->at("height"), r.height);
  EXPECT_EQ(v->at("nb_frames"), "50");
  EXPECT_EQ(v->at("nb_read_frames"), "50");
  EXPECT_EQ(v->at("r_frame_rate"), "50/1");
  const double video_s = Number(*v, "duration"), audio_s = Number(*a, "duration");
  EXPECT_NEAR(video_s, 1.0, 1e-3);
  EXPECT_EQ(a->at("codec_name"), "aac");
  EXPECT_LE(std::abs(audio_s - video_s), 1.0 / 50) << audio_s << " vs " << video_s;
  EXPECT_NEAR(Number(probe["format"], "duration"), 1.0, 1.0 / 50);

  // Output frame 25 shows input frame round(25 * 100 / 50) = 50.
  const std::vector<uint8_t> frame = DecodeFrame(o.out, 25, r.width, r.height);
  ASSERT_FALSE(frame.empty());
  int w = 0, h = 0;
  const double gt_psnr = PanelPsnr(frame, r.width, r.panels[0], ExpectedPanel(Gt(), 50, &w, &h));
  const double pred_psnr =
      PanelPsnr(frame, r.width, r.panels[1], ExpectedPanel(Pred(), 50, &w, &h));
  EXPECT_GE(gt_psnr, 30.0);
  EXPECT_GE(pred_psnr, 30.0);
  // A neighbouring input frame fits worse than the right one: the mapping is
  // not off by a frame.
  const double other = PanelPsnr(frame, r.width, r.panels[1], ExpectedPanel(Pred(), 40, &w, &h));
  EXPECT_LT(other, pred_psnr);
  std::printf(
      "PSNR of frame 25 (input 50): GT panel %.2f dB, prediction panel %.2f dB; video "
      "%.3f s, audio %.3f s\n",
      gt_psnr, pred_psnr, video_s, audio_s);
}

// With the image detector the video draws the landmarks `score` measures:
// tracked the same way (from the previous frame, keyframes every 16 frames,
// a warm-up for a range that starts inside a track), so its per-frame mouth
// error is score's, value for value.
TEST(VideoTest, ImageDetectorStripIsScoresPerFrameError) {
  const std::string dir = test::FreshTmpDir("video_tracked");
  VideoJobOptions o;
  o.gt = Gt();
  o.preds = {Pred()};
  o.frames = "1003:1035";  // starts and ends inside tracks
  o.detector = "image";
  o.threads = 2;
  o.out = dir + "/clip.mp4";
  const VideoJobResult v = RunVideoJob(o);
  ASSERT_EQ(v.strip_region, "mouth");
  ASSERT_EQ(v.strip_rmse_px.size(), 1u);
  ASSERT_EQ(v.strip_rmse_px[0].size(), 32u);

  ScoreJobOptions so;
  so.avatar = "amara";
  so.gt = Gt();
  so.pred = Pred();
  so.frames = o.frames;
  so.detector = "image";
  so.use_cache = false;
  so.render.threads = 2;
  so.summary.bootstrap.resamples = 0;
  so.out = dir + "/results";
  const ScoreJobResult r = RunScoreJob(so);
  ASSERT_EQ(r.results.sequences.size(), 1u);
  const std::vector<FrameRecord>& frames = r.results.sequences[0].frames;
  ASSERT_EQ(frames.size(), 32u);
  int mouth = -1;
  for (size_t k = 0; k < r.results.settings.summary.regions.size(); ++k)
    if (r.results.settings.summary.regions[k] == "mouth") mouth = static_cast<int>(k);
  ASSERT_GE(mouth, 0);
  for (size_t t = 0; t < frames.size(); ++t) {
    const FrameRecord& f = frames[t];
    ASSERT_GT(f.count[mouth], 0);
    const float expected = static_cast<float>(std::sqrt(f.sq_px2[mouth] / f.count[mouth]));
    EXPECT_EQ(v.strip_rmse_px[0][t], expected) << "frame " << 1003 + t;
  }
  o.track_interval = 0;
  EXPECT_THROW(RunVideoJob(o), Error);

  // The gallery of tracked results draws its frames tracked too (a frame
  // inside a track is landmarked after its track's earlier frames).
  WorstFramesOptions w;
  w.results = dir + "/results/results.json";
  w.n = 2;
  w.out = dir + "/worst.png";
  const WorstFramesResult g = RunWorstFramesJob(w);
  ASSERT_EQ(g.frames.size(), 2u);
  for (const WorstFrame& f : g.frames) EXPECT_TRUE(f.frame >= 1003 && f.frame < 1035) << f.frame;
  EXPECT_TRUE(fs::exists(w.out));
}

TEST(VideoTest, CliWritesAVideoWithoutAudio) {
  const std::string dir = test::FreshTmpDir("video_cli");
  const std::string out = dir + "/sub/v.mp4";
  const test::CliRun r =
      test::RunCli("video --avatar amara --gt " + Gt() + " --pred " + Pred() + " --pred " + Gt() +
                   " --label delayed --label copy --frames 10:30 --fps-out 25 --threads 2 "
                   "--scale 0.25 --out " +
                   out);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json probe = Probe(out);
  const Json* v = Stream(probe, "video");
  ASSERT_TRUE(v);
  EXPECT_EQ(Stream(probe, "audio"), nullptr);
  // 20 input frames at 100 Hz -> 5 frames at 25 fps; 3 panels of 240x160.
  EXPECT_EQ(v->at("nb_read_frames"), "5");
  EXPECT_EQ(v->at("width"), 720);
  EXPECT_EQ(v->at("height"), kVideoBandHeight + 160 + kVideoStripHeight);
  EXPECT_NEAR(Number(*v, "duration"), 0.2, 1e-3);
}

TEST(VideoTest, BadOptionsAndInputsLeaveNothing) {
  const std::string dir = test::FreshTmpDir("video_errors");
  const std::string out = dir + "/v.mp4";
  const std::string base =
      "video --gt " + Gt() + " --pred " + Pred() + " --frames 0:4 --out " + out + " --threads 2";

  test::CliRun r = test::RunCli(base + " --fps-out 0");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--fps-out = 0"), std::string::npos) << r.err;
  r = test::RunCli(base + " --fps-out -5");
  EXPECT_EQ(r.code, 2) << r.err;
  r = test::RunCli(base + " --label a --label b");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--label"), std::string::npos) << r.err;
  r = test::RunCli(base + " --scale 0.1");
  EXPECT_EQ(r.code, 2) << r.err;
  r = test::RunCli("video --gt " + Gt() + " --pred " + Pred() + " --frames 5:2 --out " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--frames '5:2'"), std::string::npos) << r.err;

  const std::string missing = dir + "/no_such_audio.wav";
  r = test::RunCli(base + " --audio " + missing);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_EQ(test::CountLines(r.err), 1) << r.err;

  r = test::RunCli(base + " --ffmpeg " + dir + "/bin/ffmpeg");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find(dir + "/bin/ffmpeg: program not found"), std::string::npos) << r.err;

  // ffmpeg itself fails (the "audio" is not audio): its last line is quoted.
  r = test::RunCli(base + " --audio " + Gt());
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("ffmpeg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Invalid data"), std::string::npos) << r.err;

  // GT and prediction of different lengths.
  const NpyArray gt = ReadNpy(Gt());
  const std::string shorter = dir + "/shorter.npy";
  WriteNpy(shorter, {gt.rows() - 7, gt.cols()}, gt.data.data());
  r = test::RunCli("video --gt " + Gt() + " --pred " + shorter + " --out " + out);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find(shorter), std::string::npos) << r.err;
  fs::remove(shorter);

  EXPECT_TRUE(EmptyFolder(dir)) << fs::directory_iterator(dir)->path();
}

TEST(WorstFramesTest, GalleryShowsTheLargestErrors) {
  const std::string dir = test::FreshTmpDir("worst_frames");
  ScoreJobOptions s;
  s.gt = Gt();
  s.pred = Pred();
  s.frames = "0:60";
  s.detector = "oracle";
  s.cache_dir = dir + "/cache";
  s.render.threads = 2;
  s.summary.bootstrap.resamples = 0;
  s.out = dir + "/results";
  RunScoreJob(s);

  WorstFramesOptions o;
  o.results = dir + "/results/results.json";
  o.n = 4;
  o.scale = 0.25;
  o.threads = 2;
  o.out = dir + "/gallery.png";
  const WorstFramesResult r = RunWorstFramesJob(o);
  EXPECT_EQ(r.cell_width, 240);
  EXPECT_EQ(r.cell_height, 160);
  EXPECT_EQ(r.width, 4 * 240);
  EXPECT_EQ(r.height, kWorstFramesCaptionHeight + 2 * 160);
  const Image png = ReadImage(o.out);
  EXPECT_EQ(png.width, r.width);
  EXPECT_EQ(png.height, r.height);

  // The expected choice, from the stored records: largest mouth MSE first,
  // ties by frame.
  const Results res = ReadResults(o.results);
  ASSERT_EQ(res.sequences.size(), 1u);
  std::vector<std::pair<double, long>> all;
  const SequenceScore& seq = res.sequences[0];
  const std::vector<std::string>& regions = res.settings.summary.regions;
  const size_t mouth = std::find(regions.begin(), regions.end(), "mouth") - regions.begin();
  ASSERT_LT(mouth, regions.size());
  for (size_t j = 0; j < seq.frames.size(); ++j)
    if (seq.frames[j].count[mouth] > 0)
      all.push_back({seq.frames[j].sq_px2[mouth] / seq.frames[j].count[mouth],
                     seq.begin + static_cast<long>(j)});
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  ASSERT_GE(all.size(), 4u);
  ASSERT_EQ(r.frames.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r.frames[k].sequence, "amara_descriptive");
    EXPECT_EQ(r.frames[k].frame, all[k].second) << k;
    EXPECT_DOUBLE_EQ(r.frames[k].error, all[k].first) << k;
  }
  EXPECT_GT(r.frames[0].error, 0.0);

  // The CLI prints the same choice; bad flags are usage errors.
  const std::string cli_out = dir + "/cli.png";
  test::CliRun cli = test::RunCli("worst-frames --results " + o.results +
                                  " --n 2 --scale 0.1 --threads 2 --out " + cli_out);
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(test::CountLines(cli.out), 2) << cli.out;
  EXPECT_EQ(cli.out.substr(0, cli.out.find('\t')), "amara_descriptive");
  EXPECT_TRUE(fs::exists(cli_out));
  cli = test::RunCli("worst-frames --results " + o.results + " --metric lips --out " + cli_out);
  EXPECT_EQ(cli.code, 2) << cli.err;
  EXPECT_NE(cli.err.find("--metric = 'lips'"), std::string::npos) << cli.err;
  cli = test::RunCli("worst-frames --results " + o.results + " --sequence nope --out " + cli_out);
  EXPECT_EQ(cli.code, 2) << cli.err;
  EXPECT_NE(cli.err.find("nope"), std::string::npos) << cli.err;
  cli = test::RunCli("worst-frames --results " + dir + "/none.json --out " + dir + "/x.png");
  EXPECT_EQ(cli.code, 4) << cli.err;
  EXPECT_FALSE(fs::exists(dir + "/x.png"));
}

}  // namespace
}  // namespace ae
