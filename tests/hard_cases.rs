//! The hard cases of the discharge, one test each, generated from one table:
//! `siloflow_references::HARD_CASES` (crates/references/data/hard_cases.json) holds every scene (TOML), the outcome the model reference
//! (docs/model.md §6) predicts for it, and its discharge time and M(t) samples from 40-digit
//! mpmath (`python3 tools/reference/hard_cases.py` regenerates them, independently of the Rust
//! code). Every case also checks: no NaN, no negative mass, M(t) never increasing, no output past
//! the end. A few cases add a check of their own (closed forms, scaling laws).

use serde_json::Value;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, Scene, Summary};

const REFERENCES: &str = siloflow_references::HARD_CASES;

/// Relative error allowed in the discharge time and in M(t)/M0 at the default tolerance.
const ALLOWED: f64 = 1e-11;

fn reference(name: &str) -> Value {
    let doc: Value = serde_json::from_str(REFERENCES).unwrap();
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no reference for {name}"))
        .clone()
}

fn number(value: &Value) -> f64 {
    value.as_f64().unwrap()
}

/// Solve the reference scene `name`, check it against the reference, and return the discharge.
fn hard_case(name: &str, outcome: Outcome) -> Discharge {
    let reference = reference(name);
    assert_eq!(
        reference["outcome"],
        serde_json::to_value(outcome).unwrap(),
        "the reference predicts another outcome"
    );
    let (_, model) = Scene::load(reference["scene"].as_str().unwrap()).unwrap();
    let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
    assert_eq!(discharge.end().outcome, outcome);
    let m0 = model.initial_flowing_mass();
    assert!((discharge.residual_mass() - number(&reference["residual_mass"])).abs() <= 1e-12 * m0);
    let time = number(&reference["discharge_time"]);
    if time == 0.0 {
        assert_eq!(discharge.discharge_time(), 0.0);
    } else {
        let error = (discharge.discharge_time() / time - 1.0).abs();
        assert!(error <= ALLOWED, "{name}: discharge time off by {error:e}");
    }
    for sample in reference["samples"].as_array().unwrap() {
        let (t, m) = (number(&sample["time"]), number(&sample["mass"]));
        let error = (discharge.mass_at(t) - m).abs() / m0;
        assert!(error <= ALLOWED, "{name}: M({t}) off by {error:e} M0");
    }
    sane(&discharge);
    discharge
}

/// Finite, non-negative, non-increasing M(t) and finite Q(t), up to past the end; a summary
/// with no NaN (serde_json writes NaN as null).
fn sane(discharge: &Discharge) {
    let end = discharge.discharge_time();
    let mut previous = f64::INFINITY;
    for i in 0..=500 {
        let t = 1.1 * end * i as f64 / 500.0 + i as f64 * 1e-3;
        let (m, q) = (discharge.mass_at(t), discharge.flow_rate_at(t));
        assert!(m.is_finite() && m >= 0.0 && m <= previous, "M({t}) = {m}");
        assert!(q.is_finite() && q >= 0.0, "Q({t}) = {q}");
        previous = m;
    }
    let summary = serde_json::to_value(Summary::new(discharge)).unwrap();
    for (key, value) in summary.as_object().unwrap() {
        assert!(!value.is_null(), "{key} is not finite");
    }
}

/// One test per reference case: `name => outcome`, with an optional check of its own.
macro_rules! hard_cases {
    ($($name:ident => $outcome:ident $(, $check:expr)?;)*) => {
        $(
            #[test]
            fn $name() {
                let _discharge = hard_case(stringify!($name), Outcome::$outcome);
                $(($check)(&_discharge);)?
            }
        )*

        /// Every case of the table has its test, and no test names a case the table lacks.
        #[test]
        fn every_reference_case_has_a_test() {
            let doc: Value = serde_json::from_str(REFERENCES).unwrap();
            let mut table: Vec<&str> = doc["cases"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["name"].as_str().unwrap())
                .collect();
            let mut tested = vec![$(stringify!($name)),*];
            table.sort_unstable();
            tested.sort_unstable();
            assert_eq!(table, tested);
        }
    };
}

