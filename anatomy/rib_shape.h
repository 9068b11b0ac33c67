#pragma once
/// @file
/// In-plane rib centrelines from the six-parameter model of Holcombe, Wang and Grotberg
/// (2016): span Sx, peak position (PkX, PkY) as fractions of Sx, proximal inner angle, and
/// the shapes Bp, Bd of the proximal and distal logarithmic spirals.

#include <vector>

#include <Eigen/Core>

namespace torsomorph {

struct RibShapeParameters {
  double span = 0.0;               ///< Sx [mm]: head to distal end
  double peak_x = 0.0;             ///< PkX
  double peak_y = 0.0;             ///< PkY
  double proximal_angle_deg = 0.0; ///< proxInnAngle
  double proximal_shape = 0.0;     ///< Bp
  double distal_shape = 0.0;       ///< Bd

  /// Adult female means of rib k (1..12) (Holcombe et al. 2016, J Biomech; coefficients of
  /// the public rib-fitter repository).
  static RibShapeParameters female_mean(int rib);
};

/// The centreline in the rib's own plane [mm], from the head at (0, 0) to the distal end at
/// (Sx, 0), through the peak (PkX Sx, PkY Sx) where the tangent is parallel to x:
///  - a straight segment from the head at the proximal inner angle to the x axis,
///  - tangent to a logarithmic spiral of shape Bp that reaches the peak with zero slope,
///  - then a logarithmic spiral of shape Bd from the peak to the distal end.
/// Our construction of the published primitives; `samples` points, evenly spaced in arc length.
std::vector<Eigen::Vector2d> rib_centreline(const RibShapeParameters& p, int samples = 60);

}  // namespace torsomorph
