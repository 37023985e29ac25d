#include "pipeline/scoring/score_command.h"

#include <cstdio>

#include "decoder/coefficient_file.h"

namespace ae {

std::string ShellQuote(const std::string& s) {
  bool safe = !s.empty();
  for (const char c : s)
    safe = safe && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '/' || c == ':' || c == '=' ||
                    c == ',' || c == '+' || c == '@' || c == '%');
  if (safe) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ScoreCommand(const ScoreJobOptions& o) {
  const ScoreJobOptions d;
  std::string cmd = "avatar-eval score";
  auto text = [&](const char* flag, const std::string& value, const std::string& def = "") {
    if (value != def) cmd += std::string(" ") + flag + " " + ShellQuote(value);
  };
  auto num = [&](const char* flag, double value, double def) {
    if (value != def) cmd += std::string(" ") + flag + " " + FormatNumber(value);
  };
  auto flag = [&](const char* name, bool on) {
    if (on) cmd += std::string(" ") + name;
  };
  text("--avatar", o.avatar);
  text("--avatar-descriptor", o.avatar_descriptor);
  text("--anchors", o.anchors.anchors);
  text("--scheme", o.anchors.scheme);
  text("--vertex-sets", o.vertex_sets);
  text("--gt", o.gt_data ? std::string("<array>") : o.gt);
  text("--pred", o.pred_data ? std::string("<array>") : o.pred);
  text("--gt-format", o.gt_format);
  text("--pred-format", o.pred_format);
  flag("--trim", o.trim);
  num("--fps", o.fps, d.fps);
  num("--gt-fps", o.gt_fps, d.gt_fps);
  num("--pred-fps", o.pred_fps, d.pred_fps);
  num("--score-fps", o.score_fps, d.score_fps);
  num("--timecode-fps", o.timecode_fps, d.timecode_fps);
  flag("--ignore-unknown", o.ignore_unknown);
  num("--spp", o.render.spp, d.render.spp);
  text("--embree-isa", o.render.embree_isa, d.render.embree_isa);
  num("--width", o.render.width, d.render.width);
  num("--height", o.render.height, d.render.height);
  flag("--shadows", o.render.shadows);
  text("--detector", o.detector, d.detector);
  text("--landmark-model", o.landmark_model);
  flag("--refine", o.refine);
  num("--track-interval", o.track_interval, d.track_interval);
  num("--closure-threshold", o.closure_threshold_px, d.closure_threshold_px);
  num("--event-tolerance", o.summary.event_tolerance_frames, d.summary.event_tolerance_frames);
  num("--bootstrap", o.summary.bootstrap.resamples, d.summary.bootstrap.resamples);
  num("--block", o.summary.bootstrap.block_frames, d.summary.bootstrap.block_frames);
  if (o.summary.bootstrap.seed != d.summary.bootstrap.seed)
    cmd += " --seed " + std::to_string(o.summary.bootstrap.seed);
  text("--name", o.model_name);
  text("--id", o.sequence_id);
  text("--subject", o.subject);
  text("--task", o.task);
  return cmd;
}

}  // namespace ae
