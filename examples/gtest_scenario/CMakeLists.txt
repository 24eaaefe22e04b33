# A project of its own that tests scenes with scenecheck's installed package:
#   cmake -S examples/gtest_scenario -B build-example -DCMAKE_PREFIX_PATH=<scenecheck prefix>
#   cmake --build build-example && ctest --test-dir build-example
cmake_minimum_required(VERSION 3.25)
project(gtest_scenario LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(scenecheck 0.1 REQUIRED)
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()

add_executable(scenario_test scenario_test.cpp)
target_link_libraries(scenario_test PRIVATE scenecheck::testing GTest::gmock GTest::gtest_main)
# The installed example scenes, for the test that loads a file.
target_compile_definitions(scenario_test PRIVATE SCENES_DIR="${scenecheck_DATA_DIR}/scenes")
gtest_discover_tests(scenario_test DISCOVERY_MODE PRE_TEST)
