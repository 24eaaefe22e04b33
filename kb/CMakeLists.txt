# scenecheck::kb: Detections in, world model and symbolic state out. Never depends on sim/.
add_library(scenecheck_kb
  src/world_model.cpp
  src/relations.cpp
  src/geometry.cpp
)
add_library(scenecheck::kb ALIAS scenecheck_kb)
target_include_directories(scenecheck_kb PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(scenecheck_kb PUBLIC scenecheck::perception_types)
