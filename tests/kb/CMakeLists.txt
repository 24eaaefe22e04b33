scenecheck_add_test(kb_tests
  SOURCES world_model_test.cpp relations_test.cpp
  LIBS scenecheck::kb)
