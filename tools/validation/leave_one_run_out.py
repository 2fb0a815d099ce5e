"""Leave-one-run-out validation of the calibrated model on the LIGGGHTS runs in tests/data/dem.

For each run: calibrate mu_eff on all the other runs with `siloflow fit discharge` (a friction
table where they hold several particle frictions, the left-out run's friction set in it), then
predict the left-out run with `siloflow validate` and print the relative errors as a markdown
table. A run whose friction lies outside the others' is predicted from the nearest friction's
mu_eff and marked so. Uses the release binary (`cargo build --release` first).

Run: python3 tools/validation/leave_one_run_out.py
"""
import csv
import io
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
SILOFLOW = ROOT / "target" / "release" / "siloflow"
SCENE = ROOT / "examples" / "scenes" / "dem_16mm.toml"
RUNS = sorted((ROOT / "tests" / "data" / "dem").glob("liggghts_mu*_Do*mm.txt"))


def friction(run):
    return float(re.search(r"mu([0-9.]+?)_", run.name).group(1))


def siloflow(*args):
    done = subprocess.run([str(SILOFLOW), *map(str, args)], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"siloflow {' '.join(map(str, args))}: {done.stderr}")
    return done.stdout


def main():
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for left_out in RUNS:
            others = [r for r in RUNS if r != left_out]
            target = friction(left_out)
            frictions = sorted({friction(r) for r in others})
            note = ""
            if target not in frictions and not (frictions[0] < target < frictions[-1]):
                nearest = min(frictions, key=lambda f: abs(f - target))
                others = [r for r in others if friction(r) == nearest]
                frictions = [nearest]
                note = f" (mu_eff of mu = {nearest}: outside the others' frictions)"
            scene = pathlib.Path(work) / f"without_{left_out.stem}.toml"
            args = ["fit", "discharge", "--scene", SCENE, "--free", "mu", "--write-scene", scene]
            for r in others:
                args += ["--dem", r]
            siloflow(*args)
            if len(frictions) > 1:
                text = scene.read_text()
                text = re.sub(r"(?m)^particle_friction = .*$", f"particle_friction = {target}", text)
                scene.write_text(text)
            table = siloflow("validate", scene, "--dem", left_out, "--format", "csv")
            measures = {r["measure"]: r for r in csv.DictReader(io.StringIO(table))}
            error = lambda m: f"{100 * float(measures[m]['relative_error']):+.1f} %"
            rows.append((left_out.stem + note, ", ".join(r.stem for r in others),
                         error("plateau_flow_rate"), error("time_to_50_percent"),
                         error("time_to_95_percent"),
                         f"{float(measures['rms_mass_error']['model']):.3f}"))
    print("| left-out run | calibrated on | plateau Q | t50 | t95 | RMS of M(t) / M0 |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
