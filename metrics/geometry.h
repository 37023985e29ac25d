// Vertex-based metrics on the decoded meshes, so render-based results can be
// set beside the vertex-based literature. Positions come in metres (the
// decoder's world frame); every output is in millimetres.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"
#include "metrics/exact_sum.h"
#include "metrics/frame_record.h"

namespace ae {

// Vertex sets of an avatar (indices into Avatar::positions, ascending):
// - lips: vertices of triangles with the material named "lips";
// - face: vertices of the visible face materials (skin, lips, sclera, iris,
//   pupil), i.e. not teeth, tongue or mouth cavity;
// - upper_face: face vertices other than lips whose neutral y lies above the
//   midpoint between the mean y of the "eyes" anchors and the lowest "nose"
//   anchor (forehead, brows, eyes, upper nose: the region FDD is defined on).
// Throws ae::Error(kInput) naming the avatar when a set would be empty.
struct GeometryRegions {
  std::vector<uint32_t> lips, face, upper_face;
};
GeometryRegions SelectGeometryRegions(const Avatar& avatar);

// Fills the geometry fields of `record` from one frame's GT and predicted
// vertex positions (metres, Avatar::positions order), in double:
// - lve_max_sq_mm2: max over lip vertices of |p - g|^2 (lip vertex error as
//   CodeTalker's evaluation computes it, Xing et al. CVPR 2023);
// - lve_max_mm: max over lip vertices of |p - g| (FaceFormer, Fan et al.
//   CVPR 2022);
// - lve_centred_max_mm: max over lip vertices of |(p - c_p) - (g - c_g)|,
//   each mesh's lips centred on their own centroid c (MeshTalk-style,
//   Richard et al. ICCV 2021), so a rigid translation scores 0;
// - mve_mm: mean over face vertices of |p - g|.
// Throws ae::Error(kInput) when the meshes differ in size or are smaller than
// the regions' vertex indices.
void ScoreGeometryFrame(const GeometryRegions& regions, const std::vector<glm::vec3>& gt,
                        const std::vector<glm::vec3>& pred, FrameRecord* record);

// Upper-face dynamics deviation (FDD, CodeTalker, Xing et al. CVPR 2023): per
// upper-face vertex, the standard deviation over time of its displacement
// magnitude from the neutral template, prediction minus GT, averaged over the
// vertices. Kept as exact per-vertex moment sums so frame ranges merge
// exactly; std is the population std over the frames seen,
// sqrt(max(0, E[d^2] - E[d]^2)) from the sums.
class UpperFaceDynamics {
 public:
  UpperFaceDynamics() = default;
  // `vertices` = GeometryRegions::upper_face.
  explicit UpperFaceDynamics(std::vector<uint32_t> vertices);

  // Adds one frame: displacement magnitudes |p - template| in mm.
  void AddFrame(const std::vector<glm::vec3>& neutral, const std::vector<glm::vec3>& gt,
                const std::vector<glm::vec3>& pred);
  // Adds another accumulator over the same vertices (throws kInput otherwise).
  void Merge(const UpperFaceDynamics& other);

  long frames() const { return frames_; }
  const std::vector<uint32_t>& vertices() const { return vertices_; }
  // mean_v (std_pred(v) - std_gt(v)) and mean_v |std_pred(v) - std_gt(v)|,
  // mm; NaN before any frame.
  double Signed() const;
  double Absolute() const;

  // Per vertex: sum d_gt, sum d_gt^2, sum d_pred, sum d_pred^2 (mm, mm^2).
  const std::vector<ExactSum>& sums() const { return sums_; }
  // Rebuilds from stored sums (4 per vertex) and a frame count; throws
  // ae::Error(kInput) when the sizes disagree.
  static UpperFaceDynamics FromSums(std::vector<uint32_t> vertices, std::vector<ExactSum> sums,
                                    long frames);

 private:
  std::vector<uint32_t> vertices_;
  std::vector<ExactSum> sums_;  // 4 per vertex
  long frames_ = 0;
};

}  // namespace ae
