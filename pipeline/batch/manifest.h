// The batch manifest: which sequences to score and which models' predictions
// to score on them. JSON, schema "avatar-eval/manifest" version 1:
//
//   {"schema": "avatar-eval/manifest", "version": 1,
//    "sequences": [{"id": "amara_descriptive", "avatar": "amara", "subject": "amara",
//                   "task": "descriptive", "gt": "gt/amara_descriptive.npy",
//                   "audio": "audio/amara_descriptive.wav", "fps": 100}, ...],
//    "models": [{"name": "copy", "predictions": "predictions/copy"},
//               {"name": "phone", "predictions": "predictions/phone", "fps": 60}, ...]}
//
// Relative paths are relative to the manifest's folder. `subject` defaults
// to `avatar`, `task` to "", `audio` is optional. Coefficient files are any
// supported format (decoder/coefficient_file.h: .npy, .npz, .csv, .json). A
// file that states its frame rate (CSV timecodes, JSON exportFps, npz fps)
// uses it; otherwise a sequence's `fps` (default 100) is its GT's rate, and
// a model's `fps` (default: the sequence's) the rate of its predictions. A
// model's prediction for sequence ID is the one file <predictions>/<ID>.<ext>
// with a supported extension (see ManifestModel::PredictionFor). Ids and
// model names are unique and made of [A-Za-z0-9_.-] (they become file names).
#pragma once

#include <string>
#include <vector>

namespace ae {

struct ManifestSequence {
  std::string id, avatar, subject, task;
  std::string gt;     // absolute or as resolved against the manifest folder
  std::string audio;  // empty when none
  double fps = 100;
};

struct ManifestModel {
  std::string name;
  std::string predictions;  // folder
  double fps = 0;           // Hz, rate of a prediction that states none; 0 = the sequence's fps
  // The prediction for `s`: the existing <predictions>/<id>.<ext> for ext in
  // npy, npz, csv, json (or their upper case); <predictions>/<id>.npy when
  // none exists (for the caller to report missing). Two existing candidates
  // are an ae::Error(kInput) naming both.
  std::string PredictionFor(const ManifestSequence& s) const;
};

struct Manifest {
  std::string path;
  std::vector<ManifestSequence> sequences;
  std::vector<ManifestModel> models;
};

// Parses and checks a manifest (fields, types, uniqueness, names). Does not
// check that the files exist. Throws ae::Error (kIo unreadable, kInput
// otherwise) naming the file and the field, e.g.
// "m.json: sequences[2].fps = -1: must be > 0".
Manifest ReadManifest(const std::string& path);

}  // namespace ae
