torsomorph_library(core
  SOURCES configuration.cpp energy.cpp errors.cpp finite_difference.cpp psd.cpp so3.cpp
  PUBLIC_DEPS Eigen3::Eigen)
