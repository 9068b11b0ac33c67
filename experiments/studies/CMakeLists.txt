# Studies built on the fit: synthetic cases, parameter sweeps (and, to come, phantoms and ablations).
torsomorph_library(studies
  SOURCES sweep.cpp synthetic_case.cpp
  PUBLIC_DEPS torsomorph::fit
  PRIVATE_DEPS Threads::Threads)
