#include "anatomy/template_binary.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace torsomorph {

namespace {

// Format tag and version; the version changes with any change of the layout below.
constexpr char kMagic[8] = {'T', 'M', 'T', 'P', 'L', 'B', 'I', 'N'};
constexpr std::uint32_t kVersion = 1;
// Written after the version: 1 in the machine's byte order (a record of another order fails).
constexpr std::uint32_t kByteOrder = 1;

// Writes the fields visit() hands it.
class Writer {
 public:
  template <class T>
  void scalar(const T& v) {
    static_assert(std::is_arithmetic_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void flag(const bool& v) { scalar<std::uint8_t>(v ? 1 : 0); }
  void text(const std::string& s) {
    scalar(static_cast<std::uint64_t>(s.size()));
    out_.append(s);
  }
  template <class Derived>
  void matrix(const Eigen::PlainObjectBase<Derived>& m) {
    scalar(static_cast<std::int64_t>(m.rows()));
    scalar(static_cast<std::int64_t>(m.cols()));
    out_.append(reinterpret_cast<const char*>(m.data()), sizeof(typename Derived::Scalar) * static_cast<size_t>(m.size()));
  }
  template <class V, class F>
  void list(const V& items, F&& each) {
    scalar(static_cast<std::uint64_t>(items.size()));
    for (const auto& item : items) each(item);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads them back in the same order, every size checked against the bytes left.
class Reader {
 public:
  explicit Reader(const std::string& bytes) : p_(bytes.data()), end_(bytes.data() + bytes.size()) {}
  template <class T>
  void scalar(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    take(&v, sizeof v);
  }
  template <class T>
  T scalar() {
    T v;
    scalar(v);
    return v;
  }
  void flag(bool& v) { v = scalar<std::uint8_t>() != 0; }
  void text(std::string& s) {
    s.assign(count(1), '\0');
    take(s.data(), s.size());
  }
  template <class Derived>
  void matrix(Eigen::PlainObjectBase<Derived>& m) {
    using Scalar = typename Derived::Scalar;
    const std::int64_t rows = scalar<std::int64_t>(), cols = scalar<std::int64_t>();
    const std::int64_t left = static_cast<std::int64_t>((end_ - p_) / static_cast<std::ptrdiff_t>(sizeof(Scalar)));
    if (rows < 0 || cols < 0 || (rows > 0 && cols > left / rows)) fail("a matrix larger than the record");
    if ((Derived::RowsAtCompileTime != Eigen::Dynamic && rows != Derived::RowsAtCompileTime) ||
        (Derived::ColsAtCompileTime != Eigen::Dynamic && cols != Derived::ColsAtCompileTime)) {
      fail("a matrix of the wrong shape");
    }
    m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    take(m.data(), sizeof(Scalar) * static_cast<size_t>(m.size()));
  }
  // Every item takes at least 8 bytes but the ints of node_bone: a count is refused before
  // anything is allocated when the bytes left cannot hold it.
  template <class V, class F>
  void list(V& items, F&& each) {
    items.resize(count(sizeof(typename V::value_type) < 8 ? sizeof(typename V::value_type) : 8));
    for (auto& item : items) each(item);
  }
  void expect_end() const {
    if (p_ != end_) fail("bytes after the end of the record");
  }
  [[noreturn]] static void fail(const std::string& what) { throw std::runtime_error("not a template record: " + what); }

 private:
  size_t count(size_t item_bytes) {
    const std::uint64_t n = scalar<std::uint64_t>();
    if (n > static_cast<std::uint64_t>(end_ - p_) / item_bytes) fail("a count larger than the record");
    return static_cast<size_t>(n);
  }
  void take(void* to, size_t n) {
    if (static_cast<size_t>(end_ - p_) < n) fail("truncated");
    if (n) std::memcpy(to, p_, n);
    p_ += n;
  }
  const char* p_;
  const char* end_;
};

// Every field, in the record's order, for writing (Io = Writer, T = const TorsoTemplate) and
// reading (Reader, TorsoTemplate): one list of fields, so that the two cannot disagree.
template <class Io, class T>
void visit(Io& io, T& t) {
  auto pose = [&](auto& p) {
    io.matrix(p.R);
    io.matrix(p.t);
  };
  auto mesh = [&](auto& m) {
    io.matrix(m.vertices);
    io.matrix(m.triangles);
  };
  io.list(t.bones, [&](auto& b) {
    io.text(b.name);
    io.text(b.kind);
    pose(b.frame);
    mesh(b.surface);
    io.list(b.cores, mesh);
    io.list(b.anchors, [&](auto& a) { io.matrix(a); });
  });
  io.list(t.joints, [&](auto& j) {
    io.text(j.name);
    io.text(j.kind);
    io.text(j.bone_a);
    io.text(j.bone_b);
    pose(j.frame);
    io.matrix(j.stiffness);
    io.flag(j.replaces_tissue);
    io.text(j.source);
  });
  io.list(t.landmarks, [&](auto& l) {
    io.text(l.name);
    io.text(l.bone);
    io.matrix(l.position);
    io.matrix(l.normal);
    io.scalar(l.width);
    io.scalar(l.depth);
  });
  auto& s = t.tissue;
  io.matrix(s.mesh.nodes);
  io.matrix(s.mesh.tets);
  io.matrix(s.mesh.region);
  io.list(s.materials, [&](auto& m) {
    io.text(m.name);
    io.scalar(m.youngs_modulus);
    io.scalar(m.poisson_ratio);
  });
  io.list(s.node_bone, [&](auto& b) { io.scalar(b); });
  mesh(s.skin);
  io.list(s.regions, [&](auto& r) {
    io.text(r.name);
    io.scalar(r.material);
    io.text(r.bone_a);
    io.text(r.bone_b);
    mesh(r.surface);
  });
  auto& p = t.parameters;
  io.scalar(p.age_years);
  io.scalar(p.stature_mm);
  io.scalar(p.rib_cage_width_mm);
  io.scalar(p.kyphosis_deg);
  io.scalar(p.lordosis_deg);
  io.scalar(p.vertebra_scale);
  io.text(p.resolution);
  io.scalar(p.max_tet_volume_mm3);
  io.text(t.generator);
}

}  // namespace

std::string template_to_bytes(const TorsoTemplate& t) {
  Writer w;
  for (char c : kMagic) w.scalar(c);
  w.scalar(kVersion);
  w.scalar(kByteOrder);
  visit(w, t);
  return w.take();
}

TorsoTemplate template_from_bytes(const std::string& bytes) {
  Reader r(bytes);
  for (char c : kMagic) {
    if (r.scalar<char>() != c) Reader::fail("no format tag");
  }
  if (r.scalar<std::uint32_t>() != kVersion) Reader::fail("another format version");
  if (r.scalar<std::uint32_t>() != kByteOrder) Reader::fail("another byte order");
  TorsoTemplate t;
  visit(r, t);
  r.expect_end();
  return t;
}

}  // namespace torsomorph
