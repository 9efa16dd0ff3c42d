# The mujoco3 external engine: a Node driver of MuJoCo 3's WebAssembly module
# (npm mujoco-js, pinned in package.json). Nothing is compiled; configuring
# checks that the driver can run, and says how to make it run when it cannot.
find_program(MODALBENCH_NODE node)
if(NOT MODALBENCH_NODE)
  message(FATAL_ERROR "The mujoco3 engine needs Node 18 or newer: apt-get install nodejs npm "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_MUJOCO3=OFF.")
endif()
execute_process(COMMAND ${MODALBENCH_NODE} --version OUTPUT_VARIABLE node_version
  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE node_failed)
string(REGEX MATCH "^v([0-9]+)" node_major "${node_version}")
if(node_failed OR NOT node_major OR CMAKE_MATCH_1 LESS 18)
  message(FATAL_ERROR "The mujoco3 engine needs Node 18 or newer; ${MODALBENCH_NODE} is "
    "'${node_version}': apt-get install nodejs, or configure with -DMODALBENCH_WITH_MUJOCO3=OFF.")
endif()
# The module itself, at the version package-lock.json pins: its driver loads
# it (and prints MuJoCo's version) or the check fails.
execute_process(
  COMMAND ${MODALBENCH_NODE} --input-type=module -e
    "const m = await (await import('mujoco-js')).default(); console.log(m.mj_versionString());"
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE mujoco3_version OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE mujoco3_failed ERROR_QUIET)
if(mujoco3_failed OR NOT mujoco3_version STREQUAL "3.3.8")
  message(FATAL_ERROR "The mujoco3 engine's packages are not installed (or not the pinned "
    "mujoco-js 0.0.7, MuJoCo 3.3.8): cd ${CMAKE_CURRENT_SOURCE_DIR} && npm ci "
    "(scripts/install-deps.sh does), or configure with -DMODALBENCH_WITH_MUJOCO3=OFF.")
endif()
