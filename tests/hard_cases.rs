//! The hard cases of the discharge, one test each: the scene, its expected outcome (model notes
//! §6 predicts each), and the discharge time and M(t) against the 50-digit mpmath references of
//! `tests/data/hard_cases.json` (`python3 tools/reference/hard_cases.py` regenerates them).
//! Every case also checks: no NaN, no negative mass, M(t) never increasing, no output past the end.

use serde_json::Value;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, Scene, Summary};

const REFERENCES: &str = include_str!("data/hard_cases.json");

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

/// Solve `scene`, check it against the reference `name`, and return the discharge.
fn hard_case(name: &str, outcome: Outcome, scene: &str) -> Discharge {
    let reference = reference(name);
    assert_eq!(
        reference["scene"].as_str(),
        Some(scene),
        "test and reference scenes differ"
    );
    assert_eq!(
        reference["outcome"],
        outcome.name(),
        "the reference predicts another outcome"
    );
    let (_, model) = Scene::load(scene).unwrap();
    let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
    assert_eq!(discharge.end().outcome, outcome);
    let m0 = model.initial_mass();
    assert!((discharge.residual_mass() - number(&reference["residual_mass"])).abs() <= 1e-12 * m0);
    let time = number(&reference["discharge_time"]);
    if time == 0.0 {
        assert_eq!(discharge.discharge_time(), 0.0);
    } else {
        let error = (discharge.discharge_time() / time - 1.0).abs();
        assert!(error <= 1e-10, "{name}: discharge time off by {error:e}");
    }
    for sample in reference["samples"].as_array().unwrap() {
        let (t, m) = (number(&sample["time"]), number(&sample["mass"]));
        let error = (discharge.mass_at(t) - m).abs() / m0;
        assert!(error <= 1e-10, "{name}: M({t}) off by {error:e} M0");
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

/// The paper's silo: empties, Q ~ sqrt(M) at the end.
#[test]
fn default() {
    hard_case(
        "default",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// A 50 g overweight: empties with Q(0) > 0.
#[test]
fn loaded_emptying() {
    let discharge = hard_case(
        "loaded_emptying",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5

[load]
type = "overweight"
mass = 0.05
"#,
    );
    // Model notes §6: a loaded silo with q < 1 empties with
    // Q(0) = sqrt(2) rho_o A_o sqrt(P_t (1 - q)/rho_b).
    let model = discharge.model();
    let (rho_b, h, ds) = (1475.0, 0.006 - 1.72 * 0.001, 0.03);
    let area = std::f64::consts::PI * ds * ds / 4.0;
    let top_pressure = 0.05 * 9.81 / area;
    let q = 2.0 * 0.2 * 2.5 * (1.0 - h / ds);
    let orifice_area = std::f64::consts::PI * h * h / 4.0;
    let expected =
        2f64.sqrt() * 0.5 * rho_b * orifice_area * (top_pressure * (1.0 - q) / rho_b).sqrt();
    assert!((model.flow_rate(0.0) / expected - 1.0).abs() < 1e-12);
    let just_before = discharge.flow_rate_at(discharge.discharge_time() * (1.0 - 1e-9));
    assert!((just_before / expected - 1.0).abs() < 1e-6);
}

/// Q > 1: arrest at M* (mu = 0.19, alpha = 3.5).
#[test]
fn arrest_midway() {
    let discharge = hard_case(
        "arrest_midway",
        Outcome::Arrested,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.19
alpha = 3.5
"#,
    );
    let model = discharge.model();
    let residual = discharge.residual_mass();
    assert_eq!(model.flow_rate(residual * (1.0 - 1e-9)), 0.0);
    assert!(model.flow_rate(residual * (1.0 + 1e-6)) > 0.0);
    assert!(discharge.end().outcome.is_arrested());
}

/// Beta(M0) <= 0 (mu = 0.23).
#[test]
fn no_flow() {
    hard_case(
        "no_flow",
        Outcome::NoFlow,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.23
alpha = 2.5
"#,
    );
}

/// Q = 1 - 2^-30 exactly (exact binary inputs).
#[test]
fn near_asymptotic() {
    let discharge = hard_case(
        "near_asymptotic",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.015
k = 0.0
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.125
alpha = 7.999999992549419
"#,
    );
    // Exact binary inputs make q = 2 (1/8)(8 - 2^-27)(1/2) = 1 - 2^-30 exactly.
    assert_eq!(
        discharge.model().converging_friction_number(),
        1.0 - 2f64.powi(-30)
    );
}

/// Q = 1 exactly, no load: exponential decay to 1e-9 M0.
#[test]
fn asymptotic() {
    let discharge = hard_case(
        "asymptotic",
        Outcome::Asymptotic,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.015
k = 0.0
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.125
alpha = 8.0
"#,
    );
    assert_eq!(discharge.model().converging_friction_number(), 1.0);
    let m0 = discharge.model().initial_mass();
    assert!((discharge.residual_mass() / (1e-9 * m0) - 1.0).abs() < 1e-15);
    assert!(!discharge.end().outcome.is_arrested());
}

/// H = D_o - k d < 0.
#[test]
fn blocked() {
    hard_case(
        "blocked",
        Outcome::Blocked,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.0015
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// H = 0.2 mm: still flows.
#[test]
fn nearly_blocked_flowing() {
    let discharge = hard_case(
        "nearly_blocked_flowing",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.00192
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
    // h = 1.92 - 1.72 = 0.2 mm; the default material stops flowing at about 0.16 mm (§6).
    assert!((discharge.model().orifice.effective_size - 2e-4).abs() < 1e-15);
}

/// H = 0.1 mm: no flow.
#[test]
fn nearly_blocked_stopped() {
    hard_case(
        "nearly_blocked_stopped",
        Outcome::NoFlow,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.00182
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// Z0/D_s = 1e4 with mu = tan(phi): a constant tall-column rate.
#[test]
fn tall_fill() {
    hard_case(
        "tall_fill",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 300.0

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.19988322423023375
alpha = 2.5
"#,
    );
}

/// Default friction, fill 7.32 m (stops flowing above 7.33 m).
#[test]
fn tall_just_flowing() {
    hard_case(
        "tall_just_flowing",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 7.32

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// Default friction, fill 7.34 m.
#[test]
fn tall_not_flowing() {
    hard_case(
        "tall_not_flowing",
        Outcome::NoFlow,
        r#"[silo]
diameter = 0.03
fill_height = 7.34

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// Z0/D_s = 1e-6.
#[test]
fn shallow_fill() {
    hard_case(
        "shallow_fill",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 3e-08

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// D_s/D_o = 1.5.
#[test]
fn narrow_silo() {
    hard_case(
        "narrow_silo",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.009
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// D_s/D_o = 1e4, fill 1 m.
#[test]
fn wide_silo() {
    hard_case(
        "wide_silo",
        Outcome::Emptied,
        r#"[silo]
diameter = 60.0
fill_height = 1.0

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// 1 um grains, everything scaled by 1e-3.
#[test]
fn powder() {
    let discharge = hard_case(
        "powder",
        Outcome::Emptied,
        r#"[silo]
diameter = 3e-05
fill_height = 0.0003

[material]
grain_diameter = 1e-06
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 6e-06
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
    // Every length times 1e-3: times scale as sqrt(1e-3) (dimensional analysis).
    let default = reference("default");
    let expected = default["discharge_time"].as_f64().unwrap() * 1e-3f64.sqrt();
    assert!((discharge.discharge_time() / expected - 1.0).abs() < 1e-12);
}

/// 0.1 m grains, everything scaled by 100.
#[test]
fn rocks() {
    let discharge = hard_case(
        "rocks",
        Outcome::Emptied,
        r#"[silo]
diameter = 3.0
fill_height = 30.0

[material]
grain_diameter = 0.1
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.6
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
    // Every length times 100: times scale as 10.
    let expected = reference("default")["discharge_time"].as_f64().unwrap() * 10.0;
    assert!((discharge.discharge_time() / expected - 1.0).abs() < 1e-12);
}

/// Wall_friction = 0: B = 0, hydrostatic stresses, fill 5 mm.
#[test]
fn frictionless_wall() {
    let discharge = hard_case(
        "frictionless_wall",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.005

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.0

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
    assert_eq!(
        discharge.model().stresses.coefficients.redirection_factor,
        0.0
    );
}

/// Wall_friction = 1e-12, fill 5 mm.
#[test]
fn nearly_frictionless_wall() {
    hard_case(
        "nearly_frictionless_wall",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.005

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 1e-12

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// A 10 mm square orifice.
#[test]
fn square_orifice() {
    hard_case(
        "square_orifice",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "square"
side = 0.01
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "quasi_static"
mu = 0.2
alpha = 2.5
"#,
    );
}

/// Dissipation none: Torricelli.
#[test]
fn inviscid() {
    hard_case(
        "inviscid",
        Outcome::Emptied,
        r#"[silo]
diameter = 0.03
fill_height = 0.3

[material]
grain_diameter = 0.001
bulk_density = 1475.0
particle_density = 2500.0
gravity = 9.81

[orifice]
type = "circle"
diameter = 0.006
k = 1.72
density_ratio = 0.5

[pressure]
type = "walters"
tan_delta = 0.204
wall_friction = 0.5

[dissipation]
type = "none"
"#,
    );
}
