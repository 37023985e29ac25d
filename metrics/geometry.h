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
  // Where the sets came from (results.json settings.vertex_sets):
  // "materials", "sidecar" or "anchors".
  std::string source = "materials";
};
GeometryRegions SelectGeometryRegions(const Avatar& avatar);

// The same sets derived from the landmark anchors on the neutral mesh, for
// avatars without the lips/skin materials. Anchors and vertices are
// projected through the avatar's camera (its -Z view; without a camera, the
// front view along -Z) and a vertex is a candidate when its normal faces the
// camera:
// - lips: candidates inside the convex hull of the "mouth" anchors'
//   projections, no deeper (along the view) than the deepest mouth anchor;
// - face: candidates inside the convex hull of the "jaw" anchors and the
//   "eyebrows" anchors lifted by the brow-to-eye distance (the forehead
//   margin), no deeper than the deepest jaw anchor;
// - upper_face: the SelectGeometryRegions rule on these sets (face minus
//   lips, above the eyes-to-nose midpoint).
// Interior parts (teeth, tongue) that project inside a contour and pass the
// depth test are counted too. Throws ae::Error(kInput) naming the avatar
// when a region has fewer than 3 anchors or a set is empty.
GeometryRegions DeriveGeometryRegions(const Avatar& avatar);

// Vertex sets sidecar: {"schema": "avatar-eval/vertex_sets", "version": 1,
// "lips": [v, ...], "face": [...], "upper_face": [...] (optional: then the
// SelectGeometryRegions rule on face minus lips)}, indices into
// Avatar::positions. Throws ae::Error(kInput) naming `source`, the field and
// the value (out of range, not an integer, an empty set).
GeometryRegions ParseVertexSets(const std::string& json_text, const std::string& source,
                                const Avatar& avatar);

// The sets an avatar is scored with: `file` when given (kIo when missing),
// else NAME.vertex_sets.json beside the glTF `avatar_path`, else the
// materials when the avatar has a "lips" material, else derived from the
// anchors. The rules above read the paper's region names ("eyes", "nose",
// ...); when avatar.landmarks (the scheme's anchors) lack the regions a rule
// needs and `own_anchors` (the glTF's own anchors, e.g. a built-in's
// avatar-eval-100 extras) have them, the rule reads `own_anchors`, so a
// scheme with its own regions gets the vertex sets the avatar always had.
GeometryRegions LoadGeometryRegions(const std::string& avatar_path, const std::string& file,
                                    const Avatar& avatar,
                                    const std::vector<LandmarkAnchor>& own_anchors = {});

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
