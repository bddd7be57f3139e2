find_package(Torch REQUIRED)
# one file per header with logic; one executable (every file that includes torch costs ~20 s to
# compile, the link once)
g2p_test(NAME model_test
         SOURCES net_test.cc predictor_test.cc train_test.cc augment_test.cc score_test.cc cli_test.cc
                 synthetic_test.cc config_test.cc bench_test.cc
         DEPS g2p::model g2p::core ${TORCH_LIBRARIES} LABELS model)
# real c10d ranks on loopback (processes of the CLI through scripts/train_ranks.sh)
g2p_test(NAME model_distributed_test SOURCES distributed_test.cc
         DEPS g2p::model g2p::core ${TORCH_LIBRARIES} LABELS model)
