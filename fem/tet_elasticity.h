#pragma once
/// @file
/// Hyperelastic linear tetrahedra: per-element energy, gradient and 12 x 12 Hessian with
/// respect to the element's node positions.

#include <vector>

#include "core/energy.h"
#include "fem/material.h"
#include "fem/stable_neo_hookean.h"
#include "fem/tet_geometry.h"
#include "core/tet_mesh.h"

namespace torsomorph {

/// The elastic energy of a tetrahedral mesh with one Stable Neo-Hookean material per region:
/// E = sum_e V_e psi_r(e)(F_e), F_e = D(x_e) D(X_e)^{-1}, V_e the rest volume.
class TetElasticity {
 public:
  /// Validates the mesh (indices, regions, positive rest volumes) and the materials; throws
  /// std::invalid_argument naming the element or material at fault.
  TetElasticity(TetMesh mesh, std::vector<Material> materials);

  const TetMesh& mesh() const { return mesh_; }
  const std::vector<Material>& materials() const { return materials_; }
  int num_elements() const { return mesh_.num_tets(); }
  double rest_volume(int e) const { return volume_[static_cast<size_t>(e)]; }

  /// Positions of element e's nodes taken from the columns of `x` (3 x num_nodes).
  Matrix3x4d gather(int e, const Eigen::Ref<const Eigen::Matrix3Xd>& x) const;
  Eigen::Matrix3d deformation_gradient(int e, const Matrix3x4d& xe) const;
  /// Strain energy density psi(F_e) [J/m^3].
  double energy_density(int e, const Matrix3x4d& xe) const;

  /// V_e psi(F_e) [J].
  double energy(int e, const Matrix3x4d& xe) const;
  /// Energy, gradient (node-major: x0, y0, z0, x1, ...) and, if H is given, the Hessian.
  /// With a projection, dP/dF is projected to PSD before the 9 -> 12 map, so H is PSD.
  double derivatives(int e, const Matrix3x4d& xe, Vector12d& g, Matrix12d* H, PsdProjection projection) const;

 private:
  TetMesh mesh_;
  std::vector<Material> materials_;
  std::vector<StableNeoHookean> models_;
  std::vector<Eigen::Matrix3d> dm_inverse_;
  std::vector<double> volume_;
};

}  // namespace torsomorph
