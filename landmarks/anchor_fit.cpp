#include "landmarks/anchor_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <nanoflann.hpp>

#include "decoder/error.h"
#include "landmarks/mesh_closest_point.h"

namespace ae {

namespace {

constexpr int kBlend = 4;        // nodes blended per point
constexpr int kGraph = 6;        // node-graph neighbours per node
constexpr float kLipCos = 0.5f;  // inner-lip anchors: min cos(target, source normal)

struct Similarity {
  float s = 1;
  glm::mat3 r{1.0f};
  glm::vec3 t{0.0f};
  glm::vec3 operator()(const glm::vec3& x) const { return s * (r * x) + t; }
};

// Area-weighted centroid, RMS radius and principal axes (columns, by
// decreasing variance, right-handed) of a mesh's triangle centroids.
struct Frame3 {
  glm::vec3 centroid{0.0f};
  float radius = 1;
  glm::mat3 axes{1.0f};
};

Frame3 MeshFrame(const FitMesh& m) {
  const std::vector<glm::vec3>& p = *m.positions;
  const std::vector<uint32_t>& ix = *m.indices;
  double area = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<std::pair<double, Eigen::Vector3d>> tri(ix.size() / 3);
  for (size_t t = 0; t < tri.size(); ++t) {
    const glm::vec3 &a = p[ix[3 * t]], &b = p[ix[3 * t + 1]], &d = p[ix[3 * t + 2]];
    const double w = 0.5 * glm::length(glm::cross(b - a, d - a));
    const glm::vec3 m3 = (a + b + d) / 3.0f;
    tri[t] = {w, Eigen::Vector3d(m3.x, m3.y, m3.z)};
    area += w;
    c += w * tri[t].second;
  }
  if (!(area > 0)) throw InputError(m.source + ": every triangle has zero area");
  c /= area;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& [w, x] : tri) cov += w * (x - c) * (x - c).transpose();
  cov /= area;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Matrix3d u = es.eigenvectors().rowwise().reverse();  // decreasing variance
  if (u.determinant() < 0) u.col(2) *= -1;
  Frame3 f;
  f.centroid = glm::vec3(c.x(), c.y(), c.z());
  f.radius = static_cast<float>(std::sqrt(std::max(cov.trace(), 1e-30)));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.axes[j][i] = static_cast<float>(u(i, j));
  return f;
}

// The 24 proper rotations that permute and flip the coordinate axes.
std::vector<glm::mat3> AxisRotations() {
  std::vector<glm::mat3> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& pm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      glm::mat3 g(0.0f);
      for (int col = 0; col < 3; ++col) g[col][pm[col]] = (signs >> col) & 1 ? -1.0f : 1.0f;
      if (glm::determinant(g) > 0) out.push_back(g);
    }
  return out;
}

// Per-vertex unit normals: area-weighted sums of the incident faces' normals.
std::vector<glm::vec3> VertexNormals(const FitMesh& m) {
  const std::vector<glm::vec3>& p = *m.positions;
  const std::vector<uint32_t>& ix = *m.indices;
  std::vector<glm::vec3> n(p.size(), glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < ix.size(); t += 3) {
    const glm::vec3 f = glm::cross(p[ix[t + 1]] - p[ix[t]], p[ix[t + 2]] - p[ix[t]]);
    for (int k = 0; k < 3; ++k) n[ix[t + k]] += f;
  }
  for (glm::vec3& v : n) {
    const float l = glm::length(v);
    v = l > 0 ? v / l : glm::vec3(0.0f);
  }
  return n;
}

// Vertices of the mesh that some triangle uses, every stride-th of them.
std::vector<uint32_t> SampleVertices(const FitMesh& m, int count) {
  std::vector<char> used(m.positions->size(), 0);
  for (uint32_t v : *m.indices) used[v] = 1;
  std::vector<uint32_t> all;
  for (uint32_t v = 0; v < used.size(); ++v)
    if (used[v]) all.push_back(v);
  const size_t stride = std::max<size_t>(1, all.size() / std::max(1, count));
  std::vector<uint32_t> out;
  for (size_t k = 0; k < all.size(); k += stride) out.push_back(all[k]);
  return out;
}

