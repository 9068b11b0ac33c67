#include "experiments/random_system.h"

#include <algorithm>
#include <random>
#include <string>

#include "core/so3.h"

namespace torsomorph {

RandomSystem make_random_system(int bodies, int extra_joints, double target_fraction, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  RandomSystem s;
  std::vector<Pose> poses(static_cast<size_t>(bodies));
  for (Pose& X : poses) {
    X.t = 0.25 * vec();
    X.R = exp_so3(3.0 * vec());
  }
  s.rest = Configuration(poses, Eigen::Matrix3Xd(3, 0));
  auto stiffness = [&] { return JointStiffness::thoracic().scaled(std::pow(2.0, u(rng))); };
  auto add_joint = [&](int a, int b) {
    Pose J;
    J.t = 0.5 * (poses[static_cast<size_t>(a)].t + poses[static_cast<size_t>(b)].t);
    J.R = exp_so3(3.0 * vec());
    s.joints.add_at_rest("j" + std::to_string(s.joints.size()), s.rest, a, b, J, stiffness());
  };
  for (int b = 1; b < bodies; ++b) add_joint(static_cast<int>(rng() % static_cast<std::uint64_t>(b)), b);
  for (int k = 0; k < extra_joints; ++k) {
    const int a = static_cast<int>(rng() % static_cast<std::uint64_t>(bodies));
    // a near partner: the closest of a few random candidates
    int best = -1;
    double best_d = 1e300;
    for (int c = 0; c < 8; ++c) {
      const int b = static_cast<int>(rng() % static_cast<std::uint64_t>(bodies));
      if (b == a) continue;
      const double d = (poses[static_cast<size_t>(a)].t - poses[static_cast<size_t>(b)].t).norm();
      if (d < best_d) best = b, best_d = d;
    }
    if (best >= 0) add_joint(a, best);
  }
  const int n_targets = std::max(1, static_cast<int>(target_fraction * bodies));
  for (int k = 0; k < n_targets; ++k) {
    const int b = static_cast<int>(rng() % static_cast<std::uint64_t>(bodies));
    Pose T = poses[static_cast<size_t>(b)];
    T.t += 0.02 * vec() / std::sqrt(3.0);
    T.R = T.R * exp_so3(0.3 * vec() / std::sqrt(3.0));
    s.targets.add("t" + std::to_string(k), Frame{b, Pose{}}, T,
                  TargetWeights{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(1e3)});
  }
  return s;
}

}  // namespace torsomorph
