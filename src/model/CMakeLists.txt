# The only module that sees LibTorch. find_package(Torch) runs here, so its variables and
# imported targets stay local to this folder (and tests/model, which finds it again).
find_package(Torch REQUIRED)
g2p_module(NAME model
  SOURCES net.cc convert.cc train_bench.cc data_parallel.cc train.cc predictor.cc curve.cc synthetic.cc augment.cc score.cc
  DEPS g2p::core g2p::data
  PRIVATE_DEPS ${TORCH_LIBRARIES})
# c10d's Gloo process group is compiled into Debian's LibTorch; its header needs these defines
# and the gloo headers of libgloo-dev
target_compile_definitions(g2p_model PRIVATE USE_C10D_GLOO USE_DISTRIBUTED USE_C10D)
if(G2P_FUZZ)
  # clang 14 in C++20 mode cannot compile LibTorch 1.13's ATen/core/List.h unless c10::IValue is
  # complete first (libstdc++ 12's constexpr vector needs it); gcc is not affected
  target_compile_options(g2p_model PRIVATE -include ATen/core/ivalue.h)
endif()
