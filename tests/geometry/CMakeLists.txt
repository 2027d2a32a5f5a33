# Meshes, surface sampling and the model readers and writers (assimp, PCL).
actuate_add_gtest(test_models SOURCES test_sampling.cpp test_model_io.cpp LIBS actuate_io)
