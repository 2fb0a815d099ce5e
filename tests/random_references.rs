//! A seeded random set of scenes against 40-digit mpmath (`siloflow_references::RANDOM_SCENES`,
//! written by `tools/reference/random_scenes.py` with hard_cases.py's textbook model, independent
//! of the Rust code): cylinders and boxes (squares, slots, plates of their own friction), every
//! slice law in both states, loads, quasi-static or no dissipation. At tolerance 1e-12 every
//! outcome must match, and the discharge time, the residual mass and M(t) at three times must lie
//! within `ALLOWED` of the reference; the worst errors are printed.

use serde_json::Value;
use siloflow::core::{Discharge, Scene};

/// Relative error allowed in the discharge time, and in the masses relative to M0.
const ALLOWED: f64 = 1e-12;

#[test]
fn random_scenes_match_their_high_precision_references() {
    let doc: Value = serde_json::from_str(siloflow_references::RANDOM_SCENES).unwrap();
    let number = |v: &Value| v.as_f64().unwrap();
    let (mut worst_time, mut worst_mass) = (0.0f64, 0.0f64);
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 50, "{} cases", cases.len());
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let (_, model) = Scene::load(case["scene"].as_str().unwrap()).unwrap();
        let discharge = Discharge::solve(&model, 1e-12).unwrap();
        assert_eq!(
            serde_json::to_value(discharge.end().outcome).unwrap(),
            case["outcome"],
            "{name}"
        );
        let m0 = number(&case["initial_mass"]);
        assert!(
            (model.initial_flowing_mass() / m0 - 1.0).abs() <= 4.0 * f64::EPSILON,
            "{name}"
        );
        let residual = (discharge.residual_mass() - number(&case["residual_mass"])).abs() / m0;
        worst_mass = worst_mass.max(residual);
        let time = number(&case["discharge_time"]);
        let error = if time == 0.0 {
            discharge.discharge_time()
        } else {
            (discharge.discharge_time() / time - 1.0).abs()
        };
        worst_time = worst_time.max(error);
        assert!(error <= ALLOWED, "{name}: discharge time off by {error:e}");
        for sample in case["samples"].as_array().unwrap() {
            let (t, m) = (number(&sample["time"]), number(&sample["mass"]));
            let error = (discharge.mass_at(t) - m).abs() / m0;
            worst_mass = worst_mass.max(error);
            assert!(error <= ALLOWED, "{name}: M({t}) off by {error:e} M0");
        }
        assert!(
            residual <= ALLOWED,
            "{name}: residual mass off by {residual:e} M0"
        );
    }
    println!(
        "{} scenes: worst discharge time {worst_time:e}, worst mass {worst_mass:e} M0",
        cases.len()
    );
}
