# The Simbody adapter (Debian 12: Simbody 3.7).
find_package(Simbody QUIET CONFIG)
if(NOT Simbody_FOUND)
  message(FATAL_ERROR "The Simbody adapter needs Simbody: apt-get install libsimbody-dev, or "
    "configure with -DMODALBENCH_WITH_SIMBODY=OFF.")
endif()

# Simbody 3.7's headers do not compile as C++20 (ambiguous comparison
# operators): the code that includes them is C++17, behind simbody_model.h.
add_library(modalbench_simbody_model OBJECT simbody_model.cc)
set_target_properties(modalbench_simbody_model PROPERTIES CXX_STANDARD 17)
target_include_directories(modalbench_simbody_model SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_include_directories(modalbench_simbody_model PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(modalbench_simbody_model PRIVATE fmt::fmt Eigen3::Eigen modalbench::warnings)

add_library(modalbench_engine_simbody simbody_adapter.cc $<TARGET_OBJECTS:modalbench_simbody_model>)
target_link_libraries(modalbench_engine_simbody
  PUBLIC modalbench::engine_api
  PRIVATE ${Simbody_LIBRARIES} fmt::fmt modalbench::warnings)
