#include "meshing/primitives.h"

#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace torsomorph {

TriangleMesh box_surface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n) {
  if (n < 1) throw std::invalid_argument("box_surface: n must be at least 1");
  std::vector<Eigen::Vector3d> verts;
  std::map<std::array<int, 3>, int> index;  // lattice coordinates -> vertex
  auto vertex = [&](int i, int j, int k) {
    const std::array<int, 3> key{i, j, k};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const Eigen::Vector3d t(double(i) / n, double(j) / n, double(k) / n);
    verts.push_back(lo + t.cwiseProduct(hi - lo));
    index[key] = static_cast<int>(verts.size()) - 1;
    return static_cast<int>(verts.size()) - 1;
  };
  std::vector<Eigen::Vector3i> tris;
  // For each axis a and side s, a face with in-plane axes (b, c) ordered so the normal points out.
  for (int a = 0; a < 3; ++a) {
    for (int side = 0; side < 2; ++side) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int u = 0; u < n; ++u) {
        for (int v = 0; v < n; ++v) {
          auto at = [&](int du, int dv) {
            int p[3];
            p[a] = side * n;
            p[b] = u + du;
            p[c] = v + dv;
            return vertex(p[0], p[1], p[2]);
          };
          const int v00 = at(0, 0), v10 = at(1, 0), v01 = at(0, 1), v11 = at(1, 1);
          if (side == 1) {
            tris.emplace_back(v00, v10, v11);
            tris.emplace_back(v00, v11, v01);
          } else {
            tris.emplace_back(v00, v11, v10);
            tris.emplace_back(v00, v01, v11);
          }
        }
      }
    }
  }
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(verts.size()));
  for (size_t i = 0; i < verts.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = verts[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (size_t i = 0; i < tris.size(); ++i) m.triangles.col(static_cast<Eigen::Index>(i)) = tris[i];
  return m;
}

TriangleMesh icosphere(const Eigen::Vector3d& c, double r, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<size_t>(a)] + v[static_cast<size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri(0), tri(1)), b = midpoint(tri(1), tri(2)), d = midpoint(tri(2), tri(0));
      g.emplace_back(tri(0), a, d);
      g.emplace_back(tri(1), b, a);
      g.emplace_back(tri(2), d, b);
      g.emplace_back(a, b, d);
    }
    f = std::move(g);
  }
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = c + r * v[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(f.size()));
  for (size_t i = 0; i < f.size(); ++i) m.triangles.col(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

TriangleMesh ellipsoid(const Pose& X, const Eigen::Vector3d& semi_axes, int levels) {
  TriangleMesh m = icosphere(Eigen::Vector3d::Zero(), 1.0, levels);
  for (int i = 0; i < m.num_vertices(); ++i) m.vertices.col(i) = X.apply(semi_axes.cwiseProduct(m.vertices.col(i)));
  return m;
}

TriangleMesh transformed(const TriangleMesh& m, const Pose& X) {
  TriangleMesh out = m;
  for (int i = 0; i < out.num_vertices(); ++i) out.vertices.col(i) = X.apply(m.vertices.col(i));
  return out;
}

}  // namespace torsomorph
