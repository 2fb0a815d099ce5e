"""High-precision references for the inertial balance (docs/model.md §7), independent of the Rust code.

The balance (a M + m_w) dQ/dt = c Q^2 + g C^2 (beta - Q^2/K^2) (C = rho_b A_s) is, while Q > 0, a
linear first-order equation for Y = Q^2 in the mass: dY/dM = (2/(lambda m))((1 - c lambda) Y - K^2 beta)
with lambda = K^2/(g C^2), m = a M + m_w and Y(M0) = 0. Its solution, by the integrating factor
m^{1/theta} (theta = lambda a/(2 (1 - c lambda))), written in r = ln(m'/m)/theta, is

    Y(M) = K^2/(1 - c lambda) * int_0^{R} beta(M + (m/a)(e^{theta r} - 1)) e^{-r} dr,
    R = ln((a M0 + m_w)/m)/theta,

a Laplace-type integral evaluated here by tanh-sinh quadrature with the textbook head of
hard_cases.py (not the slow-manifold series the Rust code sums). Then
t(M) = int_M^{M0} dM'/sqrt(Y), the start-up time solves Y = 0.99^2 K^2 beta, and the peak solves
dQ/dt = 0, i.e. (1 - c lambda) Y = K^2 beta (or is Q at the base if Q still rises there).
mpmath at 30 digits. Writes crates/references/data/inertial.json:
    python3 tools/reference/inertial.py
"""
import json
import tomllib
from pathlib import Path

from mpmath import exp, expm1, findroot, log1p, mp, mpf, quad, sqrt

import hard_cases as hc

mp.dps = 30
hc.GUARD = 15
NODES = 48
LAGUERRE = list(zip(*mp.gauss_quadrature(NODES, "laguerre")))
LEGENDRE = list(zip(*mp.gauss_quadrature(NODES, "legendre")))
FRACTIONS = ["0.9", "0.5", "0.1", "1e-3"]

BASE = {
    "silo": {"diameter": 0.03, "fill_height": 0.3},
    "material": {"grain_diameter": 0.001, "bulk_density": 1475.0, "particle_density": 2500.0, "gravity": 9.81},
    "orifice": {"type": "circle", "diameter": 0.006, "k": 1.72, "density_ratio": 0.5},
    "pressure": {"type": "walters", "tan_delta": 0.204, "wall_friction": 0.5},
    "dissipation": {"type": "quasi_static", "mu": 0.2, "alpha": 2.5},
    "balance": {"inertia": True},
}


def case(name, description, **tables):
    scene = json.loads(json.dumps(BASE))
    for table, fields in tables.items():
        scene.setdefault(table, {}).update(fields)
    return name, description, scene


NARROW = {"diameter": 0.012, "fill_height": 0.1}
CASES = [
    case("default", "the paper's silo with inertia (plug flow)"),
    case("narrow", "D_s = 2 D_o: A_o/A_s = 0.13, inertia shows", silo=NARROW),
    case("narrow_centre_of_mass", "the narrow silo with the paper's Eq. (B2) kinetic energy",
         silo=NARROW, balance={"inertia": True, "kinetic_energy": "centre_of_mass"}),
    case("narrow_overweight", "the narrow silo under a 20 g overweight", silo=NARROW,
         load={"type": "overweight", "mass": 0.02}),
    case("applied_pressure", "the paper's silo under 500 Pa", load={"type": "pressure", "pressure": 500.0}),
]


def to_toml(scene):
    lines = []
    for table, fields in scene.items():
        lines.append(f"[{table}]")
        for key, value in fields.items():
            if isinstance(value, bool):
                lines.append(f"{key} = {'true' if value else 'false'}")
            elif isinstance(value, str):
                lines.append(f'{key} = "{value}"')
            else:
                lines.append(f"{key} = {value!r}")
        lines.append("")
    return "\n".join(lines)


