actuate_add_gtest(test_sim SOURCES test_simulator.cpp test_tool_models.cpp test_audio_synth.cpp LIBS actuate_sim)
# Probe trials (issue 15): touches where the line meets the object, none past it, earlier part kept.
actuate_add_gtest(test_sim_probes SOURCES test_probes.cpp LIBS actuate_sim)
