//! The head bounded by a reach (docs/model.md §16): a reach at or above the fill is the paper's
//! model bit for bit; otherwise the expectations are closed forms written here (Torricelli's
//! drain under a plateau, without dissipation) or a second scene, filled to the reach, that must
//! agree with the part of the discharge below it.

mod common;

use std::f64::consts::PI;

use common::rel;
use siloflow::core::{
    DEFAULT_TOLERANCE, Discharge, Method, Outcome, PowerBudget, Scene, SolverOptions, Summary,
};
use siloflow::fit::discharge::{Curve, fit_discharge};

const G: f64 = 9.81;
const RHO_B: f64 = 1450.0;
/// h = D_o - k d of the 6 mm hole, k = 1.72, d = 1 mm (m).
const H: f64 = 0.006 - 1.72e-3;

/// A 16 mm cylinder with a 6 mm hole (k = 1.72, r = 0.5), 1 mm grains, Walters' stresses, the
/// given dissipation table, `material` lines and `[balance]` lines.
fn cylinder(fill: f64, dissipation: &str, material: &str, balance: &str) -> Scene {
    parse(&text(fill, dissipation, material, balance))
}

/// The text of [`cylinder`]'s scene.
fn text(fill: f64, dissipation: &str, material: &str, balance: &str) -> String {
    format!(
        "[silo]\ndiameter = 0.016\nfill_height = {fill}\n[material]\ngrain_diameter = 0.001\n\
         bulk_density = {RHO_B}\nparticle_density = 2500.0\n{material}\n[orifice]\n\
         type = \"circle\"\ndiameter = 0.006\n[pressure]\ntype = \"walters\"\ntan_delta = 0.204\n\
         wall_friction = 0.5\n[balance]\n{balance}\n[dissipation]\n{dissipation}\n"
    )
}

