# The scenecheck command line and the harness that wires sim -> perception -> kb -> metrics.
find_package(CLI11 REQUIRED)

# The harness is the only code that sees both truth (sim) and belief (kb).
add_library(scenecheck_harness
  harness/src/scenario.cpp
  harness/src/matching.cpp
  harness/src/paper_stack.cpp
  harness/src/frame_record.cpp
  harness/src/stack.cpp
  harness/src/stack_protocol.cpp
  harness/src/external_stack.cpp
  harness/src/report.cpp
  harness/src/html_report.cpp
  harness/src/overlay.cpp
  harness/src/eval_stability.cpp
  harness/src/training.cpp
  harness/src/eval_recognition.cpp
  harness/src/eval_consistency.cpp
  harness/src/eval_relations.cpp
  harness/src/interpret.cpp
  harness/src/pcd.cpp
  harness/src/recording_files.cpp
  harness/src/eval_segmentation.cpp
  harness/src/eval_realism.cpp
  harness/src/scoring.cpp
  harness/src/hunt.cpp
  harness/src/stack_params.cpp
  harness/src/mutants.cpp
  harness/src/merge.cpp
)
add_library(scenecheck::harness ALIAS scenecheck_harness)
target_include_directories(scenecheck_harness PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/harness/include> $<INSTALL_INTERFACE:include>
  PRIVATE harness/src)
target_compile_definitions(scenecheck_harness PRIVATE SCENECHECK_VERSION="${PROJECT_VERSION}")
target_link_libraries(scenecheck_harness
  PUBLIC scenecheck::sim scenecheck::kb scenecheck::perception
  PRIVATE scenecheck::gen nlohmann_json::nlohmann_json opencv_imgproc)

# Synthetic datasets in the BOP layout (`scenecheck gen`): sim truth only, no kb.
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
add_library(scenecheck_gen
  gen/src/dataset.cpp
  gen/src/png.cpp         # zlib
)
add_library(scenecheck::gen ALIAS scenecheck_gen)
target_include_directories(scenecheck_gen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/gen/include> $<INSTALL_INTERFACE:include>
  PRIVATE gen/src)
target_link_libraries(scenecheck_gen
  PUBLIC scenecheck::sim opencv_core
  PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads opencv_imgproc)
# PNG encoding touches every byte of every image: its loops (filters, checksum) are
# written to vectorise.
set_source_files_properties(gen/src/png.cpp PROPERTIES COMPILE_OPTIONS "-O3")

add_executable(scenecheck
  scenecheck/main.cpp
  scenecheck/cmd_gen.cpp
  scenecheck/cmd_run.cpp
  scenecheck/cmd_eval.cpp
  scenecheck/cmd_realism.cpp
  scenecheck/cmd_interpret.cpp
  scenecheck/cmd_train.cpp
  scenecheck/cmd_hunt.cpp
  scenecheck/cmd_params.cpp
  scenecheck/cmd_range.cpp
  scenecheck/cmd_merge.cpp
)
target_link_libraries(scenecheck PRIVATE scenecheck::harness scenecheck::gen CLI11::CLI11)

# GoogleTest matchers for scenario tests (header only): scenecheck::testing.
find_package(GTest QUIET)
if(GTest_FOUND)
  add_library(scenecheck_testing INTERFACE)
  add_library(scenecheck::testing ALIAS scenecheck_testing)
  target_include_directories(scenecheck_testing INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/testing/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(scenecheck_testing INTERFACE scenecheck::harness GTest::gmock)
endif()

# Generates the catalog's meshes into a folder: `make_meshes meshes/`.
add_executable(make_meshes make_meshes.cpp)
target_link_libraries(make_meshes PRIVATE scenecheck::sim)

if(SCENECHECK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
