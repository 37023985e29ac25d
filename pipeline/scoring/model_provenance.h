// What an image landmark model was trained for: `MODEL.json` beside
// `MODEL.dat` (written by train-landmarks; committed beside the shipped
// model), with the scheme and the content hash of every avatar it saw. The
// detector's numbers only hold on those avatars' pixels, so score, landmarks
// and video refuse a model made for other avatars unless it was named
// explicitly (`--model` / `--landmark-model`), which then warns.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace ae {

struct LandmarkModelAvatar {
  std::string name;  // the avatar as train-landmarks was given it (built-in name or file stem)
  std::string content_hash;  // AvatarContentHash
};

struct LandmarkModelProvenance {
  std::string scheme;  // LandmarkScheme::name
  int points = 0;
  std::vector<LandmarkModelAvatar> avatars;
  std::string recipe;  // the train-landmarks settings, as a command line
};

// `MODEL` + ".json" for a model path ending in ".dat" (kazemi100.dat ->
// kazemi100.dat.json).
std::string ProvenancePath(const std::string& model);

// 16 hex digits identifying an avatar's content: FNV-1a 64 over
// "name:HashFile(file);" for the avatar file and, for a .gltf, every
// external file its buffers[] and images[] name and its texture basis
// (extras.avatar_eval.textureBasis.uri), in that order, so a moved or
// renamed folder keeps its hash and a changed buffer or texture does not.
// Throws ae::Error(kIo) for a missing file.
std::string AvatarContentHash(const std::string& avatar_path);

void WriteLandmarkModelProvenance(const std::string& model, const LandmarkModelProvenance& p);
// Empty when MODEL.json does not exist; throws ae::Error(kInput) naming the
// file and field when it is malformed.
std::optional<LandmarkModelProvenance> ReadLandmarkModelProvenance(const std::string& model);

// STEM.kazemi.dat beside the avatar file: where a model trained for it is
// found by default (LandmarkModelFor, pipeline/jobs/landmarks_job.h).
std::string LandmarkModelBeside(const std::string& avatar_path);

// Checks that `model` was trained for the avatar at `avatar_path` and the
// scheme `scheme`. A scheme mismatch always throws ae::Error(kInput). An
// avatar the model was not trained for, or a model without provenance,
// throws ae::Error(kInput) with the train-landmarks command that makes one,
// unless `explicit_model` (the user named the model): then the returned
// warning says so. Empty return = fine.
std::string CheckLandmarkModelFor(const std::string& model, bool explicit_model,
                                  const std::string& avatar_path, const std::string& scheme);

}  // namespace ae
