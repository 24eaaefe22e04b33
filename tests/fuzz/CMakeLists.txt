# libFuzzer targets (configure preset `fuzz`: clang, AddressSanitizer and
# UndefinedBehaviorSanitizer). `ctest --preset fuzz` (label `fuzz`) runs each for
# SCENECHECK_FUZZ_SECONDS (60 by default) from a corpus seeded with the project's own
# files; new inputs it finds stay in the build folder's corpus/<target>/, crashes in
# crashes/<target>/. A crash found becomes a unit test of the reader it broke.
set(SCENECHECK_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz test runs")

# The readers that live in the harness, without the rest of it (no PCL, no LINE-MOD).
add_library(scenecheck_fuzz_readers STATIC
  ${SCENECHECK_SOURCE_DIR}/tools/harness/src/pcd.cpp
  ${SCENECHECK_SOURCE_DIR}/tools/harness/src/recording_files.cpp)
target_include_directories(scenecheck_fuzz_readers PUBLIC ${SCENECHECK_SOURCE_DIR}/tools/harness/include)
target_link_libraries(scenecheck_fuzz_readers
  PUBLIC scenecheck::sim scenecheck::perception_types opencv_imgcodecs
  PRIVATE nlohmann_json::nlohmann_json)

set(S ${SCENECHECK_SOURCE_DIR})
set(fuzz_targets scene catalog camera_presets generator_spec ply pcd scene_camera png)
set(seeds_scene ${S}/scenes ${S}/scenes/regressions ${S}/scenes/open ${S}/tests/bad_inputs/scenes)
set(seeds_catalog ${S}/meshes/catalog.yaml)
set(seeds_camera_presets ${S}/sim/cameras.yaml)
set(seeds_generator_spec ${S}/tests/fuzz/seeds/generator_spec)
set(seeds_ply ${S}/tests/fuzz/seeds/ply ${S}/meshes/red_block.ply ${S}/meshes/black_box.ply)
set(seeds_pcd ${S}/tests/fuzz/seeds/pcd)
set(seeds_scene_camera ${S}/tests/fuzz/seeds/scene_camera)
set(seeds_png ${S}/tests/fuzz/seeds/png)

add_custom_target(fuzzers)
foreach(t ${fuzz_targets})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE scenecheck_fuzz_readers scenecheck::sim)
  target_compile_definitions(fuzz_${t} PRIVATE SCENECHECK_SOURCE_DIR="${SCENECHECK_SOURCE_DIR}")
  add_dependencies(fuzzers fuzz_${t})
  # The seeds, copied: the fuzzer adds to its first corpus folder.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${t})
  file(MAKE_DIRECTORY ${corpus} ${CMAKE_CURRENT_BINARY_DIR}/crashes/${t})
  foreach(seed ${seeds_${t}})
    if(IS_DIRECTORY ${seed})
      file(GLOB files ${seed}/*)
      foreach(f ${files})
        if(NOT IS_DIRECTORY ${f})
          file(COPY ${f} DESTINATION ${corpus})
        endif()
      endforeach()
    else()
      file(COPY ${seed} DESTINATION ${corpus})
    endif()
  endforeach()
  add_test(NAME fuzz.${t}
    COMMAND fuzz_${t} -max_total_time=${SCENECHECK_FUZZ_SECONDS} -max_len=65536
            -rss_limit_mb=3072 -timeout=20 -print_final_stats=1
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crashes/${t}/ ${corpus})
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 7200)
endforeach()
