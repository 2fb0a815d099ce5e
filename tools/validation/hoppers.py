"""The hopper LIGGGHTS runs (tests/data/dem/hopper, committed ones only) against the discharge
through a hopper (docs/model.md §24), with the flat-based runs of the same silo beside them.

Each run is predicted from its own scene (the silo, the cone's half-angle, the orifice) with the
chosen closure of the free runs (examples/scenes/dem_16mm_orifice_zone.toml: k, lambda, the
orifice's converging zone, mu_eff and alpha at particle friction 0.5, nothing refitted) and the
hopper's channel angle theta_n: first at the default, 45 degrees (no parameter); then with
theta_n calibrated on the 16 mm silo's runs and on each set of them with one left out (a
golden-section search on the RMS of the plateau and t95 errors); a run in another silo is
predicted at the 16 mm calibration. Measures are `siloflow validate`'s: the
plateau (a line through M(t) between 80 % and 40 % of M0), t50, t95. The stagnant zone of each
run is read from its `stagnant.dump` (grains that moved less than a diameter since the
opening): how many stand still, and how far from the walls, against the regime and the stagnant zone the model names at the
calibrated theta_n (`siloflow run`'s `flow_regime` and `stagnant_zone_mass`, in grains). The DEM
is taken to show a funnel flow where, at the first frame after the opening, the grains that have
not moved a diameter form a zone more than one grain layer thick on the walls.

Run: python3 tools/validation/hoppers.py [--all] [--exponent=E] (--all: the runs on disk,
committed or not; --exponent: the convergence exponent e instead of the default 0.35). Uses the
release binary.
"""
import json
import math
import pathlib
import re
import sys
import tempfile

from forced import chosen_for, field
from leave_one_run_out import ROOT, committed, errors, siloflow

# The mass of one grain (kg): the runs' 1 mm spheres of 2500 kg/m^3.
GRAIN_MASS = 2500.0 * math.pi / 6 * 1e-9

EXPONENT = next((float(a.split("=")[1]) for a in sys.argv if a.startswith("--exponent=")), None)


def runs():
    pattern = "tests/data/dem/hopper/*/liggghts_mu*_Do*mm.txt"
    if "--all" in sys.argv:
        return sorted(ROOT.glob(pattern))
    return committed(pattern)


def closure_scene(run_scene, channel_angle=None, exponent=None):
    """The chosen closure's scene for a run: its silo, fill and orifice, its `[hopper]` with the
    channel angle `channel_angle` (degrees) and the convergence exponent `exponent` (None: the
    defaults, 45 degrees and 0.35)."""
    chosen = chosen_for(run_scene)
    hopper = re.search(r"(?s)(\[hopper\][^\[]*)", run_scene)
    if hopper is None:
        return chosen
    table = hopper.group(1).strip()
    if channel_angle is not None:
        table += f"\nchannel_angle = {channel_angle!r}"
    if exponent is not None:
        table += f"\nconvergence_exponent = {exponent!r}"
    return f"{chosen}\n{table}\n"


class Run:
    def __init__(self, path):
        self.path = path
        self.name = path.parent.name
        self.scene = (path.parent / "scene.toml").read_text()
        self.angle = field(self.scene, "half_angle")
        self.orifice = round(1e3 * float(
            re.search(r"(?s)\[orifice\][^\[]*?diameter = ([0-9.e+-]+)", self.scene).group(1)))
        self.radius = field(self.scene, "diameter") / 2

    def errors(self, channel_angle, work, exponent=None):
        scene = pathlib.Path(work) / f"{self.name}.toml"
        scene.write_text(closure_scene(self.scene, channel_angle, exponent or EXPONENT))
        return errors(scene, self.path)

    def stagnant(self):
        """[(t after the opening (s), grains unmoved against the wall, grains unmoved, the 90th
        percentile of their distance from the walls (m))] from stagnant.dump (grains that moved
        less than a diameter since the opening, every second): against the wall when their centre
        lies within 1.5 d of the cone's (or the cylinder's) surface; the distance is the smaller
        of the distances normal to the cone and to the cylinder."""
        dump = self.path.parent / "stagnant.dump"
        if not dump.exists():
            return []
        opening = float(next(l for l in self.path.read_text().splitlines()
                             if l and l[0] != "#").split()[0])
        t = math.tan(math.radians(self.angle))
        cos = math.cos(math.radians(self.angle))
        outlet = self.orifice * 1e-3 / 2
        frames = []
        for frame in dump.read_text().split("ITEM: TIMESTEP")[1:]:
            lines = frame.strip().splitlines()
            time = int(lines[0]) * 1.2e-5 - opening
            start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
            rows = [[float(x) for x in l.split()] for l in lines[start:]]
            wall = sum(1 for r in rows
                       if abs(math.hypot(r[1], r[2]) - min(outlet + r[3] * t, self.radius)) < 1.5e-3)
            distances = sorted(
                min(self.radius - rho, (outlet + r[3] * t - rho) * cos
                    if outlet + r[3] * t < self.radius else math.inf)
                for r in rows for rho in [math.hypot(r[1], r[2])])
            p90 = distances[int(0.9 * (len(distances) - 1))] if distances else 0.0
            frames.append((time, wall, len(rows), p90))
        return frames

    def grains(self):
        """The grains in the silo when the orifice opens, and when the run ends."""
        rows = self.series()
        return int(rows[0][1]), int(rows[-1][1])

    def series(self):
        """The series' rows (t from the opening, grains inside)."""
        rows = [l.split() for l in self.path.read_text().splitlines() if l and l[0] != "#"]
        t0 = float(rows[0][0])
        return [(float(r[0]) - t0, float(r[1])) for r in rows]

    def descent(self, time):
        """How far the column has come down (m) `time` (s) after the opening: the grains out
        over rho_b A_s (rho_b = 1450 kg/m^3, the scenes')."""
        rows = self.series()
        inside = next((n for t, n in rows if t >= time), rows[-1][1])
        return (rows[0][1] - inside) * GRAIN_MASS / (1450.0 * math.pi * self.radius ** 2)

    def predicted(self, channel_angle, work):
        """The regime and the stagnant zone (grains) the model names at `channel_angle`."""
        scene = pathlib.Path(work) / f"{self.name}.toml"
        scene.write_text(closure_scene(self.scene, channel_angle, EXPONENT))
        summary = json.loads(siloflow("run", scene, "--format", "json"))
        zone = summary.get("stagnant_zone_mass")
        return summary["flow_regime"], None if zone is None else zone / GRAIN_MASS


