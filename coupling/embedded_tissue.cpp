#include "coupling/embedded_tissue.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/parallel.h"


namespace torsomorph {

EmbeddedTissue::EmbeddedTissue(TetElasticity elasticity, std::vector<int> node_body, const std::vector<Pose>& bodies,
                               int first_free_node)
    : elasticity_(std::move(elasticity)) {
  const TetMesh& mesh = elasticity_.mesh();
  if (static_cast<int>(node_body.size()) != mesh.num_nodes()) {
    throw std::invalid_argument("embedded tissue: " + std::to_string(node_body.size()) + " node bindings for " +
                                std::to_string(mesh.num_nodes()) + " nodes");
  }
  nodes_ = EmbeddedNodes(std::move(node_body), mesh.nodes, bodies, first_free_node);
  rigid_.assign(static_cast<size_t>(mesh.num_tets()), 0);
  for (int e = 0; e < mesh.num_tets(); ++e) {
    const int b0 = nodes_.body(mesh.tets(0, e));
    bool same = b0 != kFreeNode;
    for (int k = 1; k < 4 && same; ++k) same = nodes_.body(mesh.tets(k, e)) == b0;
    rigid_[static_cast<size_t>(e)] = same;
  }
}

Matrix3x4d EmbeddedTissue::element_positions(const Configuration& q, int e) const {
  Matrix3x4d xe;
  for (int a = 0; a < 4; ++a) xe.col(a) = nodes_.position(q, elasticity_.mesh().tets(a, e));
  return xe;
}

EmbeddedNodes::Group EmbeddedTissue::element_group(int e, const DofLayout& dofs) const {
  const int tet[4] = {elasticity_.mesh().tets(0, e), elasticity_.mesh().tets(1, e), elasticity_.mesh().tets(2, e),
                      elasticity_.mesh().tets(3, e)};
  return nodes_.group(tet, 4, dofs);
}

double EmbeddedTissue::element(const Configuration& q, int e, const EmbeddedNodes::Group& group, EmbeddedNodes::LocalVector& g,
                               EmbeddedNodes::LocalMatrix* H, PsdProjection projection) const {
  Vector12d gx;
  Matrix12d Hx;
  const double energy = elasticity_.derivatives(e, element_positions(q, e), gx, H ? &Hx : nullptr, projection);
  nodes_.pull_back(q, group, gx, Hx, g, H, projection);
  return energy;
}

namespace {

// Elements per chunk and chunks in flight: computed in parallel into per-element slots
// (compute of one chunk beside the emit of the one before), then combined in element order.
constexpr int kChunk = 512;
constexpr int kBuffers = 4;
constexpr int kGrain = 64;

// compute(e, slot) for the elements that are not rigid, chunk by chunk and in parallel, and
// emit(e, slot) for the same elements in element order; slot < kChunk * kBuffers.
template <class Compute, class Emit>
void in_chunks(int n, const std::vector<char>& rigid, int threads, Compute&& compute, Emit&& emit) {
  const int chunks = (n + kChunk - 1) / kChunk;
  ordered_chunks(
      chunks, kBuffers, threads,
      [&](int c, int buffer) {
        for (int e = c * kChunk, end = std::min(n, e + kChunk); e < end; ++e) {
          if (!rigid[static_cast<size_t>(e)]) compute(e, buffer * kChunk + (e - c * kChunk));
        }
      },
      [&](int c, int buffer) {
        for (int e = c * kChunk, end = std::min(n, e + kChunk); e < end; ++e) {
          if (!rigid[static_cast<size_t>(e)]) emit(e, buffer * kChunk + (e - c * kChunk));
        }
      });
}

}  // namespace

double EmbeddedTissue::element_into(const Configuration& q, int e, EmbeddedNodes::Group& group, EmbeddedNodes::LocalVector& g,
                                    EmbeddedNodes::LocalMatrix* H, PsdProjection projection) const {
  group = element_group(e, q.layout());
  return element(q, e, group, g, H, projection);
}

double EmbeddedTissue::value(const Configuration& q) const {
  const int n = elasticity_.num_elements();
  std::vector<double> energy(static_cast<size_t>(n), 0.0);
  parallel_ranges(n, 4 * kGrain, threads_, [&](int begin, int end) {
    for (int e = begin; e < end; ++e) {
      if (!rigid_[static_cast<size_t>(e)]) energy[static_cast<size_t>(e)] = elasticity_.energy(e, element_positions(q, e));
    }
  });
  double sum = 0.0;
  for (double v : energy) sum += v;
  return sum;
}

void EmbeddedTissue::add_gradient(const Configuration& q, Eigen::Ref<Eigen::VectorXd> g) const {
  struct Slot {
    EmbeddedNodes::Group group;
    EmbeddedNodes::LocalVector g;
  };
  const int n = elasticity_.num_elements();
  std::vector<Slot> slots(static_cast<size_t>(std::min(n, kChunk * kBuffers)));
  in_chunks(
      n, rigid_, threads_,
      [&](int e, int i) { element_into(q, e, slots[static_cast<size_t>(i)].group, slots[static_cast<size_t>(i)].g, nullptr, PsdProjection::kNone); },
      [&](int, int i) {
        const Slot& s = slots[static_cast<size_t>(i)];
        for (int k = 0; k < s.group.size; ++k) g(s.group.dofs[k]) += s.g(k);
      });
}

void EmbeddedTissue::add_hessian(const Configuration& q, PsdProjection projection, HessianSink& sink) const {
  struct Slot {
    EmbeddedNodes::Group group;
    EmbeddedNodes::LocalVector g;
    EmbeddedNodes::LocalMatrix H;
  };
  const int n = elasticity_.num_elements();
  if (!sink.wants_values()) {  // the pattern only: the dof lists, no element computed
    EmbeddedNodes::LocalMatrix zero;
    for (int e = 0; e < n; ++e) {
      if (rigid_[static_cast<size_t>(e)]) continue;
      const EmbeddedNodes::Group l = element_group(e, q.layout());
      zero.setZero(l.size, l.size);
      sink.add(std::span<const int>(l.dofs, static_cast<size_t>(l.size)), zero);
    }
    return;
  }
  std::vector<Slot> slots(static_cast<size_t>(std::min(n, kChunk * kBuffers)));
  in_chunks(
      n, rigid_, threads_,
      [&](int e, int i) {
        Slot& s = slots[static_cast<size_t>(i)];
        element_into(q, e, s.group, s.g, &s.H, projection);
      },
      [&](int, int i) {
        const Slot& s = slots[static_cast<size_t>(i)];
        sink.add(std::span<const int>(s.group.dofs, static_cast<size_t>(s.group.size)), s.H);
      });
}

double EmbeddedTissue::add_all(const Configuration& q, Eigen::Ref<Eigen::VectorXd> g, PsdProjection projection,
                               HessianSink& sink) const {
  if (!sink.wants_values()) return Energy::add_all(q, g, projection, sink);
  struct Slot {
    EmbeddedNodes::Group group;
    EmbeddedNodes::LocalVector g;
    EmbeddedNodes::LocalMatrix H;
    double energy = 0.0;
  };
  const int n = elasticity_.num_elements();
  std::vector<Slot> slots(static_cast<size_t>(std::min(n, kChunk * kBuffers)));
  double energy = 0.0;
  in_chunks(
      n, rigid_, threads_,
      [&](int e, int i) {
        Slot& s = slots[static_cast<size_t>(i)];
        s.energy = element_into(q, e, s.group, s.g, &s.H, projection);
      },
      [&](int, int i) {
        const Slot& s = slots[static_cast<size_t>(i)];
        energy += s.energy;
        for (int k = 0; k < s.group.size; ++k) g(s.group.dofs[k]) += s.g(k);
        sink.add(std::span<const int>(s.group.dofs, static_cast<size_t>(s.group.size)), s.H);
      });
  return energy;
}

}  // namespace torsomorph
