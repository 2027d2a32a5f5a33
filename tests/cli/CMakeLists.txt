# The actuate-cli commands end to end: each test runs the built executable on a small simulated
# session and checks the files it writes and the messages it gives. Black-box on purpose: the
# tests link no Actuate library, so they check the files as another program would read them.
# render and process --snapshot exist with the scene library only.
set(render_tests "")
if(ACTUATE_BUILD_GUI)
  set(render_tests test_render.cpp)
endif()
actuate_add_gtest(test_cli SOURCES CliTestSupport.cpp test_process.cpp test_register.cpp
  test_evaluate.cpp test_project.cpp test_cli_errors.cpp ${render_tests}
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
# simulate --touches and --extend (issue 15).
actuate_add_gtest(test_cli_simulate SOURCES CliTestSupport.cpp test_simulate_touches.cpp
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
# suggest and explore (issue 15).
actuate_add_gtest(test_cli_suggest SOURCES CliTestSupport.cpp test_suggest_explore.cpp
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
# Manual annotations: process and detect --annotations, a project's annotations (issue 17).
actuate_add_gtest(test_cli_annotations SOURCES CliTestSupport.cpp test_annotations_cli.cpp
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
# batch: sessions x sweeps through child process runs, resume, task index, collect, SIGINT
# (issue 18).
actuate_add_gtest(test_cli_batch SOURCES CliTestSupport.cpp test_batch.cpp
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
# import-bag (issue 18): bags written by tests/data/session_to_bag.py under Debian's python.
actuate_add_gtest(test_cli_import_bag SOURCES CliTestSupport.cpp test_import_bag_cli.cpp
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen NEEDS_CLI)
target_compile_definitions(test_cli_import_bag PRIVATE ACTUATE_PYTHON="/usr/bin/python3")
target_include_directories(test_cli_import_bag PRIVATE ${CMAKE_SOURCE_DIR})  # tests/RosbagTestSupport.h
