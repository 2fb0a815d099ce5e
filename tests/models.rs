//! The model library (docs/model.md §3, §4, Appendix B): each law against an independent result.

mod common;

use common::rel;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, PowerBudget, Scene};
use siloflow::dissipation::{MuI, Preset, QuasiStatic};
use siloflow::pressure::{
    InternalFriction, Janssen, LateralRatio, PressureLaw, StressState, Walker, Walters,
};

#[test]
fn janssen_with_walters_ratios_reproduces_walters() {
    // Walters' K_w and Jenike's tan(phi) fed to Janssen give Walters' B = K_w tan(phi) (Eq. 12).
    for (tan_delta, wall_friction) in [(0.204, 0.5), (0.6, 0.3), (1.5, 0.05)] {
        let walters = Walters::new(tan_delta, wall_friction);
        let c = walters.coefficients().unwrap();
        let janssen = Janssen {
            tan_delta,
            wall_friction: c.tan_phi,
            lateral_ratio: LateralRatio::Value(c.wall_stress_ratio),
        };
        let j = janssen.coefficients().unwrap();
        assert!(rel(j.redirection_factor, c.redirection_factor) < 4.0 * f64::EPSILON);
        assert_eq!(j.wall_stress_ratio, c.wall_stress_ratio);
        let scene = |law: Box<dyn PressureLaw>| {
            let mut s = Scene::paper();
            s.pressure = law;
            s.resolve().unwrap()
        };
        let (a, b) = (scene(Box::new(walters)), scene(Box::new(janssen)));
        for z in [1e-6, 0.01, 0.1, 0.3, 3.0] {
            assert!(rel(a.stresses.sigma_zz_bottom(z), b.stresses.sigma_zz_bottom(z)) < 1e-14);
            assert!(rel(a.stresses.sigma_rr_mean(z), b.stresses.sigma_rr_mean(z)) < 1e-14);
        }
    }
}

#[test]
fn slice_laws_tend_to_rankine_times_wall_friction() {
    // As mu_wall -> 0, B -> K_p mu_wall (passive) and K_a mu_wall (active), K_p = (1+s)/(1-s).
    let tan_delta = 0.75; // s = 3/5: K_p = 4, K_a = 1/4
    let mu = 1e-8;
    for state in [StressState::Passive, StressState::Active] {
        let k = if state == StressState::Passive {
            4.0
        } else {
            0.25
        };
        let walters = Walters {
            state,
            ..Walters::new(tan_delta, mu)
        }
        .coefficients()
        .unwrap();
        let walker = Walker {
            state,
            ..Walker::new(tan_delta, mu)
        }
        .coefficients()
        .unwrap();
        assert!(
            rel(walters.redirection_factor, k * mu) < 1e-6,
            "{state:?} Walters"
        );
        assert!(
            rel(walker.redirection_factor, k * mu) < 1e-6,
            "{state:?} Walker"
        );
        assert!(
            rel(walters.wall_stress_ratio, k) < 1e-6 && rel(walker.wall_stress_ratio, k) < 1e-6
        );
    }
}

#[test]
fn mu_i_with_equal_frictions_is_quasi_static() {
    let mu = 0.3818628674187188;
    let scene = |dissipation: Box<dyn siloflow::dissipation::DissipationLaw>| {
        let mut s = Scene::paper();
        s.pressure = Box::new(Walters::new(0.6, 0.5));
        s.dissipation = dissipation;
        s.resolve().unwrap()
    };
    let quasi = scene(Box::new(QuasiStatic { mu, alpha: 1.2 }));
    let rheology = scene(Box::new(MuI {
        preset: None,
        mu_s: Some(mu),
        mu_2: Some(mu),
        i0: Some(0.279),
        alpha: 1.2,
    }));
    for fraction in [1.0, 0.5, 0.01] {
        let m = fraction * quasi.initial_flowing_mass();
        assert!(rel(rheology.flow_rate(m), quasi.flow_rate(m)) < 1e-15);
    }
    let t = |m| {
        Discharge::solve(m, DEFAULT_TOLERANCE)
            .unwrap()
            .discharge_time()
    };
    assert!(rel(t(&rheology), t(&quasi)) < 1e-12);
}

#[test]
fn mu_i_flow_rate_solves_its_equation() {
    // Q under mu(I) equals the quasi-static Q at the friction mu(I(Q)) that Q itself sets.
    let (_, model) = Scene::load(include_str!("../examples/scenes/mu_i.toml")).unwrap();
    let (mu_s, alpha) = (model.friction.mu, model.friction.alpha);
    for fraction in [1.0, 0.3, 0.02] {
        let m = fraction * model.initial_flowing_mass();
        let z = model.height_of_mass(m);
        let q = model.flow_rate(m);
        let mu = model.effective_friction(z, q);
        assert!(mu > mu_s);
        let mut fixed = Scene::load(include_str!("../examples/scenes/mu_i.toml"))
            .unwrap()
            .0;
        fixed.dissipation = Box::new(QuasiStatic { mu, alpha });
        assert!(rel(fixed.resolve().unwrap().flow_rate(m), q) < 1e-12);
    }
    // Rate-dependent friction lowers the flow below the quasi-static one at mu_s.
    let mut at_rest = Scene::load(include_str!("../examples/scenes/mu_i.toml"))
        .unwrap()
        .0;
    at_rest.dissipation = Box::new(QuasiStatic { mu: mu_s, alpha });
    assert!(
        model.flow_rate(model.initial_flowing_mass())
            < at_rest
                .resolve()
                .unwrap()
                .flow_rate(model.initial_flowing_mass())
    );
}

