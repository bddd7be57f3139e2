# The Python package `gesture2path`: the pybind11 module _core plus the pure-Python files, laid
# out under <build>/python so that `PYTHONPATH=build/release/python /usr/bin/python3` imports it.
# Debian's interpreter (/usr/bin/python3) is the one with numpy and torch (python3-numpy,
# python3-torch); another python3 on PATH may lack them.
set(G2P_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/gesture2path)
pybind11_add_module(g2p_python MODULE bindings.cc)
set_target_properties(g2p_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${G2P_PYTHON_DIR})
target_link_libraries(g2p_python PRIVATE g2p::eval g2p::data g2p::policy g2p::model)
g2p_apply_flags(g2p_python)
foreach(file __init__.py torch_net.py)
  configure_file(gesture2path/${file} ${G2P_PYTHON_DIR}/${file} COPYONLY)
endforeach()
# where the package finds the repository's configs (the demo default)
file(WRITE ${G2P_PYTHON_DIR}/_paths.py
     "SOURCE_DIR = \"${PROJECT_SOURCE_DIR}\"\n")
