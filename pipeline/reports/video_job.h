// `avatar-eval video`: a side-by-side comparison video of the GT and one or
// more predictions, encoded by the ffmpeg program (H.264 + AAC in MP4).
//
// Frame layout (W x H, both even), top to bottom:
//   label band (kVideoBandHeight px): per panel its label ("GT", then the
//     prediction labels) and a lip-closure badge (filled disc "closed" when
//     the panel's inner-lip gap LipGap <= the closure threshold, ring "open",
//     "no face" when undetermined);
//   panels: GT, then each prediction, left to right, each the 960x640 render
//     area-averaged to (panel_width x panel_height) = the render size times
//     `scale`, rounded to even numbers, with the landmarks (coloured by
//     region) drawn on it unless `overlay` is off;
//   error strip (kVideoStripHeight px): landmark RMSE (px) of one region
//     (the scheme's "mouth"; without one the region of the first inner-lip
//     pair's upper landmark, else "all") of each prediction against the GT,
//     per input frame, over +-`window_seconds`
//     around the current frame (cursor in the middle), one colour per
//     prediction, with the frame time "t = 12.34 s, frame 1234".
//
// Inputs are read as `score` reads them (pipeline/io/sequence.h): .npy, .npz,
// .csv, .json, named columns mapped onto the avatar. A file that states its
// rate (CSV timecodes, JSON exportFps, npz fps) uses it; otherwise gt_fps /
// pred_fps, where 0 means fps_in (so a .npy is at fps_in, as before). Every
// sequence is then linearly resampled (decoder/resample.h) to the input rate
// R = score_fps, or the GT's rate when 0; a file already at R is used as is.
//
// Time mapping: input frame i (of the sequences, at R) is at i / R seconds.
// For the range [A, B) of n = B - A input frames, the video has
// K = max(1, round(n * fps_out / R)) frames at fps_out (duration
// K / fps_out s), and output frame k shows input frame
// A + min(n - 1, round(k * R / fps_out)). The audio, when given, is taken
// from A / R seconds on, cut or padded with silence to exactly the video's
// duration.
//
// Landmarks (and so the badges and the strip) are computed for every input
// frame first (the oracle needs no pixels; the image detector renders each
// frame once more for that), then output frames are rendered in parallel and
// piped, in order, to ffmpeg as raw rgb24. The frames' pixels do not depend on
// the number of threads.
//
// Encoding: libx264 (-preset veryfast, -crf `crf`), yuv420p converted with the
// BT.601 matrix to limited range and tagged so, -movflags +faststart; audio
// AAC 160 kb/s. The file's bytes do not depend on `threads` either.
#pragma once

#include <string>
#include <vector>

#include "landmarks/anchors.h"

namespace ae {

constexpr int kVideoBandHeight = 32;    // label band above the panels, px
constexpr int kVideoStripHeight = 160;  // error strip below the panels, px

struct VideoJobOptions {
  std::string avatar;  // built-in name or .gltf/.glb path; empty = default
  // --avatar-descriptor: the descriptor of a template-mesh avatar (.obj/.ply,
  // decoder/template_mesh.h); empty = NAME.avatar.json beside it.
  std::string avatar_descriptor;
  AnchorOptions anchors;               // --anchors, --scheme (landmarks/anchors.h)
  std::string gt;                      // GT coefficients: .npy, .npz, .csv or .json
  std::vector<std::string> preds;      // predictions, same formats; at least one
  std::string gt_format, pred_format;  // npy, npz, csv, json; empty = by extension
  // Panel labels of the predictions, one per prediction; empty = defaults:
  // the file stem, or its folder's name when the stem equals the GT's (the
  // demo layout predictions/MODEL/SEQ.npy).
  std::vector<std::string> labels;
  std::string audio;            // optional audio file (any ffmpeg input, e.g. .wav)
  double fps_in = 100;          // Hz, the rate of a file that states none (--fps-in, --fps)
  double gt_fps = 0;            // Hz, GT rate when the file states none; 0 = fps_in
  double score_fps = 0;         // Hz, the common input rate R; 0 = the GT's rate
  double timecode_fps = 0;      // CSV timecode rate, Hz; 0 = inferred
  bool ignore_unknown = false;  // named columns the avatar lacks: ignored, else an error
  // Hz, rates of predictions that state none: empty = fps_in; one value =
  // every prediction's; else one per prediction (0 = fps_in).
  std::vector<double> pred_fps;
  double fps_out = 50;              // frame rate of the video, Hz
  std::string frames;               // "A:B" half-open range of input frames; empty = all
  std::string detector = "oracle";  // "oracle" or "image"
  std::string landmark_model;       // image detector model; empty = the installed one
  bool refine = false;              // Ceres refinement (image detector)
  // Image detector: each sequence's frames tracked from the previous one,
  // from scratch at multiples of this, as `score` does (the landmarks and
  // errors drawn are the ones it measures); 1 = every frame from scratch.
  int track_interval = 16;
  bool overlay = true;  // draw the landmarks on the panels
  double closure_threshold_px = 2.0;
  double window_seconds = 2.0;    // the strip shows +- this around the current frame
  int spp = 1;                    // samples per pixel: 1, 4 or 16
  int threads = 0;                // frame workers; 0 = all hardware threads
  double scale = 0.5;             // panel = render size x scale, in [0.25, 2]
  std::string ffmpeg = "ffmpeg";  // program to encode with: a name on $PATH or a path
  int crf = 18;                   // libx264 constant rate factor, [0, 51]
  std::string out;                // output .mp4 (written to a temporary, then renamed)

  // Empty when valid, else one line naming the flag, its value and the
  // constraint, e.g. "--fps-out = 0: must be > 0".
  std::string Validate() const;
};

struct VideoPanelRect {
  int x = 0, y = 0, width = 0, height = 0;  // in video pixels
};

struct VideoJobResult {
  std::string out;
  int width = 0, height = 0;            // video size, px (even)
  long frames = 0;                      // K, video frames written
  long input_begin = 0, input_end = 0;  // the input range [A, B)
  double input_fps = 0;                 // R, the rate of the input frames, Hz
  std::vector<std::string> warnings;    // missing / ignored names of the inputs, one line each
  double duration = 0;                  // K / fps_out, seconds
  bool audio = false;
  // Where each panel's render is: [0] = GT, then the predictions in order.
  std::vector<VideoPanelRect> panels;
  std::vector<std::string> labels;  // the labels drawn, parallel to `panels`
  // The strip's region and its landmark RMSE (px) per prediction and input
  // frame of the range; NaN where none of its landmarks is visible in both.
  std::string strip_region;
  std::vector<std::vector<float>> strip_rmse_px;
  double seconds = 0;  // wall clock
};

// Throws ae::Error: kUsage (options), kInput (mismatched or malformed
// sequences), kIo (missing inputs, ffmpeg not found or failing: the message
// names the program and quotes its last error line). `out` appears only when
// the video is complete; the temporary file is removed on any failure.
VideoJobResult RunVideoJob(const VideoJobOptions& options);

}  // namespace ae
