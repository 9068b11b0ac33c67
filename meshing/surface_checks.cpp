// The only translation unit of the mesh checks that includes CGAL (slow to compile).

#include "meshing/surface_checks.h"

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

namespace torsomorph {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh to_cgal(const TriangleMesh& m) {
  // Faces are added as a soup: Surface_mesh::add_face refuses faces that make a vertex
  // temporarily non-manifold, which depends on the order of the triangles.
  std::vector<Point> points;
  points.reserve(static_cast<size_t>(m.num_vertices()));
  for (int i = 0; i < m.num_vertices(); ++i) points.emplace_back(m.vertices(0, i), m.vertices(1, i), m.vertices(2, i));
  std::vector<std::array<std::size_t, 3>> faces;
  faces.reserve(static_cast<size_t>(m.num_triangles()));
  for (int t = 0; t < m.num_triangles(); ++t) {
    faces.push_back({static_cast<std::size_t>(m.triangles(0, t)), static_cast<std::size_t>(m.triangles(1, t)),
                     static_cast<std::size_t>(m.triangles(2, t))});
  }
  if (!PMP::is_polygon_soup_a_polygon_mesh(faces)) {
    throw std::invalid_argument("the triangles do not form a manifold surface (a pinched vertex or edge)");
  }
  Mesh out;
  PMP::polygon_soup_to_polygon_mesh(points, faces, out);
  return out;
}

std::string quoted(const NamedSurface& s) { return "surface '" + s.name + "'"; }

}  // namespace

bool self_intersects(const TriangleMesh& mesh) { return PMP::does_self_intersect(to_cgal(mesh)); }

bool surfaces_intersect(const TriangleMesh& a, const TriangleMesh& b) {
  return PMP::do_intersect(to_cgal(a), to_cgal(b), CGAL::parameters::do_overlap_test_of_bounded_sides(false),
                           CGAL::parameters::do_overlap_test_of_bounded_sides(false));
}

void check_volume_input(const VolumeMeshInput& input) {
  std::vector<const NamedSurface*> all = {&input.outer};
  for (const NamedSurface& s : input.holes) all.push_back(&s);
  for (const NamedSurface& s : input.regions) all.push_back(&s);

  std::vector<Mesh> meshes;
  meshes.reserve(all.size());
  for (const NamedSurface* s : all) {
    const MeshCheck c = check_closed_manifold(s->mesh);
    if (!c.ok()) throw std::invalid_argument(quoted(*s) + ": " + c.problem);
    if (!(signed_volume(s->mesh) > 0.0)) {
      throw std::invalid_argument(quoted(*s) + ": encloses a negative volume (triangles oriented inwards)");
    }
    try {
      meshes.push_back(to_cgal(s->mesh));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(quoted(*s) + ": " + e.what());
    }
    if (PMP::does_self_intersect(meshes.back())) throw std::invalid_argument(quoted(*s) + ": intersects itself");
  }

  std::vector<Eigen::AlignedBox3d> boxes;
  for (const NamedSurface* s : all) boxes.push_back(s->mesh.bounds());
  std::vector<std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, Kernel>>> inside;
  for (const Mesh& m : meshes) inside.push_back(std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, Kernel>>(m));
  auto first_vertex = [&](size_t k) {
    const Eigen::Vector3d p = all[k]->mesh.vertices.col(0);
    return Point(p.x(), p.y(), p.z());
  };

  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t j = i + 1; j < all.size(); ++j) {
      if (!boxes[i].intersects(boxes[j])) {
        if (i == 0) {
          throw std::invalid_argument(quoted(*all[j]) + " is not inside the outer " + quoted(*all[0]));
        }
        continue;
      }
      if (PMP::do_intersect(meshes[i], meshes[j], CGAL::parameters::do_overlap_test_of_bounded_sides(false),
                            CGAL::parameters::do_overlap_test_of_bounded_sides(false))) {
        throw std::invalid_argument(quoted(*all[i]) + " and " + quoted(*all[j]) + " intersect");
      }
      if (i == 0) {
        if ((*inside[0])(first_vertex(j)) != CGAL::ON_BOUNDED_SIDE) {
          throw std::invalid_argument(quoted(*all[j]) + " is not inside the outer " + quoted(*all[0]));
        }
        continue;
      }
      if ((*inside[j])(first_vertex(i)) == CGAL::ON_BOUNDED_SIDE) {
        throw std::invalid_argument(quoted(*all[i]) + " lies inside " + quoted(*all[j]));
      }
      if ((*inside[i])(first_vertex(j)) == CGAL::ON_BOUNDED_SIDE) {
        throw std::invalid_argument(quoted(*all[j]) + " lies inside " + quoted(*all[i]));
      }
    }
  }
}

}  // namespace torsomorph
