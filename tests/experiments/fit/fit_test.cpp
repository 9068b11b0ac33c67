// End-to-end tests of `torsomorph fit` on the bundled examples.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/so3.h"
#include "experiments/case/aasce.h"
#include "experiments/fit/fit.h"
#include "experiments/studies/ablation.h"
#include "meshing/vtk_io.h"
#include "experiments/output/model_output.h"
#include "tests/template_fixture.h"

#include "tests/command.h"
#include "tests/aasce_data.h"

namespace torsomorph {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::CommandResult;

CommandResult run(const std::string& args) { return test::run_torsomorph(args); }

using test::example;

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("torsomorph_fit_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::remove_all(p.string() + ".not-converged");
  return p;
}

// Every VTK file of a result folder names its frame and describes each of its arrays; the
// target lines run from the fitted frame to the target; ids come with their names.
void expect_self_describing(const fs::path& out) {
  std::ifstream pvd_file(out / "model.pvd");
  const std::string pvd((std::istreambuf_iterator<char>(pvd_file)), std::istreambuf_iterator<char>());
  for (const char* f : {"bones.vtp", "skin.vtp", "cartilage.vtp", "targets.vtp", "joints.vtp", "landmarks.vtp"}) {
    EXPECT_NE(pvd.find(std::string("file=\"") + f + "\""), std::string::npos) << f;
    const PolyData d = read_vtp(out / f);
    EXPECT_TRUE(undescribed_arrays(d).empty()) << f << ": " << undescribed_arrays(d).front();
    ASSERT_NE(d.field_data.string("frame"), nullptr) << f;
    EXPECT_EQ(d.field_data.string("frame")->values.at(0), kCaseFrame) << f;
    for (const DataField& a : d.point_data) EXPECT_EQ(d.cell_field(a.name), nullptr) << f << ": " << a.name << " twice";
  }
  const TetGrid tissue = read_vtu(out / "tissue.vtu");
  EXPECT_TRUE(undescribed_arrays(tissue).empty()) << undescribed_arrays(tissue).front();
  const PolyData targets = read_vtp(out / "targets.vtp");
  const StringField* role = targets.point_string("role_name");
  ASSERT_NE(role, nullptr);
  ASSERT_NE(targets.cell_string("target_name"), nullptr);
  for (Eigen::Index i = 0; i < targets.lines.cols(); ++i) {
    EXPECT_EQ(role->values[static_cast<size_t>(targets.lines(0, i))], "fitted");
    EXPECT_EQ(role->values[static_cast<size_t>(targets.lines(1, i))], "target");
  }
  EXPECT_EQ(targets.cell_string("bone_name")->values.front(), "T1") << "in bone order, T1 first";
  const PolyData joints = read_vtp(out / "joints.vtp");
  for (const char* a : {"joint_name", "joint_kind", "bone_a", "bone_b"}) EXPECT_NE(joints.point_string(a), nullptr) << a;
  const PolyData landmarks = read_vtp(out / "landmarks.vtp");
  std::set<std::string> roles(landmarks.point_string("role_name")->values.begin(), landmarks.point_string("role_name")->values.end());
  EXPECT_TRUE(roles.count("annotated") && roles.count("target") && roles.count("fitted")) << roles.size();
  // One name, three roles: the annotated, the asked-for and the reached body centre.
  std::set<std::string> t7;
  for (size_t i = 0; i < landmarks.point_string("landmark_name")->values.size(); ++i) {
    if (landmarks.point_string("landmark_name")->values[i] == "T7.center") t7.insert(landmarks.point_string("role_name")->values[i]);
  }
  EXPECT_EQ(t7, (std::set<std::string>{"annotated", "target", "fitted"}));
  std::ifstream report(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_EQ(md.find("(converged)"), std::string::npos);
}

// The fitted model reproduces the annotated spine: every measured metric within a few
// degrees or millimetres.
void expect_reproduces_measurements(const json& m) {
  ASSERT_TRUE(m["solver"]["converged"].get<bool>());
  ASSERT_FALSE(m["comparison"].empty());
  for (auto it = m["comparison"].begin(); it != m["comparison"].end(); ++it) {
    const double tol = 3.0;  // degrees or millimetres
    EXPECT_LT(it.value()["abs_error"].get<double>(), tol) << it.key();
  }
}

TEST(Fit, RightThoracicLeftLumbarWithSoftTissueReproducesTheSpineAndWritesReadableOutputs) {
  const fs::path out = fresh("rtll");
  const CommandResult r = run("fit " + example("rt_ll").string() + " --quiet --resolution coarse --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"model.pvd", "bones.vtp", "tissue.vtu", "skin.vtp", "cartilage.vtp", "targets.vtp", "joints.vtp", "landmarks.vtp",
                        "metrics.json", "report.md", "frontal.svg", "sagittal.svg", "convergence.csv", "convergence.svg", "view.py"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  for (const char* picture : {"frontal.svg", "sagittal.svg"}) EXPECT_NE(test::read_text(out / picture).find(">100 mm</text>"), std::string::npos) << picture;
  expect_self_describing(out);
  const json m = read_json(out / "metrics.json");
  expect_reproduces_measurements(m);
  for (const char* k : {"MT_Cobb_deg", "TLL_Cobb_deg", "AVT_thorax_mm", "AVT_lumbar_mm", "TK_deg", "LL_deg", "PLR_deg", "RH_8_mm",
                        "RSD_7_12_mm", "AVBR", "RVA_R6_deg", "RVAD_7_deg", "STNT_y_mm"}) {
    EXPECT_TRUE(m["metrics"].contains(k)) << k;
  }
  EXPECT_TRUE(m["model"]["soft_tissue"].get<bool>());
  int main_thoracic = 0;
  for (const json& c : m["model_curves"]) main_thoracic += c["main_thoracic"].get<bool>();
  EXPECT_EQ(main_thoracic, 1);
  // A right thoracic curve: the apex moves towards the convex chest wall.
  EXPECT_LT(m["metrics"]["AVBR"].get<double>(), 1.0);
  // How far the apical ribs turn with their vertebra: both ribs of three levels, the
  // vertebra turned (the 52 % rule), the ratio consistent with the two twists.
  ASSERT_EQ(m["rib_follow"].size(), 6u);
  for (const json& f : m["rib_follow"]) {
    EXPECT_GT(std::abs(f["vertebra_axial_deg"].get<double>()), 3.0) << f.dump();
    EXPECT_NEAR(f["ratio"].get<double>(), f["rib_axial_deg"].get<double>() / f["vertebra_axial_deg"].get<double>(), 1e-9);
  }
  const torsomorph::TetGrid t = torsomorph::read_vtu(out / "tissue.vtu");
  EXPECT_EQ(t.tets.cols(), m["model"]["tetrahedra"].get<int>());
  for (const char* f : {"region_id", "strain_energy_density_J_per_m3", "volume_ratio"}) EXPECT_NE(t.cell_field(f), nullptr) << f;
  EXPECT_NE(t.point_field("displacement_mm"), nullptr);
  EXPECT_GT(t.cell_field("volume_ratio")->values.minCoeff(), 0.0) << "no inverted tissue";
  const torsomorph::PolyData b = torsomorph::read_vtp(out / "bones.vtp");
  EXPECT_NE(b.cell_field("bone_id"), nullptr);
  EXPECT_EQ(b.cell_field("bone_id")->values.maxCoeff(), 42.0);
  const torsomorph::PolyData tg = torsomorph::read_vtp(out / "targets.vtp");
  EXPECT_EQ(tg.lines.cols(), static_cast<int>(m["targets"].size()));
  fs::remove_all(out);
}

TEST(Fit, MissingSagittalVerticesAndDetectedCurvesWithoutSoftTissue) {
  const fs::path out = fresh("partial");
  const CommandResult r = run("fit " + example("thoracic_partial").string() + " --quiet --no-soft-tissue --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(out / "metrics.json");
  expect_reproduces_measurements(m);
  EXPECT_FALSE(m["model"]["soft_tissue"].get<bool>());
  EXPECT_FALSE(fs::exists(out / "tissue.vtu"));
  EXPECT_FALSE(fs::exists(out / "skin.vtp"));
  // Without tissue the cartilage is joints, told apart by their kind.
  const PolyData joints = read_vtp(out / "joints.vtp");
  int cartilage = 0;
  for (const std::string& k : joints.point_string("joint_kind")->values) cartilage += k == "costal_cartilage";
  EXPECT_EQ(cartilage, static_cast<int>(test::coarse_template().tissue.regions.size()));
  bool detected = false;
  for (const json& c : m["case_curves"]) detected = detected || c["source"] == "detected";
  EXPECT_TRUE(detected);
  std::string assumptions = m["assumptions"].dump();
  EXPECT_NE(assumptions.find("T2: no sagittal annotation"), std::string::npos);
  fs::remove_all(out);
}

TEST(Fit, PartialSagittalCaseConvergesWithSoftTissueAtTheDefaultResolution) {
  // Apex near-constraints whose flexion weight is zero (no sagittal annotation) once made
  // the projected Hessian nearly singular; the Gauss-Newton stand-in keeps this quick.
  const fs::path out = fresh("partial_tissue");
  const CommandResult r = run("fit " + example("thoracic_partial").string() + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(out / "metrics.json");
  expect_reproduces_measurements(m);
  // How many iterations it takes is a speed figure: `torsomorph bench --fit-case` prints it.
  EXPECT_TRUE(m["solver"]["converged"].get<bool>());
  fs::remove_all(out);
}

TEST(Fit, FrontalOnlyCaseTakesTheSagittalProfileFromTheTemplate) {
  const fs::path out = fresh("frontal");
  const CommandResult r = run("fit " + example("frontal_only").string() + " --quiet --resolution coarse --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(out / "metrics.json");
  expect_reproduces_measurements(m);
  EXPECT_NE(m["assumptions"].dump().find("no sagittal radiograph"), std::string::npos);
  fs::remove_all(out);
}

// The same keys, strings and structure; numbers equal to 1e-9 relative (a phantom's
// annotations come out of a solve, whose last digits move with the order of floating-point
// operations in the element kernels).
// Byte for byte, whatever the number of BLAS threads (table4 is a phantom of the paper's
// Table 4 patient with its published radiograph values: its truth is solved on one BLAS
// thread, so that it does not depend on the machine's cores).
TEST(Fit, BundledExamplesAreWhatExampleCaseWritesByteForByte) {
  const fs::path dir = fresh("examples");
  fs::create_directories(dir);
  for (const char* kind : {"rt_ll", "thoracic_partial", "frontal_only", "table4"}) {
    for (const char* threads : {"1", "2"}) {
      SCOPED_TRACE(std::string(kind) + " with " + threads + " BLAS threads: regenerate with torsomorph example-case");
      ::setenv("OPENBLAS_NUM_THREADS", threads, 1);
      const int code = run(std::string("example-case ") + kind + " --force --out " + (dir / "x.json").string()).code;
      ::unsetenv("OPENBLAS_NUM_THREADS");
      ASSERT_EQ(code, 0);
      EXPECT_EQ(test::read_text(dir / "x.json"), test::read_text(example(kind)));
    }
  }
  fs::remove_all(dir);
}

TEST(Fit, UsesACustomTemplateFolder) {
  const fs::path dir = fresh("custom_template");
  ASSERT_EQ(run("template --quiet --resolution coarse --rib-cage-width 230 --out " + (dir / "tpl").string()).code, 0);
  const CommandResult r = run("fit " + example("rt_ll").string() + " --quiet --template " + (dir / "tpl").string() + " --out " +
                       (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(dir / "out/metrics.json");
  EXPECT_NE(m["model"]["template"].get<std::string>().find("tpl"), std::string::npos);
  expect_reproduces_measurements(m);
  EXPECT_TRUE(fs::exists(dir / "out/cartilage.vtp"));
  {
    // A template whose tissue has no cartilage: no cartilage.vtp, no empty block.
    const fs::path vtu = dir / "tpl/tissue.vtu";
    TetGrid g = read_vtu(vtu);
    for (DataField& f : g.cell_data) {
      if (f.name == "region_id") f.values.setZero();
    }
    write_vtu(vtu, g);
    const CommandResult nc = run("fit " + example("rt_ll").string() + " --quiet --template " + (dir / "tpl").string() + " --out " +
                                 (dir / "out_nc").string());
    ASSERT_EQ(nc.code, 0) << nc.output;
    EXPECT_FALSE(fs::exists(dir / "out_nc/cartilage.vtp"));
    std::ifstream pvd(dir / "out_nc/model.pvd");
    const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.find("cartilage"), std::string::npos);
    EXPECT_TRUE(fs::exists(dir / "out_nc/skin.vtp"));
  }
  // The folder's bones as surfaces named by the TotalSegmentator classes.
  const CommandResult meshes = run("template --quiet --from " + (dir / "tpl").string() + " --write-meshes " + (dir / "meshes").string() +
                                   " --mesh-format obj");
  ASSERT_EQ(meshes.code, 0) << meshes.output;
  EXPECT_TRUE(fs::exists(dir / "meshes/vertebrae_T7.obj"));
  EXPECT_TRUE(fs::exists(dir / "meshes/rib_left_6.obj"));
  EXPECT_TRUE(fs::exists(dir / "meshes/classes.csv"));
  EXPECT_FALSE(fs::exists(dir / "meshes/template.json")) << "--write-meshes alone writes no template folder";
  EXPECT_NE(run("template --quiet --from " + (dir / "tpl").string() + " --write-meshes " + (dir / "m2").string() + " --mesh-format off").code, 0);
  // And as a label volume: kept unless --force, refused under another extension.
  const std::string seg = "template --quiet --from " + (dir / "tpl").string() + " --write-segmentation " + (dir / "seg.nii.gz").string();
  ASSERT_EQ(run(seg).code, 0);
  EXPECT_TRUE(fs::exists(dir / "seg.nii.gz"));
  const CommandResult again = run(seg);
  EXPECT_EQ(again.code, 2) << again.output;
  EXPECT_NE(again.output.find("--force"), std::string::npos) << again.output;
  EXPECT_EQ(run(seg + " --force").code, 0);
  EXPECT_EQ(run("template --quiet --from " + (dir / "tpl").string() + " --write-segmentation " + (dir / "seg.png").string()).code, 2);
  // A broken template folder is refused like a bad case.
  fs::remove(dir / "tpl/bones/T3.vtp");
  const CommandResult bad = run("fit " + example("rt_ll").string() + " --quiet --template " + (dir / "tpl").string() + " --out " +
                         (dir / "out2").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("T3.vtp"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "out2"));
  fs::remove_all(dir);
}

TEST(Fit, DrawsOverTheRadiographTheCaseNames) {
  // A 40 x 30 grey PNG.
  static const unsigned char png[] = {137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 40, 0, 0, 0, 30, 8, 0, 0, 0, 0, 123, 182, 3, 1, 0, 0, 0, 24, 73, 68, 65, 84, 120, 156, 99, 104, 32, 18, 48, 140, 42, 28, 85, 56, 170, 112, 84, 225, 96, 86, 8, 0, 193, 61, 88, 31, 246, 220, 158, 113, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130};
  const fs::path dir = fresh("image");
  fs::create_directories(dir);
  std::ofstream(dir / "frontal.png", std::ios::binary).write(reinterpret_cast<const char*>(png), sizeof png);
  json c = read_json(example("rt_ll"));
  c["radiographs"]["frontal"]["image"] = "frontal.png";
  c["radiographs"]["sagittal"]["image"] = "missing.jpg";
  std::ofstream(dir / "case.json") << c.dump();
  const CommandResult r = run("fit " + (dir / "case.json").string() + " --quiet --no-soft-tissue --out " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir / "out/frontal.svg");
  std::stringstream svg;
  svg << in.rdbuf();
  EXPECT_NE(svg.str().find("<image href=\"data:image/png;base64,iVBOR"), std::string::npos);
  EXPECT_NE(svg.str().find("width=\"12\" height=\"9\""), std::string::npos) << "40 x 30 px at 0.3 mm";
  EXPECT_NE(read_json(dir / "out/metrics.json")["assumptions"].dump().find("missing.jpg"), std::string::npos);
  fs::remove_all(dir);
}

// Real frontal landmarks (AASCE 2019): frontal-only cases made from the first radiographs,
// curves up to 60 deg. The fit converges and its major curve matches the annotated one.
TEST(Fit, RealAasceRadiographsAsFrontalOnlyCases) {
  if (!test::have_aasce_csv()) GTEST_SKIP() << test::aasce_skip_message();
  const fs::path csv = test::aasce_csv();
  const std::vector<AasceRadiograph> all = read_aasce_csv(csv);
  const fs::path dir = fresh("aasce");
  fs::create_directories(dir);
  for (int row = 0; row < 6; ++row) {
    const fs::path file = dir / ("case" + std::to_string(row) + ".json");
    std::ofstream(file) << aasce_case(all[static_cast<size_t>(row)]).dump();
    const fs::path out = dir / ("out" + std::to_string(row));
    const CommandResult r = run("fit " + file.string() + " --quiet --no-soft-tissue --out " + out.string());
    ASSERT_EQ(r.code, 0) << "row " << row << ": " << r.output;
    const json m = read_json(out / "metrics.json");
    double case_major = 0.0, model_major = 0.0;
    for (const json& cc : m["case_curves"]) case_major = std::max(case_major, cc["cobb_deg"].get<double>());
    for (const json& mc : m["model_curves"]) model_major = std::max(model_major, mc["cobb_deg"].get<double>());
    EXPECT_GT(case_major, 15.0) << "row " << row;
    EXPECT_NEAR(model_major, case_major, 5.0) << "row " << row;
  }
  fs::remove_all(dir);
}

TEST(Fit, BadCasesExitTwoAndLeaveNothing) {
  const fs::path dir = fresh("bad_cases");
  fs::create_directories(dir);
  json c = read_json(example("rt_ll"));
  c["vertebrae"]["T7"]["frontal"]["endplate"][1] = c["vertebrae"]["T7"]["frontal"]["endplate"][0];
  std::ofstream(dir / "case.json") << c.dump();
  const fs::path out = dir / "out";
  CommandResult r = run("fit " + (dir / "case.json").string() + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("vertebrae.T7.frontal.endplate[1]"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = run("fit " + (dir / "missing.json").string() + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(out));
  std::ofstream(dir / "params.json") << R"({"weights": {"apex": {"rotation_Nm_per_rad": [1, 2]}}})";
  r = run("fit " + example("rt_ll").string() + " --quiet --params " + (dir / "params.json").string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("weights.apex.rotation_Nm_per_rad: must be three numbers"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(Fit, ASolveThatDoesNotConvergeExitsThreeUnderAnHonestName) {
  const fs::path dir = fresh("nc");
  fs::create_directories(dir);
  std::ofstream(dir / "params.json") << R"({"solver": {"max_iterations": 1}})";
  const fs::path out = dir / "out";
  const CommandResult r = run("fit " + example("rt_ll").string() + " --quiet --no-soft-tissue --params " +
                       (dir / "params.json").string() + " --out " + out.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(out.string() + ".not-converged/metrics.json"));
  fs::remove_all(dir);
}

TEST(Fit, ParamsPrintsTheFullDefaultThatFitAcceptsBack) {
  const fs::path dir = fresh("params");
  fs::create_directories(dir);
  const CommandResult p = run("params");
  ASSERT_EQ(p.code, 0);
  std::ofstream(dir / "params.json") << p.output;
  const json j = json::parse(p.output);
  EXPECT_EQ(j["weights"]["apex"]["rotation_Nm_per_rad"][0].get<double>(), 1e12);
  const CommandResult r = run("fit " + example("rt_ll").string() + " --quiet --no-soft-tissue --params " + (dir / "params.json").string() +
                       " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  fs::remove_all(dir);
}

// The relaxation solver's options reach it: on_step hears every step; fixed unknowns, which
// a fit does not have, are refused rather than dropped.
TEST(Fit, TheRelaxationOptionsAreUsedOrRefusedNeverDropped) {
  FitSettings settings;
  settings.soft_tissue = false;
  settings.solver = FitSolver::kRelaxation;
  int steps = 0;
  settings.relaxation.on_step = [&](const RelaxationStep&) { ++steps; };
  const FitResult r = fit(read_case(example("rt_ll")), test::coarse_template(), FitParams{}, settings);
  ASSERT_TRUE(r.relaxation);
  EXPECT_GT(steps, 0);
  EXPECT_EQ(steps, r.relaxation->iterations);
  // One report type: the fit's report is the relaxation's own summary, no Newton report.
  EXPECT_FALSE(r.newton);
  EXPECT_EQ(r.report.iterations, r.relaxation->iterations);
  EXPECT_EQ(r.report.unknowns, r.solution.layout().size());
  EXPECT_GT(r.report.final_gradient_norm, 0.0);
  EXPECT_EQ(r.status(), r.relaxation->status + " (dynamic relaxation)");
  settings.relaxation.fixed_dofs = {0};
  EXPECT_THROW(fit(read_case(example("rt_ll")), test::coarse_template(), FitParams{}, settings), std::invalid_argument);
}

// The fit as a library call: one template, several cases, typed results, no files.
TEST(Fit, IsALibraryCallWithTypedResultsOnOneReusedTemplate) {
  const TorsoTemplate& tpl = test::coarse_template();
  const std::vector<TissueMaterial> materials_before = tpl.tissue.materials;
  FitSettings settings;
  settings.soft_tissue = false;
  int phases = 0;
  settings.on_phase = [&](const std::string&) { ++phases; };
  for (const char* name : {"rt_ll", "frontal_only"}) {
    SCOPED_TRACE(name);
    const FitResult r = fit(read_case(example(name)), tpl, FitParams{}, settings);
    ASSERT_TRUE(r.converged()) << r.report.status;
    ASSERT_FALSE(r.comparison.empty());
    for (const MetricComparison& m : r.comparison) {
      EXPECT_LT(std::abs(m.error()), 3.0) << m.name;
      EXPECT_EQ(*r.metrics.value(m.name), m.model);
    }
    for (const auto& [key, value] : r.metrics.values) EXPECT_TRUE(is_metric_name(key)) << key;
    EXPECT_FALSE(r.metrics.curves.empty());
    EXPECT_FALSE(r.residuals.empty());
    EXPECT_EQ(r.residuals.size(), static_cast<size_t>(r.target_springs.size()));
    const Pose l5 = r.bone_pose_mm("L5");
    EXPECT_TRUE(l5.t.allFinite());
    // L5 is placed on its target (translation weights pull it there, within millimetres).
    EXPECT_LT((l5.t - r.targets.vertebrae.at("L5").position).head<2>().norm(), 5.0);
    EXPECT_EQ(r.moved.bones.size(), tpl.bones.size());
  }
  EXPECT_EQ(phases, 2);
  // The template is not changed by the fits.
  ASSERT_EQ(tpl.tissue.materials.size(), materials_before.size());
  for (size_t i = 0; i < materials_before.size(); ++i) EXPECT_EQ(tpl.tissue.materials[i].youngs_modulus, materials_before[i].youngs_modulus);
}

// The warm start puts the model near its solution (energy some orders of magnitude below
// the rest state's) and the solve from there reaches the equilibrium of the solve from rest.
TEST(Fit, TheWarmStartReachesTheEquilibriumOfTheColdStart) {
  const CaseFile c = read_case(example("rt_ll"));
  FitSettings warm, cold;
  cold.warm_start = false;
  const FitResult w = fit(c, test::coarse_template(), FitParams{}, warm);
  const FitResult r = fit(c, test::coarse_template(), FitParams{}, cold);
  ASSERT_TRUE(w.converged()) << w.report.status;
  ASSERT_TRUE(r.converged()) << r.report.status;
  EXPECT_TRUE(w.warm_start.tried);
  EXPECT_TRUE(w.warm_start.used) << w.warm_start.note;
  EXPECT_TRUE(w.warm_start.bones_converged);
  EXPECT_FALSE(r.warm_start.tried);
  EXPECT_LT(w.warm_start.start_energy, 1e-6 * w.warm_start.rest_energy);
  EXPECT_DOUBLE_EQ(w.report.initial_energy, w.warm_start.start_energy);
  EXPECT_DOUBLE_EQ(r.report.initial_energy, w.warm_start.rest_energy);
  EXPECT_NEAR(w.report.final_energy, r.report.final_energy, 1e-9 * r.report.final_energy);
  for (const TemplateBone& b : w.placed.bones) {
    const Pose a = w.bone_pose_mm(b.name), z = r.bone_pose_mm(b.name);
    EXPECT_LT((a.t - z.t).norm(), 1e-3) << b.name;  // mm
    EXPECT_LT(log_so3(a.R.transpose() * z.R).norm(), 1e-5) << b.name;
  }
  std::printf("warm start: %d bone iterations, %d collapsed, %.3g J from %.3g J; Newton %d (cold %d)\n", w.warm_start.bone_iterations,
              w.warm_start.collapsed_elements, w.warm_start.start_energy, w.warm_start.rest_energy, w.report.iterations, r.report.iterations);
}

// Rib contact keeps apart the bones that cross without it: the example's right thoracic curve
// fitted without tissue pushes ribs of the left side into each other, and the Table 4 patient's
// T12 into L1 with tissue; with contact no pair of bones crosses but at the rib joints
// (articulations: the rib head and tubercle on their vertebrae), and the spine is as accurate.
TEST(Fit, RibContactKeepsApartTheBonesThatCrossWithoutIt) {
  const TorsoTemplate& tpl = test::coarse_template();
  auto crossing = [&](const FitResult& r) {
    std::vector<std::string> out;
    for (const BoneContact& b : bone_contacts(r.placed, r.moved)) {
      if (!b.articulation) out.push_back(b.a + "-" + b.b);
    }
    return out;
  };
  FitParams contact;
  contact.contact.enabled = true;
  for (const auto& [name, tissue] : {std::pair{"rt_ll", false}, std::pair{"table4", true}}) {
    SCOPED_TRACE(name);
    const CaseFile c = read_case(example(name));
    FitSettings s;
    s.soft_tissue = tissue;
    const FitResult without = fit(c, tpl, FitParams{}, s);
    ASSERT_TRUE(without.converged()) << without.report.status;
    EXPECT_FALSE(crossing(without).empty()) << "the case no longer tests contact";
    const FitResult with = fit(c, tpl, contact, s);
    ASSERT_TRUE(with.converged()) << with.report.status;
    ASSERT_NE(with.model->contact(), nullptr);
    EXPECT_EQ(with.model->contact()->first_intersecting_pair(with.solution), -1);
    const std::vector<std::string> left = crossing(with);
    EXPECT_TRUE(left.empty()) << left.front();
    for (size_t i = 0; i < with.comparison.size(); ++i) {
      const MetricComparison &m = with.comparison[i], &w = without.comparison.at(i);
      ASSERT_EQ(m.name, w.name);
      if (m.name.find("Cobb") != std::string::npos || m.name == "TK_deg" || m.name == "LL_deg") {
        EXPECT_NEAR(m.model, w.model, 1.5) << m.name;
      }
    }
    if (tissue) {
      EXPECT_TRUE(with.warm_start.used) << with.warm_start.note;
    }
    std::printf("%s: Newton %d iterations without contact, %d with\n", name, without.report.iterations, with.report.iterations);
  }
  // The command: --rib-contact over the parameters, and what the barrier kept in metrics.json.
  const fs::path out = fresh("contact");
  const CommandResult r = run("fit " + example("rt_ll").string() + " --quiet --resolution coarse --no-soft-tissue --rib-contact --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(out / "metrics.json");
  EXPECT_TRUE(m["params"]["contact"]["enabled"].get<bool>());
  EXPECT_GT(m["contact"]["pairs"].get<int>(), 100);
  EXPECT_TRUE(m["contact"]["crossing"].empty());
  EXPECT_GT(m["contact"]["closest"]["gap_mm"].get<double>(), 0.0);
  EXPECT_GE(m["contact"]["pairs_within_activation"].get<int>(), 1);  // the ribs the curve pushes together
  fs::remove_all(out);
  EXPECT_NE(run("fit " + example("rt_ll").string() + " --quiet --rib-contact --no-rib-contact --out " + out.string()).code, 0);
  EXPECT_FALSE(fs::exists(out));
  // Contact needs the Newton solver's step filter.
  FitSettings relaxation;
  relaxation.solver = FitSolver::kRelaxation;
  EXPECT_THROW(fit(read_case(example("rt_ll")), tpl, contact, relaxation), InputError);
}

// Materials are matched by name: the parameters set soft_tissue and costal_cartilage,
// whatever their order; a template with another material is refused.
TEST(Fit, SetsTemplateMaterialsByNameAndRefusesUnknownOnes) {
  TorsoTemplate tpl = test::coarse_template();
  std::swap(tpl.tissue.materials[0], tpl.tissue.materials[1]);
  for (int e = 0; e < tpl.tissue.mesh.num_tets(); ++e) {
    int& r = tpl.tissue.mesh.region(e);
    if (r < 2) r = 1 - r;
  }
  FitParams p;
  p.soft_tissue_youngs_modulus = 12345.0;
  p.solver.max_iterations = 0;
  const FitResult r = fit(read_case(example("rt_ll")), tpl, p);
  const TissueMaterial& soft = r.placed.tissue.materials[1];
  EXPECT_EQ(soft.name, "soft_tissue");
  EXPECT_EQ(soft.youngs_modulus, 12345.0);
  EXPECT_EQ(r.placed.tissue.materials[0].youngs_modulus, p.cartilage_youngs_modulus);
  tpl.tissue.materials[0].name = "lung";
  try {
    fit(read_case(example("rt_ll")), tpl, p);
    FAIL() << "a template with an unknown material was fitted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "materials[0].name");
  }
}

// The built-in template is generated once and then read from the cache (XDG_CACHE_HOME),
// with the same results; --no-cache generates it again.
TEST(Fit, ASecondFitReadsTheBuiltInTemplateFromTheCache) {
  const fs::path dir = fresh("cache");
  const std::string saved = std::getenv("XDG_CACHE_HOME") ? std::getenv("XDG_CACHE_HOME") : "";
  ::setenv("XDG_CACHE_HOME", (dir / "xdg").c_str(), 1);
  const std::string fit = "fit " + example("frontal_only").string() + " --no-soft-tissue --resolution coarse --out ";
  const CommandResult a = run(fit + (dir / "a").string());
  const CommandResult b = run(fit + (dir / "b").string());
  const CommandResult c = run(fit + (dir / "c").string() + " --no-cache");
  ::setenv("XDG_CACHE_HOME", saved.c_str(), 1);
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_NE(a.output.find("template: vertebrae"), std::string::npos) << a.output;
  EXPECT_NE(b.output.find("template from the cache"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("template: vertebrae"), std::string::npos) << b.output;
  EXPECT_NE(c.output.find("template: vertebrae"), std::string::npos) << c.output;
  EXPECT_TRUE(fs::exists(dir / "xdg/torsomorph/templates"));
  json ma = read_json(dir / "a/metrics.json"), mb = read_json(dir / "b/metrics.json");
  EXPECT_EQ(ma["provenance"]["template_digest"], mb["provenance"]["template_digest"]) << "the same template, from the cache";
  for (json* m : {&ma, &mb}) {
    m->erase("timing");
    m->erase("solver");
    m->erase("provenance");  // the command lines differ in --out
  }
  EXPECT_EQ(ma, mb);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace torsomorph
