#include "anatomy/template_vtk.h"

#include "anatomy/surface_embedding.h"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

namespace torsomorph {

const char* const kTemplateFrame =
    "template frame: the template's own model space, x patient's left, y superior, z anterior, mm; "
    "origin where the generator put it (not the case's frame)";

namespace {

void push(FieldData& f, const std::string& array, const std::string& value) {
  for (StringField& s : f.strings) {
    if (s.name == array) {
      s.values.push_back(value);
      return;
    }
  }
  f.strings.push_back({array, {value}});
}

StringField names_of(const std::string& name, std::vector<std::string> values) { return {name, std::move(values)}; }

Eigen::VectorXd ids(const std::vector<int>& v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i];
  return out;
}

template <class Data>
std::vector<std::string> undescribed(const Data& d) {
  std::set<std::string> listed;
  if (const StringField* s = d.field_data.string("array_name")) listed.insert(s->values.begin(), s->values.end());
  std::vector<std::string> missing;
  auto check = [&](const std::string& n) {
    if (!listed.count(n)) missing.push_back(n);
  };
  for (const DataField& f : d.point_data) check(f.name);
  for (const DataField& f : d.cell_data) check(f.name);
  for (const StringField& f : d.point_strings) check(f.name);
  for (const StringField& f : d.cell_strings) check(f.name);
  for (const DataField& f : d.field_data.numbers) check(f.name);
  for (const StringField& f : d.field_data.strings) {
    if (f.name != "array_name" && f.name != "array_unit" && f.name != "array_meaning") check(f.name);
  }
  return missing;
}

std::vector<std::string> bone_names(const TorsoTemplate& t) {
  std::vector<std::string> n;
  for (const TemplateBone& b : t.bones) n.push_back(b.name);
  return n;
}

// Point data of a deformed point set: displacement from rest and the rest position.
template <class Data>
void add_motion(Data& d, const Eigen::Matrix3Xd& rest_mm) {
  d.point_data.push_back(DataField::vectors("displacement_mm", d.points - rest_mm));
  d.point_data.push_back(DataField::vectors("rest_position_mm", rest_mm));
  describe_array(d.field_data, "displacement_mm", "mm", "position minus rest position (the placed, unloaded template)");
  describe_array(d.field_data, "rest_position_mm", "mm", "position at rest, in the same frame (overlay the rest state with it)");
}

// A face of the tetrahedral mesh: its sorted node triple, its tetrahedron and its local index
// (the face opposite that vertex).
struct Face {
  std::array<int, 3> key;
  int tet, local;
  bool operator<(const Face& o) const { return key < o.key || (key == o.key && tet < o.tet); }
};

std::vector<Face> sorted_faces(const TetMesh& m) {
  std::vector<Face> faces;
  faces.reserve(static_cast<size_t>(4 * m.num_tets()));
  for (int e = 0; e < m.num_tets(); ++e) {
    for (int k = 0; k < 4; ++k) {
      std::array<int, 3> key{};
      for (int i = 0, n = 0; i < 4; ++i) {
        if (i != k) key[static_cast<size_t>(n++)] = m.tets(i, e);
      }
      std::sort(key.begin(), key.end());
      faces.push_back({key, e, k});
    }
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

// The face as a triangle whose normal points away from the tetrahedron (at rest).
Eigen::Vector3i outward(const TetMesh& m, const Face& f) {
  Eigen::Vector3i tri;
  for (int i = 0, n = 0; i < 4; ++i) {
    if (i != f.local) tri(n++) = m.tets(i, f.tet);
  }
  const Eigen::Vector3d a = m.nodes.col(tri(0)), b = m.nodes.col(tri(1)), c = m.nodes.col(tri(2));
  const Eigen::Vector3d opposite = m.nodes.col(m.tets(f.local, f.tet));
  if ((b - a).cross(c - a).dot(opposite - a) > 0.0) std::swap(tri(1), tri(2));
  return tri;
}

double distance_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (p.cwiseMax(lo).cwiseMin(hi) - p).norm();
}

}  // namespace

void describe_array(FieldData& f, const std::string& name, const std::string& unit, const std::string& meaning) {
  push(f, "array_name", name);
  push(f, "array_unit", unit);
  push(f, "array_meaning", meaning);
}

void describe_arrays(FieldData& f, const std::vector<ArrayDescription>& arrays) {
  for (const ArrayDescription& a : arrays) describe_array(f, a.name, a.unit, a.meaning);
}

void describe_frame(FieldData& f, const std::string& frame) {
  f.strings.push_back({"frame", {frame}});
  f.strings.push_back({"length_unit", {"mm"}});
  describe_array(f, "frame", "text", "the coordinate frame of the points");
  describe_array(f, "length_unit", "text", "unit of the point coordinates");
}

std::vector<std::string> undescribed_arrays(const PolyData& d) { return undescribed(d); }
std::vector<std::string> undescribed_arrays(const TetGrid& g) { return undescribed(g); }

PolyData bones_polydata(const TorsoTemplate& rest, const std::vector<Pose>& poses, const std::string& frame) {
  if (poses.size() != rest.bones.size()) throw std::invalid_argument("bones_polydata: one pose per bone is needed");
  int nv = 0, nt = 0;
  for (const TemplateBone& b : rest.bones) {
    nv += b.surface.num_vertices();
    nt += b.surface.num_triangles();
  }
  PolyData d;
  d.points.resize(3, nv);
  d.triangles.resize(3, nt);
  Eigen::Matrix3Xd rest_mm(3, nv);
  std::vector<int> cell_bone;
  std::vector<std::string> cell_name, cell_kind, kinds;
  cell_bone.reserve(static_cast<size_t>(nt));
  int v = 0, t = 0;
  for (size_t b = 0; b < rest.bones.size(); ++b) {
    const TemplateBone& bone = rest.bones[b];
    kinds.push_back(bone_kind_name(bone.kind));
    const Pose move = poses[b] * bone.frame.inverse();
    for (int i = 0; i < bone.surface.num_triangles(); ++i, ++t) {
      d.triangles.col(t) = bone.surface.triangles.col(i).array() + v;
      cell_bone.push_back(static_cast<int>(b));
      cell_name.push_back(bone.name);
      cell_kind.push_back(bone_kind_name(bone.kind));
    }
    for (int i = 0; i < bone.surface.num_vertices(); ++i, ++v) {
      rest_mm.col(v) = bone.surface.vertices.col(i);
      d.points.col(v) = move.apply(rest_mm.col(v));
    }
  }
  describe_frame(d.field_data, frame);
  add_motion(d, rest_mm);
  d.cell_data.push_back(DataField::scalar("bone_id", ids(cell_bone), true));
  d.cell_strings = {{"bone_name", cell_name}, {"bone_kind", cell_kind}};
  d.field_data.strings.push_back(names_of("bone_names", bone_names(rest)));
  d.field_data.strings.push_back(names_of("bone_kinds", kinds));
  describe_arrays(d.field_data, {
      {"bone_id", "index", "the bone of the triangle: index into bone_names"},
      {"bone_name", "name", "the bone of the triangle"},
      {"bone_kind", "name", "vertebra, pelvis, sternum or rib"},
      {"bone_names", "name", "bone names indexed by bone_id"},
      {"bone_kinds", "name", "bone kinds indexed by bone_id"},
  });
  return d;
}

TetGrid tissue_grid(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::string& frame) {
  const TetMesh& m = rest.tissue.mesh;
  if (nodes_mm.cols() != m.num_nodes()) throw std::invalid_argument("tissue_grid: one position per tissue node is needed");
  TetGrid g;
  g.points = nodes_mm;
  g.tets = m.tets;
  describe_frame(g.field_data, frame);
  add_motion(g, m.nodes);
  std::vector<int> node_bone(rest.tissue.node_bone.begin(), rest.tissue.node_bone.end());
  node_bone.resize(static_cast<size_t>(m.num_nodes()), -1);
  std::vector<std::string> node_name;
  for (int b : node_bone) node_name.push_back(b >= 0 && b < static_cast<int>(rest.bones.size()) ? rest.bones[static_cast<size_t>(b)].name : "free");
  g.point_data.push_back(DataField::scalar("embedded_bone_id", ids(node_bone), true));
  g.point_strings.push_back({"embedded_bone_name", node_name});
  std::vector<std::string> materials, cell_region;
  for (const TissueMaterial& mat : rest.tissue.materials) materials.push_back(mat.name);
  for (int e = 0; e < m.num_tets(); ++e) {
    const int r = m.region(e);
    cell_region.push_back(r >= 0 && r < static_cast<int>(materials.size()) ? materials[static_cast<size_t>(r)] : "region " + std::to_string(r));
  }
  g.cell_data.push_back(DataField::scalar("region_id", m.region.cast<double>(), true));
  g.cell_strings.push_back({"region_name", cell_region});
  g.field_data.strings.push_back(names_of("bone_names", bone_names(rest)));
  g.field_data.strings.push_back(names_of("region_names", materials));
  describe_arrays(g.field_data, {
      {"embedded_bone_id", "index", "the bone the node is embedded in and moves with (index into bone_names), -1 for a free node"},
      {"embedded_bone_name", "name", "the bone the node moves with, or free"},
      {"region_id", "index", "the material of the tetrahedron: index into region_names"},
      {"region_name", "name", "the material of the tetrahedron"},
      {"bone_names", "name", "bone names indexed by embedded_bone_id"},
      {"region_names", "name", "material names indexed by region_id"},
  });
  return g;
}

namespace {

// Cell data cartilage_id and cartilage_name (the template region of each face) and field data cartilage_names.
void name_cartilage_faces(PolyData& d, const std::vector<int>& id, std::vector<std::string> name, std::vector<std::string> names) {
  d.cell_data.push_back(DataField::scalar("cartilage_id", ids(id), true));
  d.cell_strings.push_back({"cartilage_name", std::move(name)});
  d.field_data.strings.push_back(names_of("cartilage_names", std::move(names)));
  describe_arrays(d.field_data, {
      {"cartilage_id", "index", "the cartilage region of the face: index into cartilage_names (-1: none)"},
      {"cartilage_name", "name", "the template cartilage region (rib and side) the face belongs to"},
      {"cartilage_names", "name", "cartilage region names indexed by cartilage_id"},
  });
}

PolyData surface_from_faces(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Face>& faces,
                            TissueSurface which, const std::string& frame) {
  const TetMesh& m = rest.tissue.mesh;
  const int cartilage = material_index(rest.tissue, MaterialRole::kCostalCartilage);
  std::vector<Eigen::Vector3i> tris;
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key) ++j;
    const bool boundary = j - i == 1;
    if (which == TissueSurface::skin) {
      if (boundary) tris.push_back(outward(m, faces[i]));
    } else if (cartilage >= 0) {
      for (size_t a = i; a < j; ++a) {
        const bool inside = m.region(faces[a].tet) == cartilage;
        const bool other_inside = !boundary && m.region(faces[a == i ? i + 1 : i].tet) == cartilage;
        if (inside && !other_inside) tris.push_back(outward(m, faces[a]));
      }
    }
    i = j;
  }
  if (which == TissueSurface::skin && !tris.empty()) {
    // The boundary is the skin and the bones' cores, each a closed surface of its own: keep
    // the connected part that holds the point of largest x (a core lies inside the skin).
    std::vector<std::pair<std::pair<int, int>, int>> edges;
    for (size_t t = 0; t < tris.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        const int a = tris[t](c), b = tris[t]((c + 1) % 3);
        edges.push_back({{std::min(a, b), std::max(a, b)}, static_cast<int>(t)});
      }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<int> parent(tris.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int x) {
      while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      return x;
    };
    for (size_t e = 1; e < edges.size(); ++e) {
      if (edges[e].first == edges[e - 1].first) parent[static_cast<size_t>(root(edges[e].second))] = root(edges[e - 1].second);
    }
    size_t extreme = 0;
    double best = -std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < tris.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        if (m.nodes(0, tris[t](c)) > best) {
          best = m.nodes(0, tris[t](c));
          extreme = t;
        }
      }
    }
    const int outer = root(static_cast<int>(extreme));
    std::vector<Eigen::Vector3i> kept;
    for (size_t t = 0; t < tris.size(); ++t) {
      if (root(static_cast<int>(t)) == outer) kept.push_back(tris[t]);
    }
    tris.swap(kept);
  }
  // Compact the nodes the faces use.
  std::vector<int> local(static_cast<size_t>(m.num_nodes()), -1);
  std::vector<int> used;
  PolyData d;
  d.triangles.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (size_t t = 0; t < tris.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      int& l = local[static_cast<size_t>(tris[t](c))];
      if (l < 0) {
        l = static_cast<int>(used.size());
        used.push_back(tris[t](c));
      }
      d.triangles(c, static_cast<Eigen::Index>(t)) = l;
    }
  }
  d.points.resize(3, static_cast<Eigen::Index>(used.size()));
  Eigen::Matrix3Xd rest_mm(3, d.points.cols());
  for (size_t i = 0; i < used.size(); ++i) {
    d.points.col(static_cast<Eigen::Index>(i)) = nodes_mm.col(used[i]);
    rest_mm.col(static_cast<Eigen::Index>(i)) = m.nodes.col(used[i]);
  }
  describe_frame(d.field_data, frame);
  add_motion(d, rest_mm);
  if (which == TissueSurface::cartilage) {
    // Each face takes the name of the nearest template cartilage region (at rest).
    const std::vector<TissueRegion>& regions = rest.tissue.regions;
    std::vector<Eigen::Vector3d> lo, hi;
    std::vector<std::string> names;
    for (const TissueRegion& r : regions) {
      names.push_back(r.name);
      lo.push_back(r.surface.num_vertices() ? Eigen::Vector3d(r.surface.vertices.rowwise().minCoeff()) : Eigen::Vector3d::Zero());
      hi.push_back(r.surface.num_vertices() ? Eigen::Vector3d(r.surface.vertices.rowwise().maxCoeff()) : Eigen::Vector3d::Zero());
    }
    std::vector<int> id;
    std::vector<std::string> name;
    for (Eigen::Index t = 0; t < d.triangles.cols(); ++t) {
      const Eigen::Vector3d c = (rest_mm.col(d.triangles(0, t)) + rest_mm.col(d.triangles(1, t)) + rest_mm.col(d.triangles(2, t))) / 3.0;
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t r = 0; r < regions.size(); ++r) {
        if (distance_to_box(c, lo[r], hi[r]) >= best_d) continue;
        const double dist = (regions[r].surface.vertices.colwise() - c).colwise().norm().minCoeff();
        if (dist < best_d) {
          best_d = dist;
          best = static_cast<int>(r);
        }
      }
      id.push_back(best);
      name.push_back(best >= 0 ? names[static_cast<size_t>(best)] : "cartilage");
    }
    name_cartilage_faces(d, id, name, names);
  }
  return d;
}

}  // namespace

