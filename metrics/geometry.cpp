#include "metrics/geometry.h"

#include "decoder/neural/neural_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"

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

// The upper-face split height (metres, neutral y): the midpoint between the
// mean y of the "eyes" anchors and the lowest "nose" anchor.
double UpperFaceSplitY(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors) {
  const std::string name = AvatarName(avatar);
  const size_t triangle_count = avatar.indices.size() / 3;
  double eyes_y = 0;
  int eyes = 0;
  double nose_low_y = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < anchors.size(); ++i) {
    const LandmarkAnchor& anchor = anchors[i];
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
                     "the upper face (or give --vertex-sets FILE with \"upper_face\")");
  return 0.5 * (eyes_y / eyes + nose_low_y);
}

// Face vertices other than lips above the split: the upper face.
std::vector<uint32_t> UpperFace(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors,
                                const std::vector<uint32_t>& face,
                                const std::vector<uint32_t>& lips) {
  const double split_y = UpperFaceSplitY(avatar, anchors);
  std::vector<uint32_t> out;
  for (uint32_t v : face)
    if (!std::binary_search(lips.begin(), lips.end(), v) &&
        static_cast<double>(avatar.positions[v].y) > split_y)
      out.push_back(v);
  if (out.empty())
    throw InputError(AvatarName(avatar) +
                     ": no face vertex lies above y = " + std::to_string(split_y) +
                     " m (between the eyes and the nose): the upper face is empty");
  return out;
}

// A point in the camera's view: (x, y) on the image plane (x / depth,
// y / depth, y up) and its depth along the view direction.
struct ViewPoint {
  glm::dvec2 xy;
  double depth = 0;
};

class View {
 public:
  explicit View(const Avatar& avatar) {
    if (avatar.camera) {
      world_to_camera_ = glm::inverse(glm::dmat4(avatar.camera->camera_to_world));
      perspective_ = true;
    }
  }
  ViewPoint Of(const glm::dvec3& p) const {
    const glm::dvec3 c = glm::dvec3(world_to_camera_ * glm::dvec4(p, 1.0));
    ViewPoint v;
    v.depth = -c.z;
    v.xy = perspective_ && v.depth > 0 ? glm::dvec2(c.x, c.y) / v.depth : glm::dvec2(c.x, c.y);
    return v;
  }
  // True when a surface with normal n at p faces the camera.
  bool Faces(const glm::dvec3& p, const glm::dvec3& n) const {
    const glm::dmat4 camera_to_world = glm::inverse(world_to_camera_);
    const glm::dvec3 eye = perspective_ ? glm::dvec3(camera_to_world[3])
                                        : p + glm::dvec3(camera_to_world * glm::dvec4(0, 0, 1, 0));
    return glm::dot(n, eye - p) > 0;
  }

 private:
  glm::dmat4 world_to_camera_{1.0};
  bool perspective_ = false;
};

