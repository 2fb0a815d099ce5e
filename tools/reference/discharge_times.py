"""High-precision reference discharge times (mpmath, 50 digits) for siloflow's tests.

Independent of the Rust code: it uses the paper's textbook formulas (Eqs. 8, 10-15 with Eq. 12
for Walters' B and Eq. 13 for Jenike's rule), finds the end point with mpmath.findroot, and
integrates t = int dM/Q(M) with tanh-sinh quadrature after the substitution z = z_end + s^2.
Prints, per scene, the end height (m) and the discharge time (s).
Run: python3 tools/reference/discharge_times.py
"""
from mpmath import mp, mpf, sqrt, pi, exp, quad, findroot, log

mp.dps = 50


def walters(tan_delta, wall_friction):
    s = tan_delta / sqrt(1 + tan_delta**2)
    tan_phi = wall_friction if s >= wall_friction else s
    c = (tan_phi / tan_delta) ** 2
    with mp.extradps(200):
        y = 2 / (3 * c) * (1 - (1 - c) ** mpf(1.5)) if c > 0 else mpf(1)
    den = (1 + s**2) - 2 * y * s
    cos2 = 1 / (1 + tan_delta**2)
    return tan_phi * cos2 / den, cos2 / den, tan_phi


def scene(**kw):
    p = dict(Ds="0.030", z0="0.30", d="0.001", rho_b="1475", g="9.81", Do="0.006", k="1.72",
             r="0.5", tan_delta="0.204", mu_w="0.5", mu="0.2", alpha="2.5", shape="circle")
    p.update(kw)
    return p


def solve(p):
    shape = p["shape"]
    F = {k: mpf(v) for k, v in p.items() if k != "shape"}
    Ds, z0, d, rb, g, Do, k, r = (F[x] for x in ("Ds", "z0", "d", "rho_b", "g", "Do", "k", "r"))
    mu, al = F["mu"], F["alpha"]
    B, Kw, tphi = walters(F["tan_delta"], F["mu_w"])
    h = Do - k * d
    Ao = pi * h**2 / 4 if shape == "circle" else h**2
    As = pi * Ds**2 / 4
    Rs = Ds / 2
    A2 = 2 * pi * Rs * (Rs - h / 2)

    def beta(z):
        # Eq. (8) with Eqs. (14), (15); extra digits for the cancellation near z = 0.
        with mp.extradps(60):
            if B == 0:
                szz = g * rb * z
                srr = Kw * g * rb * z / 2
            else:
                x = 4 * B * z / Ds
                szz = g * rb * Ds / (4 * B) * (1 - exp(-x))
                srr = Kw * g * rb * Ds / (4 * B) * (1 + (exp(-x) - 1) / x)
            Fd = mu * (srr * pi * Ds * z + al * szz * A2)
            return z - Fd / (g * rb * As)

    K = sqrt(2 * g) * r * rb * Ao
    q = mu * al * A2 / As
    if beta(z0) <= 0:
        return "no_flow", z0, mpf(0)
    if q < 1:
        z_end = mpf(0)
    elif q > 1:
        # unique root in (0, z0): bisection-safe findroot
        z_end = findroot(lambda z: beta(z) / z, (z0 * mpf("1e-30"), z0), solver="anderson")
    else:
        zr = z0 * mpf("1e-9")
        T = quad(lambda u: rb * As * z0 * exp(-u) / (K * sqrt(beta(z0 * exp(-u)))), [0, log(z0 / zr)])
        return "asymptotic", zr, T
    s0 = sqrt(z0 - z_end)
    f = lambda s: 2 * s * rb * As / (K * sqrt(beta(z_end + s**2)))
    pts = [0] + [s0 * mpf(2) ** (-j) for j in range(40, 0, -1)] + [s0]
    T = quad(f, pts)
    return ("emptied" if q < 1 else "arrested"), z_end, T


SCENES = {
    "default": scene(),
    "arrest_mu0.19_alpha3.5": scene(mu="0.19", alpha="3.5"),
    "inviscid": scene(mu="0", alpha="0"),
    "square_10mm": scene(shape="square", Do="0.010"),
}

if __name__ == "__main__":
    for name, p in SCENES.items():
        outcome, z_end, T = solve(p)
        print(f"{name}: {outcome} z_end = {mp.nstr(z_end, 20)} m, T = {mp.nstr(mp.re(T), 20)} s")
