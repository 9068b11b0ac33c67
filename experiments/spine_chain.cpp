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
  // The built-in template's spine, scaled to the requested T1-L5 arc length.
  TemplateParameters params;
  params.kyphosis_deg = kyphosis_deg;
  params.lordosis_deg = lordosis_deg;
  std::vector<Pose> poses = template_spine_frames(params);
  double arc = 0.0;
  for (size_t i = 0; i + 1 < poses.size(); ++i) arc += (poses[i + 1].t - poses[i].t).norm();
  const double scale = t1_l5_length / arc;  // mm -> m included
  for (Pose& X : poses) X.t = scale * X.t + Eigen::Vector3d(0.0, 0.9, 0.0);  // L5 centre 0.9 m above the floor
  SpineChain chain;
  chain.names = vertebra_names();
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