hard_cases! {
    default => Emptied;
    loaded_emptying => Emptied, loaded_flow_rate_at_the_base;
    arrest_midway => Arrested, flow_stops_at_the_residual_mass;
    no_flow => NoFlow;
    near_asymptotic => Emptied, |d: &Discharge| {
        // Exact binary inputs make q = 2 (1/8)(8 - 2^-27)(1/2) = 1 - 2^-30 exactly.
        assert_eq!(d.model().converging_friction_number(), 1.0 - 2f64.powi(-30));
    };
    asymptotic => Asymptotic, |d: &Discharge| {
        assert_eq!(d.model().converging_friction_number(), 1.0);
        let m0 = d.model().initial_flowing_mass();
        assert!((d.residual_mass() / (1e-9 * m0) - 1.0).abs() < 1e-15);
        assert!(!d.end().outcome.is_arrested());
    };
    blocked => Blocked;
    nearly_blocked_flowing => Emptied, |d: &Discharge| {
        // h = 1.92 - 1.72 = 0.2 mm; the default material stops flowing at about 0.16 mm (§6).
        assert!((d.model().orifice.effective_size - 2e-4).abs() < 1e-15);
    };
    nearly_blocked_stopped => NoFlow;
    tall_fill => Emptied;
    tall_just_flowing => Emptied;
    tall_not_flowing => NoFlow;
    shallow_fill => Emptied;
    narrow_silo => Emptied;
    wide_silo => Emptied;
    powder => Emptied, |d: &Discharge| {
        // Every length times 1e-3: times scale as sqrt(1e-3) (dimensional analysis).
        let expected = number(&reference("default")["discharge_time"]) * 1e-3f64.sqrt();
        assert!((d.discharge_time() / expected - 1.0).abs() < 1e-12);
    };
    rocks => Emptied, |d: &Discharge| {
        // Every length times 100: times scale as 10.
        let expected = number(&reference("default")["discharge_time"]) * 10.0;
        assert!((d.discharge_time() / expected - 1.0).abs() < 1e-12);
    };
    frictionless_wall => Emptied, |d: &Discharge| {
        assert_eq!(d.model().stresses.coefficients.redirection_factor, 0.0);
    };
    nearly_frictionless_wall => Emptied;
    square_orifice => Emptied;
    inviscid => Emptied;
    dominant_load => Emptied;
    walker => Emptied;
    walker_smooth_wall => Emptied;
    walker_active => Emptied;
    walters_active => Emptied;
    janssen_jaky => Emptied;
    janssen_ratio => Emptied;
    applied_pressure => Emptied, loaded_flow_rate_at_the_base;
    vanishing_pressure => Emptied, tends_to_the_unloaded_case;
    vanishing_overweight => Emptied, tends_to_the_unloaded_case;
    tall_loaded => Emptied;
    mu_i_emptied => Emptied;
    mu_i_arrested => Arrested;
}

/// docs/model.md §6: a loaded silo with q < 1 empties with
/// Q(0) = sqrt(2) rho_o A_o sqrt(P_t (1 - q)/rho_b), from the scene's own numbers.
fn loaded_flow_rate_at_the_base(discharge: &Discharge) {
    let model = discharge.model();
    let (rho_b, h, ds, r) = (1475.0, 0.006 - 1.72 * 0.001, 0.03, 0.5);
    let area = std::f64::consts::PI * ds * ds / 4.0;
    let top_pressure = match discharge.model().overweight_mass {
        0.0 => 500.0,
        mass => mass * 9.81 / area,
    };
    let q = 2.0 * 0.2 * 2.5 * (1.0 - h / ds);
    let orifice_area = std::f64::consts::PI * h * h / 4.0;
    let expected =
        2f64.sqrt() * r * rho_b * orifice_area * (top_pressure * (1.0 - q) / rho_b).sqrt();
    assert!((model.flow_rate(0.0) / expected - 1.0).abs() < 1e-12);
    let just_before = discharge.flow_rate_at(discharge.discharge_time() * (1.0 - 1e-9));
    assert!((just_before / expected - 1.0).abs() < 1e-6);
}

fn flow_stops_at_the_residual_mass(discharge: &Discharge) {
    let model = discharge.model();
    let residual = discharge.residual_mass();
    assert_eq!(model.flow_rate(residual * (1.0 - 1e-9)), 0.0);
    assert!(model.flow_rate(residual * (1.0 + 1e-6)) > 0.0);
    assert!(discharge.end().outcome.is_arrested());
}

/// A vanishing load tends to the unloaded default scene: T(p) - T(0) ~ sqrt(p) (the load only
/// shortens the last stretch, where Q ~ sqrt(z + p) instead of sqrt(z)).
fn tends_to_the_unloaded_case(discharge: &Discharge) {
    let unloaded = number(&reference("default")["discharge_time"]);
    assert!((discharge.discharge_time() / unloaded - 1.0).abs() < 1e-8);
}
