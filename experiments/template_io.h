#pragma once
/// @file
/// The template folder: template.json (bones, joints, landmarks, materials, parameters),
/// bones/<name>.vtp, tissue.vtu (cell data region) and template.pvd, in millimetres.

#include <filesystem>

#include "experiments/output_dir.h"
#include "meshing/torso_template.h"

namespace torsomorph {

/// Writes the folder atomically (a temporary sibling renamed at the end), with frontal.svg
/// and sagittal.svg drawings.
/// Result folders of `torsomorph template` (command "template") are replaced, nothing else.
void write_template(const TorsoTemplate& tpl, const std::filesystem::path& dir);
/// Writes the files into `out` without committing it.
void write_template(const TorsoTemplate& tpl, OutputDir& out);

/// Reads a template folder written by write_template or by hand. Throws InputError naming
/// the file and the JSON path for a broken mesh, a joint naming an unknown bone, a
/// missing landmark of metrics.md, or any malformed entry.
TorsoTemplate read_template(const std::filesystem::path& dir);

}  // namespace torsomorph