// Least-squares similarity dst ~ s R src + t (Umeyama 1991, via Eigen).
Similarity Umeyama(const std::vector<glm::vec3>& src, const std::vector<glm::vec3>& dst,
                   const std::vector<size_t>& keep) {
  Eigen::Matrix3Xd a(3, keep.size()), b(3, keep.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    const glm::vec3 &x = src[keep[k]], &y = dst[keep[k]];
    a.col(k) << x.x, x.y, x.z;
    b.col(k) << y.x, y.y, y.z;
  }
  const Eigen::Matrix4d m = Eigen::umeyama(a, b, true);
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  const double s = std::cbrt(sr.determinant());
  Similarity out;
  out.s = static_cast<float>(s);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.r[j][i] = static_cast<float>(sr(i, j) / s);
    out.t[i] = static_cast<float>(m(i, 3));
  }
  return out;
}

// Indices of the ceil(trim * n) smallest distances (ties by index).
std::vector<size_t> Trimmed(const std::vector<float>& d, float trim) {
  std::vector<size_t> order(d.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return d[a] < d[b]; });
  order.resize(std::max<size_t>(3, static_cast<size_t>(std::ceil(trim * d.size()))));
  std::sort(order.begin(), order.end());
  return order;
}

// Trimmed similarity ICP from `t`; `closest` maps a target-space point to its
// partner and distance. Returns the trimmed RMS of the last pairs.
template <class Closest>
double Icp(const std::vector<glm::vec3>& x, int iterations, float trim, const Closest& closest,
           Similarity* t) {
  std::vector<glm::vec3> q(x.size());
  std::vector<float> d(x.size());
  double rms = 0;
  for (int it = 0; it <= iterations; ++it) {
    for (size_t i = 0; i < x.size(); ++i) q[i] = closest((*t)(x[i]), &d[i]);
    const std::vector<size_t> keep = Trimmed(d, trim);
    double sum = 0;
    for (size_t k : keep) sum += double(d[k]) * d[k];
    rms = std::sqrt(sum / keep.size());
    if (it == iterations) break;
    *t = Umeyama(x, q, keep);
  }
  return rms;
}

// nanoflann adaptor over the node positions.
struct NodeCloud {
  std::vector<glm::dvec3> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using NodeTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, NodeCloud>, NodeCloud,
                                        3, uint32_t>;

// A point's kBlend nodes and normalised weights (1 - d / d_next)^2.
struct Blend {
  std::array<uint32_t, kBlend> node{};
  std::array<double, kBlend> w{};
};

Blend BlendOf(const NodeTree& tree, const glm::dvec3& p) {
  std::array<uint32_t, kBlend + 1> idx{};
  std::array<double, kBlend + 1> d2{};
  tree.knnSearch(&p[0], kBlend + 1, idx.data(), d2.data());
  Blend b;
  const double dmax = std::sqrt(d2[kBlend]);
  double sum = 0;
  for (int k = 0; k < kBlend; ++k) {
    b.node[k] = idx[k];
    const double u = dmax > 0 ? 1.0 - std::sqrt(d2[k]) / dmax : 1.0;
    b.w[k] = std::max(u * u, 1e-8);
    sum += b.w[k];
  }
  for (double& w : b.w) w /= sum;
  return b;
}

// Node j's transform applied to p: R_j (p - g_j) + g_j + t_j; params = (angle-axis, t).
template <typename T>
void NodeApply(const T* params, const double* g, const T* p, T* out) {
  T d[3] = {p[0] - T(g[0]), p[1] - T(g[1]), p[2] - T(g[2])};
  T rd[3];
  ceres::AngleAxisRotatePoint(params, d, rd);
  for (int i = 0; i < 3; ++i) out[i] = rd[i] + T(g[i]) + params[3 + i];
}

struct DataCost {
  double y[3], q[3], g[kBlend][3], w[kBlend];
  template <typename T>
  bool operator()(const T* n0, const T* n1, const T* n2, const T* n3, T* r) const {
    const T* n[kBlend] = {n0, n1, n2, n3};
    const T p[3] = {T(y[0]), T(y[1]), T(y[2])};
    T sum[3] = {T(0), T(0), T(0)};
    for (int j = 0; j < kBlend; ++j) {
      T o[3];
      NodeApply(n[j], g[j], p, o);
      for (int i = 0; i < 3; ++i) sum[i] += w[j] * o[i];
    }
    for (int i = 0; i < 3; ++i) r[i] = sum[i] - q[i];
    return true;
  }
};

struct ArapCost {
  double gj[3], gk[3], weight;
  template <typename T>
  bool operator()(const T* nj, const T* nk, T* r) const {
    const T p[3] = {T(gk[0]), T(gk[1]), T(gk[2])};
    T o[3];
    NodeApply(nj, gj, p, o);
    for (int i = 0; i < 3; ++i) r[i] = weight * (o[i] - (p[i] + nk[3 + i]));
    return true;
  }
};

// The embedded deformation: nodes, their parameters, and its application.
struct Deformation {
  NodeCloud nodes;
  std::unique_ptr<NodeTree> tree;
  std::vector<std::array<double, 6>> params;

