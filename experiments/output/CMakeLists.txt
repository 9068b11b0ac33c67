# What a fit writes: VTK files of the model, solver reports, the result folder.
torsomorph_library(output
  SOURCES fit_output.cpp model_output.cpp solver_json.cpp
  PUBLIC_DEPS torsomorph::fit)

# view.py, the ParaView script of every result folder, compiled into the program.
set(view_header "${CMAKE_CURRENT_BINARY_DIR}/generated/experiments/output/view_script.h")
add_custom_command(OUTPUT "${view_header}" "${view_header}.stamp"
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/view.py -DOUTPUT=${view_header} -DNAME=kViewScript
          -P "${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake"
  COMMAND ${CMAKE_COMMAND} -E touch "${view_header}.stamp"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/view.py" "${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake" "${PROJECT_SOURCE_DIR}/cmake/WriteIfChanged.cmake"
  COMMENT "Embedding view.py"
  VERBATIM)
add_custom_target(torsomorph_view_script DEPENDS "${view_header}.stamp")
add_dependencies(torsomorph_output torsomorph_view_script)
target_include_directories(torsomorph_output PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
