"""An inertial discharge under an overweight 3e12 times the grains' mass in a 1 m x 1 mm box
with a slot and no dissipation (docs/model.md §7): the head is affine (beta'' = 0), its
load head 1.1e15 m. Found by the random scene generator of tests/valid_scenes.rs (with a heap
of slope 9.5e-9, left out here): the closed form of Y took its difference from the top directly,
0 times an overflowing exponential having failed its expansion, and lost 3e-7 of Y; the test is
tests/inertia.rs (`an_affine_head_under_a_heavy_overweight_keeps_its_digits`). The same
Laplace-type integral as inertial.py, at 30 digits:
    python3 tools/reference/heavy_overweight_box.py
"""
import tomllib

from mpmath import mp, mpf

import inertial

SCENE = """
[silo]
type = "rectangular"
width = 1.0054614341993082e0
depth = 1.0054614341993083e-3
initial_mass = 2.8921653793316238e-3

[material]
grain_diameter = 8.120658584651097e-9
bulk_density = 7.866919032140634e-3
particle_density = 7.866919032140634e-3
gravity = 2.0723580284855086e-4

[orifice]
type = "slot"
width = 3.1661726414634474e-2
k = 1.72e0
density_ratio = 9.646958755957832e-1

[pressure]
type = "walker"
tan_delta = 3.5641622532422457e-1
wall_friction = 2.4204299342352398e-1

[dissipation]
type = "none"

[load]
type = "overweight"
mass = 8.660114535089165e9

[balance]
inertia = true
kinetic_energy = "plug_flow"
"""


def main():
    mp.dps = 30
    model = inertial.Inertial(tomllib.loads(SCENE))
    print("discharge_time", model.time_between(mpf(0), model.M0))


if __name__ == "__main__":
    main()
