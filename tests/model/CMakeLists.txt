find_package(Torch REQUIRED)
# one translation unit: every file that includes torch costs ~20 s to compile
g2p_test(NAME model_test SOURCES model_test.cc DEPS g2p::model g2p::core ${TORCH_LIBRARIES} LABELS model)
# real c10d ranks on loopback (processes of the CLI through scripts/train_ranks.sh)
g2p_test(NAME model_distributed_test SOURCES distributed_test.cc
         DEPS g2p::model g2p::core ${TORCH_LIBRARIES} LABELS model)
