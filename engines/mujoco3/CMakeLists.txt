# The mujoco3 external engine: a Node driver of MuJoCo 3's WebAssembly module
# (npm mujoco-js, pinned in package-lock.json). Nothing is compiled;
# configuring checks that the driver can run and says how to make it run.
modalbench_node_driver(mujoco3 MODALBENCH_WITH_MUJOCO3)