#[test]
fn glass_bead_preset_does_not_flow_in_the_papers_silo() {
    // Model notes §4: with alpha = 2.5 and the default tan_delta nothing flows.
    let mut scene = Scene::paper();
    scene.dissipation = Box::new(MuI {
        preset: Some(Preset::GlassBeads),
        mu_s: None,
        mu_2: None,
        i0: None,
        alpha: 2.5,
    });
    let discharge = Discharge::solve(&scene.resolve().unwrap(), DEFAULT_TOLERANCE).unwrap();
    assert_eq!(discharge.end().outcome, Outcome::NoFlow);
}

#[test]
fn mu_i_needs_the_particle_density() {
    let mut scene = Scene::load(include_str!("../examples/scenes/mu_i.toml"))
        .unwrap()
        .0;
    scene.material.particle_density = None;
    assert_eq!(
        scene.resolve().unwrap_err().field,
        "material.particle_density"
    );
}

#[test]
fn flow_rate_squared_is_affine_and_decreasing_in_friction() {
    // Eq. (8): Q^2 = 2 rho_o^2 A_o^2 g (z - mu D(z)/...), affine in mu with a negative slope
    // (docs/model.md §10: the paper's "Q scales as sqrt(mu(I))" has the direction wrong).
    let q2 = |mu: f64| {
        let mut s = Scene::paper();
        s.dissipation = Box::new(QuasiStatic { mu, alpha: 2.5 });
        let model = s.resolve().unwrap();
        model.flow_rate(model.initial_flowing_mass()).powi(2)
    };
    let (a, b, c) = (q2(0.10), q2(0.15), q2(0.20));
    assert!(a > b && b > c);
    assert!(rel((b - a) / 0.05, (c - b) / 0.05) < 1e-9);
}

/// gravity + load = outflow + dissipated in the quasi-static balance (Appendix B).
fn assert_budget_closes(model: &siloflow::core::Model) {
    for fraction in [1.0, 0.6, 0.2, 0.01] {
        let b = PowerBudget::at(model, fraction * model.initial_flowing_mass());
        let input = b.gravity_power + b.load_power;
        let output = b.outflow_power + b.dissipated_power;
        assert!(
            (input - output).abs() <= 1e-13 * input.max(f64::MIN_POSITIVE),
            "{b:?}"
        );
        let per_q_in = b.gravity_power_per_flow_rate + b.load_power_per_flow_rate;
        let per_q_out = b.outflow_power_per_flow_rate + b.dissipated_power_per_flow_rate;
        if b.flow_rate > 0.0 {
            assert!((per_q_in - per_q_out).abs() <= 1e-13 * per_q_in);
            let parts = b.dissipated_upper + b.dissipated_converging;
            assert!((parts - b.dissipated_power).abs() <= 4.0 * f64::EPSILON * b.dissipated_power);
        }
    }
}

#[test]
fn energy_budget_closes_for_every_law() {
    for text in [
        siloflow::core::DEFAULT_SCENE,
        include_str!("../examples/scenes/walker.toml"),
        include_str!("../examples/scenes/janssen.toml"),
        include_str!("../examples/scenes/mu_i.toml"),
        include_str!("../examples/scenes/friction_table.toml"),
        include_str!("../examples/scenes/inviscid.toml"),
    ] {
        assert_budget_closes(&Scene::load(text).unwrap().1);
    }
    let mut loaded = Scene::paper();
    loaded.load = Some(Box::new(siloflow::core::Overweight::new(0.05)));
    assert_budget_closes(&loaded.resolve().unwrap());
}

#[test]
fn kinetic_power_of_a_torricelli_discharge() {
    // Inviscid: Q = K sqrt(z), so M dQ/dM = Q/2 and dK/dt = -Q^3/(rho_b A_s)^2.
    let (_, model) = Scene::load(include_str!("../examples/scenes/inviscid.toml")).unwrap();
    let column = model.bulk_density * model.silo_area;
    let b = PowerBudget::at(&model, 0.4 * model.initial_flowing_mass());
    assert!(rel(b.kinetic_power, -b.flow_rate.powi(3) / (column * column)) < 1e-12);
    // The paper's Fig. 4: dissipation per unit flow is g z minus the outflow's share.
    assert!(
        rel(
            b.gravity_power_per_flow_rate,
            model.gravity * 0.4 * model.initial_height
        ) < 1e-15
    );
}

