#include "experiments/cli/template_command.h"

#include <cstdio>

#include "anatomy/template_generator.h"
#include "anatomy/template_io.h"
#include "core/input_file.h"
#include "core/output_dir.h"

namespace torsomorph {

int run_template(const TemplateParameters& parameters, const std::filesystem::path& out_path, bool quiet) {
  OutputOptions options;
  options.command = "template";
  OutputDir out(out_path, options);
  const TorsoTemplate tpl = generate_template(parameters, true, [&](const std::string& phase) {
    if (!quiet) std::fprintf(stderr, "template: %s\n", phase.c_str());
  });
  write_template(tpl, out);
  const std::filesystem::path dest = out.commit();
  if (!quiet) {
    std::printf("template: %zu bones, %zu joints, %zu landmarks, %d tetrahedra; written to %s\n", tpl.bones.size(), tpl.joints.size(),
                tpl.landmarks.size(), tpl.tissue.mesh.num_tets(), display_path(dest).c_str());
  }
  return 0;
}

}  // namespace torsomorph
