"""The inertial balance under an overweight 3.5e7 times the grains' mass (docs/model.md §7): the
regression scene of tests/inertia.rs (`a_dominant_overweight_falls_freely`), found by the random
scene generator of tests/valid_scenes.rs. The same Laplace-type integral as inertial.py, at 40 digits:
    python3 tools/reference/heavy_overweight.py
"""
import tomllib

from mpmath import mp, mpf

import inertial

SCENE = """
[silo]
diameter = 7.354628478101789
fill_height = 876.4999401260834
[material]
grain_diameter = 4.149997396951525e-6
bulk_density = 92.33245468114823
gravity = 1.2688713593925002e-2
[orifice]
type = "square"
side = 5.200502469465802
k = 10.051126857629756
density_ratio = 0.17760182391561874
[pressure]
type = "janssen"
tan_delta = 4.6135377156191826e5
wall_friction = 2.6849469971755814e-3
lateral_ratio = 5.437408454825898e4
[dissipation]
type = "none"
[load]
type = "overweight"
mass = 1.2117426214395622e14
[balance]
inertia = true
"""


def main():
    mp.dps = 40
    model = inertial.Inertial(tomllib.loads(SCENE))
    print("discharge_time", model.time_between(mpf(0), model.M0))
    half = model.M0 / 2
    print("half_mass", half, "at", model.time_between(half, model.M0))


if __name__ == "__main__":
    main()
