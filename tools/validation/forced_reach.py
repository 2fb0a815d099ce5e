"""The load through the bounded head (docs/model.md §20) on the forced-discharge LIGGGHTS runs
(tests/data/dem/forced, committed ones only): calibration of P_ref, P_c and the rise's shape
(phi, s), and a leave-one-run-out table of Q_ini, Q_end and t95.

Each run is predicted from its own scene (silo, orifice, load) with the chosen closure of the
free runs (examples/scenes/dem_16mm_orifice_zone.toml: k, lambda, the orifice's converging zone,
mu_eff and alpha at particle friction 0.5, nothing refitted) and `transmission = "footprint"`;
Q_ini and Q_end are measured on the model's M(t) with the windows of forced.py, t95 is
`siloflow validate`'s. P_ref, P_c, phi and s minimise the RMS of the three relative errors over
the calibration runs (Nelder-Mead on log P_ref, sqrt P_c, logit phi and log s, pure Python); with
--unshaped, P_ref and P_c alone (phi = 0, s = 1: Walters' screening). Uses the release binary.

Run: python3 tools/validation/forced_reach.py [--all] [--unshaped] [--fixed P_REF,P_C,PHI,S]
[--except FOLDER,...] (--fixed: predict every run with these values instead of calibrating;
--except: calibrate without these runs, e.g. runs held back to check a prediction, and predict
them; --all: the runs on disk, committed or not)
"""
import argparse
import math
import pathlib
import re
import sys
import tempfile

from forced import closure_scene, end_rate, runs, series, slope
from leave_one_run_out import errors, siloflow

class Run:
    """A forced run: its scene, its measured Q_ini and Q_end (kg/s)."""

    def __init__(self, path):
        self.path = path
        self.name = f"{path.parent.parent.name}/{path.parent.name}"
        self.scene = (path.parent / "scene.toml").read_text()
        times, masses = series(path)
        self.ini, self.end = slope(times, masses, 0.9, 0.7), end_rate(times, masses)

    def errors(self, parameters, work):
        """Relative errors (%) of Q_ini, Q_end and t95 of the closure with (P_ref, P_c, phi, s)."""
        scene = pathlib.Path(work) / "closure.toml"
        scene.write_text(closure_scene(self.scene, *parameters))
        table = siloflow("discharge", scene, "--points", "2000")
        rows = [line.split(",") for line in table.splitlines()[1:] if line]
        times, masses = [float(r[0]) for r in rows], [float(r[1]) for r in rows]
        ini, end = slope(times, masses, 0.9, 0.7), end_rate(times, masses)
        return (100 * (ini - self.ini) / self.ini, 100 * (end - self.end) / self.end,
                errors(scene, self.path)[2])


def nelder_mead(f, x0, iterations=80):
    """A minimum of f near x0 (the simplex method, steps of a quarter of each coordinate)."""
    n = len(x0)
    points = [list(x0)] + [[x + (0.25 * abs(x) or 0.5) * (i == j) for j, x in enumerate(x0)]
                           for i in range(n)]
    values = [f(p) for p in points]
    for _ in range(iterations):
        order = sorted(range(n + 1), key=values.__getitem__)
        points, values = [points[i] for i in order], [values[i] for i in order]
        centre = [sum(p[j] for p in points[:-1]) / n for j in range(n)]
        trial = lambda t: [c + t * (c - w) for c, w in zip(centre, points[-1])]
        reflected = trial(1.0)
        fr = f(reflected)
        if fr < values[0]:
            expanded = trial(2.0)
            fe = f(expanded)
            points[-1], values[-1] = (expanded, fe) if fe < fr else (reflected, fr)
        elif fr < values[-2]:
            points[-1], values[-1] = reflected, fr
        else:
            contracted = trial(-0.5)
            fc = f(contracted)
            if fc < values[-1]:
                points[-1], values[-1] = contracted, fc
            else:
                points = [points[0]] + [[b + 0.5 * (p - b) for b, p in zip(points[0], q)]
                                        for q in points[1:]]
                values = [values[0]] + [f(p) for p in points[1:]]
    best = min(range(n + 1), key=values.__getitem__)
    return points[best], values[best]


def calibrate(calibration, work, start, shaped):
    """(P_ref, P_c, phi, s) minimising the RMS of the relative errors over `calibration`; phi and
    s held at `start`'s unless `shaped`."""
    def unpack(x):
        if not shaped:
            return (math.exp(x[0]), x[1] * x[1], *start[2:])
        return (math.exp(x[0]), x[1] * x[1], 1.0 / (1.0 + math.exp(-x[2])), math.exp(x[3]))

    def cost(x):
        e = [100.0 if v is None else v for r in calibration for v in r.errors(unpack(x), work)]
        return math.sqrt(sum(v * v for v in e) / len(e))
    x0 = [math.log(start[0]), math.sqrt(start[1])]
    if shaped:
        x0 += [math.log(start[2] / (1.0 - start[2])), math.log(start[3])]
    x, _ = nelder_mead(cost, x0, 80 * (len(x0) - 1))
    return unpack(x)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--all", action="store_true", help="the runs on disk, committed or not")
    parser.add_argument("--fixed", help="P_REF,P_C,PHI,S: predict with these, no calibration")
    parser.add_argument("--unshaped", action="store_true",
                        help="calibrate P_ref and P_c only, phi = 0 and s = 1")
    parser.add_argument("--except", dest="held", default="",
                        help="FOLDER,...: calibrate without these runs and predict them")
    options = parser.parse_args()
    every = [Run(p) for p in runs()]
    every = [r for r in every if r.ini is not None and r.end is not None]
    held = [r for r in every if r.name in options.held.split(",")]
    pct = lambda e: "not reached" if e is None else f"{e:+.1f} %"
    with tempfile.TemporaryDirectory() as work:
        shaped = not options.unshaped
        start = (336.0, 97.0, 0.0, 1.0) if options.unshaped else (323.0, 66.0, 0.1, 2.45)
        if options.fixed:
            fitted = tuple(float(v) for v in options.fixed.split(","))
        else:
            fitted = calibrate([r for r in every if r not in held], work, start, shaped)
        how = ("given" if options.fixed else
               "calibrated on every run but the held-back" if held else "calibrated on every run")
        print(f"P_ref = {fitted[0]:.1f} Pa, P_c = {fitted[1]:.1f} Pa, phi = {fitted[2]:.3f}, "
              f"s = {fitted[3]:.2f} ({how})\n")
        print("| run | DEM Q_ini / Q_end (g/s) | calibrated: Q_ini / Q_end / t95 | "
              "left out: Q_ini / Q_end / t95 |")
        print("|---|---|---|---|")
        worst = [[0.0] * 3, [0.0] * 3]
        for r in every:
            fit = r.errors(fitted, work)
            if options.fixed or r in held:
                out = fit
            else:
                others = [o for o in every if o is not r and o not in held]
                out = r.errors(calibrate(others, work, fitted, shaped), work)
            for row, e in zip(worst, (fit, out)):
                row[:] = [max(w, abs(v or 0.0)) for w, v in zip(row, e)]
            mark = " (held back)" if r in held else ""
            print(f"| {r.name}{mark} | {1e3 * r.ini:.3f} / {1e3 * r.end:.3f} | "
                  f"{' / '.join(map(pct, fit))} | {' / '.join(map(pct, out))} |")
        print(f"\nworst: calibrated {' / '.join(f'{w:.1f} %' for w in worst[0])}, "
              f"left out {' / '.join(f'{w:.1f} %' for w in worst[1])}")


if __name__ == "__main__":
    sys.exit(main())
