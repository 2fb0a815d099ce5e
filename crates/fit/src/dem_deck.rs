//! A LIGGGHTS input deck that simulates a scene (docs/model.md §13): settle the grains on a
//! closed base, open the orifice, and record the discharge in the `fix print` series that
//! [`crate::data::DemRun`] reads, so that `siloflow validate SCENE --dem OUTPUT` compares the
//! model with the DEM run.
//!
//! The deck takes from the scene the silo diameter, the fill (as a grain count: the initial mass
//! over the grain mass pi d^3 rho_p/6), the orifice (a circle or a square, centred), the grain
//! diameter and density, and gravity. The contact law is that of the project's own runs (Hertz
//! with viscous damping and Coulomb friction with tangential history, the paper's Appendix A),
//! with the DEM-only parameters as [`DemOptions`]. The time step is a fraction of the Rayleigh
//! time `pi r sqrt(rho_p/G)/(0.1631 nu + 0.8766)`, G = E/(2 (1 + nu)).

use std::f64::consts::PI;
use std::fmt::Write as _;

use siloflow_check::{self as check, FieldError};
use siloflow_core::geometry::Section;
use siloflow_core::{Model, Scene};

/// The DEM-only parameters of a deck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemOptions {
    /// Coulomb friction of grain-grain and grain-wall contacts (the DEM's particle friction).
    pub friction: f64,
    /// Young's modulus (Pa): 5 MPa, softer than glass, for a larger time step (the project's runs).
    pub young_modulus: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Normal coefficient of restitution.
    pub restitution: f64,
    /// The time step as a fraction of the Rayleigh time.
    pub rayleigh_fraction: f64,
    /// MPI ranks the domain is split into along x (`processors N 1 1`).
    pub ranks: u32,
}

impl Default for DemOptions {
    /// The project's own runs: friction 0.5, E = 5 MPa, nu = 0.25, e = 0.95, a fifth of the
    /// Rayleigh time, 2 ranks.
    fn default() -> Self {
        Self {
            friction: 0.5,
            young_modulus: 5e6,
            poisson_ratio: 0.25,
            restitution: 0.95,
            rayleigh_fraction: 0.2,
            ranks: 2,
        }
    }
}

/// The most grains a deck may ask for: beyond, a run takes days on a workstation.
pub const MAX_GRAINS: f64 = 2e6;

/// The fewest: below, there is no column to discharge.
pub const MIN_GRAINS: f64 = 50.0;

/// The shape of the scene's orifice, for the base mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hole {
    /// A circle of this diameter (m).
    Circle(f64),
    /// A square of this side (m), its sides along x and y.
    Square(f64),
}

/// A written deck: its files (name, text) and what they set up.
#[derive(Debug, Clone, PartialEq)]
pub struct DemDeck {
    /// `settle.in`, `discharge.in`, `closed_base.stl`, `open_base.stl`, `README.txt`.
    pub files: Vec<(String, String)>,
    /// Grains poured.
    pub grains: u64,
    /// The time step (s).
    pub time_step: f64,
    /// The discharge series the deck writes (a file name in the deck's directory).
    pub output: String,
    /// The orifice.
    pub hole: Hole,
}

/// Segments of a circular hole's polygon: a multiple of 8, so that the square plate's corners
/// are vertices.
pub const HOLE_SEGMENTS: usize = 96;

