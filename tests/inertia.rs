//! Forced discharge and the inertial balance (docs/model.md §5-§7), against derived formulas.

mod common;

use common::rel;
use siloflow::core::{
    AppliedPressure, DEFAULT_TOLERANCE, Discharge, Method, Model, Outcome, Overweight, PowerBudget,
    Scene, SolverOptions,
};
use siloflow::dissipation::QuasiStatic;

fn narrow() -> Model {
    Scene::load(include_str!("../examples/scenes/narrow_inertia.toml"))
        .unwrap()
        .1
}

fn solve(model: &Model, tolerance: f64) -> Discharge {
    Discharge::solve_with(
        model,
        SolverOptions {
            method: Method::Auto,
            tolerance,
            ..SolverOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn inertial_flow_rate_follows_the_shifted_fixed_point_with_a_lag() {
    // Linearising (M + m_w) dQ/dt/(rho_b A_s) = F(Q, M) about its fixed point Q_f = f Q_qs(M),
    // f = (1 - 2 c r^2 (A_o/A_s)^2)^{-1/2} (docs/model.md §7), gives a relaxation time
    // tau = m K^2/(2 g (rho_b A_s)^2 Q (1 - eps)) and, once the transient has died,
    // Q/Q_qs = f (1 + tau Q dln Q_qs/dM) to first order in tau/T.
    let model = narrow();
    let discharge = solve(&model, 1e-10);
    let column = model.bulk_density * model.silo_area;
    let ratio = model.orifice.density_ratio * model.orifice.area / model.silo_area;
    let epsilon = ratio * ratio; // 2 c r^2 (A_o/A_s)^2 with c = 1/2
    let factor = 1.0 / (1.0 - epsilon).sqrt();
    let k = model.balance.flow_scale;
    let end = discharge.discharge_time();
    for fraction in [0.2, 0.5, 0.8] {
        let t = fraction * end;
        let (m, q) = (discharge.mass_at(t), discharge.flow_rate_at(t));
        let quasi = model.flow_rate(m);
        let tau = m * k * k / (2.0 * model.gravity * column * column * q * (1.0 - epsilon));
        let log_slope = model.flow_rate_slope(m / column) / column / quasi;
        let predicted = factor * (1.0 + tau * q * log_slope);
        let lag = (predicted / factor - 1.0).abs();
        assert!(
            (q / quasi - predicted).abs() < 0.05 * (factor - 1.0 + lag),
            "at {fraction}: {} vs {predicted}",
            q / quasi
        );
        // The gap is not zero: the shift alone is r^2 (A_o/A_s)^2/2 ~ 2e-3 here.
        assert!(q / quasi - 1.0 > 0.5 * epsilon / 2.0);
    }
}

#[test]
fn energy_bookkeeping_closes_along_the_inertial_solution() {
    // dK/dt = W_g + W_load - W_out - W_d with K = (M + m_w) v^2/2 (docs/model.md §7).
    let model = narrow();
    let discharge = solve(&model, 1e-10);
    let column = model.bulk_density * model.silo_area;
    let kinetic = |t: f64| {
        let (m, q) = (discharge.mass_at(t), discharge.flow_rate_at(t));
        0.5 * (m + model.overweight_mass) * (q / column).powi(2)
    };
    let startup = discharge.startup_time().unwrap();
    for t in [0.3 * startup, startup, 0.5 * discharge.discharge_time()] {
        let h = 1e-4 * startup;
        let dk = (kinetic(t + h) - kinetic(t - h)) / (2.0 * h);
        let (m, q) = (discharge.mass_at(t), discharge.flow_rate_at(t));
        let b = PowerBudget::at_state(&model, m, q, 0.0);
        let net = b.gravity_power + b.load_power - b.outflow_power - b.dissipated_power;
        assert!(
            (dk - net).abs() < 1e-6 * b.gravity_power,
            "t = {t}: dK/dt = {dk}, powers give {net}"
        );
    }
}

#[test]
fn start_up_from_rest() {
    let model = narrow();
    let discharge = solve(&model, 1e-9);
    assert_eq!(discharge.flow_rate_at(0.0), 0.0);
    let startup = discharge.startup_time().unwrap();
    // A few relaxation times tau(M0) = M0 r^2 (A_o/A_s)^2/Q: the flow needs them to build up.
    let ratio = model.orifice.density_ratio * model.orifice.area / model.silo_area;
    let tau = model.initial_flowing_mass() * ratio * ratio
        / model.flow_rate(model.initial_flowing_mass());
    assert!(
        startup > tau && startup < 20.0 * tau,
        "startup {startup}, tau {tau}"
    );
    assert!(discharge.peak_flow_rate().unwrap() >= model.flow_rate(model.initial_flowing_mass()));
    // Quasi-static scenes report neither.
    let quasi = Discharge::solve(&Scene::paper().resolve().unwrap(), DEFAULT_TOLERANCE).unwrap();
    assert_eq!((quasi.peak_flow_rate(), quasi.startup_time()), (None, None));
}

#[test]
fn inertial_discharge_time_agrees_between_implicit_and_explicit_methods() {
    let model = narrow();
    let implicit = solve(&model, 1e-10);
    let explicit = Discharge::solve_with(
        &model,
        SolverOptions {
            method: Method::DormandPrince,
            tolerance: 1e-10,
            ..SolverOptions::default()
        },
    )
    .unwrap();
    assert_eq!(implicit.end().outcome, Outcome::Emptied);
    assert!(rel(implicit.discharge_time(), explicit.discharge_time()) < 1e-7);
    // The quasi-static time differs by about the start-up delay and the fixed-point shift.
    let quasi = Discharge::solve(
        &Model {
            inertia: None,
            ..model
        },
        DEFAULT_TOLERANCE,
    )
    .unwrap();
    assert!(rel(implicit.discharge_time(), quasi.discharge_time()) < 0.05);
}

#[test]
fn inertia_stops_an_arrest_with_the_grains_at_rest() {
    let mut scene = Scene::load(include_str!("../examples/scenes/narrow_inertia.toml"))
        .unwrap()
        .0;
    scene.dissipation = Box::new(QuasiStatic {
        mu: 0.19,
        alpha: 5.0,
    }); // q = 1.22 > 1
    let model = scene.resolve().unwrap();
    let discharge = solve(&model, 1e-9);
    assert_eq!(discharge.end().outcome, Outcome::Arrested);
    let residual = discharge.residual_mass();
    assert!(residual > 0.0 && residual < model.initial_flowing_mass());
    // Where the grains stopped, friction holds them: the head at rest is not positive.
    assert!(model.balance.head(model.height_of_mass(residual)) <= 0.0);
    assert_eq!(
        discharge.flow_rate_at(2.0 * discharge.discharge_time()),
        0.0
    );
}

#[test]
fn overweight_raises_the_end_of_discharge_flow_rate() {
    let free = Scene::paper().resolve().unwrap();
    let mut loaded = Scene::paper();
    loaded.load = Some(Box::new(Overweight::new(0.1)));
    let loaded = loaded.resolve().unwrap();
    let m = 0.02 * free.initial_flowing_mass();
    assert!(loaded.flow_rate(m) > free.flow_rate(m));
    // It rises as the silo empties (EPL 123, 14004): Q near the end above Q at the start.
    assert!(loaded.flow_rate(0.0) > loaded.flow_rate(loaded.initial_flowing_mass()));
}

#[test]
fn tall_column_overweight_head_cancels_its_wall_dissipation_when_mu_kw_equals_b() {
    // Deep in a tall column (x -> infinity) beta -> s z + kappa/b^2 + p s with s = 1 - mu K_w/B
    // (docs/model.md §6): the load's head p enters only through p s, so with mu K_w = B it cancels.
    let mut scene = Scene::paper();
    let tan_phi = scene.resolve().unwrap().stresses.coefficients.tan_phi;
    scene.dissipation = Box::new(QuasiStatic {
        mu: tan_phi,
        alpha: 2.5,
    });
    scene.silo.fill_height = Some(6.0); // x = 4 B z/D_s = 200
    let free = scene.resolve().unwrap();
    scene.load = Some(Box::new(Overweight::new(1.0)));
    let loaded = scene.resolve().unwrap();
    let m0 = free.initial_flowing_mass();
    assert!(rel(loaded.flow_rate(m0), free.flow_rate(m0)) < 1e-10);
    // Near the base, where e^{-x} is not small, the load does raise the flow.
    assert!(loaded.flow_rate(1e-3 * m0) > free.flow_rate(1e-3 * m0));
}

#[test]
fn end_flow_rate_scales_as_the_square_root_of_the_applied_pressure() {
    let end_rate = |pressure: f64| {
        let mut scene = Scene::paper();
        scene.load = Some(Box::new(AppliedPressure::new(pressure)));
        scene.resolve().unwrap().flow_rate(0.0)
    };
    assert!(rel(end_rate(400.0), 2.0 * end_rate(100.0)) < 1e-14);
    assert!(rel(end_rate(900.0), 3.0 * end_rate(100.0)) < 1e-14);
}

/// The model of the scene a script of tools/reference/ holds in its second triple-quoted string.
fn reference_scene(script: &str) -> Model {
    let path = format!("{}/tools/reference/{script}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let scene = text.split("\"\"\"").nth(3).unwrap();
    Scene::load(scene).unwrap().1
}

/// Regression (found by tests/valid_scenes.rs): an overweight 3.5e7 times the grains' mass on an
/// inviscid column of 876 m under g = 0.0127 m/s^2 falls almost freely (T ~ sqrt(2 z0/g)), Q
/// three orders below its quasi-static value. The slow manifold's difference beyond one decay
/// length was taken directly, cancelling in the load's head p = 3e10 m, and the representation
/// never converged. Against 40-digit mpmath (`tools/reference/heavy_overweight.py`); far from the
/// slow manifold, Y = Y_s - homogeneous keeps about ten digits (Y/Y_s ~ 1e-6), so the bound is
/// 5e-10 rather than the requested tolerance.
#[test]
fn a_dominant_overweight_falls_freely() {
    let model = reference_scene("heavy_overweight.py");
    let d = Discharge::solve(&model, 2.879937736149042e-13).unwrap();
    assert!(rel(d.discharge_time(), 371.69115387471518) < 5e-10);
    let half = 1719046.5462114470;
    let m0 = model.initial_flowing_mass();
    assert!(rel(m0, 2.0 * half) < 1e-15);
    assert!((d.mass_at(262.82531141600432) - half).abs() / m0 < 5e-10);
}

/// An affine head (no dissipation) under an overweight 3e12 times the grains' mass, a load head
/// of 1.1e15 m: the closed form of Y took its difference from the top directly once its
/// expansion had failed on 0 times an overflowing exponential (b |z - z0| = 2e5), losing 3e-7 of
/// Y, and the M(t) quadrature ran out of pieces on the noise. Against the 30-digit mpmath
/// integral of tools/reference/heavy_overweight_box.py, at the tolerance the random scene drew.
#[test]
fn an_affine_head_under_a_heavy_overweight_keeps_its_digits() {
    let model = reference_scene("heavy_overweight_box.py");
    let d = Discharge::solve(&model, 7.978242291035363e-13).unwrap();
    assert!(rel(d.discharge_time(), 1873.3822797423995712) < 1e-12);
    // M(t), whose representation once ran out of pieces, inverts back to its time.
    let half = 0.5 * d.discharge_time();
    let mass = d.mass_at(half);
    assert!(mass > 0.0 && mass < model.initial_flowing_mass());
    assert!(rel(d.time_to_reach(mass), half) < 1e-9);
}

/// The inertial references of `siloflow_references::INERTIAL` (30-digit mpmath, the Laplace-type
/// integral of Q^2, `tools/reference/inertial.py`), independent of the Rust code.
mod references {
    use serde_json::Value;
    use siloflow::core::{Discharge, Method, Scene, SolverOptions};

    const REFERENCES: &str = siloflow_references::INERTIAL;

    fn cases() -> Vec<Value> {
        let doc: Value = serde_json::from_str(REFERENCES).unwrap();
        doc["cases"].as_array().unwrap().clone()
    }

    /// The worst relative errors of (T, M(t)/M0, start-up time, peak flow rate) with `method`.
    fn worst(method: Method, tolerance: f64) -> [f64; 4] {
        let mut worst = [0.0f64; 4];
        for case in cases() {
            let (_, model) = Scene::load(case["scene"].as_str().unwrap()).unwrap();
            let d = Discharge::solve_with(
                &model,
                SolverOptions {
                    method,
                    tolerance,
                    ..SolverOptions::default()
                },
            )
            .unwrap();
            let rel = |a: f64, b: &Value| (a / b.as_f64().unwrap() - 1.0).abs();
            let m0 = model.initial_flowing_mass();
            let mut mass: f64 = 0.0;
            for s in case["samples"].as_array().unwrap() {
                let (t, m) = (s["time"].as_f64().unwrap(), s["mass"].as_f64().unwrap());
                mass = mass.max((d.mass_at(t) - m).abs() / m0);
            }
            let errors = [
                rel(d.discharge_time(), &case["discharge_time"]),
                mass,
                rel(d.startup_time().unwrap(), &case["startup_time"]),
                rel(d.peak_flow_rate().unwrap(), &case["peak_flow_rate"]),
            ];
            for (w, e) in worst.iter_mut().zip(errors) {
                *w = w.max(e);
            }
            println!("{} {method}: {errors:?}", case["name"]);
        }
        worst
    }

    #[test]
    fn the_closed_form_of_the_squared_flow_rate_matches_the_references() {
        let [t, m, s, p] = worst(Method::Auto, 1e-12);
        assert!(t < 2e-13, "discharge time off by {t:e}");
        assert!(m < 2e-13, "M(t) off by {m:e} M0");
        assert!(s < 2e-12, "start-up time off by {s:e}");
        assert!(p < 2e-13, "peak flow rate off by {p:e}");
    }

    #[test]
    fn radau_matches_the_references_to_its_tolerance() {
        let [t, m, s, p] = worst(Method::Radau, 1e-10);
        assert!(t < 1e-10, "discharge time off by {t:e}");
        assert!(m < 1e-10, "M(t) off by {m:e} M0");
        assert!(s < 1e-9, "start-up time off by {s:e}");
        assert!(p < 1e-10, "peak flow rate off by {p:e}");
    }
}

/// Assert that `inertial`, the discharge of `model` with inertia, empties within
/// eps^2 = (r A_o/A_s)^2 of the quasi-static time (docs/model.md §7), by another method (the
/// quasi-static quadrature at 1e-12); returns eps^2 and that quasi-static discharge.
fn emptied_near_the_quasi_static_discharge(
    model: &Model,
    inertial: &Discharge,
) -> (f64, Discharge) {
    let mut quiet = model.clone();
    quiet.inertia = None;
    let quasi_static = solve(&quiet, 1e-12);
    assert_eq!(inertial.end().outcome, Outcome::Emptied);
    let ratio = model.orifice.density_ratio * model.orifice.area / model.silo_area;
    assert!(
        rel(inertial.discharge_time(), quasi_static.discharge_time()) < ratio * ratio,
        "{} vs {}",
        inertial.discharge_time(),
        quasi_static.discharge_time()
    );
    (ratio * ratio, quasi_static)
}

/// A discharge of 5.9e12 s under a load head of 1e13 m whose last seconds are a rush (Q rises
/// 100-fold in the last 1e-4 of the mass): Radau's steps near the base reach the resolution of
/// t, where the rest is left to the tail. Once stopped with a step-size underflow; now it ends
/// within eps^2 = (r A_o/A_s)^2 = 4e-9 of the quasi-static time (docs/model.md §7), by another
/// method (the quasi-static quadrature).
#[test]
fn a_rush_at_the_end_of_a_long_discharge_is_left_to_the_tail() {
    let text = include_str!(
        "../crates/cli/tests/fixtures/good/mu_i_under_a_load_head_of_1e13_m_with_inertia_ending_in_a_rush.toml"
    );
    let (scene, model) =
        Scene::load(&text.replace("method = \"auto\"", "method = \"radau\"")).unwrap();
    let inertial = Discharge::solve_with(&model, scene.solver).unwrap();
    let (eps2, quasi_static) = emptied_near_the_quasi_static_discharge(&model, &inertial);
    assert!(eps2 < 5e-9);
    let half = 0.5 * quasi_static.discharge_time();
    let m0 = model.initial_flowing_mass();
    assert!((inertial.mass_at(half) - quasi_static.mass_at(half)).abs() < 1e-8 * m0);
    assert_eq!(inertial.mass_at(inertial.discharge_time()), 0.0);
}

/// A mu(I) arrest under a load head of 1e12 m with inertia at the tightest tolerance, 1e-15:
/// near the arrest a few ulp of M move the flow's fixed point Q_qs(M) by 1e-8 kg/s, and Radau's
/// error scale did not count that noise, so its steps shrank to 2.8e-12 s, froze at the
/// resolution of M and used up the step budget. It now solves, the same within 1e-12 as at a
/// tolerance of 1e-12, and within 1e-9 of the quasi-static quadrature (another method: the
/// relaxation time here is 1/|dQ'/dQ| = 6e-9 s of a discharge of 87 s).
#[test]
fn an_arrest_under_a_huge_load_solves_at_the_tightest_tolerance() {
    let text = include_str!(
        "../crates/cli/tests/fixtures/good/mu_i_arrest_under_a_load_head_of_1e12_m_with_inertia_at_the_tightest_tolerance.toml"
    );
    let (scene, model) = Scene::load(text).unwrap();
    assert_eq!(scene.solver.tolerance, 1e-15);
    let tightest = Discharge::solve_with(&model, scene.solver).unwrap();
    let looser = solve(&model, 1e-12);
    let mut quiet = model.clone();
    quiet.inertia = None;
    let quasi_static = solve(&quiet, 1e-12);
    assert_eq!(tightest.end().outcome, Outcome::Arrested);
    assert!(rel(tightest.discharge_time(), looser.discharge_time()) < 1e-12);
    assert!(rel(tightest.discharge_time(), quasi_static.discharge_time()) < 1e-9);
    assert!(rel(tightest.residual_mass(), quasi_static.residual_mass()) < 1e-12);
}

/// A mu(I) creep of 2.4e11 s (mu_s = 0, a frictionless wall, tan_delta = 1e6) with inertia:
/// without a load the flow rate falls to 0 at the base, the last steps reach the resolution of t
/// hours before the end and Radau stopped there ("step size fell"), although the tail's whole
/// 2 M/Q was below the tolerance of T. It now hands the rest to the tail: emptied within
/// eps^2 = (r A_o/A_s)^2 of the quasi-static quadrature's time (docs/model.md §7; another
/// method), with M(t) matching at half time.
#[test]
fn a_free_creep_of_1e11_s_ends_at_the_tail() {
    let (scene, model) = Scene::load(include_str!(
        "../crates/cli/tests/fixtures/good/mu_i_creep_of_1e11_s_with_inertia_a_frictionless_wall_and_tan_delta_1e6.toml"
    ))
    .unwrap();
    let inertial = Discharge::solve_with(&model, scene.solver).unwrap();
    let (eps2, quasi_static) = emptied_near_the_quasi_static_discharge(&model, &inertial);
    assert!(quasi_static.discharge_time() > 1e11);
    let half = 0.5 * quasi_static.discharge_time();
    let m0 = model.initial_flowing_mass();
    assert!((inertial.mass_at(half) - quasi_static.mass_at(half)).abs() < eps2 * m0);
}