double Cross(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Convex hull, counter-clockwise (Andrew's monotone chain).
std::vector<glm::dvec2> Hull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  std::vector<glm::dvec2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

bool InsideHull(const std::vector<glm::dvec2>& h, const glm::dvec2& q) {
  if (h.size() < 3) return false;
  for (size_t i = 0; i < h.size(); ++i)
    if (Cross(h[i], h[(i + 1) % h.size()], q) < 0) return false;
  return true;
}

std::vector<uint32_t> IndexArray(const nlohmann::json& j, const std::string& source,
                                 const std::string& field, size_t vertex_count) {
  if (!j.is_array() || j.empty())
    throw InputError(source + ": " + field + ": expected a non-empty array of vertex indices");
  std::vector<uint32_t> out;
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number_integer() || j[i].get<long>() < 0 ||
        j[i].get<long>() >= static_cast<long>(vertex_count))
      throw InputError(source + ": " + field + "[" + std::to_string(i) + "] = " + j[i].dump() +
                       ": must be an integer in [0, " + std::to_string(vertex_count) + ")");
    out.push_back(j[i].get<uint32_t>());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The number of anchors per region.
std::map<std::string, int> RegionCounts(const std::vector<LandmarkAnchor>& anchors) {
  std::map<std::string, int> n;
  for (const LandmarkAnchor& a : anchors) ++n[a.region];
  return n;
}

// The anchors the vertex-set rules read: the avatar's when they have at
// least `need` anchors in each of `regions`, else `own` (the glTF's own
// anchors) when those have, else the avatar's (and the rule's error).
const std::vector<LandmarkAnchor>& RuleAnchors(const Avatar& avatar,
                                               const std::vector<LandmarkAnchor>& own,
                                               const std::vector<std::string>& regions, int need) {
  const auto enough = [&](const std::vector<LandmarkAnchor>& anchors) {
    std::map<std::string, int> n = RegionCounts(anchors);
    for (const std::string& r : regions)
      if (n[r] < (r == "nose" ? 1 : need)) return false;
    return true;
  };
  if (enough(avatar.landmarks) || !enough(own)) return avatar.landmarks;
  return own;
}

GeometryRegions SelectFrom(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors);
GeometryRegions DeriveFrom(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors);
GeometryRegions ParseFrom(const std::string& json_text, const std::string& source,
                          const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors);

}  // namespace

GeometryRegions SelectGeometryRegions(const Avatar& avatar) {
  return SelectFrom(avatar, avatar.landmarks);
}

GeometryRegions DeriveGeometryRegions(const Avatar& avatar) {
  return DeriveFrom(avatar, avatar.landmarks);
}

GeometryRegions ParseVertexSets(const std::string& json_text, const std::string& source,
                                const Avatar& avatar) {
  return ParseFrom(json_text, source, avatar, avatar.landmarks);
}

namespace {

GeometryRegions SelectFrom(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors) {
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

  GeometryRegions regions;
  regions.source = "materials";
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (in_lips[v]) regions.lips.push_back(v);
    if (in_face[v]) regions.face.push_back(v);
  }
  if (regions.lips.empty())
    throw InputError(name + ": no vertex has the material \"lips\": cannot measure lip errors");
  regions.upper_face = UpperFace(avatar, anchors, regions.face, regions.lips);
  return regions;
}

GeometryRegions DeriveFrom(const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors) {
  const std::string name = AvatarName(avatar);
  const View view(avatar);
  const size_t triangle_count = avatar.indices.size() / 3;
  std::map<std::string, std::vector<ViewPoint>> by_region;
  for (size_t i = 0; i < anchors.size(); ++i) {
    const LandmarkAnchor& a = anchors[i];
    if (a.triangle >= triangle_count)
      throw InputError(name + ": landmark " + std::to_string(i) + ": triangle " +
                       std::to_string(a.triangle) + " outside [0, " +
                       std::to_string(triangle_count) + ")");
    by_region[a.region].push_back(view.Of(AnchorPosition(avatar, a)));
  }
  for (const char* region : {"jaw", "eyebrows", "eyes", "mouth"})
    if (by_region[region].size() < 3)
      throw InputError(name + ": deriving vertex sets from the anchors: region " + region +
                       " has " + std::to_string(by_region[region].size()) +
                       " anchors, needs >= 3 (or give --vertex-sets FILE)");
  auto centroid = [](const std::vector<ViewPoint>& ps) {
    glm::dvec2 c(0.0);
    for (const ViewPoint& p : ps) c += p.xy;
    return c / static_cast<double>(ps.size());
  };
  auto deepest = [](const std::vector<ViewPoint>& ps) {
    double d = -std::numeric_limits<double>::infinity();
    for (const ViewPoint& p : ps) d = std::max(d, p.depth);
    return d;
  };
  std::vector<glm::dvec2> mouth, face;
  for (const ViewPoint& p : by_region["mouth"]) mouth.push_back(p.xy);
  for (const ViewPoint& p : by_region["jaw"]) face.push_back(p.xy);
  const glm::dvec2 lift = centroid(by_region["eyebrows"]) - centroid(by_region["eyes"]);
  for (const ViewPoint& p : by_region["eyebrows"]) face.push_back(p.xy + lift);
  const std::vector<glm::dvec2> mouth_hull = Hull(mouth), face_hull = Hull(face);
  const double mouth_depth = deepest(by_region["mouth"]), face_depth = deepest(by_region["jaw"]);

  GeometryRegions regions;
  regions.source = "anchors";
  for (uint32_t v = 0; v < avatar.positions.size(); ++v) {
    const glm::dvec3 p(avatar.positions[v]);
    if (v < avatar.normals.size() && !view.Faces(p, glm::dvec3(avatar.normals[v]))) continue;
    const ViewPoint q = view.Of(p);
    if (q.depth <= mouth_depth && InsideHull(mouth_hull, q.xy)) regions.lips.push_back(v);
    if (q.depth <= face_depth && InsideHull(face_hull, q.xy)) regions.face.push_back(v);
  }
  if (regions.lips.empty())
    throw InputError(name + ": no vertex lies inside the mouth anchors' contour: cannot measure " +
                     "lip errors (give --vertex-sets FILE)");
  if (regions.face.empty())
    throw InputError(name + ": no vertex lies inside the jaw and brow anchors' contour " +
                     "(give --vertex-sets FILE)");
  regions.upper_face = UpperFace(avatar, anchors, regions.face, regions.lips);
  return regions;
}

GeometryRegions ParseFrom(const std::string& json_text, const std::string& source,
                          const Avatar& avatar, const std::vector<LandmarkAnchor>& anchors) {
  using nlohmann::json;
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw InputError(source + ": JSON parse error: " + what);
  }
  if (!j.is_object()) throw InputError(source + ": top level: expected an object");
  if (j.value("schema", json()) != json("avatar-eval/vertex_sets"))
    throw InputError(source + ": schema = " + j.value("schema", json()).dump() +
                     ": expected \"avatar-eval/vertex_sets\"");
  if (j.value("version", json()) != json(1))
    throw InputError(source + ": version = " + j.value("version", json()).dump() + ": must be 1");
  const size_t n = avatar.positions.size();
  GeometryRegions regions;
  regions.source = "sidecar";
  regions.lips = IndexArray(j.value("lips", json()), source, "lips", n);
  regions.face = IndexArray(j.value("face", json()), source, "face", n);
  if (j.contains("upper_face"))
    regions.upper_face = IndexArray(j["upper_face"], source, "upper_face", n);
  else
    regions.upper_face = UpperFace(avatar, anchors, regions.face, regions.lips);
  return regions;
}

}  // namespace

