//! A rate-dependent friction law defined outside siloflow's crates (issue 13.4): implemented and
//! registered here, selected by a scene's `[dissipation] type`, solved without an edit of core.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use siloflow::check::{self as check, FieldError};
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Scene};
use siloflow::dissipation::{DissipationLaw, Friction, RateLaw};

/// mu_eff(I) = mu_s + span tanh(I/I_c): a saturating law of another shape than Jop et al.'s.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct TanhLaw {
    mu_s: f64,
    span: f64,
    i_c: f64,
    alpha: f64,
}

siloflow::check::numeric_fields!(TanhLaw {
    mu_s,
    span,
    i_c,
    alpha
});

#[derive(Debug)]
struct TanhRate {
    span: f64,
    i_c: f64,
}

impl RateLaw for TanhRate {
    fn excess(&self, inertial_number: f64) -> f64 {
        self.span * (inertial_number / self.i_c).tanh()
    }

    fn excess_slope(&self, inertial_number: f64) -> f64 {
        let c = (inertial_number / self.i_c).cosh();
        self.span / (self.i_c * c * c)
    }

    fn saturated_excess(&self) -> f64 {
        self.span
    }
}

#[typetag::serde(name = "tanh_rate")]
impl DissipationLaw for TanhLaw {
    fn friction(&self) -> Result<Friction, FieldError> {
        Ok(Friction {
            mu: check::non_negative_at_most("mu_s", self.mu_s, 1e3, "dimensionless")?,
            alpha: check::non_negative_at_most("alpha", self.alpha, 1e6, "dimensionless")?,
            rheology: Some(Arc::new(TanhRate {
                // Not range-checked here: the contract check of the resolution refuses a
                // negative span (a decreasing excess).
                span: self.span,
                i_c: check::positive_at_most("i_c", self.i_c, 1e6, "dimensionless")?,
            })),
        })
    }
}

const MU_S: f64 = 0.38;
const SPAN: f64 = 0.1;
const I_C: f64 = 1e-3;
const ALPHA: f64 = 1.2;

/// The mu(I) example scene's text with its `[dissipation]` table replaced by `table`.
fn text_with(table: &str) -> String {
    let text = include_str!("../examples/scenes/mu_i.toml");
    let head = &text[..text.find("[dissipation]").unwrap()];
    format!("{head}[dissipation]\n{table}")
}

/// That scene, loaded.
fn scene_with(table: &str) -> Scene {
    Scene::load(&text_with(table)).unwrap().0
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The law as it enters the balance, written out from its definition: I = Q d sqrt(rho_p) /
/// (rho_b A_s R_s sqrt(<sigma_rr>)) (model reference §4) and mu = mu_s + span tanh(I/I_c).
#[test]
fn an_external_rate_law_is_the_friction_the_balance_charges() {
    let table = format!(
        "type = \"tanh_rate\"\nmu_s = {MU_S}\nspan = {SPAN}\ni_c = {I_C}\nalpha = {ALPHA}\n"
    );
    let model = scene_with(&table).resolve().unwrap();
    let (d, rho_p, rho_b, silo) = (0.001f64, 2500.0f64, 1475.0f64, 0.030f64);
    let area = std::f64::consts::PI * silo * silo / 4.0;
    for fraction in [1.0, 0.3] {
        let z = model.height_of_mass(fraction * model.initial_flowing_mass());
        let sigma = model.stresses.sigma_rr_mean(z);
        for q in [1e-4, 3e-3] {
            let i = q * d * rho_p.sqrt() / (rho_b * area * (0.5 * silo) * sigma.sqrt());
            let expected = MU_S + SPAN * (i / I_C).tanh();
            assert!(rel(model.effective_friction(z, q), expected) < 1e-13);
        }
    }
}

/// Q(M) under the external law is the fixed point it must be: the quasi-static flow rate at the
/// constant friction mu_eff(I(Q)) is Q itself; and the discharge time lies between those at the
/// law's two bounds, mu_s and mu_s + span.
#[test]
fn an_external_rate_law_solves_as_its_fixed_point() {
    let table = format!(
        "type = \"tanh_rate\"\nmu_s = {MU_S}\nspan = {SPAN}\ni_c = {I_C}\nalpha = {ALPHA}\n"
    );
    let model = scene_with(&table).resolve().unwrap();
    let constant = |mu: f64| {
        scene_with(&format!(
            "type = \"quasi_static\"\nmu = {mu}\nalpha = {ALPHA}\n"
        ))
        .resolve()
        .unwrap()
    };
    for fraction in [0.9, 0.4, 0.05] {
        let m = fraction * model.initial_flowing_mass();
        let q = model.flow_rate(m);
        let mu = model.effective_friction(model.height_of_mass(m), q);
        assert!(mu > MU_S + 0.01 * SPAN && mu < MU_S + SPAN, "mu = {mu}");
        assert!(rel(constant(mu).flow_rate(m), q) < 1e-12, "M = {m}");
    }
    let time = |model: &siloflow::core::Model| {
        Discharge::solve(model, DEFAULT_TOLERANCE)
            .unwrap()
            .discharge_time()
    };
    let t = time(&model);
    assert!(
        time(&constant(MU_S)) < t && t < time(&constant(MU_S + SPAN)),
        "T = {t}"
    );
}

/// A rate law that breaks the contract (decreasing in I, non-zero at rest, not finite) is
/// refused when the scene resolves, naming the law's field and where it failed, instead of
/// leaving the solver's monotone bracket to fail.
#[test]
fn a_rate_law_that_breaks_its_contract_is_refused() {
    #[derive(Debug)]
    struct Broken(fn(f64) -> f64);
    impl RateLaw for Broken {
        fn excess(&self, i: f64) -> f64 {
            (self.0)(i)
        }
        fn excess_slope(&self, _: f64) -> f64 {
            0.0
        }
        fn saturated_excess(&self) -> f64 {
            1.0
        }
    }
    let friction = |law: fn(f64) -> f64| Friction {
        mu: MU_S,
        alpha: ALPHA,
        rheology: Some(Arc::new(Broken(law))),
    };
    for (law, found) in [
        ((|i: f64| 0.1 - 0.1 / (1.0 + i)) as fn(f64) -> f64, None),
        (|i: f64| -0.1 * i / (1.0 + i), Some("at I = 1e-12")),
        (|i: f64| 0.1 + 0.0 * i, Some("at I = 0")),
        (
            |i: f64| if i > 1.0 { f64::NAN } else { i / (1.0 + i) },
            Some("at I = 3.16"),
        ),
        (|i: f64| 2.0 * i / (1.0 + i), Some("the limit 1")),
    ] {
        match (friction(law).checked(), found) {
            (Ok(_), None) => {}
            (Err(e), Some(text)) => {
                let message = e.to_string();
                assert!(
                    message.contains("type") && message.contains(text),
                    "{message}"
                );
            }
            (result, expected) => panic!("{result:?} where {expected:?} was expected"),
        }
    }
    // Through a scene: the tanh law resolves, the same law with a negative span does not.
    let table = |span: f64| {
        format!(
            "type = \"tanh_rate\"\nmu_s = {MU_S}\nspan = {span}\ni_c = {I_C}\nalpha = {ALPHA}\n"
        )
    };
    assert!(Scene::load(&text_with(&table(SPAN))).is_ok());
    let error = Scene::load(&text_with(&table(-SPAN)))
        .unwrap_err()
        .to_string();
    assert!(error.contains("dissipation.type"), "{error}");
}
