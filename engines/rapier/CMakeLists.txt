# The rapier external engine: a Node driver of Rapier's WebAssembly build
# (npm @dimforge/rapier3d-compat, pinned in package-lock.json). Nothing is
# compiled; configuring checks that the driver can run and says how to make
# it run.
modalbench_node_driver(rapier MODALBENCH_WITH_RAPIER)
