// libFuzzer target: any bytes as a template.json, with its mesh files held in memory.
// The input is the JSON text, optionally followed by a NUL byte and mesh edits: groups of
// four bytes (which mesh, item, component, value) that spoil a coordinate, an index or a
// field value of the surfaces and the tissue mesh the JSON names. An input is refused
// with an InputError or accepted; an accepted template holds only valid indices, finite
// points and known bones. Anything else is a crash.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.h"
#include "anatomy/template_io.h"

namespace {

using torsomorph::DataField;
using torsomorph::TetGrid;
using torsomorph::TriangleMesh;

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_template: accepted template has %s\n", what);
    std::abort();
  }
}

double spoiled(std::uint8_t code) {
  switch (code % 6) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -1.0;
    case 3: return 1e9;
    case 4: return 0.0;
    default: return 2.5;
  }
}

// A closed, outward unit cube [mm].
TriangleMesh cube() {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) m.vertices.col(i) = Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  m.triangles.resize(3, 12);
  for (int t = 0; t < 12; ++t) m.triangles.col(t) = Eigen::Vector3i(f[t][0], f[t][1], f[t][2]);
  return m;
}

// The unit cube as five positive tetrahedra, with region 0 and bone -1 / 0 fields.
TetGrid block() {
  TetGrid g;
  g.points = cube().vertices;
  g.tets.resize(4, 5);
  g.tets.col(0) << 0, 1, 3, 5;
  g.tets.col(1) << 0, 3, 2, 6;
  g.tets.col(2) << 0, 5, 4, 6;
  g.tets.col(3) << 3, 5, 6, 7;
  g.tets.col(4) << 0, 3, 5, 6;
  for (int e = 0; e < 5; ++e) {
    const Eigen::Vector3d a = g.points.col(g.tets(0, e));
    const double v = (g.points.col(g.tets(1, e)) - a).cross(g.points.col(g.tets(2, e)) - a).dot(g.points.col(g.tets(3, e)) - a);
    if (v < 0.0) std::swap(g.tets(1, e), g.tets(2, e));
  }
  Eigen::VectorXd bone = Eigen::VectorXd::Constant(8, -1.0);
  bone(0) = 0.0;
  g.point_data = {DataField::scalar("bone", bone, true)};
  g.cell_data = {DataField::scalar("region", Eigen::VectorXd::Zero(5), true)};
  return g;
}

class MemoryFiles : public torsomorph::TemplateFiles {
 public:
  explicit MemoryFiles(const std::vector<std::uint8_t>& edits) : surface_(cube()), tissue_(block()) {
    for (size_t k = 0; k + 3 < edits.size(); k += 4) {
      const int item = edits[k + 1], component = edits[k + 2] % 4;
      const double value = spoiled(edits[k + 3]);
      switch (edits[k] % 5) {
        case 0: surface_.vertices(component % 3, item % 8) = value; break;
        case 1: surface_.triangles(component % 3, item % 12) = static_cast<int>(edits[k + 3]) - 3; break;
        case 2: tissue_.points(component % 3, item % 8) = value; break;
        case 3: tissue_.tets(component, item % 5) = static_cast<int>(edits[k + 3]) - 3; break;
        default:
          if (item % 2) tissue_.point_data[0].values(0, item % 8) = value;
          else tissue_.cell_data[0].values(0, item % 5) = value;
      }
    }
  }
  std::string name(const std::string& rel) const override { return rel; }
  std::string problem(const std::string& rel) const override { return rel.find("missing") != std::string::npos ? "no such file" : ""; }
  TriangleMesh surface(const std::string&) const override { return surface_; }
  TetGrid tissue(const std::string&) const override { return tissue_; }

 private:
  TriangleMesh surface_;
  TetGrid tissue_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  size_t n = 0;
  while (n < size && data[n] != 0) ++n;
  const std::string text(reinterpret_cast<const char*>(data), n);
  const std::vector<std::uint8_t> edits(data + std::min(size, n + 1), data + size);
  torsomorph::TorsoTemplate t;
  try {
    t = torsomorph::template_from_json(text, "template.json", MemoryFiles(edits));
  } catch (const torsomorph::InputError&) {
    return 0;
  }
  const int bones = static_cast<int>(t.bones.size());
  for (const auto& b : t.bones) {
    require(b.surface.vertices.allFinite(), "a non-finite surface point");
    require(b.surface.triangles.minCoeff() >= 0 && b.surface.triangles.maxCoeff() < b.surface.vertices.cols(), "a bad triangle");
    require(b.frame.t.allFinite() && b.frame.R.allFinite(), "a non-finite bone frame");
  }
  for (const auto& j : t.joints) {
    require(t.bone_index(j.bone_a) >= 0 && t.bone_index(j.bone_b) >= 0, "a joint with an unknown bone");
    require(j.stiffness.allFinite() && j.stiffness.minCoeff() >= 0.0, "a bad joint stiffness");
  }
  for (const auto& l : t.landmarks) {
    require(t.bone_index(l.bone) >= 0, "a landmark on an unknown bone");
    require(l.position.allFinite() && l.normal.allFinite(), "a non-finite landmark");
  }
  const auto& mesh = t.tissue.mesh;
  if (mesh.num_tets() > 0) {
    require(mesh.nodes.allFinite(), "a non-finite tissue node");
    require(mesh.tets.minCoeff() >= 0 && mesh.tets.maxCoeff() < mesh.num_nodes(), "a bad tetrahedron");
    require(static_cast<int>(t.tissue.node_bone.size()) == mesh.num_nodes(), "a node-bone list of the wrong size");
    for (int b : t.tissue.node_bone) require(b >= -1 && b < bones, "a node in an unknown bone");
    for (int e = 0; e < mesh.num_tets(); ++e) {
      require(mesh.region(e) >= 0 && mesh.region(e) < static_cast<int>(t.tissue.materials.size()), "a region without material");
    }
  }
  for (const auto& m : t.tissue.materials) {
    require(m.youngs_modulus > 0.0 && m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5, "a bad material");
  }
  return 0;
}
