enable_language(C)  # FindHDF5 probes the C compiler
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # windows inflate HDF5's deflate chunks outside the HDF5 lock
set(G2P_DATA_SOURCES h5util.cc sampler.cc writer.cc reader.cc)
set(G2P_DATA_DEPS g2p::core)
# the collection (expert in the simulator) is built when the expert module is
if(TARGET g2p::expert)
  list(APPEND G2P_DATA_SOURCES collect.cc)
  list(APPEND G2P_DATA_DEPS g2p::expert g2p::sim g2p::judge)
endif()
g2p_module(NAME data SOURCES ${G2P_DATA_SOURCES} DEPS ${G2P_DATA_DEPS}
           PRIVATE_DEPS ${HDF5_C_LIBRARIES} ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_include_directories(g2p_data PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(g2p_data PRIVATE ${HDF5_C_DEFINITIONS})
if(TARGET g2p::expert)
  target_compile_definitions(g2p_data PUBLIC G2P_DATA_HAVE_COLLECT)
endif()