/// The deck for `scene` with the DEM parameters `options`.
pub fn dem_deck(scene: &Scene, options: &DemOptions) -> Result<DemDeck, FieldError> {
    check_options(options)?;
    let model = scene.resolve()?;
    let Section::Circle {
        diameter: silo_diameter,
    } = model.section
    else {
        return Err(FieldError::not_allowed(
            "silo.type",
            "\"rectangular\"",
            "\"cylinder\": the deck builds a cylindrical silo only",
        ));
    };
    let Grains {
        density: rho_p,
        count,
    } = grains(scene, &model)?;
    let d = model.grain_diameter;
    let hole = hole_of(scene)?;
    let hole_size = match hole {
        Hole::Circle(size) | Hole::Square(size) => size,
    };
    if hole_size <= d {
        return Err(FieldError::new(
            "orifice",
            hole_size,
            &format!("> material.grain_diameter = {d} (m): a grain must fit through it"),
        ));
    }
    let time_step =
        two_figures_down(options.rayleigh_fraction * rayleigh_time(d / 2.0, rho_p, options));
    let output = output_name(options.friction, hole);
    let geometry = Geometry::new(
        silo_diameter,
        d,
        model.initial_mass() / rho_p,
        model.gravity,
    );
    let drain_estimate = model.initial_mass() / model.flow_rate(model.initial_mass()).max(1e-300);
    let files = vec![
        (
            "settle.in".to_owned(),
            settle_deck(&geometry, options, rho_p, time_step, count, model.gravity),
        ),
        (
            "discharge.in".to_owned(),
            discharge_deck(
                &geometry,
                options,
                time_step,
                model.gravity,
                &output,
                drain_estimate,
            ),
        ),
        (
            "closed_base.stl".to_owned(),
            plate_stl("closed_base", geometry.plate, None),
        ),
        (
            "open_base.stl".to_owned(),
            plate_stl("open_base", geometry.plate, Some(hole)),
        ),
        (
            "README.txt".to_owned(),
            readme(&output, count as u64, time_step, options, hole),
        ),
    ];
    Ok(DemDeck {
        files,
        grains: count as u64,
        time_step,
        output,
        hole,
    })
}

/// The grains a deck pours: their material density and how many make the scene's fill.
struct Grains {
    density: f64,
    count: f64,
}

/// The grains of `scene` (resolved as `model`), or the field that keeps it from a deck: a load,
/// no particle density, or a fill outside [`MIN_GRAINS`, `MAX_GRAINS`].
fn grains(scene: &Scene, model: &Model) -> Result<Grains, FieldError> {
    if scene.load.is_some() {
        return Err(FieldError::not_allowed(
            "load",
            "given",
            "no load: the deck does not set up an overweight or an applied pressure",
        ));
    }
    let density = model.particle_density.ok_or_else(|| {
        FieldError::missing(
            "material.particle_density",
            "given (kg/m^3): the DEM grains' material density",
        )
    })?;
    let d = model.grain_diameter;
    let count = (model.initial_mass() / (PI * d * d * d / 6.0 * density)).round();
    if !(MIN_GRAINS..=MAX_GRAINS).contains(&count) {
        return Err(FieldError::new(
            "silo.fill_height",
            model.initial_height,
            &format!(
                "a fill of {} to {} grains of this size (the scene holds {} grains)",
                MIN_GRAINS,
                MAX_GRAINS,
                check::number(count)
            ),
        ));
    }
    Ok(Grains { density, count })
}

/// The mass-flow file the discharge deck writes, named as the shipped runs are
/// (`liggghts_mu0.5_Do6mm.txt`; `So` for a square orifice's side).
fn output_name(friction: f64, hole: Hole) -> String {
    let mu = check::number(friction);
    match hole {
        Hole::Circle(size) => format!("liggghts_mu{mu}_Do{}mm.txt", check::number(size * 1e3)),
        Hole::Square(size) => format!("liggghts_mu{mu}_So{}mm.txt", check::number(size * 1e3)),
    }
}

fn check_options(options: &DemOptions) -> Result<(), FieldError> {
    check::in_range("friction", options.friction, 0.0, 10.0, "")?;
    check::in_range("young_modulus", options.young_modulus, 1e4, 1e12, "Pa")?;
    check::in_range("poisson_ratio", options.poisson_ratio, 0.0, 0.49, "")?;
    check::in_range("restitution", options.restitution, 0.01, 1.0, "")?;
    check::in_range(
        "rayleigh_fraction",
        options.rayleigh_fraction,
        0.01,
        0.5,
        "",
    )?;
    if !(1..=1024).contains(&options.ranks) {
        return Err(FieldError::new(
            "ranks",
            f64::from(options.ranks),
            "an integer in [1, 1024]",
        ));
    }
    Ok(())
}

/// The Rayleigh time of a grain of radius `radius` (m) and density `density` (kg/m^3) (s):
/// `pi r sqrt(rho_p/G)/(0.1631 nu + 0.8766)`, G = E/(2 (1 + nu)) (docs/model.md §14).
pub fn rayleigh_time(radius: f64, density: f64, options: &DemOptions) -> f64 {
    let nu = options.poisson_ratio;
    let shear_modulus = options.young_modulus / (2.0 * (1.0 + nu));
    PI * radius * (density / shear_modulus).sqrt() / (0.1631 * nu + 0.8766)
}

