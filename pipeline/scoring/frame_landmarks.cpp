#include "pipeline/scoring/frame_landmarks.h"

#include <algorithm>
#include <limits>

#include "decoder/error.h"
#include "landmarks/oracle.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/scoring/model_provenance.h"

namespace ae {

LandmarkRegions MetricRegionsOf(const LandmarkScheme& scheme) {
  LandmarkRegions r;
  r.points = scheme.size();
  for (const std::string& name : scheme.regions) {
    r.names.push_back(name);
    r.indices.push_back(scheme.Indices(name));
    if (r.indices.back().empty())
      throw InputError("scheme " + scheme.name + ": region '" + name + "' has no landmarks");
  }
  r.names.push_back(kAllRegion);
  r.indices.emplace_back();
  for (int i = 0; i < scheme.size(); ++i) r.indices.back().push_back(i);
  r.inner_lip_pairs = scheme.inner_lip_pairs;
  // The nose (or the scheme's openingReference) orients the opening
  // direction (metrics/frame_record.h LipGap).
  r.opening_reference = scheme.opening_reference;
  return r;
}

LandmarkMethod MakeLandmarkMethod(const std::string& detector, const std::string& model,
                                  bool refine, const LandmarkScheme& scheme,
                                  const std::string& avatar_path,
                                  const RefineOptions& refine_options) {
  LandmarkMethod m;
  m.refine = refine;
  m.refine_options = refine_options;
  if (detector != "image") return m;
  m.image = true;
  const std::string path = model.empty() ? LandmarkModelFor(avatar_path) : model;
  m.warning = CheckLandmarkModelFor(path, !model.empty(), avatar_path, scheme.name);
  m.detector.model = path;
  try {
    m.detector.parts = InstalledPartModels(path, scheme);
    m.detector.cnn_parts = InstalledCnnPartModels(path, scheme);
    m.first_detector = std::make_unique<LandmarkDetector>(m.detector);
  } catch (const Error& e) {
    // A model of another scheme: say which scheme it was checked against.
    if (e.kind() != Error::Kind::kInput) throw;
    throw Error(e.kind(), std::string(e.what()) + " (not a model for scheme " + scheme.name +
                              " of " + std::to_string(scheme.size()) + " landmarks)");
  }
  const LandmarkDetector& probe = *m.first_detector;
  if (probe.points() != scheme.size())
    throw InputError(path + ": model has " + std::to_string(probe.points()) +
                     " landmarks, scheme " + scheme.name + " has " + std::to_string(scheme.size()));
  m.id = probe.id() + (refine ? "+ceres" : "");
  m.model_hash = probe.model_hash();
  if (refine) m.shape_model = ReadShapeModel(path + ".shape.npy");
  return m;
}

void SetTracking(int interval, LandmarkMethod* method) {
  if (std::string p = TrackIntervalProblem(interval); !p.empty()) throw UsageError(p);
  if (!method->image || interval == method->track_interval) return;
  if (method->track_interval > 1) throw InternalError("SetTracking: tracking set twice");
  method->track_interval = interval;
  method->id += TrackSuffix(interval);
}

std::string TrackSuffix(int interval) {
  return interval > 1 ? "+track" + std::to_string(interval) : "";
}

int TrackIntervalOf(const std::string& detector_id) {
  const size_t p = detector_id.rfind("+track");
  if (p == std::string::npos) return 1;
  const std::string digits = detector_id.substr(p + 6);
  if (digits.empty() || digits.size() > 4 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("detector id '" + detector_id + "': '+track' is not followed by an interval");
  return std::stoi(digits);
}

FrameLandmarker::FrameLandmarker(LandmarkMethod& method)
    : method_(method), detector_(std::move(method.first_detector)) {
  if (method.image && !detector_) detector_ = std::make_unique<LandmarkDetector>(method.detector);
}

bool FrameLandmarker::Run(const Avatar& avatar, const Frame& frame, const Renderer& renderer,
                          const Image& image, int points, float* xy, uint8_t* vis,
                          TrackState* track) {
  if (!detector_) {
    ProjectOracle(avatar, frame, renderer, xy, vis);
    return true;
  }
  FullImageSource source(image);
  return Detect(source, points, xy, vis, track);
}

bool FrameLandmarker::RunOnDemand(const Avatar& avatar, const Frame& frame, OnDemandPixels& pixels,
                                  int points, float* xy, uint8_t* vis, TrackState* track) {
  pixels.Begin(frame);
  if (!detector_) {
    ProjectOracle(avatar, frame, pixels.renderer(), xy, vis);
    return true;
  }
  return Detect(pixels, points, xy, vis, track);
}

bool FrameLandmarker::Detect(PixelSource& source, int points, float* xy, uint8_t* vis,
                             TrackState* track) {
  const bool found = track ? detector_->Track(source, track, xy) : detector_->Detect(source, xy);
  if (!found) {
    std::fill_n(xy, 2 * points, std::numeric_limits<float>::quiet_NaN());
    std::fill_n(vis, points, 0);
    return false;
  }
  if (method_.refine) RefineShape(method_.shape_model, method_.refine_options, xy, points, xy);
  // The image detector has no notion of occlusion: every fitted point counts.
  std::fill_n(vis, points, 1);
  return true;
}

}  // namespace ae
