mapfw_add_test(NAME model_weights_test LABELS unit SOURCES weights_test.cpp LIBS mapfw_model)
mapfw_add_test(NAME model_engine_test LABELS unit SOURCES engine_test.cpp reference_model.cpp LIBS mapfw_model)
