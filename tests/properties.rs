//! Property tests of the balance and the discharge (bounded case counts), each against a closed
//! form, a limit or an independent evaluation (docs/model.md §6, Eq. 9).

mod common;

use common::{Params, rel, textbook_flow_rate};
use proptest::prelude::*;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, Square};
use siloflow::pressure::InternalFriction;

/// Bounded cases; a failing case is saved under `target/`, not in the source tree.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(
                "target/proptest-regressions/properties.txt",
            ),
        )),
        ..ProptestConfig::default()
    }
}

/// A scene with random geometry and friction; the orifice fits with margin.
fn any_params() -> impl Strategy<Value = Params> {
    (
        0.01f64..1.0,  // silo diameter (m)
        0.02f64..20.0, // fill height in silo diameters
        1e-4f64..3e-3, // grain diameter (m)
        0.05f64..0.6,  // orifice diameter as a fraction of the silo's
        0.05f64..1.5,  // tan_delta
        0.0f64..1.0,   // wall friction
        0.0f64..0.4,   // mu
        0.0f64..4.0,   // alpha
    )
        .prop_map(
            |(ds, fill, d, fraction, tan_delta, wall_friction, mu, alpha)| Params {
                silo_diameter: ds,
                fill_height: fill * ds,
                // At least one grain deep (a shallower fill is refused), and the hole 10 grains wide.
                grain_diameter: d.min(0.1 * fraction * ds).min(0.5 * fill * ds),
                orifice_diameter: fraction * ds,
                tan_delta,
                wall_friction,
                mu,
                alpha,
                ..Params::paper()
            },
        )
}

