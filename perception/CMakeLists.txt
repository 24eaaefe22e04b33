# scenecheck::perception_types: the value types that cross modules (RgbdFrame, the camera
# model, Detection, SupportPlane) and the one way output files are written. sim (which produces frames) and kb (which consumes
# detections) link this light target alone: no PCL, no LINE-MOD, no OpenCV beyond core.
add_library(scenecheck_perception_types
  src/camera.cpp
  src/rgbd_frame.cpp
  src/detection.cpp
  src/output_file.cpp  # every output file, written whole or not at all
  src/one_line.cpp     # quoted input text in one-line messages
  src/pddl_name.cpp    # names the KB's PDDL export accepts
  src/view_model.cpp   # solids drawn from the camera and compared with the depth
)
add_library(scenecheck::perception_types ALIAS scenecheck_perception_types)
target_include_directories(scenecheck_perception_types PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(scenecheck_perception_types PUBLIC Eigen3::Eigen opencv_core)

# scenecheck::perception: RgbdFrame in, Detections out. Never depends on sim/.
add_library(scenecheck_perception
  src/pipeline.cpp            # the stages wired in order, with their rejections
  src/white_balance.cpp       # the light's colour estimated and divided out
  src/camera_pose.cpp         # the camera over the dominant support plane (Eigen only)
  src/segmentation.cpp        # the only translation unit that includes PCL
  src/segmentation_split.cpp  # splitting touching objects (no PCL)
  src/segmentation_fit.cpp    # boxes, ROIs and support of the parts (no PCL)
  src/segmentation_merge.cpp  # parts of one object split by an occluder (no PCL)
  src/recognition.cpp         # LINE-MOD + H-S model, training, persistence, matching
  src/recognition_geometry.cpp  # canonical resampling, histograms, boxes of known size
  src/match_memory.cpp        # LINE-MOD's matches kept for the regions that stay the same
  src/linemod_score.cpp       # LINE-MOD's similarity of one template at one place
)
add_library(scenecheck::perception ALIAS scenecheck_perception)
target_include_directories(scenecheck_perception PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include> PRIVATE src)
target_link_libraries(scenecheck_perception
  PUBLIC scenecheck::perception_types
  PRIVATE opencv_imgproc opencv_rgbd ${PCL_PART_LIBRARIES} ${LZ4_LIBRARY})
target_include_directories(scenecheck_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIR})
