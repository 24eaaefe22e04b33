# The scenecheck command line and the harness that wires sim -> perception -> kb -> metrics.
if(SCENECHECK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
