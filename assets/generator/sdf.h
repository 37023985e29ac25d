// Small signed-distance helpers for the implicit head shape (metres).
// Values are bounds (|f| <= true distance), which is what sphere tracing needs.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace ae::assets {

inline double Smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Polynomial smooth minimum with blend radius k (metres).
inline double SmoothMin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}
inline double SmoothMax(double a, double b, double k) { return -SmoothMin(-a, -b, k); }

// Ellipsoid bound (Quilez): exact on the surface, a good bound near it.
inline double Ellipsoid(const glm::dvec3& p, const glm::dvec3& c, const glm::dvec3& r) {
  const glm::dvec3 q = p - c;
  const double k0 = glm::length(q / r);
  const double k1 = glm::length(q / (r * r));
  if (k1 < 1e-12) return -std::min(r.x, std::min(r.y, r.z));
  return k0 * (k0 - 1.0) / k1;
}

inline double Sphere(const glm::dvec3& p, const glm::dvec3& c, double r) {
  return glm::length(p - c) - r;
}

// Segment a-b with radius growing linearly from ra to rb.
inline double RoundCone(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, double ra,
                        double rb) {
  const glm::dvec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab)) - (ra + t * (rb - ra));
}

inline double Gauss(double x, double s) { return std::exp(-(x * x) / (s * s)); }

}  // namespace ae::assets
