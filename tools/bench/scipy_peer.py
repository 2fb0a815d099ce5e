"""The SciPy peer of `siloflow sweep`: the discharge time of each scene of an orifice sweep,
as a researcher would script it (NumPy for Eq. 8, scipy.integrate.solve_ivp for dM/dt = -Q(M)).

Independent of the Rust code: the paper's textbook formulas (Eqs. 8, 10-15; Walters' B by
Eq. 12, Jenike's rule Eq. 13) for the default scene (docs/model.md §1-§5), integrated with
RK45 at rtol 1e-10 until M reaches 0 (located by the solver's event on its dense output),
as siloflow's `discharge_time` of an emptying silo does.

Run: python3 tools/bench/scipy_peer.py START STOP COUNT
Prints a CSV (orifice.diameter [m], discharge_time [s]) on stdout and, on stderr, the
wall time per scene (s).
"""
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

# The default scene (the paper's silo), SI units.
DS, Z0, D, RHO_B, G = 0.030, 0.30, 0.001, 1475.0, 9.81
K_BEV, RATIO, TAN_DELTA, MU_W, MU, ALPHA = 1.72, 0.5, 0.204, 0.5, 0.2, 2.5


def walters(tan_delta, wall_friction):
    """B, K_w and tan(phi) of Walters' stresses at the wall (Eqs. 12-13)."""
    s = tan_delta / math.sqrt(1 + tan_delta**2)
    tan_phi = min(wall_friction, s)
    c = (tan_phi / tan_delta) ** 2
    y = 2 / (3 * c) * (1 - (1 - c) ** 1.5) if c > 0 else 1.0
    den = (1 + s**2) - 2 * y * s
    cos2 = 1 / (1 + tan_delta**2)
    return tan_phi * cos2 / den, cos2 / den


def discharge_time(orifice_diameter):
    b, kw = walters(TAN_DELTA, MU_W)
    h = orifice_diameter - K_BEV * D
    a_o = math.pi * h**2 / 4
    a_s = math.pi * DS**2 / 4
    r_s = DS / 2
    a_2 = 2 * math.pi * r_s * (r_s - h / 2)
    column = RHO_B * a_s
    k = math.sqrt(2 * G) * RATIO * RHO_B * a_o

    def flow_rate(mass):
        z = max(mass / column, 0.0)
        x = 4 * b * z / DS
        szz = G * RHO_B * DS / (4 * b) * -math.expm1(-x)
        srr = kw * G * RHO_B * DS / (4 * b) * (1 + math.expm1(-x) / x) if x > 0 else 0.0
        fd = MU * (srr * math.pi * DS * z + ALPHA * szz * a_2)
        beta = z - fd / (G * RHO_B * a_s)
        return k * math.sqrt(max(beta, 0.0))

    m0 = column * Z0
    end = lambda t, m: m[0]
    end.terminal = True
    sol = solve_ivp(lambda t, m: [-flow_rate(m[0])], (0.0, 1e6), [m0], method="RK45",
                    rtol=1e-10, atol=1e-12 * m0, events=end)
    return sol.t_events[0][0]


def main():
    start, stop, count = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
    diameters = np.linspace(start, stop, count)
    began = time.perf_counter()
    times = [discharge_time(d) for d in diameters]
    elapsed = time.perf_counter() - began
    print("orifice.diameter,discharge_time")
    for d, t in zip(diameters, times):
        print(f"{float(d)!r},{float(t)!r}")
    print(f"{elapsed / count:.6e}", file=sys.stderr)


if __name__ == "__main__":
    main()
