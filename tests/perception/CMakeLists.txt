scenecheck_add_test(perception_tests
  SOURCES camera_test.cpp segmentation_test.cpp view_model_test.cpp white_balance_test.cpp
  LIBS scenecheck::perception opencv_imgproc)
scenecheck_add_test(perception_recognition_tests
  SOURCES recognition_test.cpp
  LIBS scenecheck::perception opencv_imgproc)
# An internal part of recognition, tested through its own header in perception/src.
scenecheck_add_test(perception_score_tests
  SOURCES linemod_score_test.cpp
  LIBS scenecheck::perception opencv_rgbd)
target_include_directories(perception_score_tests PRIVATE ${SCENECHECK_SOURCE_DIR}/perception/src)
