actuate_add_gtest(test_sim SOURCES test_simulator.cpp test_tool_models.cpp test_audio_synth.cpp LIBS actuate_sim)
# The closed loop (issue 15): several simulated sessions registered by the global search.
actuate_add_gtest(test_closed_loop SOURCES test_closed_loop.cpp LIBS actuate_sim LABELS slow)
# Probe trials (issue 15): touches where the line meets the object, none past it, earlier part kept.
actuate_add_gtest(test_sim_probes SOURCES test_probes.cpp LIBS actuate_sim)
