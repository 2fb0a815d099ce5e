//! The paper's numbers (model notes §9), an independent textbook evaluation of Eq. (8), and
//! discharge times against 50-digit mpmath references (`tools/reference/discharge_times.py`).

mod common;

use std::f64::consts::PI;

use common::{Params, rel, textbook_flow_rate, with_friction};
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, Scene, Square};

#[test]
fn initial_flow_rate_matches_the_textbook_equation_8() {
    let model = Scene::paper().resolve().unwrap();
    let m0 = model.initial_mass();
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
            let m = fraction * model.initial_mass();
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
    assert!(
        discharge.evaluations() <= 200,
        "{}",
        discharge.evaluations()
    );
}
