// The driver side of modalbench's external-engine protocol, for engines
// driven from Node (engines/external/README.md defines the protocol). A
// driver calls serve() with its engine's name and version and a build
// function; serve() answers the harness's requests until it says quit or
// closes its end. Requests arrive on file descriptor 3, one JSON object per
// line; replies go to descriptor 4, one JSON line each, a `step` or `state`
// reply followed by its rows as little-endian float64. stdout and stderr
// stay free for whatever the engine prints.
import { readSync, writeSync } from "node:fs";

const kRequests = 3;
const kReplies = 4;
export const kProtocol = 1;

function writeAll(bytes) {
  let done = 0;
  while (done < bytes.length) done += writeSync(kReplies, bytes, done, bytes.length - done);
}

function reply(object, payload) {
  writeAll(Buffer.from(JSON.stringify(object) + "\n"));
  if (payload) writeAll(new Uint8Array(payload.buffer, payload.byteOffset, payload.byteLength));
}

// Lines from descriptor 3; null at its end.
function lineReader() {
  const chunk = Buffer.alloc(1 << 16);
  let pending = Buffer.alloc(0);
  return () => {
    for (;;) {
      const newline = pending.indexOf(10);
      if (newline >= 0) {
        const line = pending.subarray(0, newline).toString();
        pending = pending.subarray(newline + 1);
        return line;
      }
      let n;
      try {
        n = readSync(kRequests, chunk, 0, chunk.length, null);
      } catch (e) {
        if (e.code === "EAGAIN") continue;
        if (e.code === "EOF") return null;
        throw e;
      }
      if (n === 0) return null;
      pending = Buffer.concat([pending, chunk.subarray(0, n)]);
    }
  };
}

// The columns of a state row: t, theta, x, thetadot, xdot, and with `drift`
// the pivot's and the rail's drift.
function columns(drift) {
  return drift ? 7 : 5;
}

// Runs the protocol, and exits when the harness says quit or closes its end. `build(request)` gets the build request (variant,
// options, dt, parameters, state) and returns either { refusal: "why" } or
// { simulation, info, drift, statisticsPerStep }, where `simulation` has
// setState([theta, x, thetadot, xdot]) (time back to 0), step() (one step of
// dt) and read(row, offset), which writes the current state's columns into
// the Float64Array `row` from `offset`. It throws an Error for a request it
// cannot serve; the message goes back to the harness.
export function serve({ engine, version, build }) {
  const next = lineReader();
  reply({ protocol: kProtocol, engine, version });
  let sim = null;
  let width = 5;
  let scratch = new Float64Array(7);
  for (;;) {
    const line = next();
    if (line === null) process.exit(0);
    if (line.trim() === "") continue;
    let request;
    try {
      request = JSON.parse(line);
    } catch (e) {
      reply({ ok: false, error: `not a JSON request: ${line.slice(0, 80)}` });
      continue;
    }
    try {
      if (request.op === "quit") process.exit(0);
      if (request.op === "build") {
        if (sim) throw new Error("build: this driver has built its model already");
        const built = build(request);
        if (built.refusal) {
          reply({ ok: true, refusal: built.refusal });
          continue;
        }
        sim = built.simulation;
        width = columns(Boolean(built.drift));
        scratch = new Float64Array(width);
        reply({
          ok: true,
          info: Object.entries(built.info ?? {}).map(([k, v]) => [k, String(v)]),
          drift: Boolean(built.drift),
          statistics_per_step: built.statisticsPerStep ?? {},
        });
        continue;
      }
      if (!sim) throw new Error(`${request.op}: no model is built yet`);
      if (request.op === "set_state") {
        sim.setState(request.state);
        reply({ ok: true });
      } else if (request.op === "step") {
        const n = request.n;
        const rows = new Float64Array(n * width);
        for (let i = 0; i < n; ++i) {
          sim.step();
          sim.read(rows, i * width);
        }
        reply({ ok: true, bytes: rows.byteLength }, rows);
      } else if (request.op === "state") {
        sim.read(scratch, 0);
        reply({ ok: true, bytes: scratch.byteLength }, scratch);
      } else if (request.op === "loop") {
        // The engine's own stepping loop, timed here: n steps, each read
        // back into the driver's memory when `readback`, nothing sent.
        const n = request.n;
        const start = process.hrtime.bigint();
        if (request.readback) {
          for (let i = 0; i < n; ++i) {
            sim.step();
            sim.read(scratch, 0);
          }
        } else {
          for (let i = 0; i < n; ++i) sim.step();
        }
        const ns = Number(process.hrtime.bigint() - start);
        reply({ ok: true, ns });
      } else {
        throw new Error(`unknown request '${request.op}'`);
      }
    } catch (e) {
      reply({ ok: false, error: String(e && e.message ? e.message : e) });
    }
  }
}
