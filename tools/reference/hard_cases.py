"""High-precision references for the discharge test cases and the accuracy report.

Independent of the Rust code: the driving head uses the paper's textbook formulas (Eqs. 8, 10-15,
with the surcharge of model notes §3, Eq. 12 for Walters' B and Eq. 13 for Jenike's rule),
evaluated with mpmath at 40 significant digits plus 60 guard digits; the end point comes from
mpmath.findroot; times from tanh-sinh quadrature (mpmath.quad) after the substitution
z = z_end + s^2 (z = z0 e^{-u} for the asymptotic case), with breakpoints refined geometrically
towards the end point.

Each case is a scene in TOML, parsed back with tomllib, so that the numbers are the doubles the
Rust code reads. Writes tests/data/hard_cases.json:
    python3 tools/reference/hard_cases.py
"""
import json
import tomllib
from pathlib import Path

from mpmath import exp, findroot, log, mp, mpf, pi, quad, sqrt

mp.dps = 40
GUARD = 60
ASYMPTOTIC_FRACTION = mpf("1e-9")
SAMPLE_FRACTIONS = ["0.9", "0.5", "0.1", "1e-3", "1e-6"]

BASE = {
    "silo": {"diameter": 0.030, "fill_height": 0.30},
    "material": {"grain_diameter": 0.001, "bulk_density": 1475.0, "particle_density": 2500.0, "gravity": 9.81},
    "orifice": {"type": "circle", "diameter": 0.006, "k": 1.72, "density_ratio": 0.5},
    "pressure": {"type": "walters", "tan_delta": 0.204, "wall_friction": 0.5},
    "dissipation": {"type": "quasi_static", "mu": 0.2, "alpha": 2.5},
}

# mu = tan(phi) = sin(delta) of the default material, as a double.
TAN_PHI = float(mpf(0.204) / sqrt(1 + mpf(0.204) ** 2))


def case(name, description, **changes):
    scene = json.loads(json.dumps(BASE))
    for path, value in changes.items():
        table, _, key = path.partition("__")
        if value is None:
            scene[table].pop(key, None)
        elif key == "":
            scene[table] = value
        else:
            scene[table][key] = value
    return name, description, scene


CASES = [
    case("default", "the paper's silo: empties, Q ~ sqrt(M) at the end"),
    case("loaded_emptying", "a 50 g overweight: empties with Q(0) > 0", load={"type": "overweight", "mass": 0.05}),
    case("arrest_midway", "q > 1: arrest at M* (mu = 0.19, alpha = 3.5)", dissipation__mu=0.19, dissipation__alpha=3.5),
    case("no_flow", "beta(M0) <= 0 (mu = 0.23)", dissipation__mu=0.23),
    case("near_asymptotic", "q = 1 - 2^-30 exactly (exact binary inputs)",
         orifice__diameter=0.015, orifice__k=0.0, dissipation__mu=0.125, dissipation__alpha=8.0 - 2.0**-27),
    case("asymptotic", "q = 1 exactly, no load: exponential decay to 1e-9 M0",
         orifice__diameter=0.015, orifice__k=0.0, dissipation__mu=0.125, dissipation__alpha=8.0),
    case("blocked", "h = D_o - k d < 0", orifice__diameter=0.0015),
    case("nearly_blocked_flowing", "h = 0.2 mm: still flows", orifice__diameter=0.00192),
    case("nearly_blocked_stopped", "h = 0.1 mm: no flow", orifice__diameter=0.00182),
    case("tall_fill", "z0/D_s = 1e4 with mu = tan(phi): a constant tall-column rate",
         silo__fill_height=300.0, dissipation__mu=TAN_PHI),
    case("tall_just_flowing", "default friction, fill 7.32 m (stops flowing above 7.33 m)", silo__fill_height=7.32),
    case("tall_not_flowing", "default friction, fill 7.34 m", silo__fill_height=7.34),
    case("shallow_fill", "z0/D_s = 1e-6", silo__fill_height=3e-8),
    case("narrow_silo", "D_s/D_o = 1.5", silo__diameter=0.009),
    case("wide_silo", "D_s/D_o = 1e4, fill 1 m", silo__diameter=60.0, silo__fill_height=1.0),
    case("powder", "1 um grains, everything scaled by 1e-3",
         silo__diameter=3e-5, silo__fill_height=3e-4, material__grain_diameter=1e-6, orifice__diameter=6e-6),
    case("rocks", "0.1 m grains, everything scaled by 100",
         silo__diameter=3.0, silo__fill_height=30.0, material__grain_diameter=0.1, orifice__diameter=0.6),
    case("frictionless_wall", "wall_friction = 0: B = 0, hydrostatic stresses, fill 5 mm",
         pressure__wall_friction=0.0, silo__fill_height=0.005),
    case("nearly_frictionless_wall", "wall_friction = 1e-12, fill 5 mm",
         pressure__wall_friction=1e-12, silo__fill_height=0.005),
    case("square_orifice", "a 10 mm square orifice", orifice={"type": "square", "side": 0.010, "k": 1.72, "density_ratio": 0.5}),
    case("inviscid", "dissipation none: Torricelli", dissipation={"type": "none"}),
]