/// `x` > 0 rounded down to two significant figures (a time step a reader can check).
fn two_figures_down(x: f64) -> f64 {
    let unit = 10f64.powi(x.log10().floor() as i32 - 1);
    ((x / unit).floor() * unit).min(x)
}

/// The scene's orifice as a hole in the base.
fn hole_of(scene: &Scene) -> Result<Hole, FieldError> {
    let value = |field: &str| scene.field_value(field).ok().flatten();
    match (value("orifice.diameter"), value("orifice.side")) {
        (Some(diameter), _) => Ok(Hole::Circle(diameter)),
        (None, Some(side)) => Ok(Hole::Square(side)),
        (None, None) => Err(FieldError::not_allowed(
            "orifice.type",
            "this shape",
            "\"circle\" or \"square\": the deck's base mesh knows these",
        )),
    }
}

/// The boxes and regions of the deck (m).
struct Geometry {
    /// The silo's radius.
    radius: f64,
    /// The grain's radius.
    grain_radius: f64,
    /// Half the side of the square base plates, beyond the wall.
    plate: f64,
    /// The pouring region: from `pour_bottom` to `pour_top`, radius `pour_radius`.
    pour_bottom: f64,
    pour_top: f64,
    pour_radius: f64,
    /// The domain's top and bottom (grains below the bottom have left).
    top: f64,
    bottom: f64,
    /// The time to pour and settle (s).
    settle_time: f64,
}

/// The solid fraction grains are poured at.
const POUR_FRACTION: f64 = 0.25;

impl Geometry {
    /// For a silo of diameter `silo` holding grains of diameter `d` whose solid volume is
    /// `solid` (m^3), under `gravity` (m/s^2).
    fn new(silo: f64, d: f64, solid: f64, gravity: f64) -> Self {
        let radius = silo / 2.0;
        let pour_radius = radius - 0.6 * d;
        let pour_bottom = 2.0 * d;
        let pour_top = pour_bottom + solid / (POUR_FRACTION * PI * pour_radius * pour_radius);
        let fall = (2.0 * pour_top / gravity).sqrt();
        Self {
            radius,
            grain_radius: d / 2.0,
            plate: radius + d,
            pour_bottom,
            pour_top,
            pour_radius,
            top: pour_top + 5.0 * d,
            bottom: -20.0 * d,
            settle_time: (3.0 * fall + 0.3).max(0.5),
        }
    }
}

/// The first lines of both decks: the atom style, boundaries, units and the ranks.
fn box_settings(options: &DemOptions) -> String {
    format!(
        "atom_style      granular\natom_modify     map array\nboundary        f f f\n\
         newton          off\ncommunicate     single vel yes\nunits           si\n\
         processors      {} 1 1\n",
        options.ranks
    )
}

/// The lines both decks share after the box: materials, contacts, gravity and the silo's wall
/// of radius `radius` (m).
fn contacts(options: &DemOptions, time_step: f64, gravity: f64, radius: f64) -> String {
    let n = check::number;
    format!(
        "fix m1 all property/global youngsModulus peratomtype {}\n\
         fix m2 all property/global poissonsRatio peratomtype {}\n\
         fix m3 all property/global coefficientRestitution peratomtypepair 1 {}\n\
         fix m4 all property/global coefficientFriction peratomtypepair 1 {}\n\
         pair_style      gran model hertz tangential history\npair_coeff      * *\n\
         timestep        {}\nfix             gravi all gravity {} vector 0.0 0.0 -1.0\n\
         fix             cyl all wall/gran model hertz tangential history primitive type 1 \
         zcylinder {} 0. 0.\n",
        n(options.young_modulus),
        n(options.poisson_ratio),
        n(options.restitution),
        n(options.friction),
        n(time_step),
        n(gravity),
        n(radius)
    )
}

