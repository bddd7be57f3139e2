# The Python package's tests (pytest, Debian's /usr/bin/python3), one CTest test per file so they
# run in parallel with the C++ tests.
file(GLOB G2P_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS G2P_PY_TESTS)
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python_${name}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;G2P_CLI=$<TARGET_FILE:gesture2path>;G2P_BINARY_DIR=${PROJECT_BINARY_DIR};OMP_NUM_THREADS=1")
  set_property(TEST python_${name} APPEND PROPERTY DEPENDS g2p_python)
endforeach()
