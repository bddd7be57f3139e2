# libFuzzer targets (preset `fuzz`, clang only). scripts/fuzz.sh builds and runs them; the seed
# corpus of each is fuzz/corpus/<target>/ (made by scripts/fuzz.sh --seed from the project's own
# writers, committed).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "G2P_FUZZ needs clang (cmake --preset fuzz sets it)")
endif()

# g2p_fuzzer(NAME fuzz_map SOURCES fuzz_map.cc DEPS g2p::grid)
function(g2p_fuzzer)
  cmake_parse_arguments(F "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${F_NAME} ${F_SOURCES} fuzz_util.cc)
  target_link_libraries(${F_NAME} PRIVATE ${F_DEPS})
  target_include_directories(${F_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize=vptr
                                           -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

g2p_fuzzer(NAME fuzz_config SOURCES fuzz_config.cc DEPS g2p::eval)
g2p_fuzzer(NAME fuzz_map SOURCES fuzz_map.cc DEPS g2p::grid)
g2p_fuzzer(NAME fuzz_dataset SOURCES fuzz_dataset.cc DEPS g2p::data)
g2p_fuzzer(NAME fuzz_checkpoint SOURCES fuzz_checkpoint.cc DEPS g2p::model)
g2p_fuzzer(NAME fuzz_bvh SOURCES fuzz_bvh.cc DEPS g2p::sim)
target_compile_options(fuzz_checkpoint PRIVATE -include ATen/core/ivalue.h)  # see src/model
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(fuzz_dataset PRIVATE ${HDF5_C_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/src/data
                                                ${PROJECT_SOURCE_DIR}/tests/data)
target_link_libraries(fuzz_dataset PRIVATE ${HDF5_C_LIBRARIES})
find_package(Torch REQUIRED)  # model links LibTorch privately; the checkpoint target builds tensors
target_link_libraries(fuzz_checkpoint PRIVATE ${TORCH_LIBRARIES})