  glm::dvec3 Apply(const Blend& b, const glm::dvec3& p) const {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < kBlend; ++j) {
      double o[3];
      NodeApply(params[b.node[j]].data(), &nodes.pts[b.node[j]][0], &p[0], o);
      sum += b.w[j] * glm::dvec3(o[0], o[1], o[2]);
    }
    return sum;
  }
  // The normal n turned by the heaviest node's rotation.
  glm::dvec3 Turn(const Blend& b, const glm::dvec3& n) const {
    double o[3];
    ceres::AngleAxisRotatePoint(params[b.node[0]].data(), &n[0], o);
    return {o[0], o[1], o[2]};
  }
};

}  // namespace

std::string AnchorFitOptions::Validate() const {
  auto bad = [](const std::string& f, const std::string& v, const std::string& rule) {
    return "AnchorFitOptions." + f + " = " + v + ": " + rule;
  };
  if (rotation_samples < 3)
    return bad("rotation_samples", std::to_string(rotation_samples), ">= 3");
  if (fit_samples < 3) return bad("fit_samples", std::to_string(fit_samples), "must be >= 3");
  if (rotation_iterations < 0 || icp_iterations < 0)
    return bad("icp_iterations", std::to_string(icp_iterations), "must be >= 0");
  if (!(trim > 0 && trim <= 1)) return bad("trim", std::to_string(trim), "must be in (0, 1]");
  if (nodes != 0 && nodes < kGraph + 1)
    return bad("nodes", std::to_string(nodes), "must be 0 or >= " + std::to_string(kGraph + 1));
  if (rounds < 0 || solver_iterations < 1)
    return bad("solver_iterations", std::to_string(solver_iterations), "must be >= 1");
  if (!(smoothness > 0) || !(smoothness_min > 0))
    return bad("smoothness", std::to_string(smoothness), "must be > 0");
  return "";
}

