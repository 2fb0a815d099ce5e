//! Hoppers (docs/model.md §24): a flat base is 90 degrees bit for bit; without dissipation the
//! discharge through a cone is a closed form written here (a plateau at K sqrt(z_r), then
//! t = int rho_b A(u)/(K sqrt(u)) du, a polynomial in sqrt(z)); the rate rises as the hopper
//! steepens in mass flow and is the flat base's at and beyond the channel's angle; the regime is
//! the channel's or Jenike's boundary, a funnel flow's stagnant zone and a shallow hopper's heap
//! the heap of §15 between a slope and the walls; the refusals name their fields.

mod common;

use std::f64::consts::PI;

use common::rel;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Method, Scene, SolverOptions};

const G: f64 = 9.81;
const RHO_B: f64 = 1450.0;
/// h = D_o - k d of the 6 mm hole, k = 1.40, d = 1 mm (m).
const H: f64 = 0.006 - 1.40e-3;
/// lambda.
const LAMBDA: f64 = 1.43;

/// The 16 mm silo of the DEM runs with the chosen closure (docs/model.md §16), filled 49 mm above
/// the orifice, the given `[hopper]` lines (none: a flat base) and dissipation table.
fn scene(hopper: &str, dissipation: &str) -> Scene {
    let hopper = if hopper.is_empty() {
        String::new()
    } else {
        format!("[hopper]\n{hopper}\n")
    };
    let text = format!(
        "[silo]\ndiameter = 0.016\nfill_height = 0.049\n{hopper}[material]\n\
         grain_diameter = 0.001\nbulk_density = {RHO_B}\nparticle_density = 2500.0\n\
         [orifice]\ntype = \"circle\"\ndiameter = 0.006\nk = 1.40\ndensity_ratio = 0.5\n\
         [pressure]\ntype = \"walters\"\ntan_delta = 0.204\nwall_friction = 0.5\n[balance]\n\
         head_reach = {LAMBDA}\nconverging_zone = \"orifice\"\n[dissipation]\n{dissipation}\n"
    );
    Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

const CLOSURE: &str = "type = \"quasi_static\"\nmu = 0.080\nalpha = 2.5";
const NONE: &str = "type = \"none\"";

fn solve(scene: &Scene) -> Discharge {
    Discharge::solve(&scene.resolve().unwrap(), DEFAULT_TOLERANCE).unwrap()
}

/// `[hopper] half_angle = 90` is the flat base: the same model, number for number.
#[test]
fn ninety_degrees_is_the_flat_base_bit_for_bit() {
    let flat = scene("", CLOSURE).resolve().unwrap();
    let ninety = scene("half_angle = 90.0", CLOSURE).resolve().unwrap();
    assert_eq!(format!("{flat:?}"), format!("{ninety:?}"));
    let (a, b) = (
        solve(&scene("", CLOSURE)),
        solve(&scene("half_angle = 90.0", CLOSURE)),
    );
    assert_eq!(a.discharge_time(), b.discharge_time());
}

/// Without dissipation beta = z, Q = K F^e sqrt(min(z, z_r)) with K = sqrt(2 g) r rho_b A_o,
/// z_r = lambda h, F = tan(45)/tan(theta) in a cone steeper than the 45 degree channel and e =
/// 0.35 (the default) or 0.5. The cone of
/// half-angle theta from the orifice (l_o = D_o = 6 mm) holds A(u) = pi (l_o + 2 u t)^2/4, so
/// below the reach t(z) = (pi rho_b/(4 K)) [2 l^2 s + (8/3) l t s^3 + (8/5) t^2 s^5] between
/// s = sqrt(z) and sqrt(z_r); above it the mass falls at K sqrt(z_r) from rho_b V(z0).
#[test]
fn an_inviscid_cone_drains_as_its_closed_form() {
    for (theta, e) in [(10.0f64, 0.35), (15.0, 0.5), (30.0, 0.35)] {
        let hopper = if e == 0.35 {
            format!("half_angle = {theta}")
        } else {
            format!("half_angle = {theta}\nconvergence_exponent = {e}")
        };
        let scene = scene(&hopper, NONE);
        let model = scene.resolve().unwrap();
        let t = theta.to_radians().tan();
        let z_r = LAMBDA * H;
        assert!(rel(model.reach_height, z_r) < 1e-15);
        let k = (2.0 * G).sqrt() * 0.5 * RHO_B * PI * H * H / 4.0 * (1.0 / t).powf(e);
        let l = 0.006;
        let big = 0.016;
        let h_h = (big - l) / (2.0 * t);
        // V(z): the frustum up to z <= H_h, the cylinder above it.
        let volume = |z: f64| {
            if z <= h_h {
                let s = l + 2.0 * t * z;
                PI * (s.powi(3) - l.powi(3)) / (24.0 * t)
            } else {
                PI * (big.powi(3) - l.powi(3)) / (24.0 * t) + PI * big * big / 4.0 * (z - h_h)
            }
        };
        let z0 = 0.049;
        // The time from height z down to the outlet: the cone's polynomial, and above the
        // transition the cylinder's 2 rho_b A_s (sqrt(z) - sqrt(H_h))/K.
        let cone = |z: f64| {
            let s = z.sqrt();
            PI * RHO_B / (4.0 * k)
                * (2.0 * l * l * s + 8.0 / 3.0 * l * t * s.powi(3) + 1.6 * t * t * s.powi(5))
        };
        let below = |z: f64| {
            if z <= h_h {
                cone(z)
            } else {
                cone(h_h) + 2.0 * RHO_B * PI * big * big / 4.0 * (z.sqrt() - h_h.sqrt()) / k
            }
        };
        let plateau = RHO_B * (volume(z0) - volume(z_r)) / (k * z_r.sqrt());
        let discharge = solve(&scene);
        assert!(rel(discharge.initial_mass(), RHO_B * volume(z0)) < 1e-14);
        let drain = below(z_r);
        let total = plateau + drain;
        assert!(
            rel(discharge.discharge_time(), total) < 1e-10,
            "theta = {theta}: {} against {total}",
            discharge.discharge_time()
        );
        // Within the cone and above it: the mass, the time, and back.
        for z in [0.3 * h_h.min(z_r), 0.5 * (h_h + z_r)] {
            if z >= z_r {
                continue;
            }
            let time = plateau + drain - below(z);
            let mass = RHO_B * volume(z);
            assert!(
                rel(discharge.time_to_reach(mass), time) < 1e-9,
                "theta = {theta}"
            );
            assert!(rel(discharge.mass_at(time), mass) < 1e-8, "theta = {theta}");
            assert!(rel(discharge.flow_rate_at(time), k * z.sqrt()) < 1e-8);
        }
        // On the plateau the mass falls linearly at K sqrt(z_r).
        let early = 0.3 * plateau;
        let expected = RHO_B * volume(z0) - k * z_r.sqrt() * early;
        assert!(rel(discharge.mass_at(early), expected) < 1e-13);
        assert!(rel(discharge.flow_rate_at(early), k * z_r.sqrt()) < 1e-15);
    }
}

/// The plateau rises as the cone steepens below the channel's 45 degrees, as
/// (tan(45)/tan(theta))^0.35 (Rose & Tanaka's exponent, the default), and is the flat base's at
/// and beyond 45 degrees, where the flow
/// converges in its own channel (Rose & Tanaka's hopper factor is 1 there too; docs/model.md
/// §24); the plateau ends where the flat base's does, at z_r = lambda h.
#[test]
fn the_rate_rises_as_the_cone_steepens_and_is_the_flat_bases_beyond_the_channel() {
    let plateau = |hopper: &str| {
        let model = scene(hopper, CLOSURE).resolve().unwrap();
        model.flow_rate(model.mass_at_height(model.reach_height))
    };
    let flat = plateau("");
    for theta in [45.0, 60.0, 80.0] {
        let q = plateau(&format!("half_angle = {theta}"));
        assert!(rel(q, flat) < 1e-12, "theta = {theta}: {q} against {flat}");
    }
    let reach = |hopper: &str| scene(hopper, CLOSURE).resolve().unwrap().reach_height;
    assert_eq!(reach("half_angle = 15.0"), reach(""));
    let mut last = flat;
    for theta in [40.0f64, 30.0, 20.0, 15.0, 10.0] {
        let q = plateau(&format!("half_angle = {theta}"));
        assert!(q > last, "theta = {theta}");
        let expected = flat * (1.0 / theta.to_radians().tan()).powf(0.35);
        assert!(
            rel(q, expected) < 2e-3,
            "theta = {theta}: {q} against {expected}"
        );
        last = q;
    }
    // A channel of 30 degrees and e = 1/2: a 40 degree cone is the flat base, a 20 degree one
    // sqrt(tan 30/tan 20) faster.
    let channel = |theta: f64| {
        plateau(&format!(
            "half_angle = {theta}\nchannel_angle = 30.0\nconvergence_exponent = 0.5"
        ))
    };
    assert!(rel(channel(40.0), flat) < 1e-12);
    let expected = flat * (30f64.to_radians().tan() / 20f64.to_radians().tan()).sqrt();
    assert!(rel(channel(20.0), expected) < 1e-12);
}

/// The mass-flow boundary theta_b (docs/model.md §24) is the channel's angle theta_n: walls
/// shallower than the flat base's own channel hold a stagnant zone; Jenike's boundary lowers it
/// where it is steeper: for walls of friction angle 20 degrees and phi_e = 40 degrees, theta_c =
/// 26.99297 degrees (crates/core/src/hopper_flow.rs, by hand).
#[test]
fn the_regime_is_the_channels_or_jenikes() {
    let regime = |hopper: &str| {
        let mut scene = scene(hopper, CLOSURE);
        let walls = format!(
            "type = \"walters\"\ntan_delta = 0.204\nwall_friction = {}",
            20f64.to_radians().tan()
        );
        scene.pressure = toml::from_str(&walls).unwrap();
        let hopper = scene.resolve().unwrap().hopper.unwrap();
        (hopper.mass_flow_limit(), hopper.regime().name())
    };
    let jenike = |theta: f64| {
        let (limit, name) = regime(&format!(
            "half_angle = {theta}\neffective_friction_angle = 40.0"
        ));
        assert!((limit - 26.99297).abs() < 1e-5, "{limit}");
        name
    };
    assert_eq!(jenike(15.0), "mass_flow");
    assert_eq!(jenike(26.9), "mass_flow");
    assert_eq!(jenike(27.1), "funnel_flow");
    assert_eq!(jenike(45.0), "funnel_flow");
    // Without phi_e (and for any wedge) the boundary is the channel: 45 degrees by default.
    let channel = |hopper: &str, limit: f64| {
        let (found, name) = regime(hopper);
        assert_eq!(found, limit);
        name
    };
    assert_eq!(channel("half_angle = 45.0", 45.0), "mass_flow");
    assert_eq!(channel("half_angle = 46.0", 45.0), "funnel_flow");
    assert_eq!(
        channel("half_angle = 60.0\nchannel_angle = 61.04", 61.04),
        "mass_flow"
    );
    assert_eq!(
        channel("half_angle = 75.0\nchannel_angle = 61.04", 61.04),
        "funnel_flow"
    );
    // A channel steeper than Jenike's boundary is the boundary.
    let (limit, _) =
        regime("half_angle = 20.0\nchannel_angle = 25.0\neffective_friction_angle = 40.0");
    assert_eq!(limit, 25.0);
}

/// The stagnant zone of a funnel flow lies between the channel, rising at cot(theta_n) from the
/// orifice's edge, and the walls: in a cone ending at the orifice and below the fill, the flat
/// base's heap of §15 with the slope cot(theta_n) - cot(theta), rho_b pi t L^2 (2R + a)/3
/// (L = R - a), and its depth from the walls L k/(1 + k), k = t/sqrt(1 + cot^2 theta)
/// (crates/core/src/stagnant_zone.rs). A zone no deeper than 1.5 d is a layer that slides: the
/// 75 degree cone is a funnel flow below the 24 mm silo (depth 1.9 d) and a mass flow below the
/// 16 mm one (1.1 d), and every silo wide enough keeps its funnel flow. None in mass flow; none
/// sized where Jenike's boundary alone makes a funnel.
#[test]
fn a_funnel_flows_stagnant_zone_is_outside_its_channel() {
    let solved = |hopper: &str, diameter: f64| {
        let mut scene = scene(hopper, CLOSURE);
        scene.silo.diameter = Some(diameter);
        // Above the zone's top, t_n L, in every silo here.
        scene.silo.fill_height = Some(2.0 * diameter.max(0.049));
        let discharge = solve(&scene);
        let summary = siloflow::core::Summary::new(&discharge);
        (summary.flow_regime, summary.stagnant_zone_mass)
    };
    let zone = |hopper: &str| solved(hopper, 0.016).1;
    let shallow = "half_angle = 75.0\nchannel_angle = 61.04";
    let t = 1.0 / 61.04f64.to_radians().tan() - 1.0 / 75f64.to_radians().tan();
    let k = t / (1.0 / 75f64.to_radians().tan()).hypot(1.0);
    for (diameter, regime) in [
        (0.016, "mass_flow"),
        (0.024, "funnel_flow"),
        (0.1, "funnel_flow"),
        (1.0, "funnel_flow"),
    ] {
        let (r, a) = (diameter / 2.0, 0.003);
        let depth = (r - a) * k / (1.0 + k);
        assert_eq!(
            depth > 1.5e-3,
            regime == "funnel_flow",
            "{diameter}: {depth}"
        );
        let (found_regime, found_zone) = solved(shallow, diameter);
        assert_eq!(found_regime, regime, "{diameter}");
        let expected = if regime == "funnel_flow" {
            RHO_B * PI * t * (r - a) * (r - a) * (2.0 * r + a) / 3.0
        } else {
            0.0
        };
        let found = found_zone.unwrap();
        assert!(
            (found - expected).abs() <= 1e-12 * expected,
            "{diameter}: {found} vs {expected}"
        );
    }
    assert_eq!(zone("half_angle = 45.0\nchannel_angle = 61.04"), Some(0.0));
    assert_eq!(
        zone("half_angle = 45.0\neffective_friction_angle = 40.0\nchannel_angle = 61.04"),
        None
    );
    // At 90 degrees there is no hopper and no zone is reported.
    assert_eq!(zone("half_angle = 90.0"), None);
}

/// A hopper keeps a heap (`material.tan_repose`, §15 carried to §24) only where its walls are
/// shallower than the heap's slope: the mass left is the heap between the slope and the walls,
/// the outcome `heaped`. As the hopper flattens to 90 degrees its heap tends to the flat base's
/// closed form.
#[test]
fn a_shallow_hoppers_heap_stays() {
    let heaped = |hopper: &str, slope: f64| {
        let mut scene = scene(hopper, CLOSURE);
        scene.material.tan_repose = Some(slope);
        solve(&scene)
    };
    let steep = heaped("half_angle = 45.0\nchannel_angle = 61.04", 0.5);
    assert_eq!(steep.residual_mass(), 0.0);
    assert_eq!(steep.outcome(), siloflow::core::Outcome::Emptied);
    let shallow = heaped("half_angle = 75.0\nchannel_angle = 61.04", 0.5);
    let (r, a) = (0.008, 0.003);
    let slope = 0.5 - 1.0 / 75f64.to_radians().tan();
    let expected = RHO_B * PI * slope * (r - a) * (r - a) * (2.0 * r + a) / 3.0;
    assert!(rel(shallow.residual_mass(), expected) < 1e-12);
    assert_eq!(shallow.outcome(), siloflow::core::Outcome::Heaped);
    // The flat base's heap, pi t L^2 (2R + a)/3, as the cone flattens.
    let flat = RHO_B * PI * 0.5 * (r - a) * (r - a) * (2.0 * r + a) / 3.0;
    let nearly_flat = heaped("half_angle = 89.9999\nchannel_angle = 61.04", 0.5);
    assert!(rel(nearly_flat.residual_mass(), flat) < 1e-5);
}

/// What the hopper's discharge is not derived for is refused by field; the methods other than
/// quadrature say why.
#[test]
fn what_a_hopper_does_not_model_is_refused_by_field() {
    let mut paper = scene("half_angle = 15.0", CLOSURE);
    paper.balance.head_reach = None;
    assert_eq!(paper.resolve().unwrap_err().field, "hopper.half_angle");
    let bad = |hopper: &str| scene(hopper, CLOSURE).resolve().unwrap_err().field;
    assert_eq!(
        bad("half_angle = 15.0\nchannel_angle = 90.0"),
        "hopper.channel_angle"
    );
    assert_eq!(
        bad("half_angle = 15.0\neffective_friction_angle = 10.0"),
        "hopper.effective_friction_angle"
    );
    assert_eq!(
        bad("half_angle = 15.0\nconvergence_exponent = 0.0"),
        "hopper.convergence_exponent"
    );
    let model = scene("half_angle = 15.0", CLOSURE).resolve().unwrap();
    for method in [
        Method::Regularised,
        Method::DormandPrince,
        Method::FixedStep,
        Method::ClosedForm,
    ] {
        let options = SolverOptions {
            method,
            ..SolverOptions::default()
        };
        assert!(Discharge::solve_with(&model, options).is_err(), "{method}");
    }
}

/// A scene's `initial_mass` fills the hopper's volume: the same column as the fill height whose
/// V(z0) holds it. A DEM run's bulk density comes from its centre of mass: a series whose first
/// row puts N grains' centre at z_cm = int u A du/V(H) over the 15 degree cone and the cylinder
/// above it (Simpson's rule on 2,000 panels, here) gives rho_b = N m/V(H) back.
#[test]
fn a_mass_fills_the_hopper_and_a_runs_centre_of_mass_its_density() {
    let by_height = scene("half_angle = 15.0", CLOSURE);
    let model = by_height.resolve().unwrap();
    let mass = model.mass_at_height(0.049);
    let mut by_mass = by_height.clone();
    by_mass.silo.fill_height = None;
    by_mass.silo.initial_mass = Some(mass);
    assert!(rel(by_mass.resolve().unwrap().initial_height, 0.049) < 1e-14);

    let t = 15f64.to_radians().tan();
    let area = |u: f64| PI * (0.006 + 2.0 * t * u).min(0.016).powi(2) / 4.0;
    let simpson = |f: &dyn Fn(f64) -> f64, top: f64| {
        let n = 2000;
        let step = top / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(i as f64 * step)
            })
            .sum::<f64>()
            * step
            / 3.0
    };
    // The kink at the transition: integrate each side on its own.
    let h_h = 0.005 / t;
    let both = |f: &dyn Fn(f64) -> f64| simpson(f, h_h) + simpson(&|u| f(h_h + u), 0.049 - h_h);
    let volume = both(&|u| area(u));
    let centroid = both(&|u| u * area(u)) / volume;
    let grain = PI * 1e-9 * 2500.0 / 6.0;
    let grains = 9000.0;
    let pe = grains * grain * G * centroid;
    let series = format!(
        "# t[s] grains_inside base_force_z[N] ke_trans_inside[J] ke_rot_inside[J] pe_grav_inside[J]\n\
         0.0 9000 0 0 0 {pe:e}\n0.1 8000 0 0 0 0\n0.2 7000 0 0 0 0\n"
    );
    let dir = std::env::temp_dir().join(format!("siloflow-hopper-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("liggghts_mu0.5_Do6mm.txt");
    std::fs::write(&path, series).unwrap();
    let run = siloflow::fit::data::DemRun::read_for(&path, &by_height).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let expected = grains * grain / volume;
    assert!(
        rel(run.bulk_density, expected) < 1e-9,
        "{} against {expected}",
        run.bulk_density
    );
}

/// `fit discharge --free channel_angle` recovers theta_n from the exact M(t) of a 15 degree
/// cone whose channel is at 60 degrees, started from the default 45 (the data: the closed form
/// of the inviscid cone above, Q = K F^0.35 sqrt(min(z, z_r)), sampled at 200 times by the
/// solver at 1e-12 and checked against the plateau's closed form first).
#[test]
fn a_fit_recovers_the_channel_angle() {
    use siloflow::fit::discharge::{Curve, fit_discharge};
    let truth = scene("half_angle = 15.0\nchannel_angle = 60.0", NONE);
    let options = SolverOptions {
        tolerance: 1e-12,
        ..SolverOptions::default()
    };
    let discharge = Discharge::solve_with(&truth.resolve().unwrap(), options).unwrap();
    let k = (2.0 * G).sqrt() * 0.5 * RHO_B * PI * H * H / 4.0
        * (60f64.to_radians().tan() / 15f64.to_radians().tan()).powf(0.35);
    assert!(rel(discharge.flow_rate_at(0.1), k * (LAMBDA * H).sqrt()) < 1e-14);
    let end = discharge.discharge_time();
    let times: Vec<f64> = (0..200).map(|i| end * i as f64 / 199.0).collect();
    let masses = times.iter().map(|&t| discharge.mass_at(t)).collect();
    let curve = Curve {
        name: "synthetic".into(),
        scene: scene("half_angle = 15.0\nchannel_angle = 45.0", NONE),
        times,
        masses,
    };
    let fit = fit_discharge(
        std::slice::from_ref(&curve),
        &["channel_angle"],
        (0.95, 0.05),
    )
    .unwrap();
    let angle = fit.parameter("channel_angle").unwrap().value;
    assert!((angle - 60.0).abs() < 1e-5, "{angle}");
    // The geometry too, each from a wrong start: the half-angle (the channel known), then a
    // truncated cone's outlet (from 12 mm for 9; started below 7.5 mm the fit stops in a local
    // minimum near 7.3 mm, where the two curves differ by 6e-5 of M0: the outlet is read from
    // the tail alone).
    let known = Curve {
        scene: scene("half_angle = 25.0\nchannel_angle = 60.0", NONE),
        ..curve.clone()
    };
    let fit = fit_discharge(&[known], &["half_angle"], (0.95, 0.05)).unwrap();
    let angle = fit.parameter("half_angle").unwrap().value;
    assert!((angle - 15.0).abs() < 1e-5, "{angle}");
    let truncated = |outlet: f64| scene(&format!("half_angle = 15.0\noutlet = {outlet}"), NONE);
    let discharge = Discharge::solve_with(&truncated(0.009).resolve().unwrap(), options).unwrap();
    let end = discharge.discharge_time();
    let times: Vec<f64> = (0..200).map(|i| end * i as f64 / 199.0).collect();
    let masses = times.iter().map(|&t| discharge.mass_at(t)).collect();
    let ring = Curve {
        scene: truncated(0.012),
        times,
        masses,
        ..curve
    };
    let fit = fit_discharge(&[ring], &["outlet"], (0.95, 0.05)).unwrap();
    let outlet = fit.parameter("outlet").unwrap().value;
    assert!((outlet - 0.009).abs() < 1e-8, "{outlet}");
}

/// A hopper whose flow arrests above its outlet (q = 2 mu alpha = 1.2 > 1 and kappa < 0 at
/// alpha = 5 > K_w/(2 B): beta
/// is negative near the outlet and positive higher up, so the flow stops at its root z*): the
/// drain ends at z*, the residual is rho_b V(z*), and the time below the reach is the integral
/// of rho_b A/Q from z* up, here by the midpoint rule on 200,000 panels in sqrt(z - z*).
#[test]
fn a_hopper_whose_flow_arrests_stops_at_the_root() {
    let mut scene = scene(
        "half_angle = 20.0",
        "type = \"quasi_static\"\nmu = 0.12\nalpha = 5.0",
    );
    scene.balance.head_reach = Some(10.0);
    let model = scene.resolve().unwrap();
    let discharge = solve(&scene);
    assert_eq!(discharge.outcome(), siloflow::core::Outcome::Arrested);
    let root = discharge.end().height;
    assert!(
        root > 0.0 && model.balance.head(root).abs() < 1e-15,
        "{root}"
    );
    assert!(rel(discharge.residual_mass(), model.mass_at_height(root)) < 1e-14);
    let z_r = model.reach_height.min(model.initial_height);
    let q = |z: f64| model.balance.flow_scale * model.balance.head(z).max(0.0).sqrt();
    let top = (z_r - root).sqrt();
    let n = 200_000;
    let dw = top / n as f64;
    let below: f64 = (0..n)
        .map(|i| {
            let w = (i as f64 + 0.5) * dw;
            let z = root + w * w;
            2.0 * w * model.mass_per_height_at(z) / q(z) * dw
        })
        .sum();
    let plateau = (model.mass_at_height(model.initial_height) - model.mass_at_height(z_r)) / q(z_r);
    assert!(
        rel(discharge.discharge_time(), plateau + below) < 1e-8,
        "{} against {}",
        discharge.discharge_time(),
        plateau + below
    );
}

/// examples/scenes/dem_16mm_hopper.toml carried to each hopper LIGGGHTS run (its cone and
/// orifice) predicts the run's plateau (between 80 % and 40 % of M0), t50 and t95 within the
/// accuracy of its calibration on the first four (4.2 %, 3.6 %, 4.0 %; the fifth, the 60 degree
/// cone run afterwards, within 1.4 %, 2.1 %, 1.2 %); the expected values are the runs' own.
#[test]
fn the_calibrated_hopper_scene_predicts_the_hopper_runs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dem/hopper");
    let example = include_str!("../examples/scenes/dem_16mm_hopper.toml");
    let mut worst = [0.0f64; 3];
    for (folder, series) in [
        ("cone15deg_Do6mm", "liggghts_mu0.5_Do6mm.txt"),
        ("cone15deg_Do8mm", "liggghts_mu0.5_Do8mm.txt"),
        ("cone45deg_Do6mm", "liggghts_mu0.5_Do6mm.txt"),
        ("cone45deg_Do8mm", "liggghts_mu0.5_Do8mm.txt"),
        ("cone60deg_Do6mm", "liggghts_mu0.5_Do6mm.txt"),
    ] {
        let given = Scene::from_toml(
            &std::fs::read_to_string(dir.join(folder).join("scene.toml")).unwrap(),
        )
        .unwrap();
        let mut scene = Scene::from_toml(example).unwrap();
        for field in ["hopper.half_angle", "orifice.diameter"] {
            scene
                .set_field(field, given.field_value(field).unwrap().unwrap())
                .unwrap();
        }
        let errors = common::dem_errors(&scene, &dir.join(folder).join(series));
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e.abs());
        }
    }
    assert!(
        worst[0] < 0.045 && worst[1] < 0.04 && worst[2] < 0.045,
        "{worst:?}"
    );
}

