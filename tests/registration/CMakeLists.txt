actuate_add_gtest(test_registration SOURCES test_registration.cpp test_density.cpp
  test_registration_accuracy.cpp LIBS actuate_io actuate_sim)
# The figures `evaluate` reports (model/RegistrationEvaluation), on constructed transforms.
actuate_add_gtest(test_registration_evaluation SOURCES test_registration_evaluation.cpp
  LIBS actuate_model)
