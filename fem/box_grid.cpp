#include "fem/box_grid.h"

#include <stdexcept>
#include <utility>

#include "fem/tet_geometry.h"

namespace torsomorph {

TetMesh box_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3i& cells) {
  if (cells.minCoeff() < 1 || !((hi - lo).minCoeff() > 0.0)) {
    throw std::invalid_argument("box_grid: need at least one cell per axis and hi > lo");
  }
  const int nx = cells.x() + 1, ny = cells.y() + 1, nz = cells.z() + 1;
  TetMesh m;
  m.nodes.resize(3, nx * ny * nz);
  auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector3d t(double(i) / cells.x(), double(j) / cells.y(), double(k) / cells.z());
        m.nodes.col(id(i, j, k)) = lo + t.cwiseProduct(hi - lo);
      }
  // Six tetrahedra around the diagonal from corner 0 to corner 7 of each cube: one per
  // permutation of the axes, walking 0 -> +e_a -> +e_b -> +e_c.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  m.tets.resize(4, 6 * cells.prod());
  int t = 0;
  for (int k = 0; k < cells.z(); ++k)
    for (int j = 0; j < cells.y(); ++j)
      for (int i = 0; i < cells.x(); ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          Eigen::Vector4i tet;
          tet(0) = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            tet(s + 1) = id(c[0], c[1], c[2]);
          }
          Matrix3x4d X;
          for (int a = 0; a < 4; ++a) X.col(a) = m.nodes.col(tet(a));
          if (tet_signed_volume(X) < 0.0) std::swap(tet(2), tet(3));
          m.tets.col(t++) = tet;
        }
  m.region = Eigen::VectorXi::Zero(m.num_tets());
  return m;
}

}  // namespace torsomorph
