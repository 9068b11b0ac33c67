#include "experiments/fit/template_scaling.h"

#include <stdexcept>
#include <string>

namespace torsomorph {

namespace {

// Frame through the scaling: superior axis like a normal (S^-1), lateral axis like a
// tangent (S), made orthonormal.
Pose scaled_frame(const Pose& X, const Eigen::Vector3d& s, const Eigen::Vector3d& offset) {
  Pose Y;
  Y.t = s.cwiseProduct(X.t) + offset;
  const Eigen::Vector3d y = X.R.col(1).cwiseQuotient(s).normalized();
  Eigen::Vector3d x = s.cwiseProduct(X.R.col(0));
  x = (x - x.dot(y) * y).normalized();
  Y.R.col(0) = x;
  Y.R.col(1) = y;
  Y.R.col(2) = x.cross(y);
  return Y;
}

void scale_mesh(TriangleMesh& m, const Eigen::Vector3d& s, const Eigen::Vector3d& offset) {
  for (int i = 0; i < m.num_vertices(); ++i) m.vertices.col(i) = s.cwiseProduct(m.vertices.col(i)) + offset;
}

}  // namespace

TorsoTemplate scaled_template(const TorsoTemplate& tpl, const Eigen::Vector3d& s, const Eigen::Vector3d& offset) {
  if (!(s.minCoeff() > 0.0) || !s.allFinite()) throw std::invalid_argument("template scale must be positive and finite");
  TorsoTemplate t = tpl;
  for (TemplateBone& b : t.bones) {
    b.frame = scaled_frame(b.frame, s, offset);
    scale_mesh(b.surface, s, offset);
    for (TriangleMesh& c : b.cores) scale_mesh(c, s, offset);
    for (Eigen::Vector3d& a : b.anchors) a = s.cwiseProduct(a) + offset;
  }
  for (TemplateJoint& j : t.joints) j.frame = scaled_frame(j.frame, s, offset);
  for (Landmark& l : t.landmarks) {
    l.position = s.cwiseProduct(l.position) + offset;
    if (l.normal.squaredNorm() > 0.0) l.normal = l.normal.cwiseQuotient(s).normalized();
    l.width *= s.x();
    l.depth *= s.z();
  }
  for (int n = 0; n < t.tissue.mesh.num_nodes(); ++n) {
    t.tissue.mesh.nodes.col(n) = s.cwiseProduct(t.tissue.mesh.nodes.col(n)) + offset;
  }
  scale_mesh(t.tissue.skin, s, offset);
  for (TissueRegion& r : t.tissue.regions) scale_mesh(r.surface, s, offset);
  return t;
}

double template_rib_cage_width(const TorsoTemplate& tpl, int level) {
  const int l = tpl.bone_index("rib_L" + std::to_string(level)), r = tpl.bone_index("rib_R" + std::to_string(level));
  if (l < 0 || r < 0) throw std::invalid_argument("the template has no ribs at level " + std::to_string(level));
  return tpl.bones[static_cast<size_t>(l)].surface.vertices.row(0).maxCoeff() -
         tpl.bones[static_cast<size_t>(r)].surface.vertices.row(0).minCoeff();
}

}  // namespace torsomorph
