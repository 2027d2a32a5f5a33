# model/: data types and algorithms. Plain C++ with Eigen; no Qt widgets, no VTK.
file(GLOB ACTUATE_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_model STATIC ${ACTUATE_MODEL_SOURCES})
target_include_directories(actuate_model PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(actuate_model PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE actuate_warnings opencv_core opencv_imgproc PkgConfig::FFTW3F)
target_include_directories(actuate_model SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
