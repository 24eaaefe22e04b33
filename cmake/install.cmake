# `cmake --install BUILD [--prefix P]`: the libraries, their headers, the scenecheck
# command, the data (catalog, meshes, camera presets, scenes) and a CMake package, so that
# another project's `find_package(scenecheck)` gives scenecheck::perception_types,
# ::perception, ::kb, ::sim, ::harness, ::gen and ::testing (GoogleTest matchers).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(scenecheck_install_targets
  scenecheck_perception_types scenecheck_perception scenecheck_kb scenecheck_sim
  scenecheck_harness scenecheck_gen)
if(TARGET scenecheck_testing)
  list(APPEND scenecheck_install_targets scenecheck_testing)
endif()
foreach(t ${scenecheck_install_targets})
  string(REPLACE "scenecheck_" "" export_name ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
endforeach()

install(TARGETS ${scenecheck_install_targets} EXPORT scenecheckTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS scenecheck RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS scenecheck_imgcodecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/scenecheck)
foreach(dir perception/include kb/include sim/include tools/harness/include tools/gen/include
            tools/testing/include)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

# The data the libraries read at run time, laid out as in the source tree.
set(SCENECHECK_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/scenecheck)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/meshes DESTINATION ${SCENECHECK_INSTALL_DATADIR})
install(FILES ${PROJECT_SOURCE_DIR}/sim/cameras.yaml DESTINATION ${SCENECHECK_INSTALL_DATADIR}/sim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes DESTINATION ${SCENECHECK_INSTALL_DATADIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/stack-protocol.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(SCENECHECK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/scenecheck)
install(EXPORT scenecheckTargets NAMESPACE scenecheck:: DESTINATION ${SCENECHECK_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/scenecheckConfig.cmake.in
  ${PROJECT_BINARY_DIR}/scenecheckConfig.cmake
  INSTALL_DESTINATION ${SCENECHECK_CMAKE_DIR}
  PATH_VARS SCENECHECK_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/scenecheckConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/scenecheckConfig.cmake
              ${PROJECT_BINARY_DIR}/scenecheckConfigVersion.cmake
  DESTINATION ${SCENECHECK_CMAKE_DIR})