namespace {

// A template surface carried by the tissue and the bones (surface_embedding.h).
PolyData carried_surface(const TorsoTemplate& rest, const TriangleMesh& surface, const Eigen::Matrix3Xd& nodes_mm,
                         const std::vector<Pose>& bone_poses_mm, const std::string& frame) {
  PolyData d;
  d.points = carried_vertices(embed_in_tissue(rest, surface.vertices), rest, nodes_mm, bone_poses_mm);
  d.triangles = surface.triangles;
  describe_frame(d.field_data, frame);
  add_motion(d, surface.vertices);
  return d;
}

// The cartilage bars of the template (its regions' surfaces), one after the other, each
// face with the index and name of its region.
PolyData carried_cartilage(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm,
                           const std::string& frame) {
  const std::vector<TissueRegion>& regions = rest.tissue.regions;
  std::vector<const TriangleMesh*> parts;
  std::vector<int> id;
  std::vector<std::string> name, names;
  for (size_t r = 0; r < regions.size(); ++r) {
    parts.push_back(&regions[r].surface);
    id.insert(id.end(), static_cast<size_t>(regions[r].surface.num_triangles()), static_cast<int>(r));
    name.insert(name.end(), static_cast<size_t>(regions[r].surface.num_triangles()), regions[r].name);
    names.push_back(regions[r].name);
  }
  const TriangleMesh all = merged(parts);  // the parts' triangles in order
  PolyData d = carried_surface(rest, all, nodes_mm, bone_poses_mm, frame);
  name_cartilage_faces(d, id, name, names);
  return d;
}

void check_sizes(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm) {
  if (nodes_mm.cols() != rest.tissue.mesh.num_nodes()) throw std::invalid_argument("tissue_surface: one position per tissue node is needed");
  if (bone_poses_mm.size() != rest.bones.size()) throw std::invalid_argument("tissue_surface: one pose per bone is needed");
}

}  // namespace

