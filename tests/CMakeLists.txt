find_package(GTest REQUIRED)
include(GoogleTest)

# actuate_add_gtest(NAME SOURCES a.cpp ... LIBS lib ... [XVFB] [NEEDS_CLI] [LABELS label ...])
# One executable per test folder, each GoogleTest case a CTest test. Paths reach tests as
# compile definitions (never through the working directory). LABELS adds CTest labels to every
# case: `slow` for cases that take a minute or more or write hundreds of MB (a target of their
# own; packaging/sanitize.sh leaves them out unless --all).
function(actuate_add_gtest name)
  cmake_parse_arguments(T "XVFB;NEEDS_CLI" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main actuate_warnings)
  target_compile_definitions(${name} PRIVATE
    ACTUATE_SHARED_DATA_DIR="${ACTUATE_SHARED_DATA_DIR}"
    ACTUATE_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    ACTUATE_CLI="$<TARGET_FILE:actuate-cli>"
    ACTUATE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ACTUATE_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
  # Only tests that run the CLI wait for it, so one layer's half-done work blocks no other.
  if(T_NEEDS_CLI)
    add_dependencies(${name} actuate-cli)
  endif()
  set(labels ${T_LABELS})
  if(T_XVFB)
    list(APPEND labels gui xvfb)
  endif()
  if(labels)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
