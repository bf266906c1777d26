# The Vision Model (seed §3.4.2) on OpenCV: colour deficiencies, field loss, glare, PNG/JPEG;
# the LookAt module (§3.4.1): head and eye coordination, lines of sight, fields of view.
# Only the OpenCV modules used (Debian's libopencv-dev); core is public: the headers take cv::Mat.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/vision/colour_deficiency.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/vision/vision_filter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/vision/image_codec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/vision/look_at.cpp
)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(veritas_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(veritas_sim PUBLIC opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