PolyData tissue_surface(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm,
                        TissueSurface which, const std::string& frame) {
  check_sizes(rest, nodes_mm, bone_poses_mm);
  if (which == TissueSurface::skin && rest.tissue.skin.num_triangles() > 0) return carried_surface(rest, rest.tissue.skin, nodes_mm, bone_poses_mm, frame);
  if (which == TissueSurface::cartilage && !rest.tissue.regions.empty()) {
    // The bars only where the mesh has cartilage (a template may mark none: then none is drawn).
    const int cartilage = material_index(rest.tissue, MaterialRole::kCostalCartilage);
    if (cartilage >= 0 && (rest.tissue.mesh.region.array() == cartilage).any()) return carried_cartilage(rest, nodes_mm, bone_poses_mm, frame);
  }
  return surface_from_faces(rest, nodes_mm, sorted_faces(rest.tissue.mesh), which, frame);
}

std::pair<PolyData, PolyData> tissue_surfaces(const TorsoTemplate& rest, const Eigen::Matrix3Xd& nodes_mm, const std::vector<Pose>& bone_poses_mm,
                                              const std::string& frame) {
  return {tissue_surface(rest, nodes_mm, bone_poses_mm, TissueSurface::skin, frame),
          tissue_surface(rest, nodes_mm, bone_poses_mm, TissueSurface::cartilage, frame)};
}

