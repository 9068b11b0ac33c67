#pragma once
// The built-in template at coarse resolution, generated once per test process.

#include "anatomy/template_generator.h"

namespace torsomorph::test {

inline const TorsoTemplate& coarse_template() {
  static const TorsoTemplate t = [] {
    TemplateParameters p;
    p.resolution = "coarse";
    return generate_template(p);
  }();
  return t;
}

}  // namespace torsomorph::test
