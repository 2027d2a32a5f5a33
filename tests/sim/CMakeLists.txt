actuate_add_gtest(test_sim SOURCES test_simulator.cpp test_tool_models.cpp test_audio_synth.cpp LIBS actuate_sim)
