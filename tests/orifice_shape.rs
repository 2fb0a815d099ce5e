//! An orifice shape defined outside siloflow's crates (issue 30): a regular hexagon, implemented
//! and registered in this file alone, selected by a scene's `[orifice] type`, solved, fitted and
//! refused where the heap and the DEM deck have no outline for it, without an edit of any crate.

use serde::{Deserialize, Serialize};
use siloflow::check::{self as check, FieldError};
use siloflow::core::geometry::Section;
use siloflow::core::hole::{NominalHole, Outline};
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, EffectiveOrifice, Orifice, Scene};
use siloflow::fit::orifice::{OrificeModel, fit_orifice};

/// A regular hexagon of `across_flats` F (m), centred: h = F - k d across its flats, area
/// (sqrt 3/2) h^2, perimeter 2 sqrt 3 h, so its funnel factor P_f h/(2 A_o) is 2, a circle's.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Hexagon {
    across_flats: f64,
    k: f64,
    #[serde(default = "half")]
    density_ratio: f64,
}

fn half() -> f64 {
    0.5
}

siloflow::check::numeric_fields!(Hexagon {
    across_flats,
    k,
    density_ratio
});

const SQRT_3: f64 = 1.732_050_807_568_877_2;

impl Hexagon {
    /// The largest F whose corners, 2F/sqrt 3 apart, stay inside a cylinder's base.
    fn largest(section: &Section) -> f64 {
        match *section {
            Section::Circle { diameter } => 0.5 * SQRT_3 * diameter,
            Section::Rectangle { .. } => 0.0,
        }
    }
}

#[typetag::serde(name = "hexagon")]
impl Orifice for Hexagon {
    fn effective(
        &self,
        grain_diameter: f64,
        section: &Section,
    ) -> Result<EffectiveOrifice, FieldError> {
        let largest = Self::largest(section);
        check::in_range("across_flats", self.across_flats, 1e-9, largest, "m")?;
        check::non_negative_at_most("k", self.k, 1e3, "dimensionless")?;
        check::in_range(
            "density_ratio",
            self.density_ratio,
            1e-6,
            1.0,
            "rho_o/rho_b",
        )?;
        let h = self.across_flats - self.k * grain_diameter;
        Ok(EffectiveOrifice {
            effective_size: h,
            effective_length: h,
            area: if h > 0.0 { 0.5 * SQRT_3 * h * h } else { 0.0 },
            density_ratio: self.density_ratio,
            funnel_factor: 2.0,
        })
    }

    fn hole(&self, section: &Section) -> NominalHole {
        NominalHole {
            size_field: "across_flats",
            size: self.across_flats,
            largest_size: Self::largest(section),
            area: 0.5 * SQRT_3 * self.across_flats * self.across_flats,
            outline: Outline::Other,
        }
    }
}

/// The default scene's text (the paper's 30 mm silo) with its `[orifice]` table replaced by
/// `table`.
fn text_with(table: &str) -> String {
    let text = siloflow::core::DEFAULT_SCENE;
    let start = text.find("[orifice]").unwrap();
    let end = start + 1 + text[start + 1..].find("\n[").unwrap();
    format!("{}[orifice]\n{table}{}", &text[..start], &text[end..])
}

/// That scene, loaded.
fn scene_with(table: &str) -> Scene {
    Scene::load(&text_with(table)).unwrap().0
}

const F: f64 = 0.006;
const K: f64 = 1.5;

fn hexagon() -> Scene {
    scene_with(&format!(
        "type = \"hexagon\"\nacross_flats = {F}\nk = {K}\n"
    ))
}

