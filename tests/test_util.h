#pragma once
// Seeded random configurations shared by the tests.

#include <cstdint>
#include <random>

#include "core/configuration.h"
#include "core/so3.h"

namespace torsomorph::test {

class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo = -1.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Eigen::Vector3d vector(double scale = 1.0) { return scale * Eigen::Vector3d(uniform(), uniform(), uniform()); }
  /// A random rotation (angle up to ~ max_angle).
  Eigen::Matrix3d rotation(double max_angle = 3.0) { return exp_so3(vector(max_angle / 1.7320508075688772)); }
  Pose pose(double translation = 0.2, double max_angle = 3.0) { return {rotation(max_angle), vector(translation)}; }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

}  // namespace torsomorph::test
