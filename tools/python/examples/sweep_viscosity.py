#!/usr/bin/python3
"""Sweeps the viscosity of a running sph-server and prints its effect on the flow.

For each value: pause, reset to the scene's start, set the viscosity, advance a fixed number
of steps, and read the stats. Run a server first, e.g.
    build/release/server/app/sph-server --scene tiny --paused
then
    PYTHONPATH=build/release/python:tools/python /usr/bin/python3 tools/python/examples/sweep_viscosity.py
"""
import argparse

from sphclient import Client, ServerError


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--control", default="tcp://127.0.0.1:5557")
    ap.add_argument("--frames", default="tcp://127.0.0.1:5555")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--values", type=float, nargs="+", default=[0.05, 0.5, 2.0, 8.0])
    args = ap.parse_args()

    with Client(control=args.control, frames=args.frames, timeout_ms=60000) as c:
        info = c.hello()
        print("scene %s, %d particles" % (info["scene"], info["particle_count"]))
        c.pause()
        print("%10s %12s %14s %14s" % ("viscosity", "max speed", "kinetic [J]", "max rho err"))
        for mu in args.values:
            try:
                c.reset()
                c.set(viscosity=mu)
            except ServerError as e:
                print("%10g  rejected: %s" % (mu, e))
                continue
            c.step(args.steps)
            s = c.status()["stats"]
            print("%10g %12.4f %14.6g %13.2f%%" % (mu, s["max_speed"], s["kinetic_energy"],
                                                  100 * s["max_density_error"]))
        frame = next(c.frames(count=1))
        print("last frame: step %d, %d particles, mean height %.4f m" %
              (frame.step, len(frame.positions), frame.positions[:, 1].mean()))


if __name__ == "__main__":
    main()