def dem_regime(run):
    """The DEM's regime at the first frame after the opening where the column has come down at
    least 2 d (so that a grain moving with it has moved twice the threshold): funnel flow where
    the grains that have not moved a diameter form a zone more than one layer thick on the walls
    (the 90th percentile of their centres' distance from the walls above 1.5 d: a layer touching
    a wall has its centres at d/2, a second at about 1.3 d), mass flow otherwise; with that frame
    and the descent (None without a dump). A run that empties first is read at its last frame."""
    frames = [f for f in run.stagnant() if f[0] > 0]
    if not frames:
        return None, None, None
    frame = next((f for f in frames if run.descent(f[0]) >= 2e-3), frames[-1])
    regime = "funnel_flow" if frame[3] > 1.5e-3 else "mass_flow"
    return regime, frame, run.descent(frame[0])


def rms(values):
    values = [v for v in values if v is not None]
    return math.sqrt(sum(v * v for v in values) / len(values))


def calibrate(runs, work):
    """theta_n (degrees) minimising the RMS of the plateau and t95 errors over `runs`."""
    cost = lambda a: rms([e for r in runs for e in (r.errors(a, work)[0], r.errors(a, work)[2])])
    lo, hi = 10.0, 80.0
    golden = (math.sqrt(5) - 1) / 2
    a, b = hi - golden * (hi - lo), lo + golden * (hi - lo)
    fa, fb = cost(a), cost(b)
    for _ in range(24):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - golden * (hi - lo)
            fa = cost(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + golden * (hi - lo)
            fb = cost(b)
    return (a + b) / 2


def main():
    found = [Run(p) for p in runs()]
    # Calibrated and left out on the 16 mm silo's cones; a cone in another silo is predicted at
    # that calibration (a transfer, nothing refitted).
    family = [r for r in found if abs(r.radius - 0.008) < 1e-12]
    others = [r for r in found if r not in family]
    shown = lambda e: "-" if e is None else f"{e:+.1f} %"
    three = lambda e: f"{shown(e[0])} / {shown(e[1])} / {shown(e[2])}"
    with tempfile.TemporaryDirectory() as work:
        best = calibrate(family, work) if len(family) > 1 else None
        print(f"| run | theta | DEM plateau (g/s) | theta_n = 45, no parameter: plateau / t50 / t95 "
              f"| theta_n = {best:.2f} (the 16 mm runs): plateau / t50 / t95 "
              f"| left out: theta_n, plateau / t50 / t95 |")
        print("|---|---|---|---|---|---|")
        for r in family + others:
            plateau = validated_plateau(r, work)
            if r in family:
                rest = [o for o in family if o is not r]
                left = calibrate(rest, work)
                out = f"{left:.2f}: {three(r.errors(left, work))}"
            else:
                out = "(another silo: predicted at the 16 mm calibration)"
            print(f"| {r.name} | {r.angle:g} | {1e3 * plateau:.3f} | {three(r.errors(None, work))} "
                  f"| {three(r.errors(best, work))} | {out} |")
        print("\nGrains unmoved (less than a diameter) against the wall, of all unmoved, after the opening:")
        for r in found:
            frames = ", ".join(f"{w} of {n} at {t:.2f} s" for t, w, n, _ in r.stagnant() if t > 0)
            print(f"- {r.name}: {frames or 'no dump'}")
        print(f"\n| run | model at theta_n = {best:.2f}: regime, stagnant zone (grains) "
              f"| DEM: grains not moved a diameter, their distance from the walls (90 %) "
              f"| DEM's regime | grains left at the end |")
        print("|---|---|---|---|---|")
        for r in found:
            regime, zone = r.predicted(best, work)
            shown_zone = "not sized" if zone is None else f"{zone:.0f}"
            dem, frame, descent = dem_regime(r)
            still = ("no dump" if frame is None
                     else f"{frame[2]} at {frame[0]:.2f} s (column down {1e3 * descent:.1f} mm), "
                          f"{1e3 * frame[3]:.2f} mm")
            total, left = r.grains()
            print(f"| {r.name} | {regime}, {shown_zone} | {still} | {dem or '-'} "
                  f"| {left} of {total} |")


def validated_plateau(run, work):
    """The run's own plateau (kg/s), as validate measures it."""
    from leave_one_run_out import validated
    scene = pathlib.Path(work) / f"{run.name}.toml"
    scene.write_text(closure_scene(run.scene, None, EXPONENT))
    return float(validated(scene, run.path)["plateau_flow_rate"]["data"])


if __name__ == "__main__":
    main()
