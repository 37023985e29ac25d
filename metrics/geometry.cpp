#include "metrics/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "decoder/error.h"

namespace ae {
namespace {

constexpr double kMmPerMetre = 1000.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string AvatarName(const Avatar& avatar) {
  return avatar.source.empty() ? std::string("avatar") : avatar.source;
}

bool IsFaceMaterial(const std::string& name) {
  return name == "skin" || name == "lips" || name == "sclera" || name == "iris" || name == "pupil";
}

// Anchor position on the neutral mesh, metres (barycentric mix of the
// triangle's vertices).
glm::dvec3 AnchorPosition(const Avatar& avatar, const LandmarkAnchor& anchor) {
  glm::dvec3 p(0.0);
  for (int k = 0; k < 3; ++k)
    p += static_cast<double>(anchor.barycentric[k]) *
         glm::dvec3(avatar.positions[avatar.indices[3 * anchor.triangle + k]]);
  return p;
}

glm::dvec3 ToDouble(const glm::vec3& v) { return glm::dvec3(v); }

double Length(const glm::dvec3& d) { return std::sqrt(glm::dot(d, d)); }

void CheckFrameSize(const std::vector<uint32_t>& vertices, size_t size, const char* what) {
  if (!vertices.empty() && vertices.back() >= size)
    throw InputError(std::string(what) + ": vertex " + std::to_string(vertices.back()) +
                     " outside a mesh of " + std::to_string(size) + " vertices");
}

// Population standard deviation from exact sums over `n` frames.
double Std(const ExactSum& s1, const ExactSum& s2, long n) {
  const double mean = s1.value() / static_cast<double>(n);
  const double var = s2.value() / static_cast<double>(n) - mean * mean;
  return var > 0 ? std::sqrt(var) : 0.0;
}

}  // namespace

GeometryRegions SelectGeometryRegions(const Avatar& avatar) {
  const std::string name = AvatarName(avatar);
  const size_t vertex_count = avatar.positions.size();
  const size_t triangle_count = avatar.indices.size() / 3;
  if (avatar.indices.size() % 3 != 0 || avatar.triangle_material.size() != triangle_count)
    throw InputError(name + ": " + std::to_string(avatar.indices.size()) + " indices and " +
                     std::to_string(avatar.triangle_material.size()) +
                     " triangle materials: need 3 indices per triangle and one material each");

  std::vector<uint8_t> in_face(vertex_count, 0), in_lips(vertex_count, 0);
  for (size_t t = 0; t < triangle_count; ++t) {
    const uint32_t m = avatar.triangle_material[t];
    if (m >= avatar.materials.size())
      throw InputError(name + ": triangle " + std::to_string(t) + ": material " +
                       std::to_string(m) + " outside [0, " +
                       std::to_string(avatar.materials.size()) + ")");
    const std::string& material = avatar.materials[m].name;
    if (!IsFaceMaterial(material)) continue;
    const bool lips = material == "lips";
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = avatar.indices[3 * t + k];
      if (v >= vertex_count)
        throw InputError(name + ": triangle " + std::to_string(t) + ": vertex " +
                         std::to_string(v) + " outside [0, " + std::to_string(vertex_count) + ")");
      in_face[v] = 1;
      if (lips) in_lips[v] = 1;
    }
  }

  double eyes_y = 0;
  int eyes = 0;
  double nose_low_y = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < avatar.landmarks.size(); ++i) {
    const LandmarkAnchor& anchor = avatar.landmarks[i];
    if (anchor.region != "eyes" && anchor.region != "nose") continue;
    if (anchor.triangle >= triangle_count)
      throw InputError(name + ": landmark " + std::to_string(i) + ": triangle " +
                       std::to_string(anchor.triangle) + " outside [0, " +
                       std::to_string(triangle_count) + ")");
    const double y = AnchorPosition(avatar, anchor).y;
    if (anchor.region == "eyes") {
      eyes_y += y;
      ++eyes;
    } else {
      nose_low_y = std::min(nose_low_y, y);
    }
  }
  if (eyes == 0 || !std::isfinite(nose_low_y))
    throw InputError(name + ": landmark anchors: need \"eyes\" and \"nose\" anchors to select " +
                     "the upper face");
  const double split_y = 0.5 * (eyes_y / eyes + nose_low_y);

  GeometryRegions regions;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (in_lips[v]) regions.lips.push_back(v);
    if (in_face[v]) regions.face.push_back(v);
    if (in_face[v] && !in_lips[v] && static_cast<double>(avatar.positions[v].y) > split_y)
      regions.upper_face.push_back(v);
  }
  if (regions.lips.empty())
    throw InputError(name + ": no vertex has the material \"lips\": cannot measure lip errors");
  if (regions.upper_face.empty())
    throw InputError(name + ": no face vertex lies above y = " + std::to_string(split_y) +
                     " m (between the eyes and the nose): the upper face is empty");
  return regions;
}

