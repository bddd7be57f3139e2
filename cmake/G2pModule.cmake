# Helpers shared by every module's CMakeLists.txt.

# -Werror=switch: a switch over an enum without `default:` that misses an enumerator (a new
# gesture not yet taught to a module) fails the build instead of warning
set(G2P_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-unused-parameter
    -Werror=switch)

function(g2p_apply_flags target)
  target_compile_options(${target} PRIVATE ${G2P_WARNINGS})
  if(G2P_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(G2P_FUZZ)
    # coverage for libFuzzer in every library; the fuzz targets link -fsanitize=fuzzer themselves.
    # vptr is off: LibTorch's and MuJoCo's classes come from uninstrumented gcc-built libraries
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-sanitize=vptr -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
  endif()
endfunction()

# g2p_module(NAME core SOURCES a.cc b.cc DEPS Eigen3::Eigen PRIVATE_DEPS yaml-cpp)
# makes the library g2p_<name> with the alias g2p::<name>; headers live in include/g2p/<name>/.
function(g2p_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(g2p_${M_NAME} STATIC ${M_SOURCES})
  add_library(g2p::${M_NAME} ALIAS g2p_${M_NAME})
  target_include_directories(g2p_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(g2p_${M_NAME} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(g2p_${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  g2p_apply_flags(g2p_${M_NAME})
  if(G2P_SANITIZE)
    target_link_options(g2p_${M_NAME} INTERFACE -fsanitize=address,undefined)
  endif()
endfunction()

# g2p_test(NAME core_pose2_test SOURCES pose2_test.cc DEPS g2p::core [LABELS slow])
# one gtest executable, registered with CTest test by test (gtest_discover_tests).
function(g2p_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${T_NAME} PRIVATE G2P_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               G2P_BINARY_DIR="${PROJECT_BINARY_DIR}")
  g2p_apply_flags(${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # an empty LABELS value would swallow the next keyword, so add it only when given
  set(props TIMEOUT ${T_TIMEOUT} ENVIRONMENT "G2P_CLI=$<TARGET_FILE:gesture2path>")
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()
