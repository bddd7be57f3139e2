find_package(Torch REQUIRED)
# one translation unit: every file that includes torch costs ~20 s to compile
g2p_test(NAME model_test SOURCES model_test.cc DEPS g2p::model g2p::core ${TORCH_LIBRARIES} LABELS model)
