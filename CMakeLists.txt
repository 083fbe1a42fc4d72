# palletlab: synthetic stereo scenes of CAD parts on a pallet, and their recognition.
# Layers (../shared/DESIGN.md §1): cad <- scenes <- {sim, recog} <- tools. sim and recog never
# include each other; the dataset on disk is their only interface.
cmake_minimum_required(VERSION 3.25)
project(palletlab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PALLETLAB_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(PALLETLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PALLETLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PALLETLAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)
include(PalletlabTargets)

add_subdirectory(cad)
add_subdirectory(scenes)
add_subdirectory(sim)
add_subdirectory(recog)
add_subdirectory(tools)

if(PALLETLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
