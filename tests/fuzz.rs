//! Fuzzing the scene parser, the solver and the data readers with proptest: whatever comes in,
//! a clear error or a finite result; never a panic, a hang or a NaN in an output.
//!
//! CI runs a bounded number of cases; a longer run:
//! `SILOFLOW_FUZZ_CASES=100000 cargo test --release --test fuzz`.

use proptest::prelude::*;
use siloflow::core::{
    CurvePoint, DEFAULT_SCENE, Discharge, Method, PowerBudget, Scene, SolverOptions, Summary,
};

fn config(default: u32) -> ProptestConfig {
    let cases = std::env::var("SILOFLOW_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Numbers as TOML writes them, the awkward ones included.
fn any_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        Just("0.0".to_owned()),
        Just("-0.0".to_owned()),
        Just("1e-300".to_owned()),
        Just("1e300".to_owned()),
        Just("-1.0".to_owned()),
        Just("\"text\"".to_owned()),
        (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
        (-30i32..30, 1.0f64..10.0).prop_map(|(e, m)| format!("{m:?}e{e}")),
    ]
}

/// The numeric lines of the default scene: (line prefix to replace).
const FIELDS: [&str; 14] = [
    "diameter = 0.030 ",
    "fill_height = 0.30 ",
    "grain_diameter = 0.001 ",
    "bulk_density = 1475.0 ",
    "particle_density = 2500.0 ",
    "gravity = 9.81 ",
    "diameter = 0.006 ",
    "k = 1.72 ",
    "density_ratio = 0.5 ",
    "tan_delta = 0.204 ",
    "wall_friction = 0.5 ",
    "mu = 0.2 ",
    "alpha = 2.5 ",
    "type = \"walters\" ",
];

fn mutated_scene() -> impl Strategy<Value = String> {
    proptest::collection::vec((0..FIELDS.len(), any_number()), 1..5).prop_map(|changes| {
        let mut text = DEFAULT_SCENE.to_owned();
        for (field, value) in changes {
            let key = FIELDS[field].split(" = ").next().unwrap_or_default();
            text = text.replacen(FIELDS[field], &format!("{key} = {value} "), 1);
        }
        text
    })
}

/// Every output of a solved scene is finite, masses are non-negative, and M(t) never rises.
fn check_outputs(scene: &Scene, options: SolverOptions) -> Result<(), TestCaseError> {
    let Ok(model) = scene.resolve() else {
        return Ok(());
    };
    for fraction in [0.0, 1e-9, 0.5, 1.0, 2.0] {
        let m = fraction * model.initial_flowing_mass();
        let q = model.flow_rate(m);
        prop_assert!(q.is_finite() && q >= 0.0, "Q({m}) = {q}");
        let point = serde_json::to_value(CurvePoint::at(&model, m)).unwrap();
        prop_assert!(
            point.as_object().unwrap().values().all(|v| !v.is_null()),
            "{point}"
        );
        let budget = serde_json::to_value(PowerBudget::at(&model, m)).unwrap();
        prop_assert!(
            budget.as_object().unwrap().values().all(|v| !v.is_null()),
            "{budget}"
        );
    }
    let Ok(discharge) = Discharge::solve_with(&model, options) else {
        return Ok(());
    };
    let summary = serde_json::to_value(Summary::new(&discharge)).unwrap();
    prop_assert!(
        summary.as_object().unwrap().values().all(|v| !v.is_null()),
        "{summary}"
    );
    let end = discharge.discharge_time();
    prop_assert!(end.is_finite() && end >= 0.0);
    let mut previous = f64::INFINITY;
    for i in 0..=50 {
        let t = 1.2 * end * f64::from(i) / 50.0;
        let (m, q) = (discharge.mass_at(t), discharge.flow_rate_at(t));
        prop_assert!(
            m.is_finite() && m >= 0.0 && m <= previous * (1.0 + 1e-12),
            "M({t}) = {m} after {previous}"
        );
        prop_assert!(q.is_finite() && q >= 0.0, "Q({t}) = {q}");
        previous = m;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(192))]

    /// Arbitrary text: the parser answers, it never panics.
    #[test]
    fn arbitrary_text_never_panics(text in "[a-z_\\[\\]=. \"0-9\\n#+-]{0,300}") {
        let _ = Scene::load(&text);
    }

    /// The default scene with awkward numbers in its fields: an error naming a field, or finite
    /// outputs.
    #[test]
    fn mutated_scenes_give_errors_or_finite_outputs(text in mutated_scene()) {
        match Scene::load(&text) {
            Err(error) => prop_assert!(!error.to_string().is_empty()),
            Ok((scene, _)) => check_outputs(&scene, scene.solver)?,
        }
    }

    /// Every method on scenes that flow or not, at tolerances each handles in bounded work.
    #[test]
    fn every_method_gives_finite_outputs(
        text in mutated_scene(),
        method in prop::sample::select(vec![Method::Auto, Method::Quadrature, Method::Regularised, Method::DormandPrince, Method::FixedStep]),
        tolerance in prop::sample::select(vec![1e-4, 1e-6]),
    ) {
        if let Ok((scene, _)) = Scene::load(&text) {
            check_outputs(&scene, SolverOptions { method, tolerance, ..SolverOptions::default() })?;
        }
    }

    /// The inertial balance on the same awkward scenes, with loads: finite outputs or an error.
    #[test]
    fn inertial_scenes_give_finite_outputs(text in mutated_scene(), overweight in prop::sample::select(vec![0.0, 0.05, 10.0])) {
        if let Ok((mut scene, _)) = Scene::load(&text) {
            scene.balance.inertia = true;
            scene.load = Some(Box::new(siloflow::core::Overweight::new(overweight)));
            check_outputs(&scene, SolverOptions { tolerance: 1e-4, ..SolverOptions::default() })?;
        }
    }

    /// Data readers on arbitrary bytes: an error or a table, never a panic.
    #[test]
    fn data_readers_never_panic(text in "[a-z_,0-9.e+\\- \\n#]{0,300}") {
        let dir = std::env::temp_dir().join(format!("siloflow-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("data.txt");
        std::fs::write(&path, &text).unwrap();
        let _ = siloflow::fit::data::Table::read(&path);
        let _ = siloflow::fit::data::DemRun::read(&path, 1.3e-6, 2e-4, 9.81);
    }
}
