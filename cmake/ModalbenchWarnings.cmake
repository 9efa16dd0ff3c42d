# modalbench_warnings(<target>): the project's warning set, applied to its own
# targets only (never to the dependencies' headers, which are SYSTEM).
add_library(modalbench_warnings INTERFACE)
add_library(modalbench::warnings ALIAS modalbench_warnings)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(modalbench_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference
    $<$<BOOL:${MODALBENCH_WERROR}>:-Werror>)
elseif(MSVC)
  target_compile_options(modalbench_warnings INTERFACE /W4 $<$<BOOL:${MODALBENCH_WERROR}>:/WX>)
endif()
