# Helpers shared by every folder: warnings as an INTERFACE target, one library per folder.

add_library(torsomorph_warnings INTERFACE)
target_compile_options(torsomorph_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 reports -Wrestrict inside libstdc++ for "literal" + std::string (GCC bug 105651),
# a false positive in the standard library, not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(torsomorph_warnings INTERFACE -Wno-restrict)
endif()

# torsomorph_library(<folder> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates torsomorph_<folder> with the alias torsomorph::<folder>; headers are included
# as "<folder>/<name>.h" from the repository root.
function(torsomorph_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(torsomorph_${name} STATIC ${ARG_SOURCES})
  add_library(torsomorph::${name} ALIAS torsomorph_${name})
  target_include_directories(torsomorph_${name} PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(torsomorph_${name} PUBLIC ${ARG_PUBLIC_DEPS}
                        PRIVATE torsomorph_warnings ${ARG_PRIVATE_DEPS})
endfunction()

# torsomorph_test(<name> SOURCES ... DEPS ...): one GoogleTest executable, discovered by CTest.
function(torsomorph_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main torsomorph_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
