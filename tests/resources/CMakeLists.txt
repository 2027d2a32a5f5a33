# tests/resources/: the icons in resources/actuate.qrc drawn through QIcon (Qt's qsvg plugin) on
# the offscreen platform, so that no X is needed; the test's icon list against the qrc, the files
# in resources/icons/ and the camera's named views. work/icons.png shows every icon at 24 and 72 px
# on light and dark grounds, for review.
if(ACTUATE_BUILD_GUI)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work/via_archive)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
  set(qrc_path "${PROJECT_SOURCE_DIR}/resources/actuate.qrc")
  actuate_add_gtest(test_resources SOURCES test_resources.cpp
    LIBS actuate_resources actuate_model Qt5::Widgets)
  target_compile_definitions(test_resources PRIVATE ACTUATE_RESOURCES_QRC="${qrc_path}")

  # The same cases with the resources reaching the executable through a static library's PUBLIC
  # link, as the workbench's actuate_gui brings them: the registration must survive the archive.
  add_library(test_resources_archive STATIC ResourcesArchive.cpp)
  target_link_libraries(test_resources_archive PUBLIC actuate_resources)
  add_executable(test_resources_via_archive test_resources.cpp)
  target_link_libraries(test_resources_via_archive PRIVATE test_resources_archive actuate_model
    Qt5::Widgets GTest::gtest GTest::gtest_main actuate_warnings)
  target_compile_definitions(test_resources_via_archive PRIVATE
    ACTUATE_RESOURCES_QRC="${qrc_path}" ACTUATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ACTUATE_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work/via_archive")
  gtest_discover_tests(test_resources_via_archive TEST_PREFIX "via_archive." DISCOVERY_TIMEOUT 60)
endif()
