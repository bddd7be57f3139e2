enable_language(C)  # FindHDF5 probes the C compiler
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # windows inflate HDF5's deflate chunks outside the HDF5 lock
# datasets only: the collection that fills them is the collect module (above policy)
g2p_module(NAME data SOURCES h5util.cc sampler.cc writer.cc reader.cc DEPS g2p::core
           PRIVATE_DEPS ${HDF5_C_LIBRARIES} ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_include_directories(g2p_data PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(g2p_data PRIVATE ${HDF5_C_DEFINITIONS})
