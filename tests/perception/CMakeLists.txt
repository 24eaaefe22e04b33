scenecheck_add_test(perception_tests
  SOURCES camera_test.cpp segmentation_test.cpp
  LIBS scenecheck::perception opencv_imgproc)