fn settle_deck(
    g: &Geometry,
    options: &DemOptions,
    density: f64,
    time_step: f64,
    count: f64,
    gravity: f64,
) -> String {
    let n = check::number;
    let mut out = String::from(
        "# Written by siloflow dem-deck: pour the grains into the silo on a closed base and let\n\
         # them settle. Run: mpirun -np RANKS liggghts -in settle.in\n",
    );
    out.push_str(&box_settings(options));
    let half = g.plate;
    let _ = writeln!(
        out,
        "region          domain block {} {} {} {} {} {} units box\ncreate_box      1 domain\n\
         neighbor        {} bin\nneigh_modify    delay 0",
        n(-half),
        n(half),
        n(-half),
        n(half),
        n(g.bottom),
        n(g.top),
        n(0.4 * g.grain_radius)
    );
    out.push_str(&contacts(options, time_step, gravity, g.radius));
    let steps = (g.settle_time / time_step).ceil();
    let _ = writeln!(
        out,
        "fix             closed all mesh/surface/stress file closed_base.stl type 1\n\
         fix             floor all wall/gran model hertz tangential history mesh n_meshes 1 meshes closed\n\
         fix             pts all particletemplate/sphere 15485863 atom_type 1 density constant {} radius constant {}\n\
         fix             pdd all particledistribution/discrete 32452843 1 pts 1.0\n\
         region          pour cylinder z 0. 0. {} {} {} units box\n\
         fix             ins all insert/pack seed 32452867 distributiontemplate pdd maxattempt 200 insert_every once overlapcheck yes all_in yes vel constant 0. 0. -0.5 particles_in_region {} region pour\n\
         fix             integr all nve/sphere\n\
         thermo_style    custom step atoms ke\nthermo          5000\nthermo_modify   lost ignore norm no\n\
         run             1\nunfix           ins\nrun             {}\nwrite_restart   settled.restart",
        n(density),
        n(g.grain_radius),
        n(g.pour_radius),
        n(g.pour_bottom),
        n(g.pour_top),
        count as u64,
        steps as u64
    );
    out
}

fn discharge_deck(
    g: &Geometry,
    options: &DemOptions,
    time_step: f64,
    gravity: f64,
    output: &str,
    drain_estimate: f64,
) -> String {
    let n = check::number;
    let mut out = String::from(
        "# Written by siloflow dem-deck: open the orifice of the settled silo and record the\n\
         # discharge. Run after settle.in: mpirun -np RANKS liggghts -in discharge.in\n",
    );
    out.push_str(&box_settings(options));
    let _ = writeln!(
        out,
        "read_restart    settled.restart\nneighbor        {} bin\nneigh_modify    delay 0",
        n(0.4 * g.grain_radius)
    );
    out.push_str(&contacts(options, time_step, gravity, g.radius));
    // The open base's fix takes another ID than the closed one's: a restart brings back the
    // mesh of a fix of the same ID, which would close the orifice again.
    // Report every 5 ms; loops of 0.1 s until the silo holds no grain, the count has not changed
    // over 0.5 s (the heap has settled), or 20 times the model's drain time has passed.
    let print_every = (0.005 / time_step).round().max(1.0) as u64;
    let loop_steps = (0.1 / time_step).round().max(1.0) as u64;
    let loops = ((20.0 * drain_estimate).max(2.0) / 0.1)
        .ceil()
        .min(100_000.0) as u64;
    let _ = writeln!(
        out,
        "fix             base all mesh/surface/stress file open_base.stl type 1\n\
         fix             floor all wall/gran model hertz tangential history mesh n_meshes 1 meshes base\n\
         fix             integr all nve/sphere\n\
         region          above cylinder z 0. 0. {} 0.0 {} units box\n\
         compute         keat all ke/atom\ncompute         rkeat all erotate/sphere/atom\n\
         variable        peat atom mass*{}*z\n\
         compute         kein all reduce/region above sum c_keat c_rkeat v_peat\n\
         variable        t equal step*dt\nvariable        nin equal count(all,above)\n\
         variable        fzb equal f_base[3]\n\
         fix             rec all print {print_every} \"${{t}} ${{nin}} ${{fzb}} $(c_kein[1]) $(c_kein[2]) $(c_kein[3])\" file {output} screen no title \"# t[s] grains_inside base_force_z[N] ke_trans_inside[J] ke_rot_inside[J] pe_grav_inside[J]\"\n\
         thermo_style    custom step atoms v_nin v_fzb\nthermo          {loop_steps}\nthermo_modify   lost ignore norm no\n\
         variable        last5 equal ${{nin}}\n\
         variable        i loop {loops}\nlabel           loop\nrun             {loop_steps}\n\
         if              \"${{nin}} < 1\" then \"jump SELF done\"\n\
         if              \"$(v_i%5) == 0 && ${{nin}} == ${{last5}}\" then \"jump SELF done\"\n\
         if              \"$(v_i%5) == 0\" then \"variable last5 delete\" \"variable last5 equal ${{nin}}\"\n\
         next            i\njump            SELF loop\nlabel           done",
        n(g.radius + 1.2 * g.grain_radius),
        n(g.top),
        n(gravity),
    );
    out
}

