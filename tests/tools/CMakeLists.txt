# Every scene under scenes/ is a scenario test: `scenecheck run` must exit 0.
file(GLOB scene_files CONFIGURE_DEPENDS ${SCENECHECK_SOURCE_DIR}/scenes/*.yaml)
foreach(scene ${scene_files})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME scenario.${name} COMMAND scenecheck run --quiet ${scene})
  set_tests_properties(scenario.${name} PROPERTIES LABELS "scenario")
endforeach()
# Scenes the stack once got wrong, kept as they were drawn: label `regressions`.
file(GLOB regression_files CONFIGURE_DEPENDS ${SCENECHECK_SOURCE_DIR}/scenes/regressions/*.yaml)
foreach(scene ${regression_files})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME regression.${name} COMMAND scenecheck run --quiet ${scene})
  set_tests_properties(regression.${name} PROPERTIES LABELS "regressions")
endforeach()

# The command line's contract (exit codes, one-line errors, JSON keys) and the module rules.
scenecheck_add_test(tools_tests
  SOURCES cli_test.cpp layout_test.cpp bad_input_test.cpp external_stack_test.cpp
          report_test.cpp merge_test.cpp
  LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(tools_tests PRIVATE SCENECHECK_CLI="$<TARGET_FILE:scenecheck>")
add_dependencies(tools_tests scenecheck)

# `scenecheck gen`: BOP output, shards, resume, bad input (runs the CLI); its PNG encoder.
scenecheck_add_test(gen_tests
  SOURCES gen_test.cpp png_test.cpp
  LIBS scenecheck::gen nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_compile_definitions(gen_tests PRIVATE SCENECHECK_CLI="$<TARGET_FILE:scenecheck>")
add_dependencies(gen_tests scenecheck)

# The evaluations on small, physically decided cases (whole stack, a few seconds).
scenecheck_add_test(eval_tests
  SOURCES eval_test.cpp acting_test.cpp scoring_test.cpp faults_test.cpp hunt_test.cpp
          support_physics_test.cpp recordings_test.cpp realism_test.cpp stack_protocol_test.cpp
          html_report_test.cpp matchers_test.cpp
  LIBS scenecheck::harness scenecheck::testing nlohmann_json::nlohmann_json opencv_imgcodecs)
target_compile_definitions(eval_tests PRIVATE
  SCENECHECK_REGRESSIONS="${SCENECHECK_SOURCE_DIR}/scenes/regressions"
  SCENECHECK_OPEN_SCENES="${SCENECHECK_SOURCE_DIR}/scenes/open")

# Recognition with rendered views and the template cache.
scenecheck_add_test(tools_recognition_tests
  SOURCES recognition_test.cpp
  LIBS scenecheck::harness opencv_imgproc)
# The same at full size: a killed process resumes, shards of generated scenes (label slow).
scenecheck_add_test(gen_slow_tests
  SOURCES gen_slow_test.cpp
  LABELS slow)
target_compile_definitions(gen_slow_tests PRIVATE SCENECHECK_CLI="$<TARGET_FILE:scenecheck>")
add_dependencies(gen_slow_tests scenecheck)
# Naming KB objects after true ones is the harness's own (tools/harness/src).
target_include_directories(eval_tests PRIVATE ${SCENECHECK_SOURCE_DIR}/tools/harness/src)

# A long run keeps its memory: 10 000 frames of every step kind (label soak, minutes).
scenecheck_add_test(soak_tests
  SOURCES soak_test.cpp
  LIBS scenecheck::harness
  LABELS soak)
