#include "anatomy/template_io.h"

#include <algorithm>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "tests/template_fixture.h"
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "anatomy/template_generator.h"
#include "core/output_dir.h"
#include "meshing/triangle_mesh.h"
#include "meshing/vtk_io.h"
#include "anatomy/template_vtk.h"
#include "tests/scratch.h"

namespace torsomorph {
namespace {

namespace fs = std::filesystem;

fs::path written(const std::string& name) {
  const fs::path dir = test::scratch("template_io_" + name);
  fs::remove_all(dir);
  write_template(test::coarse_template(), dir);
  return dir;
}

TEST(TemplateIo, WritesTheFolderAndReadsItBackExactly) {
  const fs::path dir = written("roundtrip");
  for (const char* f : {"template.json", "anatomy.json", "template.pvd", "tissue.vtu", "skin.vtp", "frontal.svg", "sagittal.svg", "bones/T7.vtp",
                        "bones/rib_L6.vtp", "regions/cartilage_R3.vtp"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  // template.pvd holds every part: bones, cores, tissue, skin, cartilage regions, landmarks.
  {
    std::ifstream pvd(dir / "template.pvd");
    const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
    for (const char* part : {"name=\"T7\"", "name=\"tissue\"", "name=\"skin\"", "name=\"cartilage_R3\"", "name=\"landmarks\"",
                             "file=\"bones/T7.core0.vtp\"", "file=\"landmarks.vtp\""}) {
      EXPECT_NE(text.find(part), std::string::npos) << part;
    }
    const PolyData skin = read_vtp(dir / "skin.vtp");
    ASSERT_NE(skin.field_data.string("frame"), nullptr);
    EXPECT_EQ(skin.field_data.string("frame")->values.at(0), kTemplateFrame);
    EXPECT_EQ(read_vtp(dir / "bones/T7.vtp").field_data.string("bone_name")->values.at(0), "T7");
    const PolyData landmarks = read_vtp(dir / "landmarks.vtp");
    EXPECT_EQ(landmarks.point_string("landmark_name")->count(), static_cast<int>(test::coarse_template().landmarks.size()));
  }
  const TorsoTemplate& a = test::coarse_template();
  const TorsoTemplate b = read_template(dir);
  ASSERT_EQ(a.bones.size(), b.bones.size());
  for (size_t i = 0; i < a.bones.size(); ++i) {
    EXPECT_EQ(a.bones[i].name, b.bones[i].name);
    EXPECT_EQ(a.bones[i].surface.vertices, b.bones[i].surface.vertices) << a.bones[i].name;
    EXPECT_EQ(a.bones[i].surface.triangles, b.bones[i].surface.triangles) << a.bones[i].name;
    EXPECT_EQ(a.bones[i].frame.R, b.bones[i].frame.R);
    EXPECT_EQ(a.bones[i].frame.t, b.bones[i].frame.t);
    EXPECT_EQ(a.bones[i].anchors, b.bones[i].anchors);
    EXPECT_EQ(a.bones[i].cores.size(), b.bones[i].cores.size());
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    EXPECT_EQ(a.joints[i].name, b.joints[i].name);
    EXPECT_EQ(a.joints[i].stiffness, b.joints[i].stiffness);
    EXPECT_EQ(a.joints[i].frame.R, b.joints[i].frame.R);
    EXPECT_EQ(a.joints[i].frame.t, b.joints[i].frame.t);
    EXPECT_EQ(a.joints[i].replaces_tissue, b.joints[i].replaces_tissue);
  }
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    EXPECT_EQ(a.landmarks[i].position, b.landmarks[i].position) << a.landmarks[i].name;
    EXPECT_EQ(a.landmarks[i].normal, b.landmarks[i].normal) << a.landmarks[i].name;
  }
  EXPECT_EQ(a.tissue.mesh.nodes, b.tissue.mesh.nodes);
  EXPECT_EQ(a.tissue.mesh.tets, b.tissue.mesh.tets);
  EXPECT_EQ(a.tissue.mesh.region, b.tissue.mesh.region);
  EXPECT_EQ(a.tissue.node_bone, b.tissue.node_bone);
  EXPECT_EQ(a.tissue.materials.size(), b.tissue.materials.size());
  fs::remove_all(dir);
}

void expect_refused(const fs::path& dir, const std::string& message) {
  try {
    read_template(dir);
    FAIL() << "accepted a template that should fail with: " << message;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

nlohmann::json load(const fs::path& dir) {
  std::ifstream in(dir / "template.json");
  return nlohmann::json::parse(in);
}
void save(const fs::path& dir, const nlohmann::json& j) { std::ofstream(dir / "template.json") << j.dump(1); }

TEST(TemplateIo, RefusesBrokenMeshesUnknownBonesAndMissingLandmarks) {
  const fs::path dir = written("broken");
  {
    TriangleMesh m = test::coarse_template().bones[static_cast<size_t>(test::coarse_template().bone_index("T7"))].surface;
    m.triangles.conservativeResize(3, m.num_triangles() - 1);
    write_surface_vtp(dir / "bones/T7.vtp", m);
    expect_refused(dir, "bones/T7.vtp: bones[6].surface: broken mesh: the surface is open");
    write_surface_vtp(dir / "bones/T7.vtp", test::coarse_template().bones[static_cast<size_t>(test::coarse_template().bone_index("T7"))].surface);
  }
  nlohmann::json j = load(dir);
  const nlohmann::json good = j;
  j["joints"][3]["bones"][1] = "T99";
  save(dir, j);
  expect_refused(dir, "template.json: joints[3].bones[1]: names unknown bone 'T99'");
  j = good;
  for (size_t i = 0; i < j["landmarks"].size(); ++i) {
    if (j["landmarks"][i]["name"] == "rib_L4.neck") {
      j["landmarks"].erase(i);
      break;
    }
  }
  save(dir, j);
  expect_refused(dir, "missing landmark 'rib_L4.neck'");
  // Wrong types are input errors with their path, not library exceptions.
  j = good;
  j["landmarks"][2]["width_mm"] = "wide";
  save(dir, j);
  expect_refused(dir, "template.json: landmarks[2].width_mm: must be a number");
  j = good;
  j["bones"][0]["cores"] = {42};
  save(dir, j);
  expect_refused(dir, "template.json: bones[0].cores[0]: must be a string");
  j = good;
  j["joints"][0]["replaces_tissue"] = "yes";
  save(dir, j);
  expect_refused(dir, "template.json: joints[0].replaces_tissue: must be true or false");
  j = good;
  j["joints"] = {{"name", "x"}};
  save(dir, j);
  expect_refused(dir, "template.json: joints: must be an array");
  j = good;
  j["format"] = "something/2";
  save(dir, j);
  expect_refused(dir, "template.json: format: must be");
  std::ofstream(dir / "template.json") << "{ not json";
  expect_refused(dir, "is not valid JSON");
  fs::remove_all(dir);
  expect_refused(dir, "is not a template folder");
}

// A template.json read with its meshes from memory: the folder's meshes, one of them spoiled.
class SpoiledFiles : public TemplateFiles {
 public:
  SpoiledFiles(fs::path dir, std::string spoiled) : dir_(std::move(dir)), spoiled_(std::move(spoiled)) {}
  std::string name(const std::string& rel) const override { return rel; }
  std::string problem(const std::string&) const override { return ""; }
  TriangleMesh surface(const std::string& rel) const override {
    TriangleMesh m = read_surface(dir_ / rel);
    if (rel == spoiled_) m.vertices(1, 3) = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  TetGrid tissue(const std::string& rel) const override {
    TetGrid g = read_vtu(dir_ / rel);
    if (rel == spoiled_) g.tets(2, 5) = -7;
    return g;
  }

 private:
  fs::path dir_;
  std::string spoiled_;
};

std::string refusal(const fs::path& dir, const std::string& spoiled) {
  std::ifstream in(dir / "template.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    template_from_json(text, "template.json", SpoiledFiles(dir, spoiled));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TemplateIo, MeshesFromAnySourceAreCheckedForFinitePointsAndValidIndices) {
  const fs::path dir = written("spoiled");
  EXPECT_EQ(refusal(dir, ""), "");
  EXPECT_NE(refusal(dir, "bones/T7.vtp").find("bones/T7.vtp: bones[6].surface: point 3 has coordinate nan"), std::string::npos)
      << refusal(dir, "bones/T7.vtp");
  EXPECT_NE(refusal(dir, "tissue.vtu").find("tissue.vtu: tissue.mesh: tetrahedron 5 names point -7"), std::string::npos)
      << refusal(dir, "tissue.vtu");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace torsomorph

namespace torsomorph {
namespace {

namespace fs = std::filesystem;

// The nearest of `to`'s vertices to each of `from`'s, farthest of them [mm].
double farthest_nearest(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < from.cols(); ++i) worst = std::max(worst, (to.colwise() - from.col(i)).colwise().norm().minCoeff());
  return worst;
}

// Every bone as a surface named by its TotalSegmentator class, in each format, reads back as
// the same closed surface.
TEST(TemplateIo, WritesEveryBoneAsASurfaceNamedByItsSegmentationClassInEachFormat) {
  const TorsoTemplate& t = test::coarse_template();
  for (const std::string& ext : surface_extensions()) {
    const fs::path dir = test::scratch("template_meshes" + ext);
    {
      OutputOptions o;
      o.command = "template-meshes";
      OutputDir out(dir, o);
      write_template_meshes(t, out, ext);
      out.commit();
    }
    for (const char* name : {"vertebrae_T1", "vertebrae_L5", "rib_left_1", "rib_right_12", "sternum", "pelvis", "costal_cartilages", "skin"}) {
      EXPECT_TRUE(fs::exists(dir / (std::string(name) + ext))) << name << ext;
    }
    for (const TemplateBone& b : t.bones) {
      const TriangleMesh m = read_surface(dir / (segmentation_class(b) + ext));
      ASSERT_EQ(m.num_triangles(), b.surface.num_triangles()) << b.name << ext;
      EXPECT_TRUE(check_closed_manifold(m).ok()) << b.name << ext << ": " << check_closed_manifold(m).problem;
      EXPECT_LT(farthest_nearest(m.vertices, b.surface.vertices), 1e-3) << b.name << ext;  // STL and PLY hold floats
      EXPECT_LT(farthest_nearest(b.surface.vertices, m.vertices), 1e-3) << b.name << ext;
    }
    std::ifstream csv(dir / "classes.csv");
    const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("rib_left_6" + ext + ",rib_left_6,rib_L6,rib"), std::string::npos) << text.substr(0, 300);
    fs::remove_all(dir);
  }
  EXPECT_EQ(segmentation_class(t.bones[static_cast<size_t>(t.bone_index("rib_R11"))]), "rib_right_11");
  OutputOptions o;
  o.command = "template-meshes";
  OutputDir out(test::scratch("template_meshes_bad"), o);
  EXPECT_THROW(write_template_meshes(t, out, ".off"), InputError);
}

}  // namespace
}  // namespace torsomorph

namespace torsomorph {
namespace {

// Volume centroid of a closed outward surface (divergence theorem) [mm].
Eigen::Vector3d volume_centroid(const TriangleMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double v = 0.0;
  for (int t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.corner(t, 0), b = m.corner(t, 1), d = m.corner(t, 2);
    const double vt = a.dot(b.cross(d)) / 6.0;
    v += vt;
    c += vt * (a + b + d) / 4.0;
  }
  return c / v;
}

// The template as a TotalSegmentator label volume: each bone's voxels where the bone is, with
// its class's label, and the volume in RAS.
TEST(TemplateIo, WritesTheTemplateAsALabelVolumeInTotalSegmentatorsLabels) {
  const TorsoTemplate& t = test::coarse_template();
  const fs::path file = test::scratch("template_segmentation.nii.gz");
  fs::remove(file);
  const std::map<int, size_t> written = write_template_segmentation(t, file, 1.0, false);
  EXPECT_EQ(written.size(), 17u + 24u + 1u + 1u + 3u) << "vertebrae, ribs, sternum, costal cartilages, sacrum and hips";
  const NiftiLabels read = read_nifti_labels(file);
  const Eigen::Matrix4d to_template = template_to_ras().inverse() * read.voxel_to_world;
  EXPECT_LT((to_template.block<3, 3>(0, 0) - Eigen::Matrix3d::Identity()).norm(), 1e-6) << "1 mm voxels along the template's axes";
  std::map<int, Eigen::Vector3d> sum;
  std::map<int, size_t> count;
  const LabelVolume& v = read.volume;
  for (int k = 0; k < v.dims.z(); ++k) {
    for (int j = 0; j < v.dims.y(); ++j) {
      for (int i = 0; i < v.dims.x(); ++i) {
        const int l = v.labels[v.index(i, j, k)];
        if (!l) continue;
        sum.try_emplace(l, Eigen::Vector3d::Zero()).first->second += (to_template * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
        ++count[l];
      }
    }
  }
  EXPECT_EQ(count, written);
  for (const TemplateBone& b : t.bones) {
    if (b.kind == BoneKind::kPelvis) continue;
    const int l = segmentation_label(segmentation_class(b));
    ASSERT_GT(count[l], 0u) << b.name;
    const double volume = signed_volume(b.surface);
    EXPECT_NEAR(static_cast<double>(count[l]) / volume, 1.0, 0.08) << b.name << ": voxels against the enclosed volume [mm^3]";
    EXPECT_LT((sum[l] / static_cast<double>(count[l]) - volume_centroid(b.surface)).norm(), 1.0) << b.name;
  }
  // The pelvis: sacrum in the middle, hip_left on the patient's left (+x), hip_right on the right.
  EXPECT_GT(sum[77].x() / static_cast<double>(count[77]), 40.0);
  EXPECT_LT(sum[78].x() / static_cast<double>(count[78]), -40.0);
  EXPECT_LT(std::abs(sum[25].x() / static_cast<double>(count[25])), 2.0);
  EXPECT_THROW(write_template_segmentation(t, file, 1.0, false), InputError) << "an existing file is kept";
  EXPECT_EQ(segmentation_label("vertebrae_L5"), 27);
  EXPECT_EQ(segmentation_label("rib_right_12"), 115);
  EXPECT_EQ(segmentation_label("liver"), 0);
  fs::remove(file);
}

}  // namespace
}  // namespace torsomorph
