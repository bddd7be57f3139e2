cmake_minimum_required(VERSION 3.25)
project(gesture2path VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(G2P_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(G2P_BUILD_TESTS "Build the unit tests" ON)
option(G2P_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(G2P_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; every module gets coverage + ASan/UBSan)" OFF)
option(G2P_BUILD_PYTHON "Build the Python package (pybind11, /usr/bin/python3; off under asan: the interpreter is not sanitized)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(G2pModule)

# dependencies every module may use
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # MCAP chunks
find_package(ZLIB REQUIRED)  # MCAP CRCs
if(G2P_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(G2P_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# modules in dependency order (ARCHITECTURE.md): a module is built once its folder exists
set(G2P_MODULES core grid mpc sim judge expert data model policy collect eval)
# -DG2P_ONLY=core;grid builds just those modules (handy while others are half-written)
set(G2P_ONLY "" CACHE STRING "build only these modules (empty: every module present)")
foreach(module IN LISTS G2P_MODULES)
  if(G2P_ONLY AND NOT module IN_LIST G2P_ONLY)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
    list(APPEND G2P_BUILT_MODULES ${module})
    if(G2P_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${module}/CMakeLists.txt)
      add_subdirectory(tests/${module})
    endif()
  endif()
endforeach()
if(G2P_FUZZ)
  add_subdirectory(fuzz)  # the fuzz build makes only the libraries and the fuzz targets
else()
  add_subdirectory(src/apps)
endif()
if(G2P_BUILD_TESTS)
  # the one-way module rule (scripts/check_modules.py), also run by scripts/test.sh before building
  add_test(NAME modules_check COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_modules.py
           ${PROJECT_SOURCE_DIR})
  # no function over 80 lines in src/ and python/ (scripts/check_function_length.py)
  add_test(NAME function_length_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_function_length.py
           ${PROJECT_SOURCE_DIR})
  # a test file per public header with logic (scripts/check_tests_mirror.py)
  add_test(NAME tests_mirror_check
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_tests_mirror.py
           ${PROJECT_SOURCE_DIR})
  if(NOT G2P_FUZZ)
    # the MCAP logs through the official @mcap/core reader and the replay viewer in headless
    # Chromium (tests/web/web_test.sh; scripts/install-deps.sh installs both)
    add_test(NAME web_mcap_and_replay
             COMMAND ${PROJECT_SOURCE_DIR}/tests/web/web_test.sh $<TARGET_FILE:gesture2path>
                     ${PROJECT_BINARY_DIR}/web_test)
    set_tests_properties(web_mcap_and_replay PROPERTIES TIMEOUT 600 LABELS web)
  endif()
endif()
if(G2P_BUILD_PYTHON AND "eval" IN_LIST G2P_BUILT_MODULES)
  # Debian's interpreter: it has numpy and torch (see README, "From Python")
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the gesture2path package")
  find_package(pybind11 REQUIRED CONFIG)
  add_subdirectory(python)
  if(G2P_BUILD_TESTS)
    add_subdirectory(tests/python)
  endif()
endif()
if(G2P_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
message(STATUS "gesture2path modules: ${G2P_BUILT_MODULES}")