void ScoreGeometryFrame(const GeometryRegions& regions, const std::vector<glm::vec3>& gt,
                        const std::vector<glm::vec3>& pred, FrameRecord* record) {
  if (gt.size() != pred.size())
    throw InputError("geometry: GT mesh has " + std::to_string(gt.size()) +
                     " vertices, prediction " + std::to_string(pred.size()));
  if (regions.lips.empty() || regions.face.empty())
    throw InternalError("geometry: empty lip or face vertex set");
  CheckFrameSize(regions.lips, gt.size(), "geometry lips");
  CheckFrameSize(regions.face, gt.size(), "geometry face");

  glm::dvec3 centre_gt(0.0), centre_pred(0.0);
  for (uint32_t v : regions.lips) {
    centre_gt += ToDouble(gt[v]);
    centre_pred += ToDouble(pred[v]);
  }
  const double n_lips = static_cast<double>(regions.lips.size());
  centre_gt /= n_lips;
  centre_pred /= n_lips;

  double max_sq = 0, max_centred_sq = 0;
  for (uint32_t v : regions.lips) {
    const glm::dvec3 g = ToDouble(gt[v]), p = ToDouble(pred[v]);
    const glm::dvec3 d = (p - g) * kMmPerMetre;
    const glm::dvec3 c = ((p - centre_pred) - (g - centre_gt)) * kMmPerMetre;
    max_sq = std::max(max_sq, glm::dot(d, d));
    max_centred_sq = std::max(max_centred_sq, glm::dot(c, c));
  }
  double sum = 0;
  for (uint32_t v : regions.face)
    sum += Length((ToDouble(pred[v]) - ToDouble(gt[v])) * kMmPerMetre);

  record->lve_max_sq_mm2 = max_sq;
  record->lve_max_mm = std::sqrt(max_sq);
  record->lve_centred_max_mm = std::sqrt(max_centred_sq);
  record->mve_mm = sum / static_cast<double>(regions.face.size());
}

UpperFaceDynamics::UpperFaceDynamics(std::vector<uint32_t> vertices)
    : vertices_(std::move(vertices)), sums_(4 * vertices_.size()) {}

void UpperFaceDynamics::AddFrame(const std::vector<glm::vec3>& neutral,
                                 const std::vector<glm::vec3>& gt,
                                 const std::vector<glm::vec3>& pred) {
  if (gt.size() != neutral.size() || pred.size() != neutral.size())
    throw InputError("upper-face dynamics: meshes of " + std::to_string(neutral.size()) +
                     " (neutral), " + std::to_string(gt.size()) + " (GT) and " +
                     std::to_string(pred.size()) + " (prediction) vertices");
  CheckFrameSize(vertices_, neutral.size(), "upper-face dynamics");
  for (size_t i = 0; i < vertices_.size(); ++i) {
    const uint32_t v = vertices_[i];
    const glm::dvec3 n = ToDouble(neutral[v]);
    const double d_gt = Length((ToDouble(gt[v]) - n) * kMmPerMetre);
    const double d_pred = Length((ToDouble(pred[v]) - n) * kMmPerMetre);
    sums_[4 * i + 0].Add(d_gt);
    sums_[4 * i + 1].Add(d_gt * d_gt);
    sums_[4 * i + 2].Add(d_pred);
    sums_[4 * i + 3].Add(d_pred * d_pred);
  }
  ++frames_;
}

void UpperFaceDynamics::Merge(const UpperFaceDynamics& other) {
  if (other.vertices_ != vertices_)
    throw InputError("upper-face dynamics: cannot merge accumulators over different vertex sets (" +
                     std::to_string(vertices_.size()) + " and " +
                     std::to_string(other.vertices_.size()) + " vertices)");
  for (size_t i = 0; i < sums_.size(); ++i) sums_[i].Add(other.sums_[i]);
  frames_ += other.frames_;
}

double UpperFaceDynamics::Signed() const {
  if (frames_ <= 0 || vertices_.empty()) return kNaN;
  double sum = 0;
  for (size_t i = 0; i < vertices_.size(); ++i)
    sum += Std(sums_[4 * i + 2], sums_[4 * i + 3], frames_) -
           Std(sums_[4 * i + 0], sums_[4 * i + 1], frames_);
  return sum / static_cast<double>(vertices_.size());
}

double UpperFaceDynamics::Absolute() const {
  if (frames_ <= 0 || vertices_.empty()) return kNaN;
  double sum = 0;
  for (size_t i = 0; i < vertices_.size(); ++i)
    sum += std::fabs(Std(sums_[4 * i + 2], sums_[4 * i + 3], frames_) -
                     Std(sums_[4 * i + 0], sums_[4 * i + 1], frames_));
  return sum / static_cast<double>(vertices_.size());
}

UpperFaceDynamics UpperFaceDynamics::FromSums(std::vector<uint32_t> vertices,
                                              std::vector<ExactSum> sums, long frames) {
  if (sums.size() != 4 * vertices.size())
    throw InputError("upper-face dynamics: " + std::to_string(sums.size()) + " sums for " +
                     std::to_string(vertices.size()) + " vertices: need 4 per vertex");
  if (frames < 0)
    throw InputError("upper-face dynamics: frame count " + std::to_string(frames) +
                     ": must be >= 0");
  UpperFaceDynamics d;
  d.vertices_ = std::move(vertices);
  d.sums_ = std::move(sums);
  d.frames_ = frames;
  return d;
}

}  // namespace ae
