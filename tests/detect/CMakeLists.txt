actuate_add_gtest(test_detect SOURCES test_spectrogram.cpp test_detector.cpp test_simulated_detection.cpp LIBS actuate_sim)
# Recorded sounds (Debian's sound-theme-freedesktop) mixed by tests/data/write_sound_session.py,
# run under Debian's python (numpy) with sox; the test skips where any of them is missing.
actuate_add_gtest(test_recorded_sounds SOURCES test_recorded_sounds.cpp LIBS actuate_io)
target_compile_definitions(test_recorded_sounds PRIVATE
  ACTUATE_PYTHON="/usr/bin/python3"
  ACTUATE_SOUNDS_DIR="/usr/share/sounds/freedesktop/stereo")
# The audio rules (paper, transient) with their parameters' JSON and the short-click measurement.
actuate_add_gtest(test_audio_rule SOURCES test_audio_rule.cpp LIBS actuate_sim actuate_io)
# Contact normals and free space of the event clouds, on built and simulated sessions.
actuate_add_gtest(test_contact_geometry SOURCES test_contact_geometry.cpp LIBS actuate_sim)
# A+/A- only where the actuation array touched, the old point as an option (issue 15).
actuate_add_gtest(test_actuation_point SOURCES test_actuation_point.cpp LIBS actuate_sim actuate_io)
# Manual annotations (issue 17): overrides against the unannotated detection and built ground truth.
actuate_add_gtest(test_annotations SOURCES test_annotations.cpp LIBS actuate_sim)
# The spectrogram over the frames the detection reads (issue 18), against the whole spectrogram.
actuate_add_gtest(test_spectrogram_ranges SOURCES test_spectrogram_ranges.cpp LIBS actuate_sim)
