# The cannon external engine: a Node driver of cannon-es (npm, pinned in
# package.json). Nothing is compiled; configuring checks that the driver can
# run, and says how to make it run when it cannot.
find_program(MODALBENCH_NODE node)
if(NOT MODALBENCH_NODE)
  message(FATAL_ERROR "The cannon engine needs Node 18 or newer: apt-get install nodejs npm "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_CANNON=OFF.")
endif()
execute_process(COMMAND ${MODALBENCH_NODE} --version OUTPUT_VARIABLE node_version
  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE node_failed)
string(REGEX MATCH "^v([0-9]+)" node_major "${node_version}")
if(node_failed OR NOT node_major OR CMAKE_MATCH_1 LESS 18)
  message(FATAL_ERROR "The cannon engine needs Node 18 or newer; ${MODALBENCH_NODE} is "
    "'${node_version}': apt-get install nodejs, or configure with -DMODALBENCH_WITH_CANNON=OFF.")
endif()
# The package itself, at the version package-lock.json pins: the driver's
# model loads it and its version is read as the driver reads it.
execute_process(
  COMMAND ${MODALBENCH_NODE} --input-type=module -e
    "import { createRequire } from 'node:module'; await import('./model.mjs');
console.log(createRequire(process.cwd() + '/')('cannon-es/package.json').version);"
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE cannon_version OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE cannon_failed ERROR_QUIET)
if(cannon_failed OR NOT cannon_version STREQUAL "0.20.0")
  message(FATAL_ERROR "The cannon engine's packages are not installed (or not the pinned "
    "cannon-es 0.20.0): cd ${CMAKE_CURRENT_SOURCE_DIR} && npm ci "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_CANNON=OFF.")
endif()
