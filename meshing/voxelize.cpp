#include "meshing/voxelize.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace torsomorph {

LabelVolume empty_volume(const Eigen::AlignedBox3d& box, double spacing, double margin) {
  if (!(spacing > 0.0) || box.isEmpty()) throw std::invalid_argument("empty_volume: a positive spacing and a box are needed");
  LabelVolume v;
  v.spacing = spacing;
  v.origin = box.min().array() - margin;
  const Eigen::Vector3d extent = box.max().array() + margin - v.origin.array();
  for (int a = 0; a < 3; ++a) v.dims(a) = static_cast<int>(std::floor(extent(a) / spacing)) + 1;
  const double n = static_cast<double>(v.dims.x()) * v.dims.y() * v.dims.z();
  if (n > 2e9) throw std::invalid_argument("empty_volume: more than 2e9 voxels");
  v.labels.assign(static_cast<size_t>(n), 0);
  return v;
}

size_t fill_surface(LabelVolume& v, const TriangleMesh& m, std::uint8_t label) {
  // The z at which each triangle crosses the vertical line through each voxel column it
  // covers; a column's voxels between its 1st and 2nd, 3rd and 4th, ... crossings are inside.
  // Columns are shifted by a fraction of a voxel far from any round number so that no line
  // runs through a vertex or an edge of a surface given on the grid's own coordinates.
  const double shift = 1e-4 * v.spacing * std::sqrt(2.0);
  std::vector<std::vector<double>> crossings(static_cast<size_t>(v.dims.x()) * static_cast<size_t>(v.dims.y()));
  for (int t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.corner(t, 0), b = m.corner(t, 1), c = m.corner(t, 2);
    const double lo_x = std::min({a.x(), b.x(), c.x()}), hi_x = std::max({a.x(), b.x(), c.x()});
    const double lo_y = std::min({a.y(), b.y(), c.y()}), hi_y = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, static_cast<int>(std::ceil((lo_x - v.origin.x() - shift) / v.spacing)));
    const int i1 = std::min(v.dims.x() - 1, static_cast<int>(std::floor((hi_x - v.origin.x() - shift) / v.spacing)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((lo_y - v.origin.y() - 1.7 * shift) / v.spacing)));
    const int j1 = std::min(v.dims.y() - 1, static_cast<int>(std::floor((hi_y - v.origin.y() - 1.7 * shift) / v.spacing)));
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (det == 0.0) continue;  // seen edge-on from above: no line crosses it
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        const double x = v.origin.x() + i * v.spacing + shift, y = v.origin.y() + j * v.spacing + 1.7 * shift;
        // Barycentric coordinates of (x, y) in the projected triangle.
        const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
        const double w = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
        if (u < 0.0 || w < 0.0 || u + w > 1.0) continue;
        crossings[static_cast<size_t>(j) * static_cast<size_t>(v.dims.x()) + static_cast<size_t>(i)].push_back(a.z() + u * (b.z() - a.z()) + w * (c.z() - a.z()));
      }
    }
  }
  size_t filled = 0;
  for (int j = 0; j < v.dims.y(); ++j) {
    for (int i = 0; i < v.dims.x(); ++i) {
      std::vector<double>& z = crossings[static_cast<size_t>(j) * static_cast<size_t>(v.dims.x()) + static_cast<size_t>(i)];
      if (z.size() < 2) continue;
      std::sort(z.begin(), z.end());
      for (size_t p = 0; p + 1 < z.size(); p += 2) {
        const int k0 = std::max(0, static_cast<int>(std::ceil((z[p] - v.origin.z()) / v.spacing)));
        const int k1 = std::min(v.dims.z() - 1, static_cast<int>(std::floor((z[p + 1] - v.origin.z()) / v.spacing)));
        for (int k = k0; k <= k1; ++k) {
          v.labels[v.index(i, j, k)] = label;
          ++filled;
        }
      }
    }
  }
  return filled;
}

}  // namespace torsomorph
