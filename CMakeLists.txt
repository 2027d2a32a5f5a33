cmake_minimum_required(VERSION 3.25)
# Debian's VTK exports an MPI target that needs the C language enabled.
project(Actuate VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ACTUATE_BUILD_TESTS "Build the test suite" ON)
option(ACTUATE_BUILD_BENCH "Build the benchmarks" ON)
option(ACTUATE_BUILD_GUI "Build the Qt/VTK layers (widgets, actuate)" ON)
option(ACTUATE_BUILD_FUZZ "Build the libFuzzer targets (clang; see docs/fuzzing.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Each executable carries the debug info of every library it links: the main and sanitizer builds
# came to 21 GB and CI's disk ran out. Compressed when linking only, so ccache still serves the
# objects; gdb and the sanitizers' symbolizer read compressed sections.
include(CheckLinkerFlag)
check_linker_flag(CXX "LINKER:--compress-debug-sections=zlib" ACTUATE_LINKER_COMPRESSES_DEBUG)
if(ACTUATE_LINKER_COMPRESSES_DEBUG)
  add_link_options(LINKER:--compress-debug-sections=zlib)
endif()

# Warnings for our own targets only (third-party headers come in as SYSTEM).
add_library(actuate_warnings INTERFACE)
target_compile_options(actuate_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>
  -Wnon-virtual-dtor -Wno-psabi)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(assimp REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features filters registration)
find_package(Threads REQUIRED)
# ROS 1 bags (io/RosBag.cpp): Debian's librosbag-storage-dev. Its catkin config
# (find_package(rosbag_storage)) drags in ROS 2's ament through pluginlib and runs whichever
# python3 is first on PATH (it fails under pyenv), so the library and the ROS 1 libraries our
# code calls directly are found by name instead.
find_path(ROSBAG_STORAGE_INCLUDE_DIR rosbag/bag.h REQUIRED)
# rosbag/bag.h includes pluginlib (Debian ships ROS 2's), whose headers sit one folder down.
set(ROSBAG_INCLUDE_DIRS ${ROSBAG_STORAGE_INCLUDE_DIR})
foreach(header pluginlib/class_loader.hpp class_loader/class_loader.hpp
               ament_index_cpp/get_resource.hpp rcpputils/filesystem_helper.hpp rcutils/types.h)
  string(REGEX REPLACE "/.*" "" package ${header})
  find_path(ROSBAG_${package}_INCLUDE_DIR ${header} PATH_SUFFIXES ${package} REQUIRED)
  list(APPEND ROSBAG_INCLUDE_DIRS ${ROSBAG_${package}_INCLUDE_DIR})
endforeach()
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage REQUIRED)
find_library(ROSBAG_ROSTIME_LIBRARY rostime REQUIRED)
find_library(ROSBAG_SERIALIZATION_LIBRARY roscpp_serialization REQUIRED)
find_library(ROSBAG_CPP_COMMON_LIBRARY cpp_common REQUIRED)
find_library(ROSBAG_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)  # the writer's templates log
add_library(actuate_rosbag_storage INTERFACE IMPORTED)
target_include_directories(actuate_rosbag_storage SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIRS})
target_link_libraries(actuate_rosbag_storage INTERFACE ${ROSBAG_STORAGE_LIBRARY}
  ${ROSBAG_ROSTIME_LIBRARY} ${ROSBAG_SERIALIZATION_LIBRARY} ${ROSBAG_CPP_COMMON_LIBRARY}
  ${ROSBAG_CONSOLE_BRIDGE_LIBRARY})

# The project's version and data paths reach the code through one generated header.
set(ACTUATE_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
  "Third-party test data (tests skip where it is absent)")
# PCL's include list carries /usr/include itself, which as -isystem breaks libstdc++'s
# #include_next; drop it. Its definitions come with a -D prefix that CMake adds again.
set(ACTUATE_PCL_INCLUDES ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM ACTUATE_PCL_INCLUDES /usr/include)
string(REPLACE "-D" "" ACTUATE_PCL_DEFINITIONS "${PCL_DEFINITIONS}")

configure_file(model/Version.h.in ${CMAKE_BINARY_DIR}/generated/actuate/Version.h @ONLY)

add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(io)
if(ACTUATE_BUILD_GUI)
  add_subdirectory(widgets)
  add_subdirectory(resources)
endif()
add_subdirectory(app)
add_subdirectory(packaging)

if(ACTUATE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ACTUATE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
