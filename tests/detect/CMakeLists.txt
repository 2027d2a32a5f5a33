actuate_add_gtest(test_detect SOURCES test_spectrogram.cpp test_detector.cpp LIBS actuate_model)
