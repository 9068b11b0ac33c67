#include "fem/tet_elasticity.h"

#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace torsomorph {

TetElasticity::TetElasticity(TetMesh mesh, std::vector<Material> materials)
    : mesh_(std::move(mesh)), materials_(std::move(materials)) {
  if (materials_.empty()) throw std::invalid_argument("tetrahedral mesh: no materials given");
  for (const Material& m : materials_) {
    m.validate();
    models_.emplace_back(m);
  }
  const int n = mesh_.num_tets();
  if (mesh_.region.size() != n) {
    throw std::invalid_argument("tetrahedral mesh: " + std::to_string(mesh_.region.size()) + " region indices for " +
                                std::to_string(n) + " elements");
  }
  dm_inverse_.resize(static_cast<size_t>(n));
  volume_.resize(static_cast<size_t>(n));
  for (int e = 0; e < n; ++e) {
    for (int k = 0; k < 4; ++k) {
      const int v = mesh_.tets(k, e);
      if (v < 0 || v >= mesh_.num_nodes()) {
        throw std::invalid_argument("tetrahedral mesh: element " + std::to_string(e) + " names node " +
                                    std::to_string(v) + " of " + std::to_string(mesh_.num_nodes()));
      }
    }
    const int r = mesh_.region(e);
    if (r < 0 || r >= static_cast<int>(materials_.size())) {
      throw std::invalid_argument("tetrahedral mesh: element " + std::to_string(e) + " has region " +
                                  std::to_string(r) + " but there are " + std::to_string(materials_.size()) +
                                  " materials");
    }
    const Matrix3x4d X = gather(e, mesh_.nodes);
    const Eigen::Matrix3d Dm = tet_edge_matrix(X);
    const double V = Dm.determinant() / 6.0;
    if (!(V > 0.0)) {
      throw std::invalid_argument("tetrahedral mesh: element " + std::to_string(e) +
                                  " has non-positive rest volume " + std::to_string(V));
    }
    volume_[static_cast<size_t>(e)] = V;
    dm_inverse_[static_cast<size_t>(e)] = Dm.inverse();
  }
}

Matrix3x4d TetElasticity::gather(int e, const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  Matrix3x4d xe;
  for (int k = 0; k < 4; ++k) xe.col(k) = x.col(mesh_.tets(k, e));
  return xe;
}

Eigen::Matrix3d TetElasticity::deformation_gradient(int e, const Matrix3x4d& xe) const {
  return tet_edge_matrix(xe) * dm_inverse_[static_cast<size_t>(e)];
}

double TetElasticity::energy_density(int e, const Matrix3x4d& xe) const {
  return models_[static_cast<size_t>(mesh_.region(e))].energy_density(deformation_gradient(e, xe));
}

double TetElasticity::energy(int e, const Matrix3x4d& xe) const { return rest_volume(e) * energy_density(e, xe); }

double TetElasticity::derivatives(int e, const Matrix3x4d& xe, Vector12d& g, Matrix12d* H,
                                  PsdProjection projection) const {
  const StableNeoHookean& model = models_[static_cast<size_t>(mesh_.region(e))];
  const Eigen::Matrix3d F = deformation_gradient(e, xe);
  const double V = rest_volume(e);
  // dF/dx = B (tet_deformation_gradient_map) has the structure B(3j + i, 3a + i) = G(a, j),
  // G the shape-function gradients (rows 1-3: Dm^-1; row 0: minus their sum). The products
  // B^T P and B^T dP/dF B are formed block by block from G (about a third of the dense
  // products' flops, and no general matrix product for these sizes).
  const Eigen::Matrix3d& Dinv = dm_inverse_[static_cast<size_t>(e)];
  Eigen::Matrix<double, 4, 3> G;
  G.bottomRows<3>() = Dinv;
  G.row(0) = -Dinv.colwise().sum();
  const Eigen::Matrix3d P = model.stress(F);
  for (int a = 0; a < 4; ++a) g.segment<3>(3 * a) = V * (P * G.row(a).transpose());
  if (H) {
    const Matrix9d dPdF = model.stress_derivative(F, projection);
    Eigen::Matrix<double, 9, 12> T;  // dP/dF B
    for (int b = 0; b < 4; ++b) {
      T.middleCols<3>(3 * b).noalias() = G(b, 0) * dPdF.middleCols<3>(0) + G(b, 1) * dPdF.middleCols<3>(3) + G(b, 2) * dPdF.middleCols<3>(6);
    }
    for (int a = 0; a < 4; ++a) {
      H->middleRows<3>(3 * a).noalias() = (V * G(a, 0)) * T.middleRows<3>(0) + (V * G(a, 1)) * T.middleRows<3>(3) + (V * G(a, 2)) * T.middleRows<3>(6);
    }
  }
  return V * model.energy_density(F);
}

}  // namespace torsomorph
