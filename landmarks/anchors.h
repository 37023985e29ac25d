// Where an avatar's landmark anchors and their scheme come from: an anchors
// sidecar JSON (given, or NAME.anchors.json beside the glTF) or the glTF's own
// extras.avatar_eval.landmarks (the built-ins). Every job that needs
// landmarks calls ResolveAvatarLandmarks instead of looking files up itself,
// so the lookup never depends on where the avatar sits on disk.
//
// Anchors sidecar (landmarks/README.md, "Anchors"):
//   {"schema": "avatar-eval/anchors", "version": 1,
//    "scheme": "ibug-68",               // a shipped scheme name, or a path
//                                       // relative to this file
//    "landmarks": [{"name": "jaw_0", "vertex": 812},
//                  {"name": "jaw_1", "triangle": 90, "barycentric": [a, b, c]}, ...]}
// in scheme order. `vertex` indexes Avatar::positions (the merged vertex list
// of decoder/avatar.h), `triangle` the merged triangle list; a vertex anchor
// becomes the first triangle (in merged order) that uses the vertex, with
// weight 1 on it.
#pragma once

#include <string>
#include <vector>

#include "decoder/avatar.h"
#include "landmarks/scheme.h"

namespace ae {

struct AnchorOptions {
  // --anchors FILE: the sidecar to use; empty = look beside the avatar.
  std::string anchors;
  // --scheme NAME|PATH: which of the avatar's anchor sets to use; empty =
  // the first found. A value with a '/' or ending in ".json" is a scheme
  // file; anything else a scheme name.
  std::string scheme;
  // Where shipped schemes are (NAME.json); empty = AssetDir()/schemes.
  std::string scheme_dir;
};

struct AvatarLandmarks {
  LandmarkScheme scheme;
  std::vector<LandmarkAnchor> anchors;  // scheme order; regions from the scheme
  std::string origin;                   // "anchors" (--anchors), "sidecar" or "extras"
  std::string anchors_path;             // the sidecar read; empty for "extras"
  std::string scheme_path;              // the scheme file read
};

// AssetDir()/schemes/NAME.json (or `scheme_dir`/NAME.json). Throws
// ae::Error(kIo) when it does not exist, naming the shipped schemes.
std::string ShippedSchemePath(const std::string& name, const std::string& scheme_dir = "");
// A --scheme value: a path (it has a '/' or ends in ".json") as is, else
// ShippedSchemePath(name_or_path).
std::string SchemePath(const std::string& name_or_path, const std::string& scheme_dir = "");

// The anchors of `avatar` (loaded from `avatar_path`) and their scheme, by
// priority: options.anchors, then NAME.anchors.json beside the glTF, then the
// glTF extras (their scheme: the file extras.avatar_eval.landmarkScheme
// names relative to the glTF when it exists, else the shipped
// "avatar-eval-100"), then the single NAME.*.anchors.json beside the glTF.
// With options.scheme, NAME.<scheme>.anchors.json beside the glTF comes first
// and only anchor sets of that scheme are taken. Every anchor is checked
// against the scheme (names in order, triangle and vertex ranges,
// barycentric weights). Throws ae::Error: kIo when a named file is missing
// or nothing is found (the message says what to pass), kInput for a
// malformed file (naming the file, the field and the value).
AvatarLandmarks ResolveAvatarLandmarks(const std::string& avatar_path, const Avatar& avatar,
                                       const AnchorOptions& options);

// ResolveAvatarLandmarks, then replaces avatar->landmarks with the anchors
// (what the oracle, overlays and vertex sets read).
AvatarLandmarks ApplyAvatarLandmarks(const std::string& avatar_path, const AnchorOptions& options,
                                     Avatar* avatar);

// Parses an anchors sidecar against `avatar` and the scheme it names (read
// through `scheme_dir`, or relative to `source`'s folder). `source` names
// the file in messages.
AvatarLandmarks ParseAnchorsFile(const std::string& json_text, const std::string& source,
                                 const Avatar& avatar, const std::string& scheme_dir = "");

}  // namespace ae
