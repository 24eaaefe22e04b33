# Google Benchmark programs: figures for the README, never assertions in tests.
find_package(benchmark REQUIRED)
function(scenecheck_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE SCENECHECK_SOURCE_DIR="${SCENECHECK_SOURCE_DIR}")
endfunction()

scenecheck_add_bench(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE scenecheck::sim)
scenecheck_add_bench(segmentation_bench segmentation_bench.cpp)
target_link_libraries(segmentation_bench PRIVATE scenecheck::perception)
scenecheck_add_bench(kb_bench kb_bench.cpp)
target_link_libraries(kb_bench PRIVATE scenecheck::kb)
