cmake_minimum_required(VERSION 3.25)
project(scenecheck VERSION 0.1.0 LANGUAGES CXX)

# One library target per module (sim, perception, kb), the CLI in tools/, tests last.
# Dependency rule (docs/architecture.md): sim -> perception types; kb -> perception types;
# tools -> everything. Heavy third-party libraries are linked PRIVATE so that their
# headers never leak into another module's translation units.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SCENECHECK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCENECHECK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SCENECHECK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SCENECHECK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instead of the tests)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
if(SCENECHECK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Under -fsanitize=address Eigen stops assuming malloc is 16-byte aligned and pads its
  # allocations itself, while Debian's PCL (built without it) frees the same objects with
  # plain free(): ASan reports "free on address which was not malloc()-ed". glibc's and
  # ASan's malloc are 16-byte aligned on x86-64, which is all SSE2 Eigen needs.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SCENECHECK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SCENECHECK_FUZZ needs clang (libFuzzer): use the preset `fuzz`")
  endif()
  # Every project file instrumented for coverage and checked by both sanitizers; only
  # the fuzz executables link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs rgbd)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(assimp REQUIRED)
# PCL: only the libraries segmentation uses, found directly. PCLConfig.cmake would find
# VTK, Qt and MPI and put them on every link line: slow to configure, and VTK's GL
# libraries must not meet OSMesa in one executable. None of these .so files needs VTK.
find_path(PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11 REQUIRED)
set(PCL_PART_LIBRARIES "")
foreach(part common sample_consensus segmentation search kdtree filters octree)
  find_library(PCL_${part}_LIBRARY pcl_${part} REQUIRED)
  list(APPEND PCL_PART_LIBRARIES ${PCL_${part}_LIBRARY})
endforeach()
find_library(LZ4_LIBRARY lz4 REQUIRED)  # flann (behind pcl::search::KdTree) wants it

set(SCENECHECK_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(perception)
if(SCENECHECK_SANITIZE)
  # Every target depends on perception_types: whatever links the (installed) libraries
  # links the sanitizers' runtime with them.
  target_link_options(scenecheck_perception_types INTERFACE -fsanitize=address,undefined)
endif()
add_subdirectory(kb)
add_subdirectory(sim)
add_subdirectory(tools)
include(cmake/install.cmake)

if(SCENECHECK_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
elseif(SCENECHECK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
