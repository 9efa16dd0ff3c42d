# modalbench_node_driver(<name> <option>): for an external engine whose
# driver runs in Node (engines/<name>/CMakeLists.txt calls it). Fails the
# configuration, saying what to install, unless Node 18 or later is on PATH
# and the packages engines/<name>/package-lock.json pins are installed.
function(modalbench_node_driver name option)
  set(folder ${CMAKE_CURRENT_SOURCE_DIR})
  set(install "run scripts/install-deps.sh (it installs Debian's nodejs and npm and runs `npm ci` in engines/${name}), or configure with -D${option}=OFF")
  find_program(MODALBENCH_NODE node)
  if(NOT MODALBENCH_NODE)
    message(FATAL_ERROR "The ${name} engine's driver runs in Node, which is not on PATH: ${install}.")
  endif()
  execute_process(COMMAND ${MODALBENCH_NODE} --version OUTPUT_VARIABLE node_version
    OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE node_failed)
  string(REGEX MATCH "^v([0-9]+)" _ "${node_version}")
  if(node_failed OR CMAKE_MATCH_1 LESS 18)
    message(FATAL_ERROR "The ${name} engine's driver needs Node 18 or later; ${MODALBENCH_NODE} is '${node_version}': ${install}.")
  endif()
  execute_process(
    COMMAND ${MODALBENCH_NODE} ${PROJECT_SOURCE_DIR}/cmake/check-node-packages.mjs ${folder}
    OUTPUT_VARIABLE missing OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE not_installed)
  if(not_installed)
    message(FATAL_ERROR "The ${name} engine's packages are not installed (${missing}): ${install}.")
  endif()
  # A changed lock file, or packages installed again, configure again.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
    ${folder}/package-lock.json ${folder}/engine.toml)
endfunction()
