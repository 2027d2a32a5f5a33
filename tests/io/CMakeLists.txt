actuate_add_gtest(test_io SOURCES test_session_roundtrip.cpp test_session_errors.cpp test_third_party.cpp test_csv_reader.cpp
  test_save_kill.cpp test_hostile_inputs.cpp test_project_file.cpp test_transform_file.cpp
  test_density_cloud_file.cpp test_annotations_file.cpp test_isolated_read.cpp LIBS actuate_io nlohmann_json::nlohmann_json PkgConfig::SNDFILE)
# tests/data/write_session.py runs under Debian's python, not whatever python3 is first on PATH.
target_compile_definitions(test_io PRIVATE ACTUATE_PYTHON="/usr/bin/python3")
# A one-hour session written and read back whole (650 MB of files): slow, a target of its own.
actuate_add_gtest(test_io_large SOURCES test_session_large.cpp LIBS actuate_io LABELS slow)
# Float WAVs with NaN and infinities, through the reader and the detector (needs the simulator).
actuate_add_gtest(test_audio_file SOURCES test_audio_file.cpp LIBS actuate_io actuate_sim PkgConfig::SNDFILE)
# The actuate-touches file and ground_truth.json's simulator section (issue 15).
actuate_add_gtest(test_touches_file SOURCES test_touches_file.cpp LIBS actuate_io nlohmann_json::nlohmann_json)
# ROS 1 bags written by tests/data/rosbag_writer.py (Debian's python3-rosbag) through io/RosBag.
actuate_add_gtest(test_rosbag SOURCES test_rosbag.cpp LIBS actuate_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_rosbag PRIVATE ACTUATE_PYTHON="/usr/bin/python3")
# ROS 1 bag import (issue 18): bags written by tests/data/session_to_bag.py and rosbag_writer.py
# under Debian's python (python3-rosbag); the tests skip without it.
actuate_add_gtest(test_bag_import SOURCES test_bag_import.cpp
  LIBS actuate_io actuate_sim nlohmann_json::nlohmann_json PkgConfig::SNDFILE)
target_compile_definitions(test_bag_import PRIVATE ACTUATE_PYTHON="/usr/bin/python3")