/// Beverloo's independence carried to a hopper: the plateau through a cone ending at the
/// orifice is set by the outlet region, not by the silo above it, so the 15 degree cone's
/// plateau is the same below cylinders of 16 mm to 1 m and for fills from just above the reach
/// to 20 silo diameters above the transition (spread within 1 %: kappa is 0 within the 0.06 %
/// of alpha c_o tan(phi) = 1, docs/model.md §4, and the head is taken at the reach); and it is
/// the flat base's times (tan(45)/tan(15))^0.35 in every silo.
#[test]
fn a_cones_plateau_is_independent_of_the_silo_and_the_fill() {
    let mut rates = Vec::new();
    for diameter in [0.016f64, 0.032, 0.1, 0.3, 1.0] {
        let height = (diameter - 0.006) / (2.0 * 15f64.to_radians().tan());
        for fill in [
            LAMBDA * H * 1.01,
            height + 2.0 * diameter,
            height + 20.0 * diameter,
        ] {
            let plateau = |hopper: &str| {
                let mut scene = scene(hopper, CLOSURE);
                scene.silo.diameter = Some(diameter);
                scene.silo.fill_height = Some(fill);
                let model = scene.resolve().unwrap();
                model.flow_rate(model.initial_flowing_mass())
            };
            let cone = plateau("half_angle = 15.0");
            let factor = (1.0 / 15f64.to_radians().tan()).powf(0.35);
            assert!(rel(cone, factor * plateau("")) < 1e-12, "{diameter} {fill}");
            rates.push(cone);
        }
    }
    let (lo, hi) = rates.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &q| {
        (lo.min(q), hi.max(q))
    });
    assert!(hi / lo - 1.0 < 0.01, "{lo} {hi}");
}