#[test]
fn walker_cap_branch_exact() {
    let c = Walker::new(0.204, 0.5).coefficients().unwrap();
    assert_eq!(c.redirection_factor, InternalFriction::new(0.204).sin_delta);
    assert_eq!(c.wall_stress_ratio, 1.0);
}

#[test]
fn every_example_scene_runs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let (_, model) = Scene::load(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
        assert_ne!(
            discharge.end().outcome,
            Outcome::NoFlow,
            "{} does not flow",
            path.display()
        );
        assert!(discharge.discharge_time().is_finite() && discharge.discharge_time() > 0.0);
        count += 1;
    }
    assert!(count >= 7);
}

#[test]
fn mu_i_discharge_agrees_between_two_methods() {
    // Under mu(I) the approach to an arrest is exponential (the friction excess is linear in Q),
    // so the discharge time is reported to within 1e-9 (M0 - M*) of M*; quadrature and the
    // regularised Dormand-Prince integration, two independent methods, agree on it.
    use siloflow::core::{Method, SolverOptions};
    let text = include_str!("../examples/scenes/mu_i.toml");
    for alpha in ["1.2", "2.0"] {
        let scene_text = text.replace("alpha = 1.2 ", &format!("alpha = {alpha} "));
        let (_, model) = Scene::load(&scene_text).unwrap();
        let solve = |method| {
            Discharge::solve_with(
                &model,
                SolverOptions {
                    method,
                    tolerance: 1e-11,
                    ..SolverOptions::default()
                },
            )
            .unwrap()
        };
        let (quadrature, regularised) = (solve(Method::Quadrature), solve(Method::Regularised));
        let expected = if alpha == "1.2" {
            Outcome::Emptied
        } else {
            Outcome::Arrested
        };
        assert_eq!(quadrature.end().outcome, expected);
        assert!(rel(quadrature.discharge_time(), regularised.discharge_time()) < 1e-10);
        let t = 0.5 * quadrature.discharge_time();
        assert!(
            (quadrature.mass_at(t) - regularised.mass_at(t)).abs()
                < 1e-10 * model.initial_flowing_mass()
        );
    }
}

/// Regression (issue 11.4): the budget of a mu(I) scene under a load printed a NaN kinetic power
/// at M = 0. There z dQ/dz = 0, so dK/dt = -Q^3/(2 (rho_b A_s)^2) exactly.
#[test]
fn mu_i_budget_of_the_empty_silo_under_a_load_is_finite() {
    let mut scene = Scene::load(include_str!("../examples/scenes/mu_i.toml"))
        .unwrap()
        .0;
    scene.load = Some(Box::new(siloflow::core::AppliedPressure::new(500.0)));
    let model = scene.resolve().unwrap();
    let budget = PowerBudget::at(&model, 0.0);
    let q = model.flow_rate(0.0);
    assert!(q > 0.0);
    let column = model.bulk_density * model.silo_area;
    let expected = -q * q * q / (2.0 * column * column);
    assert!(rel(budget.kinetic_power, expected) < 1e-12, "{budget:?}");
    assert!(budget.kinetic_power_per_flow_rate.is_finite());
}

/// The inertial number and mu(I) at a state, written out here from their definitions (model
/// reference §4): I = Q d sqrt(rho_p) / (rho_b A_s R_s sqrt(<sigma_rr>)) with R_s = D_s/2 the
/// silo's radius, and Jop et al.'s mu_s = tan 20.9 deg, mu_2 = tan 32.76 deg, I_0 = 0.279. A
/// radius taken for the diameter, or a wrong density, moves mu by far more than 1e-12.
#[test]
fn mu_i_inertial_number_and_friction_match_their_definitions() {
    let (_, model) = Scene::load(include_str!("../examples/scenes/mu_i.toml")).unwrap();
    let (d, rho_p, rho_b, silo) = (0.001f64, 2500.0f64, 1475.0f64, 0.030f64);
    let (mu_s, mu_2, i0) = (
        20.9f64.to_radians().tan(),
        32.76f64.to_radians().tan(),
        0.279,
    );
    let area = std::f64::consts::PI * silo * silo / 4.0;
    for fraction in [1.0, 0.5, 0.05] {
        let m = fraction * model.initial_flowing_mass();
        let z = model.height_of_mass(m);
        for q in [1e-4, 3e-3, 2e-2] {
            let sigma = model.stresses.sigma_rr_mean(z);
            let i = q * d * rho_p.sqrt() / (rho_b * area * (0.5 * silo) * sigma.sqrt());
            let expected = mu_s + (mu_2 - mu_s) * i / (i + i0);
            let mu = model.effective_friction(z, q);
            assert!(
                rel(mu, expected) < 1e-12,
                "M = {m}, Q = {q}: {mu} against {expected}"
            );
        }
    }
}