class Inertial:
    def __init__(self, scene):
        self.m = hc.Model(scene)
        balance = scene.get("balance", {})
        centre = balance.get("kinetic_energy") == "centre_of_mass"
        self.a, self.c = (mpf(1) / 4, mpf(1) / 8) if centre else (mpf(1), mpf(1) / 2)
        load = scene.get("load")
        self.mw = mpf(float(load["mass"])) if load and load["type"] == "overweight" else mpf(0)
        self.C = self.m.rb * self.m.As
        self.lam = self.m.K**2 / (self.m.g * self.C**2)
        self.theta = self.lam * self.a / (2 * (1 - self.c * self.lam))
        self.M0 = self.C * self.m.z0

    def beta_mass(self, M):
        return self.m.beta(M / self.C)

    def laplace(self, f, R):
        """int_0^R f(r) e^{-r} dr: Gauss-Laguerre where e^{-R} is below the working precision,
        Gauss-Legendre on pieces of [0, R] otherwise."""
        if R >= 80:
            return mp.fsum(w * f(x) for x, w in LAGUERRE)
        cuts = [mpf(0)] + [mpf(c) for c in (0.5, 2, 8, 24) if c < R] + [R]
        total = mpf(0)
        for lo, hi in zip(cuts, cuts[1:]):
            half, mid = (hi - lo) / 2, (hi + lo) / 2
            total += half * mp.fsum(w * f(mid + half * x) * exp(-(mid + half * x)) for x, w in LEGENDRE)
        return total

    def Y(self, M, depth=None):
        """Q^2 at mass M (kg^2/s^2), from the Laplace-type integral; `depth` = M0 - M when M is
        too close to M0 to be told from it."""
        a, th = self.a, self.theta
        m0 = a * self.M0 + self.mw
        if depth is None:
            depth = self.M0 - M
        mm = m0 - a * depth
        R = -log1p(-a * depth / m0) / th
        f = lambda r: self.beta_mass(M + (mm / a) * expm1(th * r))
        return self.m.K**2 / (1 - self.c * self.lam) * self.laplace(f, R)

    def time_between(self, lo, hi):
        """t(lo) - t(hi) for masses lo < hi (s): sqrt substitutions at both ends."""
        M0 = self.M0
        total = mpf(0)
        split = M0 / 2
        if hi > split:
            # M = M0 - s^2 near the top (Y ~ M0 - M as the flow starts from rest).
            s_lo, s_hi = sqrt(M0 - hi), sqrt(M0 - max(lo, split))
            width = sqrt(self.theta * M0)
            pts = sorted({s_lo, s_hi} | {p for p in (width * mpf(2) ** j for j in range(-4, 12)) if s_lo < p < s_hi})
            total += quad(lambda s: 2 * s / sqrt(self.Y(M0 - s**2, s**2)), pts)
        if lo < split:
            # M = u^2 near the base (Y ~ M without a load).
            u_lo, u_hi = sqrt(lo), sqrt(min(hi, split))
            pts = sorted({u_lo, u_hi} | {p for p in (u_hi * mpf(2) ** (-j) for j in range(1, 30)) if u_lo < p < u_hi})
            total += quad(lambda u: 2 * u / sqrt(self.Y(u**2)), pts)
        return total


def first_root(f, lo, hi, n=48):
    """The root of f nearest hi, scanning down from hi on a geometric grid towards lo."""
    xs = [hi - (hi - lo) * mpf(2) ** (-(n - k)) for k in range(n + 1)]
    xs = sorted(set(xs), reverse=True)
    prev, fprev = xs[0], f(xs[0])
    for x in xs[1:]:
        fx = f(x)
        if (fprev < 0) != (fx < 0):
            return findroot(f, (x, prev), solver="anderson")
        prev, fprev = x, fx
    return None


def main():
    out = []
    for name, description, scene in CASES:
        text = to_toml(scene)
        model = Inertial(tomllib.loads(text))
        M0 = model.M0
        T = model.time_between(mpf(0), M0)
        entry = {"name": name, "description": description, "scene": text, "discharge_time": float(T), "samples": []}
        for frac in FRACTIONS:
            M = mpf(frac) * M0
            entry["samples"].append({"time": float(model.time_between(M, M0)), "mass": float(M)})
        K2 = model.m.K**2
        start = lambda M: model.Y(M) - mpf("0.9801") * K2 * model.beta_mass(M)
        Ms = first_root(start, M0 / 2, M0)
        entry["startup_time"] = float(model.time_between(Ms, M0))
        slope = lambda M: (1 - model.c * model.lam) * model.Y(M) - K2 * model.beta_mass(M)
        grid = [M0 * mpf(k) / 64 for k in range(63, 0, -1)] + [M0 * mpf(2) ** (-j) for j in range(7, 30)]
        peak, prev, fprev = mpf(0), M0 * (1 - mpf(2) ** -20), slope(M0 * (1 - mpf(2) ** -20))
        for M in grid:
            fM = slope(M)
            if fprev < 0 <= fM:
                root = findroot(slope, (M, prev), solver="anderson")
                peak = max(peak, sqrt(model.Y(root)))
            prev, fprev = M, fM
        if fprev < 0:
            peak = max(peak, sqrt(model.Y(mpf(0))))
        entry["peak_flow_rate"] = float(peak)
        print(name, entry["discharge_time"], entry["startup_time"], entry["peak_flow_rate"], flush=True)
        out.append(entry)
    doc = {"generator": "tools/reference/inertial.py: mpmath %s, %d digits, Laplace-type integral of Y = Q^2"
           % (__import__("mpmath").__version__, mp.dps), "cases": out}
    path = Path(__file__).resolve().parents[2] / "crates" / "references" / "data" / "inertial.json"
    path.write_text(json.dumps(doc, indent=1) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
