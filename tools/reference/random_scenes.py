"""High-precision references for a seeded random set of scenes (tests/random_references.rs).

Independent of the Rust code: every scene goes through hard_cases.py's textbook model (Eqs. 8,
10-15, the slice laws' trigonometric forms, a box's walls summed one by one), its end point by
mpmath.findroot and its times by tanh-sinh quadrature, at 40 digits plus guard digits. The draws
cover both cross-sections (cylinders; boxes with squares and slots, plates of their own
friction), every slice law in both states, circles and squares, loads, and quasi-static or no
dissipation, over moderate ranges: the hard cases of hard_cases.py probe the extremes. Writes
crates/references/data/random_scenes.json:
    python3 tools/reference/random_scenes.py [COUNT]
"""
import json
import random
import sys
import tomllib
from pathlib import Path

from mpmath import mpf

import hard_cases as hc

SEED = 20261215
FRACTIONS = ["0.75", "0.5", "0.25"]


def log_uniform(rng, lo, hi):
    return float(f"{lo * (hi / lo) ** rng.random():.6g}")


def pressure(rng):
    law = rng.choice(["walters", "walker", "janssen"])
    table = {"type": law, "tan_delta": log_uniform(rng, 0.1, 2.0),
             "wall_friction": round(rng.uniform(0.0, 1.0), 4)}
    if law == "janssen":
        table["lateral_ratio"] = "jaky" if rng.random() < 0.5 else round(rng.uniform(0.2, 1.0), 4)
    elif rng.random() < 0.25:
        table["state"] = "active"
    return table


def scene(rng):
    d = log_uniform(rng, 1e-4, 2e-3)
    fill = log_uniform(rng, 20 * d, 2.0)
    if rng.random() < 0.6:
        span = log_uniform(rng, 40 * d, 0.5)
        silo = {"diameter": span, "fill_height": fill}
        if rng.random() < 0.7:
            orifice = {"type": "circle", "diameter": float(f"{span * rng.uniform(0.05, 0.6):.6g}")}
        else:
            orifice = {"type": "square", "side": float(f"{span * rng.uniform(0.05, 0.6) / 2 ** 0.5:.6g}")}
    else:
        width = log_uniform(rng, 40 * d, 0.5)
        depth = float(f"{width * log_uniform(rng, 0.05, 1.5):.6g}")
        depth = max(depth, 4 * d)
        silo = {"type": "rectangular", "width": width, "depth": depth, "fill_height": fill}
        if rng.random() < 0.5:
            silo["plate_friction"] = round(rng.uniform(0.0, 1.0), 4)
        narrow = min(width, depth)
        if rng.random() < 0.7:
            orifice = {"type": "slot", "width": float(f"{width * rng.uniform(0.05, 0.6):.6g}")}
            if rng.random() < 0.4:
                orifice["length"] = float(f"{depth * rng.uniform(0.3, 1.0):.6g}")
        else:
            orifice = {"type": "square", "side": float(f"{narrow * rng.uniform(0.3, 0.9):.6g}")}
    orifice["k"] = round(rng.uniform(0.5, 2.5), 4)
    orifice["density_ratio"] = round(rng.uniform(0.3, 1.0), 4)
    material = {"grain_diameter": d, "bulk_density": log_uniform(rng, 500.0, 3000.0)}
    if rng.random() < 0.2:
        dissipation = {"type": "none"}
    else:
        dissipation = {"type": "quasi_static", "mu": round(rng.uniform(0.0, 0.4), 4),
                       "alpha": round(rng.uniform(0.0, 2.0), 4)}
    tables = {"silo": silo, "material": material, "orifice": orifice,
              "pressure": pressure(rng), "dissipation": dissipation}
    roll = rng.random()
    if roll < 0.15:
        tables["load"] = {"type": "pressure", "pressure": log_uniform(rng, 10.0, 1e4)}
    elif roll < 0.3:
        tables["load"] = {"type": "overweight", "mass": log_uniform(rng, 1e-3, 10.0)}
    return tables


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 60
    rng = random.Random(SEED)
    out = []
    while len(out) < count:
        text = hc.to_toml(scene(rng))
        model = hc.Model(tomllib.loads(text))
        outcome, z_end, kind = hc.solve(model)
        mass = lambda z: model.rb * model.As * z
        entry = {"name": f"random_{len(out)}", "scene": text, "outcome": outcome,
                 "initial_mass": float(mass(model.z0)), "residual_mass": float(mass(z_end)),
                 "samples": []}
        if kind is None:
            entry["discharge_time"] = 0.0
        else:
            end = hc.end_of(model, outcome, z_end)
            entry["discharge_time"] = float(hc.time_from(model, kind, z_end, end))
            for f in FRACTIONS:
                z = z_end + mpf(f) * (model.z0 - z_end)
                entry["samples"].append({"time": float(hc.time_from(model, kind, z_end, z)),
                                         "mass": float(mass(z))})
        print(entry["name"], outcome, entry["discharge_time"], flush=True)
        out.append(entry)
    doc = {"generator": "tools/reference/random_scenes.py: seed %d, hard_cases.py's textbook model, "
           "mpmath %s, %d digits" % (SEED, __import__("mpmath").__version__, hc.mp.dps), "cases": out}
    path = Path(__file__).resolve().parents[2] / "crates" / "references" / "data" / "random_scenes.json"
    path.write_text(json.dumps(doc, indent=1) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
