# The jolt external engine: a Node driver of Jolt Physics's WebAssembly build
# (npm jolt-physics, pinned in package.json). Nothing is compiled;
# configuring checks that Node runs and the pinned packages are installed.
modalbench_node_driver(jolt MODALBENCH_WITH_JOLT)
