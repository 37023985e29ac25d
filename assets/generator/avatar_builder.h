// Assembles one identity: surfaces with targets, landmark anchors, camera and
// lights. Pure computation; writing files is gltf_export / texture_painter.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "assets/generator/head_shape.h"
#include "assets/generator/identity.h"
#include "assets/generator/skin_rig.h"
#include "assets/generator/surface.h"

namespace ae::assets {

struct Anchor {
  int surface = 0;        // index into BuiltAvatar::surfaces
  uint32_t triangle = 0;  // triangle of that surface
  glm::dvec3 barycentric{1, 0, 0};
  std::string name, region;
};

struct NodePose {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1, 0, 0, 0};
};

struct BuiltLight {
  std::string name;
  NodePose pose;  // directional: travels along the node's -Z
  glm::dvec3 color{1.0};
  double intensity = 1.0;
};

// The lip contact declaration (decoder/lip_contact.h) in surface-0 vertex
// indices; gltf_export maps them to the file's merged vertex order.
struct LipSeam {
  struct Influence {
    uint32_t vertex = 0;  // surface 0 vertex
    int pair = 0;
    int side = 0;  // 0 upper, 1 lower
    double weight = 0.0;
  };
  std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (upper, lower) per interior seam column
  std::vector<Influence> influence;
  glm::dvec3 direction{0.0, 1.0, 0.0};
  double seal_gap = 0.0, open_gap = 0.0;  // metres
};

struct BuiltAvatar {
  Identity identity;
  std::unique_ptr<HeadShape> head;
  std::unique_ptr<SkinRig> skin;  // kept for the texture painter
  std::vector<Surface> surfaces;  // [0] = head skin + lips
  std::vector<Anchor> landmarks;  // in LandmarkScheme() order
  // The iBUG 300-W points on the same feature curves, in IbugScheme() order
  // (written as the NAME.ibug-68.anchors.json sidecar, not into the glTF).
  std::vector<Anchor> ibug_landmarks;
  LipSeam lip_seam;
  NodePose camera;
  double yfov = 0.55;  // radians
  std::vector<BuiltLight> lights;
};

BuiltAvatar BuildAvatar(const Identity& id);

}  // namespace ae::assets
