// Placing landmark anchors on a new head: a source head that has anchors (a
// built-in) is registered to the target's neutral mesh and its anchors are
// carried over (README "Any avatar", `avatar-eval anchor`).
//
//  1. Similarity without correspondences: both meshes normalised by their
//     area-weighted centroid and RMS radius; 48 start rotations (the 24
//     proper signed axis permutations, in the frame of the PCA axes and in
//     the file's own axes), each refined by trimmed similarity ICP (Umeyama,
//     Eigen) to the target's nearest vertices; the best by trimmed RMS is
//     refined again to closest surface points (landmarks/mesh_closest_point.h).
//  2. Non-rigid: embedded deformation (Sumner et al., SIGGRAPH 2007) solved
//     with Ceres: nodes by farthest-point sampling of the source, each a
//     rotation (angle-axis) + translation, every point blended from its 4
//     nearest nodes; energy = closest-point data term (pairs trimmed by
//     distance and normal) + the as-rigid-as-possible node-graph term; a few
//     rounds re-finding closest points with a decreasing regulariser weight.
//     Single-threaded, fixed iteration caps, SuiteSparse Cholesky: the same
//     inputs give bit-identical anchors.
//  3. Transfer: each deformed source anchor goes to the closest target point
//     on a triangle facing its way (normal . deformed source normal > 0);
//     inner-lip anchors additionally only on triangles whose centroid lies
//     on their lip's side of the pair's seam plane (through the pair's
//     midpoint, normal the pair's opening direction), so an upper and a lower
//     lip anchor never land on one lip.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"

namespace ae {

struct AnchorFitOptions {
  int rotation_samples = 1500;   // source points in the 48-start rotation search
  int rotation_iterations = 20;  // ICP steps per start
  int fit_samples = 5000;        // source points of the fine ICP and the non-rigid fit
  int icp_iterations = 30;       // fine similarity ICP steps
  float trim = 0.9f;             // fraction of closest pairs kept by ICP, (0, 1]
  int nodes = 250;               // embedded-deformation nodes; 0 = similarity only
  int rounds = 4;                // non-rigid rounds (closest points re-found per round)
  int solver_iterations = 10;    // Ceres iterations per round
  // ARAP weight of the first round, relative to the data term, in units
  // normalised by the target's RMS radius; halved each round down to
  // `smoothness_min`.
  double smoothness = 8.0;
  double smoothness_min = 1.0;

  // Empty when valid, else "AnchorFitOptions.FIELD = VALUE: rule".
  std::string Validate() const;
};

// A mesh to fit: positions (any unit) and 3 indices per triangle.
struct FitMesh {
  const std::vector<glm::vec3>* positions = nullptr;
  const std::vector<uint32_t>* indices = nullptr;
  std::string source;  // names the mesh in messages
};

struct AnchorFitResult {
  std::vector<LandmarkAnchor> anchors;  // on the target, source names and regions
  // The similarity source -> target: x -> scale * rotation * x + translation.
  float scale = 1;
  glm::mat3 rotation{1.0f};
  glm::vec3 translation{0.0f};
  int start = -1;  // index of the winning start rotation (0..47)
  // Closest-point distance of the fitted source sample points to the target
  // surface, target units: after the similarity, and after the non-rigid fit.
  double rigid_mean = 0, rigid_max = 0;
  double residual_mean = 0, residual_max = 0;
  // How far each transferred anchor moved from its deformed source point to
  // the target surface (target units): mean and max.
  double transfer_mean = 0, transfer_max = 0;
};

// Registers `source` to `target` and transfers `source_anchors` (triangles
// of `source`). `inner_lip_pairs` are (upper, lower) indices into the anchors.
// Throws ae::Error(kInput) for a mesh without triangles (naming its source)
// and ae::Error(kUsage) for invalid options.
AnchorFitResult FitAnchors(const FitMesh& source, const std::vector<LandmarkAnchor>& source_anchors,
                           const std::vector<std::pair<int, int>>& inner_lip_pairs,
                           const FitMesh& target, const AnchorFitOptions& options);

}  // namespace ae
