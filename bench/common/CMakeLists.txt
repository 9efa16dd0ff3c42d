# modalbench::bench_common: the process and file machinery every stage shares
# (child processes, the job pool, files written whole); no engine, no record.

# What a result depends on, for manifests and benchmark contexts: the commit
# built, taken at every build (a build configured before later commits still
# names the one it compiled), and the compiler and flags of the
# configuration.
find_package(Git QUIET)
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(build_info_h ${generated}/bench/common/build_info.h)
add_custom_target(modalbench_build_info
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${build_info_h} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DGIT=${GIT_EXECUTABLE} -DVERSION=${PROJECT_VERSION}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -DGNUPLOT=${GNUPLOT_EXECUTABLE}
          "-DCXX_FLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}"
          -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${build_info_h}
  COMMENT "Recording the commit built"
  VERBATIM)

add_library(modalbench_bench_common STATIC
  folder_lock.cc
  job_pool.cc
  output_file.cc
  output_folder.cc
  process.cc
)
add_library(modalbench::bench_common ALIAS modalbench_bench_common)
add_dependencies(modalbench_bench_common modalbench_build_info)
target_include_directories(modalbench_bench_common PUBLIC ${generated})
target_link_libraries(modalbench_bench_common
  PUBLIC modalbench::core
  PRIVATE fmt::fmt modalbench::warnings)
