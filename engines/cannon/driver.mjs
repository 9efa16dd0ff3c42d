// modalbench's external-engine driver for cannon-es (engines/external/README.md).
import { createRequire } from "node:module";

import { serve } from "../external/node/protocol.mjs";
import { build } from "./model.mjs";

// cannon-es reports no version of its own: its package's version is the
// engine's own, the pure JavaScript library itself.
const version = createRequire(import.meta.url)("cannon-es/package.json").version;

serve({ engine: "cannon", version, build });
