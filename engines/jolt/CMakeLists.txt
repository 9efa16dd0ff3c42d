# The jolt external engine: a Node driver of Jolt Physics's WebAssembly build
# (npm jolt-physics, pinned in package.json). Nothing is compiled; configuring
# checks that the driver can run, and says how to make it run when it cannot.
find_program(MODALBENCH_NODE node)
if(NOT MODALBENCH_NODE)
  message(FATAL_ERROR "The jolt engine needs Node 18 or newer: apt-get install nodejs npm "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_JOLT=OFF.")
endif()
execute_process(COMMAND ${MODALBENCH_NODE} --version OUTPUT_VARIABLE node_version
  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE node_failed)
string(REGEX MATCH "^v([0-9]+)" node_major "${node_version}")
if(node_failed OR NOT node_major OR CMAKE_MATCH_1 LESS 18)
  message(FATAL_ERROR "The jolt engine needs Node 18 or newer; ${MODALBENCH_NODE} is "
    "'${node_version}': apt-get install nodejs, or configure with -DMODALBENCH_WITH_JOLT=OFF.")
endif()
# The package itself, at the version package-lock.json pins: the module
# loads and its own package.json says 1.1.2, or the check fails.
execute_process(
  COMMAND ${MODALBENCH_NODE} --input-type=module -e
    "import { createRequire } from 'node:module';
     await (await import('jolt-physics/wasm-compat')).default();
     console.log(createRequire(process.cwd() + '/')('jolt-physics/package.json').version);"
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE jolt_package_version OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE jolt_failed ERROR_QUIET)
if(jolt_failed OR NOT jolt_package_version STREQUAL "1.1.2")
  message(FATAL_ERROR "The jolt engine's packages are not installed (or not the pinned "
    "jolt-physics 1.1.2): cd ${CMAKE_CURRENT_SOURCE_DIR} && npm ci "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_JOLT=OFF.")
endif()
