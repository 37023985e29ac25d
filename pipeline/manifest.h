// The batch manifest: which sequences to score and which models' predictions
// to score on them. JSON, schema "avatar-eval/manifest" version 1:
//
//   {"schema": "avatar-eval/manifest", "version": 1,
//    "sequences": [{"id": "amara_descriptive", "avatar": "amara", "subject": "amara",
//                   "task": "descriptive", "gt": "gt/amara_descriptive.npy",
//                   "audio": "audio/amara_descriptive.wav", "fps": 100}, ...],
//    "models": [{"name": "copy", "predictions": "predictions/copy"}, ...]}
//
// Relative paths are relative to the manifest's folder. `subject` defaults
// to `avatar`, `task` to "", `audio` is optional, `fps` defaults to 100. A
// model's prediction for sequence ID is <predictions>/<ID>.npy. Ids and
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
  std::string PredictionFor(const ManifestSequence& s) const {
    return predictions + "/" + s.id + ".npy";
  }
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
