# Studies built on the fit: synthetic cases (and, to come, phantoms, ablations, sweeps).
torsomorph_library(studies
  SOURCES synthetic_case.cpp
  PUBLIC_DEPS torsomorph::fit)
