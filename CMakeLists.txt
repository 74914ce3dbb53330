cmake_minimum_required(VERSION 3.22)
project(uvp VERSION 0.1.0 LANGUAGES C CXX)

# UVP: online view planning for inspecting unexplored underwater structures.
# Layout (see README.md): firmware/ (pure core + executive), hal/, protocols/, host/, tests/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(UVP_BUILD_HOST_TOOLS "Build host tools (simulator, plancheck, bench); needs OMPL, Cairo, yaml-cpp" ON)
option(UVP_BUILD_TESTS "Build the Catch2 tests" ON)
option(UVP_BUILD_FUZZ "Build libFuzzer targets (clang only)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/toolchain)
include(uvp_flags)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

if(UVP_BUILD_FUZZ)
  # Fuzz tree: no coverage instrumentation inside Eigen (tests/fuzz/coverage_ignorelist.txt).
  add_compile_options(-fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
endif()

add_subdirectory(firmware)
add_subdirectory(protocols)
add_subdirectory(hal)
if(UVP_BUILD_HOST_TOOLS)
  add_subdirectory(host)
endif()
if(UVP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
