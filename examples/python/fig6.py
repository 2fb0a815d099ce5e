"""The paper's Fig. 6 from Python: Q/Q_Beverloo against M (a) and M against t (b) for the
default silo at three wall frictions, drawn with matplotlib from the siloflow package.

Run: python examples/python/fig6.py [OUT.png]   (default docs/fig6_python.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import siloflow  # noqa: E402


def main(out):
    figure, (flow, mass) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for mu in (0.1, 0.15, 0.2):
        scene = siloflow.Scene.default()
        scene["dissipation.mu"] = mu
        model = scene.model()
        solution = scene.solve()
        beverloo = solution.summary()["beverloo_flow_rate"]
        masses = np.linspace(model.initial_mass, 0.0, 300)
        flow.plot(masses, model.flow_rate(masses) / beverloo, label=f"$\\mu$ = {mu}")
        times = np.linspace(0.0, solution.discharge_time, 300)
        mass.plot(times, solution.mass_at(times), label=f"$\\mu$ = {mu}")
    flow.set(xlabel="mass in the silo M (kg)", ylabel="Q / Q$_{Beverloo}$",
             title="(a) flow rate against mass (Eq. 8)")
    mass.set(xlabel="time t (s)", ylabel="mass in the silo M (kg)",
             title="(b) discharge curve M(t)")
    for axes in (flow, mass):
        axes.grid(alpha=0.3)
        axes.legend()
    figure.savefig(out, dpi=120)
    return out


if __name__ == "__main__":
    root = pathlib.Path(__file__).resolve().parents[2]
    print(main(sys.argv[1] if len(sys.argv) > 1 else root / "docs" / "fig6_python.png"))
