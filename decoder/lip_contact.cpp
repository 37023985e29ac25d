#include "decoder/lip_contact.h"

#include <algorithm>
#include <cmath>

namespace ae {
namespace {

// Width (metres) over which the share of an un-crossing blends from 1/2 at
// contact to the proportional split: keeps each lip's motion C1 in g.
constexpr double kShareBlend = 0.5e-3;
// Scale (metres) of the smooth max(0, x) used for "moved towards the other":
// below it both lips count as not having moved, so the split is symmetric.
constexpr double kMoveScale = 0.05e-3;

double SmoothPositive(double x) { return 0.5 * (x + std::sqrt(x * x + kMoveScale * kMoveScale)); }

// 0 at t <= 0, 1 at t >= 1, C1.
double Smoothstep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

glm::dvec3 D(const glm::vec3& v) { return glm::dvec3(v); }

}  // namespace

double LipContactTargetGap(double g, double g0, double g1) {
  if (g <= g0) return 0.0;
  if (g >= g1) return g;
  // Cubic Hermite on [g0, g1]: p0 = 0, m0 = 0, p1 = g1, m1 = 1 (slopes in g).
  const double h = g1 - g0;
  const double t = (g - g0) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (3.0 * t2 - 2.0 * t3) * g1 + (t3 - t2) * h;
}

LipContactStep::LipContactStep(const LipContact& contact, const std::vector<glm::vec3>& rest,
                               const std::vector<uint32_t>& indices)
    : contact_(contact) {
  rest_.reserve(contact_.pairs.size() * 2);
  for (const auto& p : contact_.pairs) {
    rest_.push_back(rest[p[0]]);
    rest_.push_back(rest[p[1]]);
  }
  for (const LipInfluence& e : contact_.influence) moved_.push_back(e.vertex);
  std::sort(moved_.begin(), moved_.end());
  moved_.erase(std::unique(moved_.begin(), moved_.end()), moved_.end());
  auto local = [&](uint32_t v) -> int32_t {
    const auto it = std::lower_bound(moved_.begin(), moved_.end(), v);
    return it != moved_.end() && *it == v ? static_cast<int32_t>(it - moved_.begin()) : -1;
  };
  for (const LipInfluence& e : contact_.influence)
    influence_local_.push_back(static_cast<uint32_t>(local(e.vertex)));

  // Triangles around each moved vertex (counting sort by local index).
  std::vector<uint32_t> count(moved_.size() + 1, 0);
  const size_t tris = indices.size() / 3;
  for (size_t t = 0; t < tris; ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t l = local(indices[3 * t + k]);
      if (l >= 0) ++count[l + 1];
    }
  for (size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  tri_begin_ = count;
  tri_.resize(count.back());
  for (size_t t = 0; t < tris; ++t) {
    std::array<std::pair<uint32_t, int32_t>, 3> corners;
    for (int k = 0; k < 3; ++k) corners[k] = {indices[3 * t + k], local(indices[3 * t + k])};
    for (int k = 0; k < 3; ++k)
      if (corners[k].second >= 0) tri_[count[corners[k].second]++] = corners;
  }
}

void LipContactStep::Apply(std::vector<glm::vec3>* positions,
                           std::vector<glm::vec3>* normals) const {
  std::vector<glm::vec3>& p = *positions;
  const glm::dvec3 n = D(contact_.direction);
  const double g0 = contact_.seal_gap, g1 = contact_.open_gap;

  // Per pair: the motion of its upper and lower side.
  std::vector<glm::dvec3> motion(contact_.pairs.size() * 2, glm::dvec3(0.0));
  bool any = false;
  for (size_t i = 0; i < contact_.pairs.size(); ++i) {
    const glm::dvec3 pu = D(p[contact_.pairs[i][0]]), pl = D(p[contact_.pairs[i][1]]);
    const glm::dvec3 gap = pu - pl;
    const double g = glm::dot(gap, n);
    if (g >= g1) continue;  // open: f(g) = g, s = 0
    const double f = LipContactTargetGap(g, g0, g1);
    const double delta = f - g;
    const double s = g <= g0 ? 1.0 : 1.0 - f / g;
    const glm::dvec3 q = gap - g * n;
    double a = 0.5;
    if (g < 0.0) {
      const double mu = SmoothPositive(-glm::dot(pu - D(rest_[2 * i]), n));
      const double ml = SmoothPositive(glm::dot(pl - D(rest_[2 * i + 1]), n));
      a = 0.5 + (mu / (mu + ml) - 0.5) * Smoothstep01(-g / kShareBlend);
    }
    motion[2 * i] = a * delta * n - 0.5 * s * q;
    motion[2 * i + 1] = -(1.0 - a) * delta * n + 0.5 * s * q;
    any = any || delta != 0.0 || s != 0.0;
  }
  if (!any) return;

  // Displacement of each moved vertex, summed in influence order.
  std::vector<glm::dvec3> disp(moved_.size(), glm::dvec3(0.0));
  for (size_t e = 0; e < contact_.influence.size(); ++e) {
    const LipInfluence& in = contact_.influence[e];
    disp[influence_local_[e]] += static_cast<double>(in.weight) * motion[2 * in.pair + in.side];
  }
  std::vector<glm::vec3> before(moved_.size());
  std::vector<unsigned char> changed(moved_.size(), 0);
  for (size_t k = 0; k < moved_.size(); ++k) {
    before[k] = p[moved_[k]];
    p[moved_[k]] = glm::vec3(D(before[k]) + disp[k]);
    changed[k] = p[moved_[k]] != before[k];
  }

  // Normals: the change of the area-weighted normal of the vertex's
  // triangles, added to the decoded normal.
  if (!normals) return;
  std::vector<glm::vec3>& nr = *normals;
  for (size_t k = 0; k < moved_.size(); ++k) {
    bool touched = false;
    for (uint32_t t = tri_begin_[k]; t < tri_begin_[k + 1] && !touched; ++t)
      for (const auto& c : tri_[t]) touched = touched || (c.second >= 0 && changed[c.second]);
    if (!touched) continue;
    glm::dvec3 a_before(0.0), a_after(0.0);
    for (uint32_t t = tri_begin_[k]; t < tri_begin_[k + 1]; ++t) {
      glm::dvec3 now[3], old[3];
      for (int j = 0; j < 3; ++j) {
        const auto& c = tri_[t][j];
        now[j] = D(p[c.first]);
        old[j] = c.second >= 0 ? D(before[c.second]) : now[j];
      }
      a_after += glm::cross(now[1] - now[0], now[2] - now[0]);
      a_before += glm::cross(old[1] - old[0], old[2] - old[0]);
    }
    const double lb = glm::length(a_before), la = glm::length(a_after);
    if (lb == 0.0 || la == 0.0) continue;
    const glm::dvec3 m = D(nr[moved_[k]]) + a_after / la - a_before / lb;
    const double lm = glm::length(m);
    if (lm > 0.0) nr[moved_[k]] = glm::vec3(m / lm);
  }
}

}  // namespace ae
