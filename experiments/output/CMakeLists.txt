# What a fit writes: VTK files of the model, solver reports, the result folder.
torsomorph_library(output
  SOURCES fit_output.cpp model_output.cpp solver_json.cpp
  PUBLIC_DEPS torsomorph::fit)
