#include "experiments/spine_chain.h"

#include <cmath>
#include <stdexcept>

#include "core/so3.h"
#include "meshing/template_generator.h"

namespace torsomorph {

const std::vector<std::string>& vertebra_names() { return template_vertebra_names(); }

int SpineChain::index(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  throw std::invalid_argument("no vertebra named '" + name + "'");
}

SpineChain make_spine_chain(double t1_l5_length, double kyphosis_deg, double lordosis_deg) {
  constexpr double kPi = 3.14159265358979323846;
  // Posterior body heights [mm]: thoracic T1..T12 rising linearly 14.3 -> 22.7 (Panjabi 1991),
  // lumbar L1..L5 from Panjabi 1992; disc heights 2.7 -> 5.4 mm (thoracic) and 8 -> 11.4 mm (lumbar).
  std::vector<double> body(17), disc(16);
  for (int i = 0; i < 12; ++i) body[static_cast<size_t>(i)] = 14.3 + (22.7 - 14.3) * i / 11.0;
  const double lumbar[5] = {23.8, 24.3, 23.8, 24.1, 22.9};
  for (int i = 0; i < 5; ++i) body[static_cast<size_t>(12 + i)] = lumbar[i];
  for (int i = 0; i < 11; ++i) disc[static_cast<size_t>(i)] = 2.7 + (5.4 - 2.7) * i / 10.0;
  for (int i = 0; i < 5; ++i) disc[static_cast<size_t>(11 + i)] = 8.0 + (11.4 - 8.0) * i / 4.0;
  std::vector<double> segment(16);  // centre-to-centre distances
  double total = 0.0;
  for (int i = 0; i < 16; ++i) {
    segment[static_cast<size_t>(i)] = 0.5 * body[static_cast<size_t>(i)] + disc[static_cast<size_t>(i)] +
                                      0.5 * body[static_cast<size_t>(i + 1)];
    total += segment[static_cast<size_t>(i)];
  }
  // Sagittal tilt a_i of each vertebra's superior axis about x, positive = tipped
  // posteriorly: the kyphosis spread evenly from T1 (tipped anteriorly by k/2) to T12
  // (posteriorly by k/2), the lordosis from T12 down to L5 (k/2 - l).
  std::vector<double> angle(17);
  const double k = kyphosis_deg * kPi / 180.0, l = lordosis_deg * kPi / 180.0;
  for (int i = 0; i < 17; ++i) {
    angle[static_cast<size_t>(i)] = i <= 11 ? -0.5 * k + k * i / 11.0 : 0.5 * k - l * (i - 11) / 5.0;
  }
  SpineChain chain;
  chain.names = vertebra_names();
  std::vector<Pose> poses(17);
  Eigen::Vector3d p(0.0, 0.0, 0.0);
  const double scale = t1_l5_length / (total * 1e-3);
  for (int i = 0; i < 17; ++i) {
    // Superior axis of vertebra i: tilted in the sagittal plane by its tangent angle.
    const double a = angle[static_cast<size_t>(i)];
    Pose X;
    X.R = exp_so3(Eigen::Vector3d(-a, 0.0, 0.0));
    X.t = p;
    poses[static_cast<size_t>(i)] = X;
    if (i < 16) {
      const double mid = 0.5 * (angle[static_cast<size_t>(i)] + angle[static_cast<size_t>(i + 1)]);
      const Eigen::Vector3d down = exp_so3(Eigen::Vector3d(-mid, 0.0, 0.0)) * Eigen::Vector3d(0.0, -1.0, 0.0);
      p += scale * segment[static_cast<size_t>(i)] * 1e-3 * down;
    }
  }
  // L5 centre 0.9 m above the floor: a torso in model space, not at the origin.
  const Eigen::Vector3d lift(0.0, 0.9 - p.y(), -p.z());
  for (Pose& X : poses) X.t += lift;
  chain.rest = Configuration(poses, Eigen::Matrix3Xd(3, 0));
  for (int i = 0; i < 16; ++i) {
    const Pose& A = poses[static_cast<size_t>(i)];
    const Pose& B = poses[static_cast<size_t>(i + 1)];
    Pose J;
    J.t = 0.5 * (A.t + B.t);
    J.R = A.R * exp_so3(0.5 * log_so3(A.R.transpose() * B.R));
    const JointStiffness stiff = i + 1 >= 12 ? JointStiffness::lumbar() : JointStiffness::thoracic();
    chain.joints.add_at_rest(chain.names[static_cast<size_t>(i)] + "-" + chain.names[static_cast<size_t>(i + 1)],
                             chain.rest, i, i + 1, J, stiff);
  }
  return chain;
}

std::vector<int> add_scoliosis_targets(SpineChain& chain, double apex_rotation_weight) {
  std::vector<int> ids;
  auto pose_of = [&](const std::string& n) { return chain.rest.body(chain.index(n)); };
  // Patient's right is -x.
  Pose t1 = pose_of("T1");
  t1.t += Eigen::Vector3d(-0.010, -0.004, 0.0);
  Pose t8 = pose_of("T8");
  t8.t += Eigen::Vector3d(-0.030, -0.003, 0.004);
  t8.R = t8.R * exp_so3(Eigen::Vector3d(0.0, 0.30, 0.12));  // axial rotation 17 deg, bending 7 deg
  const Pose l5 = pose_of("L5");
  const TargetWeights end{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d(100.0, 100.0, 1e3)};
  const TargetWeights apex{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(apex_rotation_weight)};
  const TargetWeights base{Eigen::Vector3d::Constant(1e5), Eigen::Vector3d::Constant(1e5)};
  ids.push_back(chain.targets.add("T1", Frame{chain.index("T1"), Pose{}}, t1, end));
  ids.push_back(chain.targets.add("T8", Frame{chain.index("T8"), Pose{}}, t8, apex));
  ids.push_back(chain.targets.add("L5", Frame{chain.index("L5"), Pose{}}, l5, base));
  return ids;
}

}  // namespace torsomorph
