find_package(GTest REQUIRED)
include(GoogleTest)

# scenecheck_add_test(NAME SOURCES ... LIBS ... [LABELS ...])
# One executable per module test file set; cases are discovered at test time so that the
# build does not run them.
function(scenecheck_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SCENECHECK_SOURCE_DIR="${SCENECHECK_SOURCE_DIR}")
  # One label per test (`unit`, or the one given, e.g. `slow`): gtest_discover_tests
  # passes PROPERTIES on as a flat list, so a list-valued LABELS would not survive.
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS "${labels}")
endfunction()

add_subdirectory(perception)
add_subdirectory(kb)
add_subdirectory(sim)
add_subdirectory(tools)

# The installed package: this build installed into a scratch prefix, and the out-of-tree
# examples/gtest_scenario configured, built and run against it (label install, ~40 s).
add_test(NAME install.gtest_scenario
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${SCENECHECK_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
          -P ${SCENECHECK_SOURCE_DIR}/tests/install_check.cmake)
set_tests_properties(install.gtest_scenario PROPERTIES LABELS install)

# A one-node Slurm on localhost runs 4-task arrays of gen and eval relations; their
# outputs must equal one process's byte for byte (label slurm, ~30 s; root and
# slurm-wlm + munge from install-deps).
add_test(NAME slurm.arrays_equal_one_process
  COMMAND ${SCENECHECK_SOURCE_DIR}/tests/slurm_check.sh $<TARGET_FILE:scenecheck>
          ${SCENECHECK_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_check)
set_tests_properties(slurm.arrays_equal_one_process PROPERTIES LABELS slurm)
