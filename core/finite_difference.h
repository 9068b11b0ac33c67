#pragma once
/// @file
/// Central finite differences taken through `Configuration::retract`, the same pose update
/// the solver uses, for checking analytic gradients and Hessians.

#include <functional>

#include <Eigen/Core>

#include "core/configuration.h"

namespace torsomorph {

using ScalarFunction = std::function<double(const Configuration&)>;
using VectorFunction = std::function<Eigen::VectorXd(const Configuration&)>;

/// g_i ~= (f(q + h e_i) - f(q - h e_i)) / 2h.
Eigen::VectorXd fd_gradient(const ScalarFunction& f, const Configuration& q, double h = 1e-6);

/// Column i ~= (g(q + h e_i) - g(q - h e_i)) / 2h, then symmetrized.
/// The gradient at q + h e_i lives in the tangent space of the moved pose; for a rotation
/// increment the raw difference is H + (1/2)(antisymmetric Lie-bracket term), which the
/// symmetrization removes exactly (H itself is symmetric).
Eigen::MatrixXd fd_hessian_from_gradient(const VectorFunction& g, const Configuration& q, double h = 1e-6);

/// H_ij ~= [f(q + h e_i + h e_j) - f(q + h e_i - h e_j) - f(q - h e_i + h e_j) + f(q - h e_i - h e_j)] / 4h^2,
/// each point reached by one retract from q: the Hessian of dx -> f(retract(q, dx)) at 0.
Eigen::MatrixXd fd_hessian_from_energy(const ScalarFunction& f, const Configuration& q, double h = 1e-4);

/// ||a - b|| / max(||a||, ||b||, floor): the error measure of the derivative tests.
double relative_difference(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                           double floor = 1e-300);

}  // namespace torsomorph