PolyData landmarks_polydata(const std::vector<NamedPoint>& points, const std::string& frame) {
  PolyData d;
  d.vertex_cells = true;
  d.points.resize(3, static_cast<Eigen::Index>(points.size()));
  std::vector<std::string> roles, name, bone, role;
  std::vector<int> role_id;
  for (size_t i = 0; i < points.size(); ++i) {
    const NamedPoint& p = points[i];
    d.points.col(static_cast<Eigen::Index>(i)) = p.position_mm;
    auto it = std::find(roles.begin(), roles.end(), p.role);
    if (it == roles.end()) it = roles.insert(roles.end(), p.role);
    role_id.push_back(static_cast<int>(it - roles.begin()));
    name.push_back(p.name);
    bone.push_back(p.bone);
    role.push_back(p.role);
  }
  describe_frame(d.field_data, frame);
  d.point_strings = {{"landmark_name", name}, {"bone_name", bone}, {"role_name", role}};
  d.point_data.push_back(DataField::scalar("role_id", ids(role_id), true));
  d.field_data.strings.push_back(names_of("role_names", roles));
  describe_arrays(d.field_data, {
      {"landmark_name", "name", "the landmark: bone.feature, e.g. T7.center, rib_L6.head"},
      {"bone_name", "name", "the bone the landmark belongs to"},
      {"role_name", "name", "annotated (from the radiographs), target (what the fit pulls towards), fitted (on the fitted model) or template"},
      {"role_id", "index", "index into role_names"},
      {"role_names", "name", "role names indexed by role_id"},
  });
  return d;
}

std::vector<NamedPoint> template_landmarks(const TorsoTemplate& t, const std::string& role) {
  std::vector<NamedPoint> out;
  for (const Landmark& l : t.landmarks) out.push_back({l.name, role, l.bone, l.position});
  return out;
}

}  // namespace torsomorph
