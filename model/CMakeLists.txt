# model/: data types and algorithms. Plain C++ with Eigen; no Qt widgets, no VTK.
file(GLOB ACTUATE_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_model STATIC ${ACTUATE_MODEL_SOURCES})
target_include_directories(actuate_model PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(actuate_model PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE actuate_warnings opencv_core opencv_imgproc PkgConfig::FFTW3F)
target_include_directories(actuate_model SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${ACTUATE_PCL_INCLUDES})
# PCL: only model/Registration.cpp and model/Fpcs.cpp include it (slow to compile).
target_compile_definitions(actuate_model PRIVATE ${ACTUATE_PCL_DEFINITIONS})
target_link_libraries(actuate_model PRIVATE ${PCL_LIBRARIES})
# GCC 12 reports Eigen's SSE loads inside PCL's templates as out of bounds (a known false
# positive for Eigen 3.4 with GCC 12); only these files instantiate them.
set_source_files_properties(Registration.cpp Fpcs.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
# The spectrogram's per-frame loops (windowing, the non-finite check) want vectorizing, which
# GCC's -O2 cost model declines for loops of unknown length.
set_source_files_properties(Spectrogram.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
