//! The paper's numbers (docs/model.md §9), an independent textbook evaluation of Eq. (8), and
//! discharge times against 50-digit mpmath references (`tools/reference/discharge_times.py`).

mod common;

use std::f64::consts::PI;

use common::{Params, rel, textbook_flow_rate, with_friction};
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, Scene, Square};

#[test]
fn initial_flow_rate_matches_the_textbook_equation_8() {
    let model = Scene::paper().resolve().unwrap();
    let m0 = model.initial_flowing_mass();
    let q0 = model.flow_rate(m0);
    assert!(rel(q0, textbook_flow_rate(&Params::paper(), m0)) < 1e-9);
    // 50-digit mpmath value of the same formula (tools/reference/discharge_times.py).
    assert!(rel(q0, 0.0030113002418346164) < 1e-14);
    // Model notes §9: Q(M0) = 0.003011 kg/s.
    assert!((q0 - 0.003011).abs() < 5e-7);
}

#[test]
fn textbook_agreement_along_the_discharge_and_for_other_scenes() {
    for p in [
        Params::paper(),
        Params {
            orifice_diameter: 0.01,
            wall_friction: 0.15,
            mu: 0.14,
            ..Params::paper()
        },
        Params {
            silo_diameter: 0.1,
            fill_height: 2.0,
            tan_delta: 0.6,
            mu: 0.3,
            alpha: 1.0,
            ..Params::paper()
        },
    ] {
        let model = p.model();
        for fraction in [1.0, 0.5, 0.1, 0.01] {
            let m = fraction * model.initial_flowing_mass();
            assert!(
                rel(model.flow_rate(m), textbook_flow_rate(&p, m)) < 1e-9,
                "{p:?} at {fraction}"
            );
        }
    }
}

#[test]
fn paper_anchors() {
    let model = Scene::paper().resolve().unwrap();
    let c = model.stresses.coefficients;
    assert!((c.tan_phi - 0.19988).abs() < 5e-6);
    assert!((c.redirection_factor - 0.25099).abs() < 5e-6);
    // C = pi sqrt(2)/8 = 0.5554 for a circle with r = 0.5.
    assert!(rel(model.beverloo_prefactor(), PI * 2f64.sqrt() / 8.0) < 1e-15);
    // Beverloo with C = 0.5554, k = 1.72 at D_o = 6 d: 0.003075 kg/s.
    assert!((model.beverloo_flow_rate() - 0.003075).abs() < 5e-7);
    // A square orifice has C = sqrt(2)/2 for r = 0.5.
    let mut square = Scene::paper();
    square.orifice = Box::new(Square::new(0.01));
    assert!(
        rel(
            square.resolve().unwrap().beverloo_prefactor(),
            2f64.sqrt() / 2.0
        ) < 1e-15
    );
}

/// (scene, outcome, end height (m), discharge time (s)) from tools/reference/discharge_times.py.
fn references() -> Vec<(Scene, Outcome, f64, f64)> {
    let mut square = Scene::paper();
    square.orifice = Box::new(Square::new(0.010));
    vec![
        (Scene::paper(), Outcome::Emptied, 0.0, 116.89998002636366385),
        (
            with_friction(0.19, 3.5),
            Outcome::Arrested,
            0.11193656344428311862,
            88.782647270223722648,
        ),
        (
            with_friction(0.0, 0.0),
            Outcome::Emptied,
            0.0,
            24.301108729285753878,
        ),
        (square, Outcome::Emptied, 0.0, 17.571443630164045299),
    ]
}

#[test]
fn discharge_times_match_high_precision_references() {
    for (scene, outcome, end_height, time) in references() {
        let discharge = Discharge::solve(&scene.resolve().unwrap(), DEFAULT_TOLERANCE).unwrap();
        assert_eq!(discharge.end().outcome, outcome);
        assert!(
            (discharge.end().height - end_height).abs() <= 1e-15 * (1.0 + end_height),
            "{scene:?}"
        );
        assert!(
            rel(discharge.discharge_time(), time) < 1e-12,
            "{}",
            rel(discharge.discharge_time(), time)
        );
    }
}

#[test]
fn default_scene_meets_the_evaluation_budget() {
    let discharge =
        Discharge::solve(&Scene::paper().resolve().unwrap(), DEFAULT_TOLERANCE).unwrap();
    let evaluations = discharge.evaluations();
    // A quadrature: flow rates only, no Jacobian, no factorisation.
    assert!(evaluations.rate <= 200, "{evaluations:?}");
    assert_eq!((evaluations.jacobian, evaluations.factorisations), (0, 0));
}

#[test]
fn tall_column_limit_is_equation_17() {
    // Eq. (17) as printed, with the effective orifice size h in place of D_o:
    // Q = (pi sqrt(2)/4) rho_o sqrt(g) h^2 [z (1 - mu/tan(phi)) + (mu R_s/(2B))(1/tan(phi) - 2 alpha)
    //     + alpha mu h/(2B)]^{1/2}.
    let model = Scene::paper().resolve().unwrap();
    let c = model.stresses.coefficients;
    let (mu, alpha, b, tan_phi) = (0.2, 2.5, c.redirection_factor, c.tan_phi);
    let h = model.orifice.effective_size;
    let eq17 = |z: f64| {
        let inner = z * (1.0 - mu / tan_phi)
            + mu * 0.015 / (2.0 * b) * (1.0 / tan_phi - 2.0 * alpha)
            + alpha * mu * h / (2.0 * b);
        PI * 2f64.sqrt() / 4.0 * 0.5 * 1475.0 * 9.81f64.sqrt() * h * h * inner.sqrt()
    };
    for z in [0.3, 2.0, 5.0] {
        assert!(rel(model.tall_column_flow_rate(z).unwrap(), eq17(z)) < 1e-12);
    }
    // Deep in the column (x = 4 B z/D_s = 67 at z = 2 m) Eq. (8) has reached its limit.
    assert!(rel(model.balance.flow_rate(2.0), eq17(2.0)) < 1e-12);
    // Model notes §6: with mu = 0.2 nothing flows above a fill of 7.33 m.
    let stop = 7.33;
    assert!(model.tall_column_flow_rate(stop - 0.01).unwrap() > 0.0);
    assert_eq!(model.tall_column_flow_rate(stop + 0.01), Some(0.0));
}

#[test]
fn frictionless_wall_has_no_tall_column_limit() {
    let mut scene = Scene::paper();
    scene.pressure = Box::new(siloflow::pressure::Walters::new(0.204, 0.0));
    assert_eq!(scene.resolve().unwrap().tall_column_flow_rate(0.3), None);
}

#[test]
fn blocked_orifice_reports_the_documented_values() {
    let mut scene = Scene::paper();
    scene.orifice = Box::new(siloflow::core::Circle::new(0.0015)); // h = 1.5 - 1.72 mm < 0
    let model = scene.resolve().unwrap();
    let summary =
        siloflow::core::Summary::new(&Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap());
    assert_eq!(summary.outcome, siloflow::core::Outcome::Blocked);
    assert!(summary.arrested);
    assert_eq!(
        (
            summary.orifice_area,
            summary.beverloo_flow_rate,
            summary.discharge_time
        ),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(summary.residual_mass, summary.initial_mass);
    assert!((summary.effective_orifice_size - (0.0015 - 0.00172)).abs() < 1e-18);
    assert_eq!(summary.initial_flow_rate, 0.0);
}
