# The only module that sees LibTorch. find_package(Torch) runs here, so its variables and
# imported targets stay local to this folder (and tests/model, which finds it again).
find_package(Torch REQUIRED)
g2p_module(NAME model
  SOURCES net.cc train.cc predictor.cc curve.cc synthetic.cc augment.cc score.cc
  DEPS g2p::core
  PRIVATE_DEPS ${TORCH_LIBRARIES})
