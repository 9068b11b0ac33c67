# The fit as a library call: parameters, scaling, the torso model, fit().
torsomorph_library(fit
  SOURCES fit.cpp fit_params.cpp template_scaling.cpp torso_model.cpp
  PUBLIC_DEPS torsomorph::case torsomorph::coupling torsomorph::anatomy)
