#include "anatomy/surface_embedding.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "meshing/surface_checks.h"

namespace torsomorph {

namespace {

// Barycentric weights of p in the tetrahedron with vertices a, b, c, d (NaN when flat).
Eigen::Vector4d barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& d) {
  Eigen::Matrix3d T;
  T << b - a, c - a, d - a;
  const Eigen::Vector3d l = T.partialPivLu().solve(p - a);
  return {1.0 - l.sum(), l(0), l(1), l(2)};
}

// The tetrahedra by cells of a uniform grid over the mesh's bounding box (each tetrahedron in
// every cell its bounding box touches).
class TetCells {
 public:
  TetCells(const TetMesh& m, double margin) : m_(m) {
    lo_ = m.nodes.rowwise().minCoeff().array() - margin;
    const Eigen::Vector3d hi = m.nodes.rowwise().maxCoeff().array() + margin;
    const double volume = std::max((hi - lo_).prod(), 1e-9);
    // About four tetrahedra a cell.
    cell_ = std::cbrt(4.0 * volume / std::max(1, m.num_tets()));
    for (int k = 0; k < 3; ++k) n_[k] = std::max(1, static_cast<int>(std::ceil((hi(k) - lo_(k)) / cell_)));
    cells_.resize(static_cast<size_t>(n_[0]) * static_cast<size_t>(n_[1]) * static_cast<size_t>(n_[2]));
    for (int e = 0; e < m.num_tets(); ++e) {
      Eigen::Vector3d a = m.nodes.col(m.tets(0, e)), b = a;
      for (int v = 1; v < 4; ++v) {
        a = a.cwiseMin(m.nodes.col(m.tets(v, e)));
        b = b.cwiseMax(m.nodes.col(m.tets(v, e)));
      }
      const Eigen::Vector3i i0 = index(a.array() - margin), i1 = index(b.array() + margin);
      for (int x = i0(0); x <= i1(0); ++x) {
        for (int y = i0(1); y <= i1(1); ++y) {
          for (int z = i0(2); z <= i1(2); ++z) cells_[flat(x, y, z)].push_back(e);
        }
      }
    }
  }

  // The tetrahedra whose boxes touch the cells within `rings` cells of p.
  template <class F>
  void near(const Eigen::Vector3d& p, int rings, F&& f) const {
    const Eigen::Vector3i c = index(p);
    for (int x = std::max(0, c(0) - rings); x <= std::min(n_[0] - 1, c(0) + rings); ++x) {
      for (int y = std::max(0, c(1) - rings); y <= std::min(n_[1] - 1, c(1) + rings); ++y) {
        for (int z = std::max(0, c(2) - rings); z <= std::min(n_[2] - 1, c(2) + rings); ++z) {
          for (int e : cells_[flat(x, y, z)]) f(e);
        }
      }
    }
  }
  int max_rings() const { return std::max({n_[0], n_[1], n_[2]}); }

  // Of the tetrahedra near p (within `rings` cells), the one p is least outside of, if p is
  // less outside of it than `best`: updates v's tetrahedron and weights and `best`.
  void closest(const Eigen::Vector3d& p, int rings, EmbeddedVertex& v, double& best) const {
    near(p, rings, [&](int e) {
      if (best == 0.0) return;
      const Eigen::Vector4d w = weights(e, p);
      if (!w.allFinite()) return;
      const double d = outside_by(e, w);
      if (d < best) {
        best = d;
        v.tet = e;
        v.weights = w;
      }
    });
  }

  Eigen::Vector4d weights(int e, const Eigen::Vector3d& p) const {
    return barycentric(p, m_.nodes.col(m_.tets(0, e)), m_.nodes.col(m_.tets(1, e)), m_.nodes.col(m_.tets(2, e)), m_.nodes.col(m_.tets(3, e)));
  }
  // Distance from p to the tetrahedron's point nearest to it, bounded below by what the
  // weights say (exact inside: 0).
  double outside_by(int e, const Eigen::Vector4d& w) const {
    // The most negative weight times the height over that face.
    int f = 0;
    w.minCoeff(&f);
    if (w(f) >= 0.0) return 0.0;
    const Eigen::Vector3d a = m_.nodes.col(m_.tets((f + 1) % 4, e)), b = m_.nodes.col(m_.tets((f + 2) % 4, e)),
                          c = m_.nodes.col(m_.tets((f + 3) % 4, e)), apex = m_.nodes.col(m_.tets(f, e));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double h = std::abs(n.dot(apex - a)) / std::max(n.norm(), 1e-300);
    return -w(f) * h;
  }

 private:
  Eigen::Vector3i index(const Eigen::Vector3d& p) const {
    Eigen::Vector3i i;
    for (int k = 0; k < 3; ++k) i(k) = std::clamp(static_cast<int>(std::floor((p(k) - lo_(k)) / cell_)), 0, n_[k] - 1);
    return i;
  }
  size_t flat(int x, int y, int z) const {
    return (static_cast<size_t>(x) * static_cast<size_t>(n_[1]) + static_cast<size_t>(y)) * static_cast<size_t>(n_[2]) + static_cast<size_t>(z);
  }