def to_toml(scene):
    lines = []
    for table, fields in scene.items():
        lines.append(f"[{table}]")
        for key, value in fields.items():
            lines.append(f'{key} = "{value}"' if isinstance(value, str) else f"{key} = {value!r}")
        lines.append("")
    return "\n".join(lines)


class Model:
    def __init__(self, scene):
        m = lambda v: mpf(float(v))
        silo, mat, ori, pre, dis = (scene[k] for k in ("silo", "material", "orifice", "pressure", "dissipation"))
        self.Ds = m(silo["diameter"])
        self.rb = m(mat["bulk_density"])
        self.g = m(mat.get("gravity", 9.81))
        d = m(mat["grain_diameter"])
        self.As = pi * self.Ds**2 / 4
        size = m(ori["diameter"] if ori["type"] == "circle" else ori["side"])
        k, r = m(ori.get("k", 1.72)), m(ori.get("density_ratio", 0.5))
        self.h = size - k * d
        self.Ao = (pi * self.h**2 / 4 if ori["type"] == "circle" else self.h**2) if self.h > 0 else mpf(0)
        self.K = sqrt(2 * self.g) * r * self.rb * self.Ao
        if "fill_height" in silo:
            self.z0 = m(silo["fill_height"])
        else:
            self.z0 = m(silo["initial_mass"]) / (self.rb * self.As)
        td, mw = m(pre["tan_delta"]), m(pre["wall_friction"])
        s = td / sqrt(1 + td**2)
        tphi = mw if s >= mw else s
        c = (tphi / td) ** 2
        with mp.extradps(400):
            y = 2 / (3 * c) * (1 - (1 - c) ** mpf(1.5)) if c > 0 else mpf(1)
        den = (1 + s**2) - 2 * y * s
        cos2 = 1 / (1 + td**2)
        self.B, self.Kw = tphi * cos2 / den, cos2 / den
        if dis["type"] == "none":
            self.mu, self.alpha = mpf(0), mpf(0)
        else:
            self.mu, self.alpha = m(dis.get("mu", 0.2)), m(dis.get("alpha", 2.5))
        load = scene.get("load")
        self.Pt = mpf(0)
        if load is not None:
            self.Pt = m(load["mass"]) * self.g / self.As if load["type"] == "overweight" else m(load["pressure"])
        Rs = self.Ds / 2
        self.A2 = 2 * pi * Rs * (Rs - self.h / 2)
        # q = mu alpha A_2/A_s = 2 mu alpha (1 - h/D_s), written without pi so that it is exact
        # for exact binary inputs.
        self.q = 2 * self.mu * self.alpha * (1 - self.h / self.Ds)

    def beta(self, z):
        """Eq. (8)'s bracket with the surcharge P_t (model notes §6), textbook stresses."""
        with mp.extradps(GUARD):
            Ds, rb, g, B, Kw, Pt = self.Ds, self.rb, self.g, self.B, self.Kw, self.Pt
            if z == 0:
                return Pt / (rb * g) * (1 - self.q)
            if B == 0:
                szz = g * rb * z + Pt
                srr = Kw * (g * rb * z / 2 + Pt)
            else:
                x = 4 * B * z / Ds
                szz = g * rb * Ds / (4 * B) * (1 - exp(-x)) + Pt * exp(-x)
                srr = Kw * (g * rb * Ds / (4 * B) * (1 + (exp(-x) - 1) / x) + Pt * (1 - exp(-x)) / x)
            Fd = self.mu * (srr * pi * Ds * z + self.alpha * szz * self.A2)
            return z + Pt / (rb * g) - Fd / (g * rb * self.As)

    def dt_dz(self, z):
        return self.rb * self.As / (self.K * sqrt(self.beta(z)))


