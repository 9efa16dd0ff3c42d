# One folder per physics engine adapter (engines/<name>/). The adapter
# interface and the first adapters arrive with the engine issues; until then
# nothing is built here.
