# The Python package `torsomorph` (pybind11): the compiled extension torsomorph._core with the
# library's cases, parameters, templates, fit and studies, and the package's __init__.py,
# type stubs and py.typed beside it in <build>/python/torsomorph. Built when pybind11 is
# found (Debian: pybind11-dev, with python3-dev); Python finds it with
# PYTHONPATH=<build>/python, or after `pip install --no-build-isolation .` (docs/python.md).
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "torsomorph: pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  return()
endif()
set(package_dir "${PROJECT_BINARY_DIR}/python/torsomorph")
pybind11_add_module(torsomorph_python MODULE module.cpp params.cpp studies.cpp)
target_link_libraries(torsomorph_python PRIVATE torsomorph::cli torsomorph_warnings)
target_include_directories(torsomorph_python PRIVATE "${PROJECT_SOURCE_DIR}")
target_compile_definitions(torsomorph_python PRIVATE TORSOMORPH_VERSION="${PROJECT_VERSION}")
set_target_properties(torsomorph_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY "${package_dir}")
foreach(file __init__.py __init__.pyi py.typed)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/torsomorph/${file}" "${package_dir}/${file}" COPYONLY)
endforeach()
