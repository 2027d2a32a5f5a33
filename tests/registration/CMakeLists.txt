actuate_add_gtest(test_registration SOURCES test_registration.cpp test_density.cpp
  test_registration_accuracy.cpp LIBS actuate_io actuate_sim)
# The figures `evaluate` reports (model/RegistrationEvaluation), on constructed transforms.
actuate_add_gtest(test_registration_evaluation SOURCES test_registration_evaluation.cpp
  LIBS actuate_model)
# The distance field, the scorer, hypotheses, unconstrained directions and the global search.
actuate_add_gtest(test_global SOURCES test_global.cpp LIBS actuate_io actuate_sim)
# PCL's 4PCS (model/Fpcs.h): minutes per case on 2 cores.
actuate_add_gtest(test_fpcs SOURCES test_fpcs.cpp LIBS actuate_io LABELS slow)
# The global search on simulated drill, flashlight and stapler sessions (3 seeds each, ~1 min).
actuate_add_gtest(test_global_sessions SOURCES test_global_sessions.cpp LIBS actuate_io actuate_sim LABELS slow)
# Where to touch next (model/NextTouches): constructed tools with known answers.
actuate_add_gtest(test_next_touches SOURCES test_next_touches.cpp LIBS actuate_model)
# Point pairs as constraints of a seeded refinement (issue 16), on a box model with known truth.
actuate_add_gtest(test_pair_constraints SOURCES test_pair_constraints.cpp LIBS actuate_model)
