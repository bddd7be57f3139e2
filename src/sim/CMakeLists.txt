# Debian's mujocoConfig.cmake (2.2.2) lists /usr/include/libqhull_r/ among its include paths,
# which does not exist; drop missing paths from the imported target before using it.
find_package(mujoco REQUIRED)
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mj_inc_ok "")
foreach(dir IN LISTS _mj_inc)
  if(EXISTS "${dir}")
    list(APPEND _mj_inc_ok "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_ok}")
find_library(G2P_EGL_LIBRARY EGL REQUIRED)
g2p_module(NAME sim
  SOURCES config.cc person.cc scene.cc lidar.cc scenario.cc world.cc egl_context.cc bvh.cc
          figures.cc benchmark.cc crowd.cc
  DEPS g2p::core g2p::grid Eigen3::Eigen
  PRIVATE_DEPS mujoco::mujoco ${G2P_EGL_LIBRARY} fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)