fn parse(text: &str) -> Scene {
    Scene::from_toml(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

const NONE: &str = "type = \"none\"";
const PAPER_FRICTION: &str = "type = \"quasi_static\"\nmu = 0.2\nalpha = 2.5";
const MU_I: &str = "type = \"mu_i\"\npreset = \"glass_beads\"\nalpha = 1.2";

fn solve(scene: &Scene) -> Discharge {
    Discharge::solve(&scene.resolve().unwrap(), DEFAULT_TOLERANCE).unwrap()
}

/// A 16 mm cylinder's cross-section (m^2).
fn silo_area() -> f64 {
    PI * 0.008 * 0.008
}

/// Torricelli's K = sqrt(2 g) r rho_b A_o (kg/(s m^{1/2})).
fn torricelli_scale() -> f64 {
    (2.0 * G).sqrt() * 0.5 * RHO_B * PI * H * H / 4.0
}

#[test]
fn a_reach_above_the_fill_is_the_papers_model_exactly() {
    for dissipation in [NONE, PAPER_FRICTION, MU_I] {
        let paper = solve(&cylinder(0.049, dissipation, "", ""));
        // z_r = 12 h = 51 mm > 49 mm.
        let above = solve(&cylinder(0.049, dissipation, "", "head_reach = 12.0"));
        // Only the tall-column limits differ: a taller fill would feel the reach (§16).
        let mut bounded = Summary::new(&above);
        assert_eq!(bounded.tall_column_head_slope, Some(0.0));
        if dissipation == NONE {
            let plateau = torricelli_scale() * (12.0 * H).sqrt();
            let tall = bounded.tall_column_flow_rate.unwrap();
            assert!(
                (tall / plateau - 1.0).abs() < 1e-14,
                "{tall} against {plateau}"
            );
        }
        let unbounded = Summary::new(&paper);
        bounded.tall_column_flow_rate = unbounded.tall_column_flow_rate;
        bounded.tall_column_head_slope = unbounded.tall_column_head_slope;
        assert_eq!(format!("{unbounded:?}"), format!("{bounded:?}"));
        for t in [0.0, 0.5, 2.0, 5.0, 100.0] {
            assert_eq!(paper.mass_at(t).to_bits(), above.mass_at(t).to_bits());
        }
    }
}

/// Without dissipation beta = z below the reach and z_r above it: Q = K sqrt(z_r) while z > z_r,
/// so z falls linearly until t_r = rho_b A_s (z0 - z_r)/(K sqrt(z_r)), then drains as
/// Torricelli's from z_r: sqrt(z) = sqrt(z_r) - (t - t_r)/(2 tau), tau = rho_b A_s/K.
#[test]
fn a_plateau_then_torricelli_without_dissipation() {
    let (z0, reach) = (0.049, 1.5);
    let discharge = solve(&cylinder(z0, NONE, "", "head_reach = 1.5"));
    let z_r = reach * H;
    let (area, k) = (silo_area(), torricelli_scale());
    let tau = RHO_B * area / k;
    let plateau = k * z_r.sqrt();
    let t_r = RHO_B * area * (z0 - z_r) / plateau;
    let expected_time = t_r + 2.0 * tau * z_r.sqrt();
    assert!(rel(discharge.discharge_time(), expected_time) < 1e-12);
    assert_eq!(discharge.outcome(), Outcome::Emptied);
    let m0 = RHO_B * area * z0;
    for t in [
        0.1 * t_r,
        0.7 * t_r,
        t_r + 0.1,
        t_r + 0.9 * (expected_time - t_r),
    ] {
        let z = if t <= t_r {
            z0 - plateau * t / (RHO_B * area)
        } else {
            (z_r.sqrt() - (t - t_r) / (2.0 * tau)).powi(2)
        };
        assert!(
            (discharge.mass_at(t) - RHO_B * area * z).abs() < 1e-12 * m0,
            "t = {t}"
        );
        let q = if t <= t_r { plateau } else { k * z.sqrt() };
        assert!(rel(discharge.flow_rate_at(t), q) < 1e-10, "t = {t}");
    }
    // Half of M0 leaves on the plateau here (z_r < z0/2).
    let t50 = discharge.time_to_discharge(0.5).unwrap();
    assert!(rel(t50, 0.5 * m0 / plateau) < 1e-13);
    let model = discharge.model();
    assert!(rel(model.flow_rate(0.8 * m0), plateau) < 1e-15);
    assert!(rel(model.flow_rate(0.01 * m0), k * (0.01 * z0).sqrt()) < 1e-14);
}

/// Below the reach the discharge is the paper's of the same silo filled to z_r, shifted by the
/// plateau's time (M0 - M_r)/Q(M_r), under a constant friction and under mu(I).
#[test]
fn below_the_reach_the_discharge_is_the_papers_from_the_reach() {
    let z0 = 0.049;
    for dissipation in [PAPER_FRICTION, MU_I] {
        let bounded = solve(&cylinder(z0, dissipation, "", "head_reach = 2.0"));
        let z_r = 2.0 * H;
        let from_reach = solve(&cylinder(z_r, dissipation, "", ""));
        let q_r = from_reach.flow_rate_at(0.0);
        let t_r = RHO_B * silo_area() * (z0 - z_r) / q_r;
        let m0 = bounded.initial_mass();
        assert!(rel(bounded.flow_rate_at(0.0), q_r) < 1e-15);
        assert!(rel(bounded.flow_rate_at(0.99 * t_r), q_r) < 1e-15);
        assert!(rel(bounded.discharge_time(), t_r + from_reach.discharge_time()) < 1e-12);
        for s in [0.2, 1.0, 2.0, 0.99 * from_reach.discharge_time()] {
            let error = (bounded.mass_at(t_r + s) - from_reach.mass_at(s)).abs();
            assert!(error < 1e-11 * m0, "{dissipation}, s = {s}: {error:e}");
        }
    }
}

/// q > 1 arrests the paper's column at the root z* of beta: a reach above z* keeps that arrest;
/// a reach below it leaves a head beta(z_r) < 0, so nothing flows although the paper's column
/// would (docs/model.md §16).
#[test]
fn an_arrest_below_the_reach_and_no_flow_above_it() {
    // q = 1.17 > 1 with mu K_w/B = 0.5 < 1: beta < 0 near the base, > 0 higher up.
    let arresting = "type = \"quasi_static\"\nmu = 0.1\nalpha = 8.0";
    let z0 = 0.2;
    let paper = solve(&cylinder(z0, arresting, "", ""));
    assert_eq!(paper.outcome(), Outcome::Arrested);
    let z_star = paper.residual_mass() / (RHO_B * silo_area());
    let above = solve(&cylinder(z0, arresting, "", "head_reach = 8.0"));
    assert!(8.0 * H > z_star && 8.0 * H < z0);
    assert_eq!(above.outcome(), Outcome::Arrested);
    assert!(rel(above.residual_mass(), paper.residual_mass()) < 1e-13);
    let below_reach = 0.5 * z_star / H;
    let stuck = solve(&cylinder(
        z0,
        arresting,
        "",
        &format!("head_reach = {below_reach}"),
    ));
    assert_eq!(stuck.outcome(), Outcome::NoFlow);
    assert_eq!(stuck.residual_mass(), stuck.initial_mass());
    assert_eq!(stuck.discharge_time(), 0.0);
    assert_eq!(stuck.flow_rate_at(1.0), 0.0);
}

/// gravity = outflow + dissipated (Appendix B): above the reach the friction is that of the
/// column z_r tall (the budget at M_r) and the plug above it dissipates g (z - z_r) per kilogram.
#[test]
fn the_energy_budget_closes_above_the_reach() {
    let model = cylinder(0.049, PAPER_FRICTION, "", "head_reach = 2.0")
        .resolve()
        .unwrap();
    let z_r = 2.0 * H;
    let m_r = RHO_B * silo_area() * z_r;
    let at_reach = PowerBudget::at(&model, m_r);
    assert_eq!(at_reach.dissipated_above_reach, 0.0);
    for mass in [0.9, 0.5, 0.3].map(|f| f * model.initial_flowing_mass()) {
        let b = PowerBudget::at(&model, mass);
        let z = mass / (RHO_B * silo_area());
        assert!(rel(b.dissipated_above_reach_per_flow_rate, G * (z - z_r)) < 1e-13);
        let balance = b.outflow_power + b.dissipated_power;
        assert!(rel(b.gravity_power, balance) < 1e-13, "{mass}");
        assert!(rel(b.flow_rate, at_reach.flow_rate) < 1e-15);
        assert!(rel(b.dissipated_upper, at_reach.dissipated_upper) < 1e-15);
        assert!(rel(b.dissipated_converging, at_reach.dissipated_converging) < 1e-15);
    }
    let below = PowerBudget::at(&model, 0.5 * m_r);
    assert_eq!(below.dissipated_above_reach, 0.0);
    assert!(
        rel(
            below.gravity_power,
            below.outflow_power + below.dissipated_power
        ) < 1e-13
    );
}

/// Under mu(I) too: above the reach the friction coefficient is the column z_r tall's at the
/// plateau's rate, so the budget closes with the friction taken at z_r (taken at the free
/// surface's height it would miss by about 1e-4).
#[test]
fn the_energy_budget_closes_above_the_reach_under_mu_i() {
    let model = cylinder(0.049, MU_I, "", "head_reach = 2.0")
        .resolve()
        .unwrap();
    let m_r = RHO_B * silo_area() * 2.0 * H;
    let at_reach = PowerBudget::at(&model, m_r);
    for mass in [0.9, 0.5, 0.3].map(|f| f * model.initial_flowing_mass()) {
        let b = PowerBudget::at(&model, mass);
        let balance = b.outflow_power + b.dissipated_power;
        assert!(
            rel(b.gravity_power, balance) < 1e-12,
            "{mass}: {}",
            rel(b.gravity_power, balance)
        );
        assert!(rel(b.dissipated_upper, at_reach.dissipated_upper) < 1e-12);
    }
}

/// With a stagnant heap the reach counts from the false floor z_f (§15): Q = K sqrt(min(z_f,
/// z_r)) without dissipation, and the heap stays.
#[test]
fn the_reach_stands_on_the_heaps_false_floor() {
    let discharge = solve(&cylinder(
        0.049,
        NONE,
        "tan_repose = 0.3",
        "head_reach = 1.5",
    ));
    let model = discharge.model();
    let heap = model.stagnant_mass;
    assert!(heap > 0.0);
    let (z_r, k) = (1.5 * H, torricelli_scale());
    let column = RHO_B * silo_area();
    for flowing in [0.6, 0.1, 0.01].map(|f| f * model.initial_flowing_mass()) {
        let z = flowing / column;
        let expected = k * z.min(z_r).sqrt();
        assert!(rel(model.silo_flow_rate(heap + flowing), expected) < 1e-14);
    }
    assert_eq!(discharge.outcome(), Outcome::Heaped);
    assert!(rel(discharge.residual_mass(), heap) < 1e-15);
    let z_f = model.initial_height;
    let tau = column / k;
    let expected = column * (z_f - z_r) / (k * z_r.sqrt()) + 2.0 * tau * z_r.sqrt();
    assert!(rel(discharge.discharge_time(), expected) < 1e-12);
}

/// The classic explicit methods solve the part below the reach as they solve the paper's model
/// filled to z_r, after the closed-form plateau; they stop 1e-12 M_r above the empty base.
#[test]
fn a_classic_method_solves_below_the_reach_as_the_papers_column() {
    let options = SolverOptions {
        method: Method::DormandPrince,
        tolerance: 1e-10,
        ..SolverOptions::default()
    };
    let solve_with = |scene: Scene| Discharge::solve_with(&scene.resolve().unwrap(), options);
    let z_r = 1.5 * H;
    let bounded = solve_with(cylinder(0.049, NONE, "", "head_reach = 1.5")).unwrap();
    let from_reach = solve_with(cylinder(z_r, NONE, "", "")).unwrap();
    let k = torricelli_scale();
    let t_r = RHO_B * silo_area() * (0.049 - z_r) / (k * z_r.sqrt());
    assert!(rel(bounded.discharge_time(), t_r + from_reach.discharge_time()) < 1e-14);
    assert!(rel(bounded.classic_stop_mass(), from_reach.classic_stop_mass()) < 1e-14);
    assert_eq!(bounded.method(), Method::DormandPrince);
    // Within the method's own error of the closed form (Torricelli's 2 tau sqrt(z_r) below).
    let tau = RHO_B * silo_area() / k;
    assert!(rel(bounded.discharge_time(), t_r + 2.0 * tau * z_r.sqrt()) < 1e-5);
}

/// `fit discharge --free head_reach` recovers lambda from a curve made with the closed form of
/// the plateau and Torricelli's drain (lambda = 1.5), starting from 3.
#[test]
fn the_fit_recovers_the_reach() {
    let z0 = 0.049;
    let z_r = 1.5 * H;
    let (area, k) = (silo_area(), torricelli_scale());
    let tau = RHO_B * area / k;
    let t_r = RHO_B * area * (z0 - z_r) / (k * z_r.sqrt());
    let end = t_r + 2.0 * tau * z_r.sqrt();
    let times: Vec<f64> = (0..400).map(|i| end * f64::from(i) / 400.0).collect();
    let masses = times
        .iter()
        .map(|&t| {
            let z = if t <= t_r {
                z0 - k * z_r.sqrt() * t / (RHO_B * area)
            } else {
                (z_r.sqrt() - (t - t_r) / (2.0 * tau)).powi(2)
            };
            RHO_B * area * z
        })
        .collect();
    let curve = Curve {
        name: "synthetic".into(),
        scene: cylinder(z0, NONE, "", "head_reach = 3.0"),
        times,
        masses,
    };
    let fit = fit_discharge(&[curve], &["head_reach"], (0.95, 0.01)).unwrap();
    let reach = fit.parameter("head_reach").unwrap().value;
    assert!(rel(reach, 1.5) < 1e-6, "{reach}");
}

#[test]
fn a_reach_is_refused_with_inertia_a_bare_load_or_out_of_range() {
    let refused_as = |scene: Scene, field: &str| {
        let error = scene.resolve().unwrap_err().to_string();
        assert!(error.contains(field), "{error}");
        error
    };
    let refused = |scene: Scene| refused_as(scene, "balance.head_reach");
    let inertia = refused(cylinder(
        0.049,
        PAPER_FRICTION,
        "",
        "inertia = true\nhead_reach = 2.0",
    ));
    assert!(inertia.contains("inertia"), "{inertia}");
    let loaded = text(0.049, PAPER_FRICTION, "", "head_reach = 2.0")
        + "[load]\ntype = \"overweight\"\nmass = 0.1\n";
    // A load passes a reach only as docs/model.md §20 says, with its reference pressure.
    let bare = refused_as(parse(&loaded), "load.reach_reference_pressure");
    assert!(bare.contains("§20"), "{bare}");
    for value in ["0.0", "-1.0", "1e5", "nan"] {
        refused(cylinder(
            0.049,
            PAPER_FRICTION,
            "",
            &format!("head_reach = {value}"),
        ));
    }
}
