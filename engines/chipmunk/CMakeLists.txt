# The Chipmunk adapter (Debian 12: Chipmunk 7.0.3, libchipmunk-dev, cpFloat
# double). Chipmunk ships neither a CMake package nor a pkg-config module:
# its headers are found in <prefix>/include/chipmunk and its library as
# `chipmunk`, and an imported target is made of them here.
find_path(CHIPMUNK_INCLUDE_DIR chipmunk/chipmunk.h)
find_library(CHIPMUNK_LIBRARY chipmunk)
if(NOT CHIPMUNK_INCLUDE_DIR OR NOT CHIPMUNK_LIBRARY)
  message(FATAL_ERROR "The Chipmunk adapter needs Chipmunk 7: apt-get install libchipmunk-dev, or "
    "configure with -DMODALBENCH_WITH_CHIPMUNK=OFF (found header: ${CHIPMUNK_INCLUDE_DIR}, "
    "library: ${CHIPMUNK_LIBRARY}).")
endif()
add_library(modalbench_chipmunk_library UNKNOWN IMPORTED)
set_target_properties(modalbench_chipmunk_library PROPERTIES
  IMPORTED_LOCATION ${CHIPMUNK_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${CHIPMUNK_INCLUDE_DIR})

add_library(modalbench_engine_chipmunk chipmunk_adapter.cc)
target_link_libraries(modalbench_engine_chipmunk
  PUBLIC modalbench::engine_api
  PRIVATE modalbench_chipmunk_library fmt::fmt modalbench::warnings)
