"""Gauss-Kronrod (15, 31) nodes and weights on [-1, 1] to 40 digits, from their definition.

The 15 Gauss nodes are the roots of the Legendre polynomial P_15. The 16 Kronrod nodes are the
roots of the Stieltjes polynomial E_16, the monic polynomial of degree 16 orthogonal to every
polynomial of degree <= 15 under the sign-changing weight P_15(x) on [-1, 1]. The weights of
the 31-point rule make it exact for x^k, k <= 46 (3n + 1 = 46 for n = 15); the Gauss weights
make the 15-point rule exact for k <= 29. Both are solved as linear systems at 60 digits.

    python3 tools/reference/gauss_kronrod.py   # prints the Rust constants of the positive half
"""

import mpmath as mp

mp.mp.dps = 60
N = 15


def legendre_roots(n):
    return sorted(mp.polyroots(mp.taylor(lambda x: mp.legendre(n, x), 0, n)[::-1], maxsteps=200, extraprec=200))


def integral_of_monomial(k):
    return mp.mpf(2) / (k + 1) if k % 2 == 0 else mp.mpf(0)


def stieltjes_roots(n):
    # E(x) = x^{n+1} + sum_{k<=n} c_k x^k with int E(x) P_n(x) x^j dx = 0 for j = 0..n.
    def moment(k):  # int x^k P_n(x) dx on [-1, 1]
        return mp.quad(lambda x: x**k * mp.legendre(n, x), [-1, 1])

    moments = [moment(k) for k in range(2 * n + 2)]
    matrix = mp.matrix(n + 1, n + 1)
    rhs = mp.matrix(n + 1, 1)
    for j in range(n + 1):
        for k in range(n + 1):
            matrix[j, k] = moments[j + k]
        rhs[j] = -moments[j + n + 1]
    c = mp.lu_solve(matrix, rhs)
    coefficients = [mp.mpf(1)] + [c[k] for k in range(n, -1, -1)]  # highest degree first
    return sorted(mp.polyroots(coefficients, maxsteps=400, extraprec=400))


def weights(nodes, degree):
    size = len(nodes)
    matrix = mp.matrix(size, size)
    rhs = mp.matrix(size, 1)
    for k in range(size):
        for i, x in enumerate(nodes):
            matrix[k, i] = x**k
        rhs[k] = integral_of_monomial(k)
    w = mp.lu_solve(matrix, rhs)
    result = [w[i] for i in range(size)]
    for k in range(size, degree + 1):
        error = mp.fsum(wi * x**k for wi, x in zip(result, nodes)) - integral_of_monomial(k)
        assert abs(error) < mp.mpf(10) ** -40, (k, error)
    return result


def main():
    gauss = legendre_roots(N)
    kronrod_only = stieltjes_roots(N)
    nodes = sorted(gauss + kronrod_only)
    kronrod_weights = weights(nodes, 3 * N + 1)
    gauss_weights = weights(gauss, 2 * N - 1)
    half = [(x, w) for x, w in zip(nodes, kronrod_weights) if x >= -mp.mpf(10) ** -50]
    half.sort(key=lambda p: -p[0])
    print("// Kronrod nodes (positive half, descending, then 0) and weights")
    for x, w in half:
        x = 0 if abs(x) < mp.mpf(10) ** -50 else x
        print(f"    ({mp.nstr(x, 20, min_fixed=-1, max_fixed=1)}, {mp.nstr(w, 20)}),")
    print("// Gauss weights of the positive Gauss nodes, descending (then 0 if N is odd)")
    pairs = sorted([(x, w) for x, w in zip(gauss, gauss_weights) if x >= -mp.mpf(10) ** -50], key=lambda p: -p[0])
    for x, w in pairs:
        print(f"    ({mp.nstr(x, 20)}, {mp.nstr(w, 20)}),")


if __name__ == "__main__":
    main()
