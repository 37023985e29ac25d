// Lip contact ("sticky lips"): a contact step applied to decoded positions
// of avatars that declare lip pairs (glTF `extras.avatar_eval.lipContact`,
// decoder/README.md). Linear morph targets cannot make lips that seal when
// the weights bring them within a small opening, nor keep mouthClose > jawOpen
// (the ARKit corrective (jawOpen + mouthClose) - jawOpen) from pushing one lip
// through the other; this step does both, smoothly and per frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace ae {

// One vertex that follows a pair's correction: it moves by `weight` times the
// correction of side `side` (0 = the pair's upper vertex, 1 = its lower one).
struct LipInfluence {
  uint32_t vertex = 0;  // index into Avatar::positions
  uint32_t pair = 0;    // index into LipContact::pairs
  uint8_t side = 0;     // 0 upper, 1 lower
  float weight = 0.0f;  // [0, 1]
};

// The declaration, in the avatar's world frame (metres).
struct LipContact {
  // (upper, lower) vertices along the inner lip line (the lip seam), where the
  // gap is measured. They coincide or face each other at rest.
  std::vector<std::array<uint32_t, 2>> pairs;
  // Unit vector from the lower lip to the upper lip at rest (the opening
  // direction): signed gap g = dot(p_upper - p_lower, direction).
  glm::vec3 direction{0.0f, 1.0f, 0.0f};
  // Target gap f(g): 0 for g <= seal_gap (sealed; crossed lips, g < 0, are
  // pushed back to contact), g for g >= open_gap, a monotone C1 cubic Hermite
  // in between. 0 <= seal_gap < open_gap.
  float seal_gap = 0.0f;  // metres
  float open_gap = 0.0f;  // metres
  // Every vertex that moves, the pairs' own vertices included (weight 1 for
  // the seam itself); a vertex listed several times sums its corrections.
  std::vector<LipInfluence> influence;
};

// f(g) above: 0 for g <= g0, g for g >= g1, else the cubic Hermite with
// f(g0) = 0, f'(g0) = 0, f(g1) = g1, f'(g1) = 1 (monotone and 0 <= f(g) <= g
// for 0 <= g0 < g1). Metres.
double LipContactTargetGap(double g, double g0, double g1);

// The step for one avatar, with its neighbourhoods precomputed. Stateless
// between calls: one instance may serve several threads, each on its own
// positions and normals.
class LipContactStep {
 public:
  // `contact` indices must be valid for `positions` (the loader checks) and
  // `indices` is the avatar's triangle list (3 per triangle); `rest` the
  // avatar's rest positions. Keeps copies of what it needs.
  LipContactStep(const LipContact& contact, const std::vector<glm::vec3>& rest,
                 const std::vector<uint32_t>& indices);

  // Per pair, with p = decoded positions, n = direction, r = rest positions:
  //   g = dot(p_u - p_l, n), q = (p_u - p_l) - g n (perpendicular offset),
  //   delta = f(g) - g (gap change), s = 1 - f(g)/g (1 for g <= g0), the
  //   fraction of q removed, so the new offset is f(g) n + (1 - s) q.
  // The upper side moves by a delta n - s q / 2, the lower by
  // -(1 - a) delta n + s q / 2, with a the upper's share of the gap change:
  // 1/2 when g >= 0 (sealing is symmetric); when crossed (g < 0) blended
  // (C1 over g in [-seal_gap, 0], or at once when seal_gap = 0) towards
  // m_u / (m_u + m_l), where m_u, m_l are how far each lip moved towards the
  // other since rest (smoothed: softplus-like with a 0.05 mm scale), so the
  // lip that pushed through retreats. Each influence moves its vertex by
  // weight x its side's motion. Pairs whose delta and s are both 0 (open
  // lips) move nothing, so an open mouth is bit-identical to no step.
  // Normals of moved vertices: n' = normalize(n + N(after) - N(before)), N
  // the normalized area-weighted normal of the vertex's triangles, so the
  // shading follows the contact motion while a vertex the step does not move
  // keeps its decoded normal bit for bit. Cost: O(pairs + influence +
  // triangles around the influenced vertices).
  // `normals` may be null: then only positions change (the same positions).
  void Apply(std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals) const;

  // The vertices Apply may move, ascending; it never changes any other.
  const std::vector<uint32_t>& moved() const { return moved_; }

 private:
  LipContact contact_;
  std::vector<glm::vec3> rest_;  // rest positions of each pair's (upper, lower)
  // Distinct influenced vertices, ascending, and the influence entries'
  // local index into them.
  std::vector<uint32_t> moved_;
  std::vector<uint32_t> influence_local_;
  // For each moved vertex k, its triangles tri_[tri_begin_[k] .. tri_begin_[k+1]),
  // each as 3 (global vertex, local index or -1) corners.
  std::vector<uint32_t> tri_begin_;
  std::vector<std::array<std::pair<uint32_t, int32_t>, 3>> tri_;
};

}  // namespace ae
