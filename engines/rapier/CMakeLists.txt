# The rapier external engine: a Node driver of Rapier's WebAssembly build
# (npm @dimforge/rapier3d-compat, pinned in package.json). Nothing is
# compiled; configuring checks that the driver can run, and says how to make
# it run when it cannot.
find_program(MODALBENCH_NODE node)
if(NOT MODALBENCH_NODE)
  message(FATAL_ERROR "The rapier engine needs Node 18 or newer: apt-get install nodejs npm "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_RAPIER=OFF.")
endif()
execute_process(COMMAND ${MODALBENCH_NODE} --version OUTPUT_VARIABLE node_version
  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE node_failed)
string(REGEX MATCH "^v([0-9]+)" node_major "${node_version}")
if(node_failed OR NOT node_major OR CMAKE_MATCH_1 LESS 18)
  message(FATAL_ERROR "The rapier engine needs Node 18 or newer; ${MODALBENCH_NODE} is "
    "'${node_version}': apt-get install nodejs, or configure with -DMODALBENCH_WITH_RAPIER=OFF.")
endif()
# The package itself, at the version package-lock.json pins: it loads and
# reports its version or the check fails.
execute_process(
  COMMAND ${MODALBENCH_NODE} --input-type=module -e
    "const R = (await import('@dimforge/rapier3d-compat')).default; await R.init(); console.log(R.version());"
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE rapier_version OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE rapier_failed ERROR_QUIET)
if(rapier_failed OR NOT rapier_version STREQUAL "0.21.0")
  message(FATAL_ERROR "The rapier engine's packages are not installed (or not the pinned "
    "@dimforge/rapier3d-compat 0.21.0): cd ${CMAKE_CURRENT_SOURCE_DIR} && npm ci "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_RAPIER=OFF.")
endif()
