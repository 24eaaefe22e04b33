# scenecheck::sim: scene loading, Bullet world, OSMesa RGB-D camera, ground-truth oracle.
# Bullet, OSMesa and assimp stay inside src/ (linked PRIVATE).
add_library(scenecheck_sim
  src/mesh.cpp            # assimp
  src/texture.cpp         # procedural surfaces, texture files
  src/image_file.cpp      # libpng; the imgcodecs plugin, loaded when needed
  src/renderer_osmesa.cpp # OSMesa / GL
  src/renderer_floor.cpp  # OSMesa / GL: the benchmarks' floor
  src/catalog.cpp
  src/scene.cpp
  src/scene_check.cpp     # ValidateScene
  src/yaml_util.cpp
  src/world.cpp           # Bullet
  src/camera.cpp
  src/sensor.cpp          # depth and colour sensor model
  src/sensor_rows.cpp     # its per-pixel work, row by row
  src/sensor_yaml.cpp     # camera presets (sim/cameras.yaml)
  src/random.cpp
  src/ground_truth.cpp
  src/scene_generator.cpp
  src/scene_grammar.cpp
  src/sensor_faults.cpp
)
add_library(scenecheck::sim ALIAS scenecheck_sim)
target_include_directories(scenecheck_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(scenecheck_sim
  PUBLIC scenecheck::perception_types Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc yaml-cpp PkgConfig::BULLET PkgConfig::OSMESA assimp::assimp PNG::PNG
          ${CMAKE_DL_LIBS})

# OpenCV's imgcodecs links 139 shared libraries (0.1 s of a process's start): it is a
# plugin, loaded by image_file.cpp at the first image that is not a PNG.
add_library(scenecheck_imgcodecs MODULE src/imgcodecs_plugin.cpp)
target_link_libraries(scenecheck_imgcodecs PRIVATE opencv_core opencv_imgcodecs)
set_target_properties(scenecheck_imgcodecs PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib CXX_VISIBILITY_PRESET hidden)
add_dependencies(scenecheck_sim scenecheck_imgcodecs)
include(GNUInstallDirs)
set_source_files_properties(src/image_file.cpp PROPERTIES COMPILE_DEFINITIONS
  "SCENECHECK_IMGCODECS_BUILD=\"$<TARGET_FILE:scenecheck_imgcodecs>\";SCENECHECK_IMGCODECS_INSTALLED=\"${CMAKE_INSTALL_FULL_LIBDIR}/scenecheck/$<TARGET_FILE_NAME:scenecheck_imgcodecs>\";SCENECHECK_IMGCODECS_RELATIVE=\"${CMAKE_INSTALL_LIBDIR}/scenecheck/$<TARGET_FILE_NAME:scenecheck_imgcodecs>\"")
target_compile_definitions(scenecheck_sim PRIVATE SCENECHECK_SOURCE_DIR="${SCENECHECK_SOURCE_DIR}")
# The sensor model runs on every pixel of every frame: its loops are written to vectorise,
# and give the same bits on every instruction set (no contraction into fused multiply-adds).
set_source_files_properties(src/sensor.cpp src/sensor_rows.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math;-ffp-contract=off")
# So does the renderer's read-back (window depth to metres).
set_source_files_properties(src/renderer_osmesa.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
