scenecheck_add_test(perception_tests
  SOURCES camera_test.cpp segmentation_test.cpp view_model_test.cpp white_balance_test.cpp
  LIBS scenecheck::perception opencv_imgproc)
scenecheck_add_test(perception_recognition_tests
  SOURCES recognition_test.cpp
  LIBS scenecheck::perception opencv_imgproc)
