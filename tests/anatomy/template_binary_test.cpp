#include "anatomy/template_binary.h"

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/template_fixture.h"

namespace torsomorph {
namespace {

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangles, b.triangles);
}

// Field by field, bit for bit.
void expect_same(const TorsoTemplate& a, const TorsoTemplate& b) {
  ASSERT_EQ(a.bones.size(), b.bones.size());
  for (size_t i = 0; i < a.bones.size(); ++i) {
    const TemplateBone &x = a.bones[i], &y = b.bones[i];
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.frame.R, y.frame.R);
    EXPECT_EQ(x.frame.t, y.frame.t);
    expect_same_mesh(x.surface, y.surface);
    ASSERT_EQ(x.cores.size(), y.cores.size());
    for (size_t k = 0; k < x.cores.size(); ++k) expect_same_mesh(x.cores[k], y.cores[k]);
    EXPECT_EQ(x.anchors, y.anchors);
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    const TemplateJoint &x = a.joints[i], &y = b.joints[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.bone_a, y.bone_a);
    EXPECT_EQ(x.bone_b, y.bone_b);
    EXPECT_EQ(x.frame.R, y.frame.R);
    EXPECT_EQ(x.frame.t, y.frame.t);
    EXPECT_EQ(x.stiffness, y.stiffness);
    EXPECT_EQ(x.replaces_tissue, y.replaces_tissue);
    EXPECT_EQ(x.source, y.source);
  }
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    const Landmark &x = a.landmarks[i], &y = b.landmarks[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.bone, y.bone);
    EXPECT_EQ(x.position, y.position);
    EXPECT_EQ(x.normal, y.normal);
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.depth, y.depth);
  }
  const TemplateTissue &s = a.tissue, &u = b.tissue;
  EXPECT_EQ(s.mesh.nodes, u.mesh.nodes);
  EXPECT_EQ(s.mesh.tets, u.mesh.tets);
  EXPECT_EQ(s.mesh.region, u.mesh.region);
  ASSERT_EQ(s.materials.size(), u.materials.size());
  for (size_t i = 0; i < s.materials.size(); ++i) {
    EXPECT_EQ(s.materials[i].name, u.materials[i].name);
    EXPECT_EQ(s.materials[i].youngs_modulus, u.materials[i].youngs_modulus);
    EXPECT_EQ(s.materials[i].poisson_ratio, u.materials[i].poisson_ratio);
  }
  EXPECT_EQ(s.node_bone, u.node_bone);
  expect_same_mesh(s.skin, u.skin);
  ASSERT_EQ(s.regions.size(), u.regions.size());
  for (size_t i = 0; i < s.regions.size(); ++i) {
    EXPECT_EQ(s.regions[i].name, u.regions[i].name);
    EXPECT_EQ(s.regions[i].material, u.regions[i].material);
    EXPECT_EQ(s.regions[i].bone_a, u.regions[i].bone_a);
    EXPECT_EQ(s.regions[i].bone_b, u.regions[i].bone_b);
    expect_same_mesh(s.regions[i].surface, u.regions[i].surface);
  }
  const TemplateParameters &p = a.parameters, &q = b.parameters;
  EXPECT_EQ(p.age_years, q.age_years);
  EXPECT_EQ(p.stature_mm, q.stature_mm);
  EXPECT_EQ(p.rib_cage_width_mm, q.rib_cage_width_mm);
  EXPECT_EQ(p.kyphosis_deg, q.kyphosis_deg);
  EXPECT_EQ(p.lordosis_deg, q.lordosis_deg);
  EXPECT_EQ(p.vertebra_scale, q.vertebra_scale);
  EXPECT_EQ(p.resolution, q.resolution);
  EXPECT_EQ(p.max_tet_volume_mm3, q.max_tet_volume_mm3);
  EXPECT_EQ(a.generator, b.generator);
}

// The built-in template with every field away from its default, each value distinct.
TorsoTemplate everything_set() {
  TorsoTemplate t = test::coarse_template();
  t.bones.front().anchors.push_back(Eigen::Vector3d(1.25, -2.5, 1e-300));
  t.joints.front().replaces_tissue = !t.joints.front().replaces_tissue;
  t.joints.back().source = std::string("with a \0 byte", 13);
  t.landmarks.front().width = 31.5;
  t.landmarks.front().depth = -0.0;
  t.parameters.age_years = 12.75;
  t.parameters.stature_mm = 1523.125;
  t.parameters.rib_cage_width_mm = 241.5;
  t.parameters.kyphosis_deg = 33.25;
  t.parameters.lordosis_deg = 51.5;
  t.parameters.vertebra_scale = 1.0625;
  t.parameters.max_tet_volume_mm3 = 4321.5;
  t.generator = "custom";
  return t;
}

TEST(TemplateBinary, TheRecordGivesBackEveryFieldBitForBit) {
  const TorsoTemplate t = everything_set();
  ASSERT_FALSE(t.tissue.regions.empty());
  ASSERT_FALSE(t.tissue.mesh.region.size() == 0);
  bool cores = false;
  for (const TemplateBone& b : t.bones) cores = cores || !b.cores.empty();
  ASSERT_TRUE(cores);
  const std::string bytes = template_to_bytes(t);
  const TorsoTemplate back = template_from_bytes(bytes);
  expect_same(t, back);
  EXPECT_EQ(template_to_bytes(back), bytes);
  // An empty template too.
  expect_same(TorsoTemplate{}, template_from_bytes(template_to_bytes(TorsoTemplate{})));
}

TEST(TemplateBinary, ATruncatedLongerOrForeignRecordIsRefused) {
  const std::string bytes = template_to_bytes(everything_set());
  // Cut anywhere (a spread of lengths, the header's and the end's included).
  for (size_t n : {size_t{0}, size_t{7}, size_t{12}, size_t{16}, size_t{23}, bytes.size() / 3, bytes.size() / 2, bytes.size() - 9,
                   bytes.size() - 1}) {
    SCOPED_TRACE(n);
    EXPECT_THROW(template_from_bytes(bytes.substr(0, n)), std::runtime_error);
  }
  EXPECT_THROW(template_from_bytes(bytes + "x"), std::runtime_error);
  std::string other = bytes;
  other[0] = 'X';  // the format tag
  EXPECT_THROW(template_from_bytes(other), std::runtime_error);
  other = bytes;
  other[8] = static_cast<char>(other[8] + 1);  // the version
  EXPECT_THROW(template_from_bytes(other), std::runtime_error);
  other = bytes;
  std::uint32_t swapped = 0x01000000u;  // the byte-order word of the other order
  std::memcpy(other.data() + 12, &swapped, 4);
  EXPECT_THROW(template_from_bytes(other), std::runtime_error);
  // A huge count where the bones' count is: refused before anything is allocated.
  other = bytes;
  const std::uint64_t huge = 1ull << 60;
  std::memcpy(other.data() + 16, &huge, 8);
  EXPECT_THROW(template_from_bytes(other), std::runtime_error);
}

}  // namespace
}  // namespace torsomorph