proptest! {
    #![proptest_config(config())]

    /// Dissipation "none": v_out = sqrt(2 g z) (Eq. 9), so sqrt(M) falls linearly in time
    /// (Torricelli): T = 2 sqrt(z0) rho_b A_s / (sqrt(2 g) rho_o A_o), with both areas written
    /// out here (pi D_s^2/4; pi (D_o - k d)^2/4 or (L - k d)^2), for both shapes and k != 0.
    #[test]
    fn inviscid_limit_is_torricelli(p in any_params(), square in any::<bool>()) {
        let p = Params { mu: 0.0, alpha: 0.0, ..p };
        let mut scene = p.scene();
        let h = if square {
            let side = 0.7 * p.orifice_diameter;
            scene.orifice = Box::new(Square { side, k: p.k, density_ratio: p.density_ratio });
            side - p.k * p.grain_diameter
        } else {
            p.orifice_diameter - p.k * p.grain_diameter
        };
        prop_assume!(h > 0.0);
        let area_o = if square { h * h } else { std::f64::consts::PI * h * h / 4.0 };
        let area_s = std::f64::consts::PI * p.silo_diameter * p.silo_diameter / 4.0;
        let model = scene.resolve().unwrap();
        let r_rho = p.density_ratio * p.bulk_density;
        for fraction in [1.0, 0.3, 1e-6] {
            let z = fraction * p.fill_height;
            let expected = r_rho * area_o * (2.0 * p.gravity * z).sqrt();
            prop_assert!(rel(model.balance.flow_rate(z), expected) < 1e-13);
        }
        let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
        let rate = (2.0 * p.gravity).sqrt() * r_rho * area_o / (p.bulk_density * area_s);
        let time = 2.0 * p.fill_height.sqrt() / rate;
        prop_assert_eq!(discharge.end().outcome, Outcome::Emptied);
        prop_assert!(rel(discharge.discharge_time(), time) < 1e-11);
        for fraction in [0.1, 0.5, 0.9, 0.999] {
            let t = fraction * time;
            let z = (p.fill_height.sqrt() - 0.5 * rate * t).powi(2);
            prop_assert!((discharge.height_at(t) - z).abs() < 1e-11 * p.fill_height);
        }
    }

    /// If mu K_w = B and 2 mu alpha = 1, beta = (1 - e^{-x}) h/(4B) exactly (docs/model.md §6); a
    /// tall column (x > 21) gives the Beverloo rate times (4B)^{-1/2} to 1e-9.
    #[test]
    fn hagen_identity(tan_delta in 0.05f64..2.0, wall_friction in 0.01f64..1.0, ds in 0.01f64..1.0, fraction in 0.05f64..0.6) {
        // Walters has K_w/B = 1/tan(phi), so mu = tan(phi) by Jenike's rule (Eq. 13).
        let friction = InternalFriction::new(tan_delta);
        let s = friction.sin_delta;
        let mu = if s >= wall_friction { wall_friction } else { s };
        let p = Params {
            silo_diameter: ds, orifice_diameter: fraction * ds, grain_diameter: 1e-3 * ds,
            tan_delta, wall_friction, mu, alpha: 0.5 / mu, ..Params::paper()
        };
        let model = p.model();
        let b = model.stresses.coefficients.redirection_factor;
        let h = model.orifice.effective_size;
        for z in [1e-8 * ds, 0.1 * ds, ds, 10.0 * ds] {
            let x = 4.0 * b * z / ds;
            let head = -(-x).exp_m1() * h / (4.0 * b);
            prop_assert!(rel(model.balance.head(z), head) < 1e-12, "z = {}", z);
        }
        let tall = 22.0 * ds / (4.0 * b);
        let expected = model.beverloo_flow_rate() / (4.0 * b).sqrt();
        prop_assert!(rel(model.balance.flow_rate(tall), expected) < 1e-9);
    }

    /// The end point of docs/model.md §6 agrees with a brute-force sign scan (random scenes).
    #[test]
    fn end_point_matches_a_sign_scan(p in any_params()) {
        check_end_point(&p)?;
    }

    /// The same near the arrest regime of the paper's silo (q > 1, Fig. 7 territory).
    #[test]
    fn arrest_matches_a_sign_scan(mu in 0.15f64..0.21, alpha in 2.6f64..4.0, fill in 0.05f64..1.0) {
        check_end_point(&Params { mu, alpha, fill_height: fill, ..Params::paper() })?;
    }

    /// Q is finite, >= 0 and non-decreasing in the orifice size.
    #[test]
    fn flow_rate_grows_with_the_orifice(p in any_params(), grow in 1.0f64..1.5, fraction in 0.0f64..1.0) {
        let small = p.model();
        let large = Params { orifice_diameter: (p.orifice_diameter * grow).min(0.9 * p.silo_diameter), ..p }.model();
        let m = fraction * small.initial_flowing_mass();
        let (q1, q2) = (small.flow_rate(m), large.flow_rate(m));
        prop_assert!(q1.is_finite() && q1 >= 0.0 && q2.is_finite());
        prop_assert!(q1 <= q2 * (1.0 + 1e-12), "{} > {}", q1, q2);
    }

    /// Every length times lambda: Q times lambda^{5/2}, times times lambda^{1/2}.
    #[test]
    fn dimensional_scaling(p in any_params(), lambda in 0.01f64..100.0) {
        let base = p.model();
        let scaled = Params {
            silo_diameter: lambda * p.silo_diameter,
            fill_height: lambda * p.fill_height,
            grain_diameter: lambda * p.grain_diameter,
            orifice_diameter: lambda * p.orifice_diameter,
            ..p
        }.model();
        let z = 0.5 * p.fill_height;
        let q = base.balance.flow_rate(z);
        let q_scaled = scaled.balance.flow_rate(lambda * z);
        prop_assert!((q_scaled - lambda.powf(2.5) * q).abs() <= 1e-11 * q_scaled.max(1e-300) + 1e-300);
        let t = Discharge::solve(&base, DEFAULT_TOLERANCE).unwrap().discharge_time();
        let t_scaled = Discharge::solve(&scaled, DEFAULT_TOLERANCE).unwrap().discharge_time();
        prop_assert!((t_scaled - lambda.sqrt() * t).abs() <= 1e-10 * t_scaled, "{} vs {}", t_scaled, lambda.sqrt() * t);
    }

    /// M(t) conserves mass: dM/dt = -Q(M(t)) by central differences, M(0) = M0, M(T) = M_end,
    /// M never increases and never goes negative.
    #[test]
    fn discharge_conserves_mass(p in any_params()) {
        let model = p.model();
        let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
        let total = discharge.discharge_time();
        prop_assert!(total.is_finite() && total >= 0.0);
        prop_assert_eq!(discharge.mass_at(0.0), model.initial_flowing_mass());
        prop_assert_eq!(discharge.mass_at(total * 1.5 + 1.0), discharge.residual_mass());
        let mut previous = model.initial_flowing_mass();
        for i in 0..=200 {
            let m = discharge.mass_at(total * i as f64 / 200.0);
            prop_assert!(m.is_finite() && m >= 0.0 && m <= previous);
            previous = m;
        }
        if total > 0.0 {
            let delta = 1e-4 * total;
            for fraction in [0.1, 0.5, 0.9] {
                let t = fraction * total;
                let derivative = (discharge.mass_at(t - delta) - discharge.mass_at(t + delta)) / (2.0 * delta);
                let q = model.flow_rate(discharge.mass_at(t));
                prop_assert!(rel(derivative, q) < 1e-5, "{} vs {}", derivative, q);
            }
        }
    }
}

/// The end point of docs/model.md §6 against a brute-force scan of the sign of the textbook Eq. (8)
/// on 2000 heights.
fn check_end_point(p: &Params) -> Result<(), TestCaseError> {
    let model = p.model();
    let end = siloflow::core::EndPoint::of(&model);
    let flows = |z: f64| {
        let q = textbook_flow_rate(p, model.mass_at_height(z));
        q.is_finite() && q > 0.0
    };
    let n = 2000;
    let grid: Vec<f64> = (1..=n)
        .map(|i| p.fill_height * i as f64 / n as f64)
        .collect();
    if !flows(p.fill_height) {
        // Within rounding of beta(z0) = 0 either answer is right.
        let near_zero = model.balance.head(p.fill_height).abs() < 1e-12 * p.fill_height;
        prop_assert!(end.outcome == Outcome::NoFlow || near_zero, "{:?}", end);
        return Ok(());
    }
    match grid.iter().rposition(|&z| !flows(z)) {
        None => prop_assert!(
            end.outcome == Outcome::Emptied
                || (end.outcome == Outcome::Arrested && end.height < grid[0]),
            "{:?}",
            end
        ),
        Some(i) => {
            prop_assert_eq!(end.outcome, Outcome::Arrested);
            prop_assert!(
                end.height >= grid[i] * (1.0 - 1e-12) && end.height <= grid[i + 1],
                "{:?} vs {}",
                end,
                grid[i]
            );
        }
    }
    Ok(())
}
