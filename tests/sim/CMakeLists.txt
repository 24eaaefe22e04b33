# Rendering, meshes (OSMesa, assimp) and image files (libpng against imgcodecs).
scenecheck_add_test(sim_render_tests
  SOURCES mesh_test.cpp renderer_test.cpp renderer_texture_test.cpp texture_test.cpp
          image_file_test.cpp
  LIBS scenecheck::sim opencv_imgproc opencv_imgcodecs yaml-cpp)
# Scenes, catalog, Bullet world and the ground-truth oracle.
scenecheck_add_test(sim_world_tests
  SOURCES scene_test.cpp world_test.cpp perturbation_test.cpp
  LIBS scenecheck::sim)
# The sensor model (depth and colour noise, presets), visibility truth, the scene generator.
scenecheck_add_test(sim_sensor_tests
  SOURCES sensor_test.cpp ground_truth_test.cpp scene_generator_test.cpp surroundings_test.cpp
  LIBS scenecheck::sim opencv_imgproc)