/// An ASCII STL of the square plate of half-side `half` (m) at z = 0, with `hole` cut out of
/// its centre: triangles between the hole's polygon and the plate's edge, along rays from the
/// centre (the plate's corners are rays of the polygon).
pub fn plate_stl(name: &str, half: f64, hole: Option<Hole>) -> String {
    let mut triangles: Vec<[(f64, f64); 3]> = Vec::new();
    match hole {
        None => {
            triangles.push([(-half, -half), (half, -half), (half, half)]);
            triangles.push([(-half, -half), (half, half), (-half, half)]);
        }
        Some(hole) => {
            let edge = |angle: f64| {
                let (s, c) = angle.sin_cos();
                let scale = half / c.abs().max(s.abs());
                (scale * c, scale * s)
            };
            let inner = |angle: f64| match hole {
                Hole::Circle(diameter) => {
                    let (s, c) = angle.sin_cos();
                    (diameter / 2.0 * c, diameter / 2.0 * s)
                }
                Hole::Square(side) => {
                    let (s, c) = angle.sin_cos();
                    let scale = side / 2.0 / c.abs().max(s.abs());
                    (scale * c, scale * s)
                }
            };
            let segments = match hole {
                Hole::Circle(_) => HOLE_SEGMENTS,
                // A square hole in a square plate: four quadrilaterals between the corners.
                Hole::Square(_) => 8,
            };
            for i in 0..segments {
                let a0 = 2.0 * PI * i as f64 / segments as f64;
                let a1 = 2.0 * PI * (i + 1) as f64 / segments as f64;
                let (p0, p1, q0, q1) = (inner(a0), inner(a1), edge(a0), edge(a1));
                triangles.push([p0, q0, q1]);
                triangles.push([p0, q1, p1]);
            }
        }
    }
    let mut out = format!("solid {name}\n");
    for triangle in triangles {
        out.push_str("facet normal 0 0 1\n outer loop\n");
        for (x, y) in triangle {
            let _ = writeln!(out, "  vertex {x:.9e} {y:.9e} 0.0");
        }
        out.push_str(" endloop\nendfacet\n");
    }
    let _ = writeln!(out, "endsolid {name}");
    out
}

