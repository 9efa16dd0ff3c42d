# The MuJoCo adapter (Debian 12: MuJoCo 2.2.2).
# mujocoConfig.cmake puts /usr/include/libqhull_r on its include path, a
# folder from libqhull-dev, which libmujoco-dev does not pull in.
find_path(MODALBENCH_QHULL_R_INCLUDE libqhull_r/libqhull_r.h)
if(NOT MODALBENCH_QHULL_R_INCLUDE)
  message(FATAL_ERROR "The MuJoCo adapter needs libqhull-dev (MuJoCo's CMake package refers to "
    "its headers): apt-get install libqhull-dev, or configure with -DMODALBENCH_WITH_MUJOCO=OFF.")
endif()
find_package(mujoco QUIET)
if(NOT mujoco_FOUND)
  message(FATAL_ERROR "The MuJoCo adapter needs MuJoCo: apt-get install libmujoco-dev "
    "libqhull-dev, or configure with -DMODALBENCH_WITH_MUJOCO=OFF.")
endif()

add_library(modalbench_engine_mujoco mujoco_adapter.cc)
target_link_libraries(modalbench_engine_mujoco
  PUBLIC modalbench::engine_api
  PRIVATE mujoco::mujoco fmt::fmt modalbench::warnings)
