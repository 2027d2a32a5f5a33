# The workbench window end to end (QVTKOpenGLNativeWidget needs X: the suite runs under
# xvfb-run), and a screenshot of the whole window on the demo against a baseline.
if(ACTUATE_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  add_executable(test_gui test_main_window.cpp test_workbench_sessions.cpp test_uncertainty.cpp
    test_model_view_builds.cpp test_annotations.cpp)
  target_link_libraries(test_gui PRIVATE actuate_gui GTest::gtest Qt5::Test actuate_warnings)
  # Sessions written by another program come from tests/data/write_session.py, run by Debian's
  # python3 (standard library only); projects are checked against actuate-cli, and the command
  # line against actuate itself.
  target_compile_definitions(test_gui PRIVATE
    ACTUATE_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
    ACTUATE_PYTHON="/usr/bin/python3"
    ACTUATE_WRITE_SESSION="${CMAKE_SOURCE_DIR}/tests/data/write_session.py"
    ACTUATE_CLI="$<TARGET_FILE:actuate-cli>"
    ACTUATE_GUI="$<TARGET_FILE:actuate>")
  add_dependencies(test_gui actuate-cli actuate)
  # One process for all cases: a QApplication per process, and the session simulated once.
  add_test(NAME gui.main_window COMMAND test_gui)
  # RUN_SERIAL: Xvfb here refuses some connections when several clients connect at once
  # (widgets/XDisplay.cpp); Qt does not retry, so the Qt processes run alone.
  set_tests_properties(gui.main_window PROPERTIES LABELS "gui;xvfb" TIMEOUT 900 RUN_SERIAL TRUE
    ENVIRONMENT "XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config;XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/cache")

  # Hearing a trial (app/gui/TrialPlayer): the PCM, the position mapping, the player with a fake
  # output, and the window's Play action (Qt Multimedia for its own look at the default device).
  find_package(Qt5 5.15 REQUIRED COMPONENTS Multimedia)
  add_executable(test_playback test_playback.cpp)
  target_link_libraries(test_playback PRIVATE actuate_gui GTest::gtest Qt5::Test Qt5::Multimedia actuate_warnings)
  target_compile_definitions(test_playback PRIVATE ACTUATE_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
  # The test that opens Qt Multimedia's real default output runs in a process of its own: the
  # PulseAudio/ALSA plugins it loads keep a thread that allocates for the rest of the process,
  # and under GCC 12's ASan (no fork handlers in its allocator) every later session load's
  # fork() then hung in the child often enough to beat IsolatedRead's 3 tries (CI, twice: the
  # next window test's load).
  set(_playback_device PlaybackPlayer.TheQtOutputSaysWhyWhenThereIsNoDevice)
  add_test(NAME gui.playback COMMAND test_playback --gtest_filter=-${_playback_device})
  add_test(NAME gui.playback_device COMMAND test_playback --gtest_filter=${_playback_device})
  set_tests_properties(gui.playback gui.playback_device PROPERTIES LABELS "gui;xvfb" TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config;XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/cache")

  # File > Import ROS Bag (issue 18): the dialog on bags written by tests/data/rosbag_writer.py
  # (Debian's python3-rosbag; the cases skip without it), the import, and the window opening it.
  add_executable(test_import_bag test_import_bag.cpp)
  target_link_libraries(test_import_bag PRIVATE actuate_gui GTest::gtest Qt5::Test actuate_warnings
    nlohmann_json::nlohmann_json)
  target_compile_definitions(test_import_bag PRIVATE ACTUATE_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
    ACTUATE_PYTHON="/usr/bin/python3" ACTUATE_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
  add_test(NAME gui.import_bag COMMAND test_import_bag)
  set_tests_properties(gui.import_bag PROPERTIES LABELS "gui;xvfb" TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config;XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/cache")

  # Without a display: --version, a clear refusal, and the headless demo (runs its own xvfb-run).
  add_test(NAME gui.no_display COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_no_display.sh
    $<TARGET_FILE:actuate> ${CMAKE_CURRENT_BINARY_DIR}/no-display ${PROJECT_VERSION})
  set_tests_properties(gui.no_display PROPERTIES LABELS gui TIMEOUT 300 RUN_SERIAL TRUE)
endif()
