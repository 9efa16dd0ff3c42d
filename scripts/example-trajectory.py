#!/usr/bin/env python3
"""A worked example of a tool outside modalbench: integrates a scenario with
its own fixed-step scheme, in plain Python (no dependencies), and writes the
trajectory file of docs/results-format.md for `modalbench score`.

The scenario's parameters, initial state, duration and dt come from
`modalbench analyze --scenario S --json` (with any --set), so that the
script integrates exactly what modalbench scores against. The equations are
those of docs/model.md, sections 3 and 8 (damping and forcing included).

    scripts/example-trajectory.py --modalbench build/bin/modalbench \\
        --scenario paper --scheme rk4 --out rk4.csv
    build/bin/modalbench score --trajectory rk4.csv
"""

import argparse
import json
import math
import subprocess
import sys

SCHEMES = ("rk4", "semi-implicit-euler")


def scenario(modalbench, name, sets):
    """The resolved scenario, as modalbench itself reads it."""
    cmd = [modalbench, "analyze", "--scenario", name, "--json"]
    for s in sets:
        cmd += ["--set", s]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"example-trajectory: {' '.join(cmd)} failed: {done.stderr.strip()}")
    return json.loads(done.stdout)


class Model:
    """The pendulum-spring-cart of docs/model.md, in SI units, theta in rad."""

    def __init__(self, p):
        self.m1, self.m2, self.k = p["m1"], p["m2"], p["k"]
        self.L, self.a, self.g = p["L"], p["a"], p["g"]
        r = p["bob_radius"]
        self.inertia = self.m1 * self.L * self.L + 0.4 * self.m1 * r * r
        self.c_theta, self.c_x = p["c_theta"], p["c_x"]
        self.F0, self.T0, self.Omega = p["F0"], p["T0"], p["Omega"]

    def accelerations(self, theta, x, thetadot, xdot, t):
        s, c = math.sin(theta), math.cos(theta)
        e = x - self.a * s  # the spring's elongation
        att = (-self.m1 * self.g * self.L * s + self.k * self.a * c * e) / self.inertia
        axx = -self.k * e / self.m2
        damped = self.c_theta != 0.0 or self.c_x != 0.0
        forced = self.F0 != 0.0 or self.T0 != 0.0
        if not damped and not forced:
            return att, axx
        f = math.sin(self.Omega * t) if forced else 0.0
        att += (self.T0 * f - self.c_theta * thetadot) / self.inertia
        axx += (self.F0 * f - self.c_x * xdot) / self.m2
        return att, axx

    def derivative(self, q, t):
        att, axx = self.accelerations(q[0], q[1], q[2], q[3], t)
        return (q[2], q[3], att, axx)

    def rk4(self, q, h, t):
        def add(a, b, w):
            return tuple(ai + w * bi for ai, bi in zip(a, b))

        k1 = self.derivative(q, t)
        k2 = self.derivative(add(q, k1, 0.5 * h), t + 0.5 * h)
        k3 = self.derivative(add(q, k2, 0.5 * h), t + 0.5 * h)
        k4 = self.derivative(add(q, k3, h), t + h)
        w = h / 6.0
        return tuple(qi + w * (a + 2 * b + 2 * c + d) for qi, a, b, c, d in zip(q, k1, k2, k3, k4))

    def semi_implicit_euler(self, q, h, t):
        att, axx = self.accelerations(q[0], q[1], q[2], q[3], t)
        thetadot = q[2] + h * att
        xdot = q[3] + h * axx
        return (q[0] + h * thetadot, q[1] + h * xdot, thetadot, xdot)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--modalbench", default="build/bin/modalbench", help="the modalbench binary")
    ap.add_argument("--scenario", default="paper", help="built-in name or .toml file")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a scenario override, as modalbench's --set (repeatable)")
    ap.add_argument("--scheme", choices=SCHEMES, default="rk4")
    ap.add_argument("--every", type=int, default=1, metavar="N",
                    help="write every Nth step (and the last); default every step")
    ap.add_argument("--steps", type=int, default=None, metavar="N",
                    help="stop after N steps (a truncated file, for the tests)")
    ap.add_argument("--out", required=True, help="the trajectory file to write")
    args = ap.parse_args()
    if args.every < 1:
        ap.error(f"--every {args.every}: must be at least 1")

    sc = scenario(args.modalbench, args.scenario, args.set)
    p = sc["parameters"]
    model = Model(p)
    dt, duration = sc["dt"], sc["duration"]
    steps = round(duration / dt)
    if args.steps is not None:
        steps = min(steps, args.steps)
    step = model.rk4 if args.scheme == "rk4" else model.semi_implicit_euler

    q = (p["theta0_deg"] * math.pi / 180.0, p["x0"], p["thetadot0"], p["xdot0"])
    with open(args.out, "w") as f:
        f.write("# format_version: 1\n")
        f.write("# tool: example-python\n")
        f.write(f"# variant: {args.scheme}\n")
        f.write(f"# version: python-{sys.version.split()[0]}\n")
        f.write(f"# scenario: {sc['scenario']}\n")
        f.write(f"# dt: {dt!r}\n")
        f.write("t,theta,x,thetadot,xdot\n")
        f.write(f"0,{q[0]!r},{q[1]!r},{q[2]!r},{q[3]!r}\n")
        for k in range(steps):
            q = step(q, dt, k * dt)
            blown_up = not all(math.isfinite(v) for v in q)
            if (k + 1) % args.every == 0 or k + 1 == steps or blown_up:
                t = (k + 1) * dt
                f.write(f"{t!r},{q[0]!r},{q[1]!r},{q[2]!r},{q[3]!r}\n")
            if blown_up:  # a scheme that blew up: its last row says so, and it stops
                break


if __name__ == "__main__":
    main()
