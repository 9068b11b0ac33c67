#pragma once
/// @file
/// `torsomorph template --out DIR`: the built-in template torso written as a template folder.

#include <filesystem>

#include "anatomy/torso_template.h"

namespace torsomorph {

/// Checks `out` (OutputDir, command "template") before generating; returns the exit code.
int run_template(const TemplateParameters& parameters, const std::filesystem::path& out, bool quiet);

}  // namespace torsomorph
