// The skin surface of the head and neck and its 52 ARKit shapes.
//
// Mesh: a latitude-longitude grid of rays from the origin (columns = azimuth,
// rows = elevation, both denser on the face), each vertex on the outermost
// surface of HeadShape, plus a fan at each pole. Three grid-row segments are
// slits with duplicated vertices: the lip seam (upper lip = the grid vertex,
// lower lip = the copy) and one eyelid slit per eye. Opening the eyes is part
// of the neutral pose (the lid vertices are moved apart along the surface).
//
// Every shape is evaluated by the same rig function at one coefficient = 1,
// so shapes are consistent by construction; mouthClose is the corrective
// (jawOpen + mouthClose) - jawOpen, as in ARKit.
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "assets/generator/head_shape.h"
#include "assets/generator/surface.h"

namespace ae::assets {

struct Slit {
  int row = 0;
  int c0 = 0, c1 = 0;           // end columns (shared vertices)
  std::vector<uint32_t> upper;  // vertex per column c0..c1 (ends shared)
  std::vector<uint32_t> lower;
};

class SkinRig {
 public:
  explicit SkinRig(const HeadShape& head);

  // Builds the surface (materials skin/lips), its normals and targets.
  Surface Build();

  // Layout, valid after construction.
  int columns() const { return cols_; }  // vertices per row (last = first, for the UV seam)
  int rows() const { return static_cast<int>(el_.size()); }
  uint32_t GridVertex(int row, int col) const { return static_cast<uint32_t>(row * cols_ + col); }
  const glm::dvec3& Base(uint32_t v) const { return base_[v]; }
  const Slit& mouth() const { return mouth_; }
  const Slit& eye(int sign) const { return sign > 0 ? eye_[1] : eye_[0]; }
  double mouth_half_width() const { return mouth_hw_; }
  double seam_y(int col) const { return base_[GridVertex(mouth_.row, col)].y; }
  double eye_inner_x() const { return x_en_; }
  double eye_outer_x() const { return x_ex_; }

  // Base (unshifted) point at texture coordinate (u, v), interpolating the
  // grid: what the painter uses to place features.
  glm::dvec3 BaseAtUv(double u, double v) const;

  // Vermilion outline: height of the upper / lower lip above / below the
  // seam at x (metres; 0 outside the mouth).
  double UpperLipHeight(double x) const;
  double LowerLipHeight(double x) const;

  // How much of the jaw's motion mouthClose cancels at vertex `v`: 1 on the
  // lower lip seam, falling smoothly (C1) to 0 at 0.7 x the lower lip height
  // + 4 mm below it; 0 off the lower lip. The lip contact's lower-side
  // influence, so sealing moves the lower lip as the rig's closing shape does.
  double MouthCloseProfile(uint32_t v) const;

  const HeadShape& head() const { return head_; }

 private:
  struct VertexInfo {
    int row = 0, col = 0;
    int side = 0;  // -1 lower copy of a slit vertex, 0 otherwise
    double az = 0, el = 0;
  };
  glm::dvec3 Position(uint32_t v, const double* w) const;
  std::vector<glm::dvec3> Posed(const double* w) const;

  const HeadShape& head_;
  const Identity& id_;
  int cols_ = 0;
  std::vector<double> az_, el_;
  std::vector<VertexInfo> info_;
  std::vector<glm::dvec3> base_;
  std::vector<glm::dvec3> neutral_;
  Slit mouth_;
  std::array<Slit, 2> eye_;  // [0] right (x < 0), [1] left (x > 0)
  double mouth_hw_ = 0.025;
  double x_en_ = 0.016, x_ex_ = 0.046;
  Surface surface_;
};

}  // namespace ae::assets
