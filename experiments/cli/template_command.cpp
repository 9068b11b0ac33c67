#include "experiments/cli/template_command.h"

#include <cstdio>
#include <memory>

#include "anatomy/template_generator.h"
#include "anatomy/template_io.h"
#include "core/errors.h"
#include "core/input_file.h"
#include "core/output_dir.h"

namespace torsomorph {

int run_template(const TemplateOptions& o) {
  if (o.mesh_format != "stl" && o.mesh_format != "obj" && o.mesh_format != "ply" && o.mesh_format != "vtp") {
    throw InputError("template", "--mesh-format", "must be stl, obj, ply or vtp, got \"" + printable(o.mesh_format) + "\"");
  }
  const std::optional<std::filesystem::path> out_path =
      o.out || o.meshes || o.segmentation ? o.out : std::optional<std::filesystem::path>("out/template");
  if (o.segmentation) {
    if (!is_nifti_name(*o.segmentation)) throw InputError("template", "--write-segmentation", "must name a .nii or .nii.gz file");
    check_output_file(*o.segmentation, o.force, "--write-segmentation");
  }
  std::unique_ptr<OutputDir> out, meshes;
  if (out_path) {
    OutputOptions options;
    options.command = "template";
    if (o.from) options.inputs = {*o.from};
    out = std::make_unique<OutputDir>(*out_path, options);
  }
  if (o.meshes) {
    OutputOptions options;
    options.command = "template-meshes";
    options.option = "--write-meshes";
    if (o.from) options.inputs = {*o.from};
    meshes = std::make_unique<OutputDir>(*o.meshes, options);
  }
  const TorsoTemplate tpl = o.from ? read_template(*o.from) : generate_template(o.parameters, true, [&](const std::string& phase) {
    if (!o.quiet) std::fprintf(stderr, "template: %s\n", phase.c_str());
  });
  std::string written;
  if (out) {
    write_template(tpl, *out);
    written = display_path(out->commit());
  }
  if (meshes) {
    write_template_meshes(tpl, *meshes, "." + o.mesh_format);
    written += (written.empty() ? "" : " and ") + display_path(meshes->commit());
  }
  if (o.segmentation) {
    const std::map<int, size_t> labels = write_template_segmentation(tpl, *o.segmentation, o.voxel_mm, o.force);
    written += (written.empty() ? "" : " and ") + display_path(*o.segmentation) + " (" + std::to_string(labels.size()) + " labels)";
  }
  if (!o.quiet) {
    std::printf("template: %zu bones, %zu joints, %zu landmarks, %d tetrahedra; written to %s\n", tpl.bones.size(), tpl.joints.size(),
                tpl.landmarks.size(), tpl.tissue.mesh.num_tets(), written.c_str());
  }
  return 0;
}

}  // namespace torsomorph
