# What the asan preset promises to catch, checked in the build it makes: each case does the
# undefined thing in a death test and expects the sanitizer's report. In a build without
# sanitizers the cases skip (the undefined behaviour would go unnoticed there by design).
actuate_add_gtest(test_sanitize SOURCES test_sanitize.cpp)
string(FIND "${CMAKE_CXX_FLAGS}" "-fsanitize=" sanitized)
if(NOT sanitized EQUAL -1)
  target_compile_definitions(test_sanitize PRIVATE ACTUATE_SANITIZED=1)
endif()
