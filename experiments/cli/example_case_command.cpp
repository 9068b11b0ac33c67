#include "experiments/cli/example_case_command.h"

#include "anatomy/template_cache.h"
#include "core/output_dir.h"
#include "experiments/studies/synthetic_case.h"

namespace torsomorph {

int run_example_case(const std::string& kind, const std::filesystem::path& out, bool force) {
  check_output_file(out, force);
  const TorsoTemplate tpl = cached_template(TemplateParameters{}, false, TemplateCacheOptions{});
  write_file_atomically(out, synthetic_case(tpl, example_spec(kind)).dump(1) + "\n", true);
  return 0;
}

}  // namespace torsomorph
