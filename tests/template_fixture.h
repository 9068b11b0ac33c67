#pragma once
// The built-in template at coarse resolution, generated once per test run: through the
// on-disk template cache in the build folder, then read once per test process from there.

#include "anatomy/template_cache.h"

namespace torsomorph::test {

inline const TorsoTemplate& coarse_template() {
  static const TorsoTemplate t = [] {
    TemplateParameters p;
    p.resolution = "coarse";
    TemplateCacheOptions cache;
    cache.folder = TORSOMORPH_TEST_CACHE_DIR;
    return cached_template(p, true, cache);
  }();
  return t;
}

}  // namespace torsomorph::test
