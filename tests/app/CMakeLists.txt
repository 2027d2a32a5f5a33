actuate_add_gtest(test_cli_session SOURCES test_simulate_inspect.cpp test_detect_command.cpp
  LIBS actuate_io actuate_sim nlohmann_json::nlohmann_json GTest::gmock NEEDS_CLI)
