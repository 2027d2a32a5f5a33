# io/: readers and writers (sessions, audio, meshes, point clouds). Depends on model/ only.
file(GLOB ACTUATE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_io STATIC ${ACTUATE_IO_SOURCES})
# Only io/PointCloudIO.cpp and io/FieldCloud.cpp include PCL headers (slow to compile).
target_include_directories(actuate_io SYSTEM PRIVATE ${ACTUATE_PCL_INCLUDES})
target_compile_definitions(actuate_io PRIVATE ${ACTUATE_PCL_DEFINITIONS})
target_link_libraries(actuate_io
  PUBLIC actuate_model
  PRIVATE actuate_warnings nlohmann_json::nlohmann_json PkgConfig::SNDFILE assimp::assimp
          ${PCL_LIBRARIES} actuate_rosbag_storage)