fn readme(output: &str, grains: u64, time_step: f64, options: &DemOptions, hole: Hole) -> String {
    let n = check::number;
    let validate = match hole {
        Hole::Circle(_) => format!("  siloflow validate SCENE.toml --dem {output}\n"),
        Hole::Square(_) => {
            "  (siloflow validate reads the orifice from a `Do<N>mm` name, circles only: \
             compare the series by hand or with `siloflow discharge`)\n"
                .to_owned()
        }
    };
    format!(
        "A LIGGGHTS deck written by siloflow dem-deck: {grains} grains, time step {} s\n\
         (a fraction {} of the Rayleigh time), friction {}, Young's modulus {} Pa, Poisson's\n\
         ratio {}, restitution {}. Run it in this directory:\n\n\
         \x20 mpirun -np {r} liggghts -in settle.in\n\
         \x20 mpirun -np {r} liggghts -in discharge.in\n\n\
         The discharge is written to {output} (t, grains_inside, base_force_z, ke_trans,\n\
         ke_rot, pe_grav); then compare it with the model:\n\n{validate}",
        n(time_step),
        n(options.rayleigh_fraction),
        n(options.friction),
        n(options.young_modulus),
        n(options.poisson_ratio),
        n(options.restitution),
        r = options.ranks,
    )
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;

    /// The silo of the project's LIGGGHTS runs (D_s = 16 mm, 1 mm grains of 2500 kg/m^3).
    fn dem_scene() -> Scene {
        let text = include_str!("../../../examples/scenes/dem_16mm.toml");
        Scene::from_toml(text).unwrap()
    }

    fn file<'a>(deck: &'a DemDeck, name: &str) -> &'a str {
        &deck.files.iter().find(|(n, _)| n == name).unwrap().1
    }

    /// Triangles of an ASCII STL, as (x, y, z) vertices.
    fn triangles(stl: &str) -> Vec<[[f64; 3]; 3]> {
        let vertices: Vec<[f64; 3]> = stl
            .lines()
            .filter_map(|l| l.trim().strip_prefix("vertex "))
            .map(|v| {
                let c: Vec<f64> = v.split_whitespace().map(|x| x.parse().unwrap()).collect();
                [c[0], c[1], c[2]]
            })
            .collect();
        vertices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect()
    }

    fn area(t: &[[f64; 3]; 3]) -> f64 {
        let (a, b, c) = (t[0], t[1], t[2]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
    }

    fn covers(t: &[[f64; 3]; 3], p: (f64, f64)) -> bool {
        let side =
            |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]) * (p.1 - a[1]) - (p.0 - a[0]) * (b[1] - a[1]);
        let (s0, s1, s2) = (side(t[0], t[1]), side(t[1], t[2]), side(t[2], t[0]));
        (s0 > 0.0 && s1 > 0.0 && s2 > 0.0) || (s0 < 0.0 && s1 < 0.0 && s2 < 0.0)
    }

    /// The Rayleigh time of the project's grains by hand: G = 5e6/2.5 = 2e6 Pa,
    /// pi 5e-4 sqrt(2500/2e6)/(0.1631 0.25 + 0.8766) = 6.0538e-5 s; a fifth is 1.21e-5 s, which the
    /// deck rounds down to 1.2e-5 s (the project's runs took 1e-5 s).
    #[test]
    fn the_time_step_is_a_fifth_of_the_rayleigh_time() {
        let options = DemOptions::default();
        let rayleigh = rayleigh_time(5e-4, 2500.0, &options);
        assert!((rayleigh / 6.0538e-5 - 1.0).abs() < 1e-4, "{rayleigh}");
        let deck = dem_deck(&dem_scene(), &options).unwrap();
        assert_eq!(deck.time_step, 1.2e-5);
        assert!(file(&deck, "settle.in").contains("timestep        1.2e-5\n"));
        assert!(file(&deck, "discharge.in").contains("timestep        1.2e-5\n"));
    }

    /// The grain count is the scene's initial mass over the grain mass: rho_b A_s z0 /
    /// (pi d^3 rho_p/6) = 1450 pi 0.008^2 0.049/(pi 1e-9 2500/6) = 10,913.3 grains.
    #[test]
    fn the_deck_pours_the_scene_s_mass_of_its_grains() {
        let deck = dem_deck(&dem_scene(), &DemOptions::default()).unwrap();
        let expected = 1450.0 * 0.008f64.powi(2) * 0.049 / (1e-9 * 2500.0 / 6.0);
        assert_eq!(deck.grains, expected.round() as u64);
        let settle = file(&deck, "settle.in");
        assert!(settle.contains(&format!("particles_in_region {} region pour", deck.grains)));
        assert!(settle.contains("density constant 2500 radius constant 0.0005"));
        for name in ["settle.in", "discharge.in"] {
            assert!(
                file(&deck, name).contains("zcylinder 0.008 0. 0."),
                "{name}"
            );
            assert!(file(&deck, name).contains("coefficientFriction peratomtypepair 1 0.5"));
        }
    }

    /// Every file a deck reads is one it ships or one the other deck writes, every `${name}` is
    /// a variable it defines, and the series it prints is the one `DemRun` reads, named so that
    /// the orifice comes from the file name.
    #[test]
    fn the_decks_are_complete_and_write_what_validate_reads() {
        let deck = dem_deck(&dem_scene(), &DemOptions::default()).unwrap();
        let shipped: BTreeSet<&str> = deck.files.iter().map(|(n, _)| n.as_str()).collect();
        let settle = file(&deck, "settle.in");
        let discharge = file(&deck, "discharge.in");
        assert!(settle.contains("file closed_base.stl") && shipped.contains("closed_base.stl"));
        // A restart restores the mesh of a fix with the same ID: the open base's must differ.
        let mesh_fix = |text: &str, file: &str| {
            let line = text.lines().find(|l| l.contains(file)).unwrap();
            line.split_whitespace().nth(1).unwrap().to_owned()
        };
        assert_ne!(
            mesh_fix(settle, "closed_base.stl"),
            mesh_fix(discharge, "open_base.stl")
        );
        assert!(discharge.contains("file open_base.stl") && shipped.contains("open_base.stl"));
        assert!(settle.contains("write_restart   settled.restart"));
        assert!(discharge.contains("read_restart    settled.restart"));
        for text in [settle, discharge] {
            let defined: BTreeSet<&str> = text
                .lines()
                .filter_map(|l| l.strip_prefix("variable"))
                .filter_map(|rest| rest.split_whitespace().next())
                .collect();
            for (at, _) in text.match_indices("${") {
                let name = &text[at + 2..at + 2 + text[at + 2..].find('}').unwrap()];
                assert!(defined.contains(name), "${{{name}}} is not defined");
            }
        }
        assert_eq!(deck.output, "liggghts_mu0.5_Do6mm.txt");
        assert!(discharge.contains(&format!(
            "file {} screen no title \"# t[s] grains_inside base_force_z[N]",
            deck.output
        )));
    }

    /// The open base is the plate less the hole: its area is (2 L)^2 minus the 96-gon of the
    /// orifice's radius (n/2 r^2 sin(2 pi/n)), no triangle covers a point of the hole, and every
    /// vertex is on the base plane; a square hole takes its side squared.
    #[test]
    fn the_base_meshes_cover_the_plate_but_the_orifice() {
        let half = 0.009;
        for (hole, hole_area, probe) in [
            (
                Hole::Circle(0.006),
                48.0 * 0.003f64.powi(2) * (2.0 * PI / 96.0).sin(),
                0.0029,
            ),
            (Hole::Square(0.005), 0.005f64.powi(2), 0.0024),
        ] {
            let mesh = triangles(&plate_stl("open", half, Some(hole)));
            let total: f64 = mesh.iter().map(area).sum();
            let expected = 4.0 * half * half - hole_area;
            assert!(
                (total / expected - 1.0).abs() < 1e-12,
                "{hole:?}: {total} {expected}"
            );
            assert!(
                mesh.iter().all(|t| area(t) > 0.0),
                "{hole:?}: a triangle turns"
            );
            assert!(mesh.iter().flatten().all(|v| v[2] == 0.0));
            for (x, y) in [
                (0.0, 0.0),
                (probe, 0.0),
                (0.0, -probe),
                (0.7 * probe, 0.7 * probe),
            ] {
                assert!(
                    !mesh.iter().any(|t| covers(t, (x, y))),
                    "{hole:?}: ({x}, {y}) covered"
                );
            }
            assert!(mesh.iter().any(|t| covers(t, (0.0085, 1e-4))));
        }
        let closed = triangles(&plate_stl("closed", half, None));
        let total: f64 = closed.iter().map(area).sum();
        assert!((total / (4.0 * half * half) - 1.0).abs() < 1e-12);
        assert!(closed.iter().any(|t| covers(t, (1e-4, 2e-4))));
    }

    /// What a deck cannot be: without the grains' density, under a load, absurdly many grains,
    /// or a parameter out of range, each naming its field.
    #[test]
    fn impossible_decks_are_refused_naming_the_field() {
        let options = DemOptions::default();
        let mut scene = dem_scene();
        scene.material.particle_density = None;
        let error = dem_deck(&scene, &options).unwrap_err();
        assert_eq!(error.field, "material.particle_density");
        let mut scene = dem_scene();
        scene.silo.fill_height = Some(5.0);
        scene.silo.diameter = Some(0.1);
        let error = dem_deck(&scene, &options).unwrap_err();
        assert_eq!(error.field, "silo.fill_height", "{error}");
        assert!(error.to_string().contains("grains"), "{error}");
        let text = include_str!("../../../examples/scenes/overweight.toml");
        let mut loaded = Scene::from_toml(text).unwrap();
        loaded.material.particle_density = Some(2500.0);
        assert_eq!(dem_deck(&loaded, &options).unwrap_err().field, "load");
        for (field, bad) in [
            (
                "friction",
                DemOptions {
                    friction: -0.1,
                    ..options
                },
            ),
            (
                "young_modulus",
                DemOptions {
                    young_modulus: f64::NAN,
                    ..options
                },
            ),
            (
                "poisson_ratio",
                DemOptions {
                    poisson_ratio: 0.5,
                    ..options
                },
            ),
            (
                "ranks",
                DemOptions {
                    ranks: 0,
                    ..options
                },
            ),
        ] {
            assert_eq!(dem_deck(&dem_scene(), &bad).unwrap_err().field, field);
        }
    }
}
