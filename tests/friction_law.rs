//! The grains' friction as a law (`[dissipation] type = "friction_law"`, docs/model.md §18):
//! mu_eff, Beverloo's k and the head's reach lambda saturating in the particle friction. Checked
//! against the closure it generalises (a flat law is the chosen scene, exactly), its two limits
//! (frictionless and saturated grains), its bounds at every friction, and the note that flags an
//! extrapolation.

mod common;

use common::rel;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Scene};

const CHOSEN: &str = include_str!("../examples/scenes/dem_16mm_orifice_zone.toml");

/// The chosen scene without its `[dissipation]` and its reach, for laws to be appended.
fn base() -> String {
    let head = CHOSEN.split("[dissipation]").next().unwrap();
    head.lines()
        .filter(|line| !line.starts_with("head_reach"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A friction law at `mu_p` whose frictionless and saturated values are (mu, k, lambda).
fn law(mu_p: f64, frictionless: [f64; 3], saturated: [f64; 3], calibrated: &str) -> Scene {
    let [mu0, k0, l0] = frictionless;
    let [mu1, k1, l1] = saturated;
    let text = format!(
        "{}\n[dissipation]\ntype = \"friction_law\"\nparticle_friction = {mu_p}\n\
         mu_frictionless = {mu0}\nmu_saturated = {mu1}\nk_frictionless = {k0}\nk_saturated = {k1}\n\
         reach_frictionless = {l0}\nreach_saturated = {l1}\nfriction_scale = 0.1\nalpha = 2.5\n\
         {calibrated}",
        base()
    );
    Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The chosen closure with its own mu, k and lambda.
fn closure(mu: f64, k: f64, lambda: f64) -> Scene {
    let text = base()
        .replace("k = 1.40 ", &format!("k = {k} "))
        .replace("[balance]", &format!("[balance]\nhead_reach = {lambda}"))
        + &format!("\n[dissipation]\ntype = \"quasi_static\"\nmu = {mu}\nalpha = 2.5\n");
    Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn time_and_rate(scene: &Scene) -> (f64, f64) {
    let model = scene.resolve().unwrap();
    let q0 = model.flow_rate(model.initial_flowing_mass());
    (
        Discharge::solve(&model, DEFAULT_TOLERANCE)
            .unwrap()
            .discharge_time(),
        q0,
    )
}

#[test]
fn a_flat_law_is_the_chosen_scene() {
    // f_0 = f_sat: no friction dependence, so the law is the quasi-static closure at any mu_p.
    let chosen = time_and_rate(&Scene::from_toml(CHOSEN).unwrap());
    for mu_p in [0.0, 0.05, 0.5, 3.0] {
        let flat = time_and_rate(&law(mu_p, [0.08, 1.40, 1.43], [0.08, 1.40, 1.43], ""));
        assert!(
            rel(flat.0, chosen.0) < 1e-13 && rel(flat.1, chosen.1) < 1e-13,
            "mu_p {mu_p}"
        );
    }
}

#[test]
fn the_limits_are_the_frictionless_and_the_saturated_grains() {
    let frictionless = [0.05, 0.9, 3.5];
    let saturated = [0.08, 1.40, 1.43];
    // mu_p = 0: exactly the frictionless values.
    let at_zero = time_and_rate(&law(0.0, frictionless, saturated, ""));
    let expected = time_and_rate(&closure(0.05, 0.9, 3.5));
    assert!(rel(at_zero.0, expected.0) < 1e-13 && rel(at_zero.1, expected.1) < 1e-13);
    // mu_p = 4 = 40 mu_c: within e^-40 of the saturated values.
    let rough = time_and_rate(&law(4.0, frictionless, saturated, ""));
    let expected = time_and_rate(&closure(0.08, 1.40, 1.43));
    assert!(rel(rough.0, expected.0) < 1e-12 && rel(rough.1, expected.1) < 1e-12);
}

#[test]
fn one_scale_mu_c_sets_every_value() {
    // At mu_p = mu_c each value is f_0 + (f_sat - f_0)(1 - 1/e).
    let w = 1.0 - (-1f64).exp();
    let between = |a: f64, b: f64| a + (b - a) * w;
    let at_scale = time_and_rate(&law(0.1, [0.05, 0.9, 3.5], [0.08, 1.40, 1.43], ""));
    let expected = time_and_rate(&closure(
        between(0.05, 0.08),
        between(0.9, 1.40),
        between(3.5, 1.43),
    ));
    assert!(rel(at_scale.0, expected.0) < 1e-12 && rel(at_scale.1, expected.1) < 1e-12);
}

#[test]
fn rates_stay_between_the_limits_at_every_friction() {
    // Each value moves monotonically from f_0 to f_sat, and Q(M0) with them: lower k, longer
    // reach and lower mu_eff all raise it, so Q falls from the frictionless to the saturated rate.
    let frictionless = [0.05, 0.9, 3.5];
    let saturated = [0.08, 1.40, 1.43];
    let (_, fast) = time_and_rate(&law(0.0, frictionless, saturated, ""));
    let (_, slow) = time_and_rate(&law(1e3, frictionless, saturated, ""));
    let mut previous = fast;
    for i in 1..=40 {
        let mu_p = 0.025 * f64::from(i);
        let (_, q) = time_and_rate(&law(mu_p, frictionless, saturated, ""));
        assert!(
            q <= previous && q >= slow,
            "mu_p {mu_p}: {q} not in [{slow}, {previous}]"
        );
        previous = q;
    }
}

#[test]
fn an_extrapolation_is_said() {
    let range = "calibrated = [0.05, 1.0]\n";
    let note = |mu_p: f64| {
        law(mu_p, [0.05, 0.9, 3.5], [0.08, 1.40, 1.43], range)
            .resolve()
            .unwrap()
            .extrapolation
    };
    assert!(note(0.02).is_some_and(|n| n.contains("0.02") && n.contains("extrapolated")));
    assert!(note(0.05).is_none() && note(1.0).is_none());
    assert!(note(1.5).is_some());
    let without_range = law(0.02, [0.05, 0.9, 3.5], [0.08, 1.40, 1.43], "");
    assert!(without_range.resolve().unwrap().extrapolation.is_none());
}

const LAW: &str = include_str!("../examples/scenes/dem_16mm_friction_law.toml");

#[test]
fn the_chosen_scenes_plateau_is_independent_of_the_silo_and_the_fill() {
    // Beverloo: a wide silo's rate depends on neither its diameter nor its head. The chosen
    // scene (the law at mu_p = 0.05, 0.5 and 1.0) in tall columns (2 D_s) from 64 mm to 1 m, and
    // filled to 1, 4 and 10 D_s at 128 mm: Q(M0) within 0.1 % of the 64 mm silo's (the issue
    // asks 3 %; the silo's band of the paper would change it by 2 % over this range, the
    // orifice's zone by the wall's O(z_r/D_h) only), and the tall-column head slope 0 above the
    // reach.
    for mu_p in ["0.05", "0.5", "1.0"] {
        let scene = |diameter: f64, fill: f64| {
            let text = LAW
                .replace("diameter = 0.016 ", &format!("diameter = {diameter} "))
                .replace("fill_height = 0.049 ", &format!("fill_height = {fill} "))
                .replace(
                    "particle_friction = 0.5 ",
                    &format!("particle_friction = {mu_p} "),
                );
            Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}"))
        };
        let (_, reference) = time_and_rate(&scene(0.064, 0.128));
        let mut cases: Vec<(f64, f64)> = [0.128, 0.256, 0.512, 1.0]
            .iter()
            .map(|&d| (d, 2.0 * d))
            .collect();
        cases.extend([(0.128, 0.128), (0.128, 0.512), (0.128, 1.28)]);
        for (diameter, fill) in cases {
            let s = scene(diameter, fill);
            let (_, q) = time_and_rate(&s);
            assert!(
                rel(q, reference) < 1e-3,
                "mu_p {mu_p}, D_s {diameter}, fill {fill}: {q} vs {reference}"
            );
            let model = s.resolve().unwrap();
            assert_eq!(
                model.tall_column_head_slope(),
                Some(0.0),
                "mu_p {mu_p}, D_s {diameter}"
            );
        }
    }
}
