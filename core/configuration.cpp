#include "core/configuration.h"

#include <stdexcept>
#include <string>

#include "core/so3.h"

namespace torsomorph {

DofLayout::DofLayout(int num_bodies, int num_nodes) : num_bodies_(num_bodies), num_nodes_(num_nodes) {
  if (num_bodies < 0 || num_nodes < 0) {
    throw std::invalid_argument("DofLayout: negative count of bodies or nodes");
  }
}

Configuration::Configuration(std::vector<Pose> bodies, Eigen::Matrix3Xd nodes)
    : layout_(static_cast<int>(bodies.size()), static_cast<int>(nodes.cols())),
      bodies_(std::move(bodies)),
      nodes_(std::move(nodes)) {}

void Configuration::retract(const Eigen::Ref<const Eigen::VectorXd>& dx, double s) {
  if (dx.size() != layout_.size()) {
    throw std::invalid_argument("Configuration::retract: increment has " + std::to_string(dx.size()) +
                                " entries, the layout " + std::to_string(layout_.size()));
  }
  for (int b = 0; b < num_bodies(); ++b) {
    Pose& X = bodies_[static_cast<size_t>(b)];
    X.t += s * dx.segment<3>(layout_.body_translation(b));
    X.R = orthonormalized(X.R * exp_so3(s * dx.segment<3>(layout_.body_rotation(b))));
  }
  for (int n = 0; n < num_nodes(); ++n) {
    nodes_.col(n) += s * dx.segment<3>(layout_.node(n));
  }
}

Configuration Configuration::retracted(const Eigen::Ref<const Eigen::VectorXd>& dx, double s) const {
  Configuration moved = *this;
  moved.retract(dx, s);
  return moved;
}

}  // namespace torsomorph
