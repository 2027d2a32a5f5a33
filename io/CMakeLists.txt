# io/: readers and writers (sessions, audio, meshes, point clouds). Depends on model/ only.
file(GLOB ACTUATE_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_io STATIC ${ACTUATE_IO_SOURCES})
# PCL's include list carries /usr/include itself, which as -isystem breaks libstdc++'s
# #include_next; drop it. Only io/PointCloudIO.cpp includes PCL headers (slow to compile).
set(ACTUATE_PCL_INCLUDES ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM ACTUATE_PCL_INCLUDES /usr/include)
string(REPLACE "-D" "" ACTUATE_PCL_DEFINITIONS "${PCL_DEFINITIONS}")
target_include_directories(actuate_io SYSTEM PRIVATE ${ACTUATE_PCL_INCLUDES})
target_compile_definitions(actuate_io PRIVATE ${ACTUATE_PCL_DEFINITIONS})
target_link_libraries(actuate_io
  PUBLIC actuate_model
  PRIVATE actuate_warnings nlohmann_json::nlohmann_json PkgConfig::SNDFILE assimp::assimp
          ${PCL_LIBRARIES})