AnchorFitResult FitAnchors(const FitMesh& source, const std::vector<LandmarkAnchor>& source_anchors,
                           const std::vector<std::pair<int, int>>& inner_lip_pairs,
                           const FitMesh& target, const AnchorFitOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  const MeshClosestPoint src_mesh(*source.positions, *source.indices, source.source);
  const MeshClosestPoint tgt(*target.positions, *target.indices, target.source);
  const Frame3 fs = MeshFrame(source), ft = MeshFrame(target);
  const std::vector<glm::vec3>& sp = *source.positions;
  const std::vector<glm::vec3>& tp = *target.positions;
  const std::vector<glm::vec3> snormal = VertexNormals(source);

  auto nearest_vertex = [&](const glm::vec3& y, float* d) { return tp[tgt.NearestVertex(y, d)]; };
  auto nearest_surface = [&](const glm::vec3& y, float* d) {
    const SurfacePoint s = tgt.Closest(y);
    *d = s.distance;
    return s.point;
  };

  // 1. Similarity: 48 starts, coarse ICP to vertices, the best refined to the surface.
  std::vector<glm::vec3> coarse;
  for (uint32_t v : SampleVertices(source, options.rotation_samples)) coarse.push_back(sp[v]);
  const std::vector<glm::mat3> g = AxisRotations();
  AnchorFitResult result;
  Similarity best;
  double best_rms = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2 * static_cast<int>(g.size()); ++k) {
    const glm::mat3 r =
        k < static_cast<int>(g.size()) ? ft.axes * g[k] * glm::transpose(fs.axes) : g[k - g.size()];
    Similarity t;
    t.s = ft.radius / fs.radius;
    t.r = r;
    t.t = ft.centroid - t.s * (r * fs.centroid);
    const double rms = Icp(coarse, options.rotation_iterations, options.trim, nearest_vertex, &t);
    if (rms < best_rms) {
      best_rms = rms;
      best = t;
      result.start = k;
    }
  }
  const std::vector<uint32_t> fit_vertices = SampleVertices(source, options.fit_samples);
  std::vector<glm::vec3> fit;
  for (uint32_t v : fit_vertices) fit.push_back(sp[v]);
  Icp(fit, options.icp_iterations, options.trim, nearest_surface, &best);
  result.scale = best.s;
  result.rotation = best.r;
  result.translation = best.t;

  // Normalised target frame for the non-rigid fit: z = (y - c) / radius.
  const glm::dvec3 c(ft.centroid);
  const double rad = ft.radius;
  auto to_z = [&](const glm::vec3& y) { return (glm::dvec3(y) - c) / rad; };
  auto to_y = [&](const glm::dvec3& z) { return glm::vec3(c + rad * z); };
  std::vector<glm::dvec3> z(fit.size()), zn(fit.size());
  for (size_t i = 0; i < fit.size(); ++i) {
    z[i] = to_z(best(fit[i]));
    zn[i] = glm::dvec3(best.r * snormal[fit_vertices[i]]);
  }
  auto residuals = [&](const std::vector<glm::dvec3>& pts, double* mean, double* max) {
    double sum = 0, mx = 0;
    for (const glm::dvec3& p : pts) {
      const double d = tgt.Closest(to_y(p)).distance;
      sum += d;
      mx = std::max(mx, d);
    }
    *mean = sum / pts.size();
    *max = mx;
  };
  residuals(z, &result.rigid_mean, &result.rigid_max);

  // 2. Embedded deformation.
  Deformation ed;
  std::vector<Blend> blends;
  const int node_count = std::min<int>(options.nodes, static_cast<int>(z.size()));
  if (node_count > kBlend) {
    std::vector<double> dist(z.size(), std::numeric_limits<double>::infinity());
    size_t next = 0;
    for (int n = 0; n < node_count; ++n) {
      ed.nodes.pts.push_back(z[next]);
      size_t far = 0;
      for (size_t i = 0; i < z.size(); ++i) {
        dist[i] = std::min(dist[i], glm::length(z[i] - z[next]));
        if (dist[i] > dist[far]) far = i;
      }
      next = far;
    }
    ed.tree = std::make_unique<NodeTree>(3, ed.nodes, nanoflann::KDTreeSingleIndexAdaptorParams(8));
    ed.tree->buildIndex();
    ed.params.assign(ed.nodes.pts.size(), {0, 0, 0, 0, 0, 0});
    for (const glm::dvec3& p : z) blends.push_back(BlendOf(*ed.tree, p));
    std::vector<std::array<uint32_t, kGraph + 1>> graph(ed.nodes.pts.size());
    for (size_t j = 0; j < graph.size(); ++j) {
      std::array<double, kGraph + 1> d2{};
      ed.tree->knnSearch(&ed.nodes.pts[j][0], kGraph + 1, graph[j].data(), d2.data());
    }
    double smooth = options.smoothness;
    for (int round = 0; round < options.rounds; ++round) {
      ceres::Problem::Options po;
      ceres::Problem problem(po);
      for (auto& p : ed.params) problem.AddParameterBlock(p.data(), 6);
      std::vector<float> d(z.size());
      std::vector<glm::dvec3> q(z.size());
      std::vector<char> ok(z.size(), 0);
      for (size_t i = 0; i < z.size(); ++i) {
        const glm::dvec3 p = ed.Apply(blends[i], z[i]);
        const SurfacePoint s = tgt.Closest(to_y(p));
        d[i] = s.distance;
        q[i] = to_z(s.point);
        ok[i] = glm::dot(glm::dvec3(tgt.TriangleNormal(s.triangle)), ed.Turn(blends[i], zn[i])) > 0;
      }
      std::vector<float> sorted = d;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const float limit = 3.0f * sorted[sorted.size() / 2] + 1e-12f;
      int data_terms = 0;
      for (size_t i = 0; i < z.size(); ++i) {
        if (!ok[i] || d[i] > limit) continue;
        auto* cost = new DataCost;
        for (int k = 0; k < 3; ++k) {
          cost->y[k] = z[i][k];
          cost->q[k] = q[i][k];
        }
        std::array<double*, kBlend> blocks{};
        for (int j = 0; j < kBlend; ++j) {
          for (int k = 0; k < 3; ++k) cost->g[j][k] = ed.nodes.pts[blends[i].node[j]][k];
          cost->w[j] = blends[i].w[j];
          blocks[j] = ed.params[blends[i].node[j]].data();
        }
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DataCost, 3, 6, 6, 6, 6>(cost),
                                 nullptr, blocks[0], blocks[1], blocks[2], blocks[3]);
        ++data_terms;
      }
      // ARAP weight per edge so the graph term's total matches `smooth` times
      // the data term's count.
      const double edge_weight =
          std::sqrt(smooth * data_terms / (double(graph.size()) * kGraph + 1e-30));
      for (size_t j = 0; j < graph.size(); ++j)
        for (int e = 1; e <= kGraph; ++e) {
          const uint32_t k = graph[j][e];
          if (k == j) continue;  // coincident nodes (e.g. a lip seam's vertex pairs)
          auto* cost = new ArapCost;
          for (int i = 0; i < 3; ++i) {
            cost->gj[i] = ed.nodes.pts[j][i];
            cost->gk[i] = ed.nodes.pts[k][i];
          }
          cost->weight = edge_weight;
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ArapCost, 3, 6, 6>(cost),
                                   nullptr, ed.params[j].data(), ed.params[k].data());
        }
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      so.sparse_linear_algebra_library_type =
          ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
              ? ceres::SUITE_SPARSE
              : ceres::EIGEN_SPARSE;
      so.num_threads = 1;
      so.max_num_iterations = options.solver_iterations;
      so.logging_type = ceres::SILENT;
      so.minimizer_progress_to_stdout = false;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      smooth = std::max(options.smoothness_min, smooth / 2);
    }
    std::vector<glm::dvec3> moved(z.size());
    for (size_t i = 0; i < z.size(); ++i) moved[i] = ed.Apply(blends[i], z[i]);
    residuals(moved, &result.residual_mean, &result.residual_max);
  } else {
    result.residual_mean = result.rigid_mean;
    result.residual_max = result.rigid_max;
  }

  // 3. Transfer.
  const size_t n = source_anchors.size();
  std::vector<glm::dvec3> ap(n), an(n);
  const std::vector<uint32_t>& si = *source.indices;
  for (size_t a = 0; a < n; ++a) {
    const LandmarkAnchor& s = source_anchors[a];
    if (s.triangle >= si.size() / 3)
      throw InputError(source.source + ": anchor " + s.name + ": triangle " +
                       std::to_string(s.triangle) + " out of range");
    glm::vec3 x(0.0f);
    for (int k = 0; k < 3; ++k) x += s.barycentric[k] * sp[si[3 * s.triangle + k]];
    glm::dvec3 p = to_z(best(x));
    glm::dvec3 nn(best.r * src_mesh.TriangleNormal(s.triangle));
    if (!blends.empty()) {
      const Blend b = BlendOf(*ed.tree, p);
      p = ed.Apply(b, p);
      nn = ed.Turn(b, nn);
    }
    ap[a] = p;
    an[a] = glm::normalize(nn);
  }
  // Seam plane per inner-lip anchor: point, and the normal pointing away from its lip.
  std::vector<int> lip_partner(n, -1);
  std::vector<double> lip_sign(n, 0);
  for (const auto& [u, l] : inner_lip_pairs) {
    if (u < 0 || l < 0 || u >= static_cast<int>(n) || l >= static_cast<int>(n)) continue;
    lip_partner[u] = l;
    lip_sign[u] = 1;
    lip_partner[l] = u;
    lip_sign[l] = -1;
  }
  double sum = 0;
  for (size_t a = 0; a < n; ++a) {
    const glm::vec3 y = to_y(ap[a]);
    const glm::vec3 nrm(an[a]);
    bool found = false;
    SurfacePoint s;
    if (lip_partner[a] >= 0) {
      const int b = lip_partner[a];
      const int upper = lip_sign[a] > 0 ? static_cast<int>(a) : b;
      const int lower = lip_sign[a] > 0 ? b : static_cast<int>(a);
      const glm::vec3 m = to_y(0.5 * (ap[upper] + ap[lower]));
      // From the upper lip across the opening towards the lower lip.
      glm::dvec3 o = an[upper] - an[lower];
      const glm::vec3 open(glm::length(o) > 0 ? glm::normalize(o) : glm::dvec3(0.0));
      const float side = static_cast<float>(lip_sign[a]);
      s = tgt.Closest(
          y,
          [&](uint32_t t) {
            return glm::dot(tgt.TriangleNormal(t), nrm) > kLipCos &&
                   side * glm::dot(tgt.TriangleCentroid(t) - m, open) < 0;
          },
          &found);
    }
    if (!found)
      s = tgt.Closest(
          y, [&](uint32_t t) { return glm::dot(tgt.TriangleNormal(t), nrm) > 0; }, &found);
    if (!found) s = tgt.Closest(y);
    LandmarkAnchor out = source_anchors[a];
    out.triangle = s.triangle;
    out.barycentric = s.barycentric;
    result.anchors.push_back(out);
    sum += s.distance;
    result.transfer_max = std::max(result.transfer_max, double(s.distance));
  }
  result.transfer_mean = n ? sum / n : 0;
  return result;
}

}  // namespace ae
