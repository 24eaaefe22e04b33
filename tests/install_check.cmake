# The installed package as another project uses it: installs this build into a scratch
# prefix, then configures, builds and runs examples/gtest_scenario against it.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P tests/install_check.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_check: -D${var}=... is required")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_check: ${what} failed (${rc}):\n${out}")
  endif()
  message(STATUS "install_check: ${what}: ok")
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f lib/cmake/scenecheck/scenecheckConfig.cmake include/scenecheck/harness/session.h
          include/scenecheck/testing/matchers.h share/scenecheck/meshes/catalog.yaml
          share/scenecheck/sim/cameras.yaml bin/scenecheck)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install_check: ${prefix}/${f} was not installed")
  endif()
endforeach()
# The installed command reads the installed data.
run("installed scenecheck run" ${CMAKE_COMMAND} -E env --unset=SCENECHECK_MESHES
    --unset=SCENECHECK_CAMERAS ${prefix}/bin/scenecheck run --quiet
    ${prefix}/share/scenecheck/scenes/stack_failure.yaml)
run("configure examples/gtest_scenario" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/gtest_scenario
    -B ${WORK_DIR}/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run("build examples/gtest_scenario" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run("ctest examples/gtest_scenario" ${CMAKE_CTEST_COMMAND} --test-dir ${WORK_DIR}/build
    --output-on-failure)
file(REMOVE_RECURSE ${WORK_DIR})
