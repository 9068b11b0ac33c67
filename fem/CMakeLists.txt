torsomorph_library(fem
  SOURCES tet_geometry.cpp
  PUBLIC_DEPS torsomorph::core)
