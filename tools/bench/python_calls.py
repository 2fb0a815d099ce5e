"""The Python package's overhead, measured: Q(M) over 10^6 masses and the default full solve
(end point, discharge time, M(t) at 100 times) through the bindings, best of 5 (timeit). Compare
with the same run's `cargo bench -p siloflow-core -- flow_rate/default full_solve/default`.

Run (with the package installed in the active environment): python tools/bench/python_calls.py
"""
import timeit

import numpy as np

import siloflow

scene = siloflow.Scene.default()
model = scene.model()
masses = np.linspace(0.1 * model.initial_mass, model.initial_mass, 1_000_000)
best = min(timeit.repeat(lambda: model.flow_rate(masses), number=1, repeat=5))
print(f"model.flow_rate over 10^6 masses: {best * 1e3:.2f} ms ({best * 1e3:.1f} ns per mass)")
times = np.linspace(0.0, scene.solve().discharge_time, 100)
n = 5000
best = min(timeit.repeat(lambda: scene.solve().mass_at(times), number=n, repeat=5)) / n
print(f"scene.solve().mass_at(100 times): {best * 1e6:.2f} us per call")
