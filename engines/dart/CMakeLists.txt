# The DART adapter (Debian 12: DART 6.12, libdart-dev). DART's CMake package
# defines the imported target `dart` (the core library: dynamics, the
# constraint solver, FCL collision, the integration module).
find_package(DART 6.12 QUIET CONFIG COMPONENTS dart)
if(NOT DART_FOUND)
  message(FATAL_ERROR "The DART adapter needs DART 6.12: apt-get install libdart-dev, or "
    "configure with -DMODALBENCH_WITH_DART=OFF.")
endif()

add_library(modalbench_engine_dart dart_adapter.cc)
target_link_libraries(modalbench_engine_dart
  PUBLIC modalbench::engine_api
  PRIVATE dart fmt::fmt modalbench::warnings)