GeometryRegions LoadGeometryRegions(const std::string& given_path, const std::string& file,
                                    const Avatar& avatar,
                                    const std::vector<LandmarkAnchor>& own_anchors) {
  // A neural avatar's vertex sets are its template's (same topology).
  const std::string& avatar_path = avatar.neural ? avatar.neural->template_path : given_path;
  const std::vector<LandmarkAnchor>& split = RuleAnchors(avatar, own_anchors, {"eyes", "nose"}, 1);
  namespace fs = std::filesystem;
  std::string path = file;
  if (path.empty()) {
    const fs::path p(avatar_path);
    const fs::path beside = p.parent_path() / (p.stem().string() + ".vertex_sets.json");
    if (fs::is_regular_file(beside)) path = beside.string();
  }
  if (!path.empty()) {
    CheckInputFile(path);
    std::ifstream f(path, std::ios::binary);
    if (!f) throw IoError(path + ": cannot open the vertex sets file");
    std::stringstream ss;
    ss << f.rdbuf();
    return ParseFrom(ss.str(), path, avatar, split);
  }
  for (const Material& m : avatar.materials)
    if (m.name == "lips") return SelectFrom(avatar, split);
  return DeriveFrom(
      avatar, RuleAnchors(avatar, own_anchors, {"jaw", "eyebrows", "eyes", "mouth", "nose"}, 3));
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
    // At rest in both frames (a vertex no coefficient moves): both
    // displacements are exactly 0 and would add exact zeros.
    if (gt[v] == neutral[v] && pred[v] == neutral[v]) continue;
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
