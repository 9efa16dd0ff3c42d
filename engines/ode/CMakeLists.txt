# The ODE adapter (Debian 12: ODE 0.16.2, double precision). Debian ships no
# CMake package for ODE, only its pkg-config module.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
endif()
if(NOT ODE_FOUND)
  message(FATAL_ERROR "The ODE adapter needs ODE: apt-get install libode-dev, or configure with "
    "-DMODALBENCH_WITH_ODE=OFF.")
endif()

add_library(modalbench_engine_ode ode_adapter.cc)
target_link_libraries(modalbench_engine_ode
  PUBLIC modalbench::engine_api
  PRIVATE PkgConfig::ODE fmt::fmt modalbench::warnings)