/// Under the quasi-static balance Q = sqrt(2 g) rho_o A_o sqrt(beta) (docs/model.md §6), and beta
/// reads the orifice only through h and c_o: a hexagon and a circle of the same effective size
/// (c_o = 2 both) flow in the ratio of their areas, (sqrt 3/2)/(pi/4) = 2 sqrt 3/pi, at every
/// mass, and empty in its inverse.
#[test]
fn a_hexagon_flows_as_a_circle_of_its_size_scaled_by_its_area() {
    let hexagon = hexagon().resolve().unwrap();
    let circle = scene_with(&format!("type = \"circle\"\ndiameter = {F}\nk = {K}\n"))
        .resolve()
        .unwrap();
    let ratio = 2.0 * SQRT_3 / std::f64::consts::PI;
    assert_eq!(
        hexagon.initial_flowing_mass(),
        circle.initial_flowing_mass()
    );
    for fraction in [1.0, 0.5, 0.1, 0.01] {
        let m = fraction * circle.initial_flowing_mass();
        let (qh, qc) = (hexagon.flow_rate(m), circle.flow_rate(m));
        assert!(
            (qh / (ratio * qc) - 1.0).abs() < 1e-14,
            "M = {m}: {qh} vs {qc}"
        );
    }
    let time = |model| {
        Discharge::solve(model, DEFAULT_TOLERANCE)
            .unwrap()
            .discharge_time()
    };
    let (th, tc) = (time(&hexagon), time(&circle));
    assert!((th * ratio / tc - 1.0).abs() < 1e-6, "{th} vs {tc}");
}

/// `fit orifice` sweeps the shape's own size field and bound: Beverloo rates C rho_b sqrt(g) h^{5/2} with the
/// hexagon's C = sqrt(2) r A_o/h^2 = sqrt(2) r sqrt(3)/2 (docs/model.md §8) and k = 1.5 return
/// that k.
#[test]
fn the_orifice_fit_reads_the_shapes_size_field() {
    let scene = hexagon();
    let (rho_b, g, d) = (1475.0f64, 9.81f64, 0.001f64);
    let c = 2f64.sqrt() * 0.5 * 0.5 * SQRT_3;
    let sizes = [0.004, 0.005, 0.006, 0.008, 0.01];
    let rates: Vec<f64> = sizes
        .iter()
        .map(|f: &f64| c * rho_b * g.sqrt() * (f - K * d).powf(2.5))
        .collect();
    let fit = fit_orifice(&scene, &sizes, &rates, OrificeModel::Beverloo, false).unwrap();
    let k = fit.parameter("k").unwrap().value;
    assert!((k - K).abs() < 1e-6, "k = {k}");
    // Eq. (8) at the fill, varying `orifice.across_flats`: rates of circles of the same sizes
    // scaled by the area ratio of the first test return k too.
    let ratio = 2.0 * SQRT_3 / std::f64::consts::PI;
    let rates: Vec<f64> = sizes
        .iter()
        .map(|f| {
            let circle = scene_with(&format!("type = \"circle\"\ndiameter = {f}\nk = {K}\n"))
                .resolve()
                .unwrap();
            ratio * circle.flow_rate(circle.initial_flowing_mass())
        })
        .collect();
    let fit = fit_orifice(&scene, &sizes, &rates, OrificeModel::Eq8, false).unwrap();
    let k = fit.parameter("k").unwrap().value;
    assert!((k - K).abs() < 1e-6, "k = {k}");
}

/// Where a model needs an outline the shape does not give, the scene is refused by field: the
/// stagnant heap (docs/model.md §15) and the DEM deck's base mesh (§14).
#[test]
fn what_needs_an_outline_refuses_an_unknown_one() {
    let mut scene = hexagon();
    scene.material.tan_repose = Some(0.3);
    let error = scene.resolve().unwrap_err().to_string();
    assert!(error.contains("material.tan_repose"), "{error}");
    let error =
        siloflow::deck::dem_deck(&hexagon(), &siloflow::deck::DemOptions::default()).unwrap_err();
    assert_eq!(error.field, "orifice.type");
    // A hexagon wider than the base admits (F > sqrt(3) D_s/2 = 25.98 mm) is the shape's own
    // range error, located in the text.
    let wide = text_with("type = \"hexagon\"\nacross_flats = 0.03\nk = 1.5\n");
    let error = Scene::load(&wide).unwrap_err();
    let message = error.to_string();
    assert!(message.contains("orifice.across_flats"), "{message}");
    assert!(message.contains("2.598"), "{message}");
    assert!(error.location().is_some(), "{message}");
}
