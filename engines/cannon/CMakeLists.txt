# The cannon external engine: a Node driver of cannon-es (npm, pinned in
# package-lock.json). Nothing is compiled; configuring checks that the driver
# can run and says how to make it run.
modalbench_node_driver(cannon MODALBENCH_WITH_CANNON)
