# The Box2D adapter (Debian 12: Box2D 2.4.1, libbox2d-dev). Box2D's CMake
# package defines the imported target box2d::box2d.
find_package(box2d 2.4 QUIET CONFIG)
if(NOT box2d_FOUND)
  message(FATAL_ERROR "The Box2D adapter needs Box2D 2.4: apt-get install libbox2d-dev, or "
    "configure with -DMODALBENCH_WITH_BOX2D=OFF.")
endif()

# box2d_traps.cc: Box2D without the adapter's safeguards, for the tests of its traps.
add_library(modalbench_engine_box2d box2d_adapter.cc box2d_traps.cc)
target_link_libraries(modalbench_engine_box2d
  PUBLIC modalbench::engine_api
  PRIVATE box2d::box2d fmt::fmt modalbench::warnings)
# The package's version: the library's own b2_version says 2.4.0 in 2.4.1.
target_compile_definitions(modalbench_engine_box2d PRIVATE
  MODALBENCH_BOX2D_VERSION="${box2d_VERSION}")