def solve(model):
    z0 = model.z0
    if model.h <= 0:
        return "blocked", z0, mpf(0), None
    if model.beta(z0) <= 0:
        return "no_flow", z0, mpf(0), None
    base = model.beta(mpf(0)) if model.Pt > 0 else mpf(0)
    if base > 0:
        outcome, z_end = "emptied", mpf(0)
    else:
        # the sign of beta near 0 decides (beta(0) = 0 without a load)
        slope = model.beta(z0 * mpf("1e-30")) / (z0 * mpf("1e-30")) if base == 0 else mpf(-1)
        if model.q == 1 and model.Pt == 0:
            zr = ASYMPTOTIC_FRACTION * z0
            return "asymptotic", zr, None, ("log", zr)
        if slope > 0:
            outcome, z_end = "emptied", mpf(0)
        else:
            f = (lambda z: model.beta(z) / z) if base == 0 else model.beta
            z_end = findroot(f, (z0 * mpf("1e-12"), z0), solver="anderson")
            outcome = "arrested"
    return outcome, z_end, None, ("sqrt", z_end)


def time_from(model, kind, z_end, z):
    """Time to go from z0 down to z (s)."""
    z0 = model.z0
    if kind == "log":
        f = lambda u: model.dt_dz(z0 * exp(-u)) * z0 * exp(-u)
        return mp.re(quad(f, [0, log(z0 / z)]))
    s_hi, s_lo = sqrt(z0 - z_end), sqrt(z - z_end)
    f = lambda s: 2 * s * model.dt_dz(z_end + s**2)
    pts = [s_lo] + [p for p in (s_hi * mpf(2) ** (-j) for j in range(48, 0, -1)) if p > s_lo] + [s_hi]
    return mp.re(quad(f, pts))


def main():
    out = []
    for name, description, scene in CASES:
        text = to_toml(scene)
        model = Model(tomllib.loads(text))
        outcome, z_end, T, param = solve(model)
        mass = lambda z: model.rb * model.As * z
        entry = {"name": name, "description": description, "scene": text, "outcome": outcome,
                 "initial_mass": float(mass(model.z0)), "residual_mass": float(mass(z_end)), "samples": []}
        if param is None:
            entry["discharge_time"] = 0.0
        else:
            kind, _ = param
            origin = z_end if kind == "sqrt" else mpf(0)
            entry["discharge_time"] = float(time_from(model, kind, origin, z_end))
            for f in SAMPLE_FRACTIONS:
                z = z_end + mpf(f) * (model.z0 - z_end)
                entry["samples"].append({"time": float(time_from(model, kind, origin, z)), "mass": float(mass(z))})
        print(name, outcome, entry["discharge_time"], entry["residual_mass"], flush=True)
        out.append(entry)
    doc = {
        "generator": "tools/reference/hard_cases.py: mpmath %s, %d digits (+%d guard), tanh-sinh quadrature"
        % (mp.__module__ and __import__("mpmath").__version__, mp.dps, GUARD),
        "cases": out,
    }
    path = Path(__file__).resolve().parents[2] / "tests" / "data" / "hard_cases.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