  const TetMesh& m_;
  Eigen::Vector3d lo_;
  double cell_ = 1.0;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<int>> cells_;
};

}  // namespace

SurfaceEmbedding embed_in_tissue(const TorsoTemplate& rest, const Eigen::Matrix3Xd& vertices, double tolerance_mm) {
  const TetMesh& m = rest.tissue.mesh;
  if (m.num_tets() == 0) throw std::invalid_argument("embed_in_tissue: the template has no tissue mesh");
  const TetCells grid(m, tolerance_mm);
  SurfaceEmbedding out;
  out.vertices.resize(static_cast<size_t>(vertices.cols()));
  std::vector<Eigen::Index> unplaced;
  for (Eigen::Index i = 0; i < vertices.cols(); ++i) {
    const Eigen::Vector3d p = vertices.col(i);
    EmbeddedVertex& v = out.vertices[static_cast<size_t>(i)];
    double best = std::numeric_limits<double>::infinity();
    grid.closest(p, 0, v, best);
    if (!(best <= tolerance_mm)) unplaced.push_back(i);
  }
  if (unplaced.empty()) return out;
  // In a bone? (Its core is a hole of the mesh; its surface encloses the core.)
  std::vector<bool> placed(unplaced.size(), false);
  for (size_t b = 0; b < rest.bones.size(); ++b) {
    const TemplateBone& bone = rest.bones[b];
    if (bone.surface.num_triangles() == 0) continue;
    const Eigen::AlignedBox3d box = bone.surface.bounds();
    std::vector<size_t> candidates;
    for (size_t k = 0; k < unplaced.size(); ++k) {
      if (!placed[k] && box.contains(vertices.col(unplaced[k]))) candidates.push_back(k);
    }
    if (candidates.empty()) continue;
    Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(candidates.size()));
    for (size_t k = 0; k < candidates.size(); ++k) pts.col(static_cast<Eigen::Index>(k)) = vertices.col(unplaced[candidates[k]]);
    const std::vector<bool> inside = inside_surface(pts, bone.surface);
    const Pose to_bone = bone.frame.inverse();
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (!inside[k]) continue;
      EmbeddedVertex& v = out.vertices[static_cast<size_t>(unplaced[candidates[k]])];
      v = EmbeddedVertex{};
      v.carrier = EmbeddedVertex::Carrier::kBone;
      v.bone = static_cast<int>(b);
      v.local = to_bone.apply(pts.col(static_cast<Eigen::Index>(k)));
      placed[candidates[k]] = true;
    }
  }
  // Else the nearest tetrahedron, by growing rings of cells.
  for (size_t k = 0; k < unplaced.size(); ++k) {
    if (placed[k]) continue;
    const Eigen::Vector3d p = vertices.col(unplaced[k]);
    EmbeddedVertex& v = out.vertices[static_cast<size_t>(unplaced[k])];
    double best = std::numeric_limits<double>::infinity();
    v.tet = -1;
    // Rings of cells grow until one holds a tetrahedron, and once more (a nearer one may lie
    // just beyond the first ring that had one).
    for (int rings = 1, extra = 1; extra >= 0; rings *= 2) {
      grid.closest(p, rings, v, best);
      if (v.tet >= 0 || rings >= grid.max_rings()) --extra;
    }
    v.carrier = EmbeddedVertex::Carrier::kNearestTetrahedron;
    ++out.outside;
  }
  return out;
}

Eigen::Matrix3Xd carried_vertices(const SurfaceEmbedding& e, const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm,
                                  const std::vector<Pose>& bone_poses_mm) {
  if (nodes_mm.cols() != rest.tissue.mesh.num_nodes()) throw std::invalid_argument("carried_vertices: one position per tissue node is needed");
  if (bone_poses_mm.size() != rest.bones.size()) throw std::invalid_argument("carried_vertices: one pose per bone is needed");
  const Eigen::Matrix4Xi& tets = rest.tissue.mesh.tets;
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(e.vertices.size()));
  for (size_t i = 0; i < e.vertices.size(); ++i) {
    const EmbeddedVertex& v = e.vertices[i];
    if (v.carrier == EmbeddedVertex::Carrier::kBone) {
      x.col(static_cast<Eigen::Index>(i)) = bone_poses_mm[static_cast<size_t>(v.bone)].apply(v.local);
    } else {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int a = 0; a < 4; ++a) p += v.weights(a) * nodes_mm.col(tets(a, v.tet));
      x.col(static_cast<Eigen::Index>(i)) = p;
    }
  }
  return x;
}

std::vector<Pose> rest_poses(const TorsoTemplate& rest) {
  std::vector<Pose> poses;
  for (const TemplateBone& b : rest.bones) poses.push_back(b.frame);
  return poses;
}

}  // namespace torsomorph
