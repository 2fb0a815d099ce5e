//! Rectangular and quasi-two-dimensional silos with slot orifices (docs/model.md §1-§4, §8):
//! each expectation is a closed form written here, a limit, or a second scene that must agree.

mod common;

use std::f64::consts::PI;

use common::rel;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Model, Outcome, Scene};

/// The scene of `silo` and `orifice` (TOML table bodies) with Walters' stresses and the given
/// quasi-static friction, 1 mm grains of rho_b = 1475 kg/m^3.
fn scene(silo: &str, orifice: &str, pressure: &str, dissipation: &str) -> Scene {
    let text = format!(
        "[silo]\n{silo}\n[material]\ngrain_diameter = 0.001\nbulk_density = 1475.0\n\
         [orifice]\n{orifice}\n[pressure]\n{pressure}\n[dissipation]\n{dissipation}\n"
    );
    Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

const WALTERS: &str = "type = \"walters\"\ntan_delta = 0.204\nwall_friction = 0.5";
const PAPER_FRICTION: &str = "type = \"quasi_static\"\nmu = 0.2\nalpha = 2.5";

fn model(silo: &str, orifice: &str, pressure: &str, dissipation: &str) -> Model {
    scene(silo, orifice, pressure, dissipation)
        .resolve()
        .unwrap()
}

fn time_to_empty(model: &Model) -> f64 {
    Discharge::solve(model, DEFAULT_TOLERANCE)
        .unwrap()
        .discharge_time()
}

/// Janssen in a 50 x 10 mm box whose plates (the 50 mm walls) have mu = 0.1 and whose side walls
/// have mu = 0.3, K = 0.4: the slice balance A dsigma/dz = rho g A - K sigma (mu_p 2W + mu_n 2D)
/// gives sigma_zz = (rho g/beta)(1 - e^{-beta z}) with beta = K (mu_p 2W + mu_n 2D)/(W D)
/// = 12.8 1/m, and the perimeter-mean wall stress K sigma_zz averages over the depth to
/// K (rho g/beta)(1 - (1 - e^{-beta z})/(beta z)).
#[test]
fn janssen_in_a_rectangle_with_glass_plates() {
    let model = model(
        "type = \"rectangular\"\nwidth = 0.05\ndepth = 0.01\nplate_friction = 0.1\nfill_height = 0.2",
        "type = \"slot\"\nwidth = 0.006",
        "type = \"janssen\"\ntan_delta = 0.75\nwall_friction = 0.3\nlateral_ratio = 0.4",
        PAPER_FRICTION,
    );
    let (weight, k) = (1475.0 * 9.81, 0.4);
    let beta = k * (0.1 * 2.0 * 0.05 + 0.3 * 2.0 * 0.01) / (0.05 * 0.01);
    assert!(rel(beta, 12.8) < 1e-15);
    assert!(rel(model.stresses.decay_rate(), beta) < 1e-14);
    for z in [1e-6, 1e-3, 0.02, 0.2, 1.0, 10.0] {
        let x = beta * z;
        let sigma = weight / beta * -(-x).exp_m1();
        // (1 - (1 - e^{-x})/x)/x = sum (-x)^n/(n + 2)!, summed directly where it cancels.
        let average = if x < 0.1 {
            (0..12).rev().fold(0.0, |sum, n| {
                let factorial: f64 = (1..=n + 2).map(f64::from).product();
                sum + (-x).powi(n) / factorial
            }) * x
        } else {
            1.0 + (-x).exp_m1() / x
        };
        let mean = k * weight / beta * average;
        assert!(rel(model.stresses.sigma_zz_bottom(z), sigma) < 1e-13, "{z}");
        assert!(rel(model.stresses.sigma_rr_mean(z), mean) < 1e-12, "{z}");
    }
}

/// A square section of side D and the cylinder of diameter D have the same hydraulic diameter
/// and, for the same orifice, the same converging-zone share A_2/A_s = 2 (1 - h/D): the same
/// head beta(z) at every height, so the square box holds 4/pi times the mass at each height and
/// takes 4/pi times as long to empty. A 60 x 15 mm box has the hydraulic diameter of a 24 mm
/// cylinder but a converging zone along its 60 mm side: there the two must differ, by
/// q = mu alpha P H_c/A_s written out.
#[test]
fn a_square_section_is_a_cylinder_of_the_same_hydraulic_diameter() {
    let orifice = "type = \"circle\"\ndiameter = 0.006";
    let cylinder = model(
        "diameter = 0.03\nfill_height = 0.3",
        orifice,
        WALTERS,
        PAPER_FRICTION,
    );
    let square = model(
        "type = \"rectangular\"\nwidth = 0.03\ndepth = 0.03\nfill_height = 0.3",
        orifice,
        WALTERS,
        PAPER_FRICTION,
    );
    for z in [1e-5, 0.01, 0.1, 0.3, 3.0] {
        assert!(
            rel(square.balance.head(z), cylinder.balance.head(z)) < 1e-14,
            "{z}"
        );
    }
    assert!(
        rel(
            square.initial_flowing_mass(),
            4.0 / PI * cylinder.initial_flowing_mass()
        ) < 1e-15
    );
    let ratio = time_to_empty(&square) / time_to_empty(&cylinder);
    assert!(rel(ratio, 4.0 / PI) < 1e-11, "{ratio}");

    let long = model(
        "type = \"rectangular\"\nwidth = 0.06\ndepth = 0.015\nfill_height = 0.3",
        orifice,
        WALTERS,
        PAPER_FRICTION,
    );
    let round = model(
        "diameter = 0.024\nfill_height = 0.3",
        orifice,
        WALTERS,
        PAPER_FRICTION,
    );
    assert!(rel(long.stresses.hydraulic_diameter, 0.024) < 1e-15);
    assert!(rel(long.stresses.decay_rate(), round.stresses.decay_rate()) < 1e-15);
    let h = 0.006 - 1.72 * 0.001;
    let q_long = 0.2 * 2.5 * (2.0 * (0.06 + 0.015)) * ((0.06 - h) / 2.0) / (0.06 * 0.015);
    let q_round = 2.0 * 0.2 * 2.5 * (1.0 - h / 0.024);
    assert!(rel(long.converging_friction_number(), q_long) < 1e-14);
    assert!(rel(round.converging_friction_number(), q_round) < 1e-14);
    assert!(q_long > 1.0 && q_round < 1.0);
}

/// Beverloo's two-dimensional rule for a slot, Q = C rho_b sqrt(g) h^{3/2} l with C = sqrt(2) r
/// and Hagen's Q = r rho_b h l sqrt(g h) (docs/model.md §8): h = w - k d, and l the depth less
/// half a rim's k d for a slot across it between plates as rough as the walls, l - k d for a
/// shorter one.
#[test]
fn slot_reference_rates() {
    let box_silo = "type = \"rectangular\"\nwidth = 0.08\ndepth = 0.005\nfill_height = 0.15";
    let across = model(
        box_silo,
        "type = \"slot\"\nwidth = 0.008",
        WALTERS,
        PAPER_FRICTION,
    );
    let (rho, g, r): (f64, f64, f64) = (1475.0, 9.81, 0.5);
    let h: f64 = 0.008 - 1.72 * 0.001;
    let l = 0.005 - 0.5 * 1.72 * 0.001;
    assert!(rel(across.orifice.area, h * l) < 1e-15);
    let beverloo = 2f64.sqrt() * r * rho * g.sqrt() * h.powf(1.5) * l;
    assert!(rel(across.beverloo_flow_rate(), beverloo) < 1e-14);
    assert!(rel(across.beverloo_prefactor(), 2f64.sqrt() * r) < 1e-15);
    assert!(rel(across.hagen_flow_rate(), r * rho * h * l * (g * h).sqrt()) < 1e-14);
    let short = model(
        box_silo,
        "type = \"slot\"\nwidth = 0.008\nlength = 0.004\nk = 1.5",
        WALTERS,
        PAPER_FRICTION,
    );
    let (h, l) = (0.008 - 1.5 * 0.001, 0.004 - 1.5 * 0.001);
    assert!(rel(short.orifice.area, h * l) < 1e-14);
    assert!(rel(short.beverloo_prefactor(), 2f64.sqrt() * r) < 1e-14);
}

/// A square slot (w = l, not across the depth) is the square orifice of that side: the same
/// scene, number for number, in a box and in a thin cell.
#[test]
fn a_square_slot_is_the_square_orifice() {
    for silo in [
        "type = \"rectangular\"\nwidth = 0.04\ndepth = 0.04\nfill_height = 0.2",
        "type = \"rectangular\"\nwidth = 0.1\ndepth = 0.012\nfill_height = 0.2",
    ] {
        let slot = model(
            silo,
            "type = \"slot\"\nwidth = 0.01\nlength = 0.01",
            WALTERS,
            "type = \"quasi_static\"\nmu = 0.2\nalpha = 0.3",
        );
        let square = model(
            silo,
            "type = \"square\"\nside = 0.01",
            WALTERS,
            "type = \"quasi_static\"\nmu = 0.2\nalpha = 0.3",
        );
        assert_eq!(slot.orifice.area, square.orifice.area);
        assert_eq!(slot.converging_zone, square.converging_zone);
        assert_eq!(slot.beverloo_flow_rate(), square.beverloo_flow_rate());
        let m0 = slot.initial_flowing_mass();
        assert_eq!(slot.flow_rate(0.5 * m0), square.flow_rate(0.5 * m0));
        assert_eq!(time_to_empty(&slot), time_to_empty(&square));
    }
}

/// The paper's route to C (docs/model.md §8) in a box: with mu K_w = B (mu = tan(phi)) and
/// 2 mu alpha = 1, a tall column's head is (1 - q)/b. For a square slot in a square box it is
/// h/(4B), Beverloo's rule with C = sqrt(2) r as for the square orifice in a cylinder; for a slot
/// across the depth D of a box of width W it is (h + W (D - W)/(W + D))/(4B).
#[test]
fn the_papers_route_to_beverloo_in_a_box() {
    let walls = siloflow::pressure::Walters::new(0.204, 0.5);
    let coefficients = siloflow::pressure::PressureLaw::coefficients(&walls).unwrap();
    let b = coefficients.redirection_factor;
    let mu = coefficients.tan_phi;
    let friction = format!("type = \"quasi_static\"\nmu = {mu}\nalpha = {}", 0.5 / mu);
    let cases = [
        (
            0.04,
            0.04,
            "type = \"slot\"\nwidth = 0.01\nlength = 0.01",
            0.0,
        ),
        (
            0.03,
            0.025,
            "type = \"slot\"\nwidth = 0.01",
            0.03 * (0.025 - 0.03) / 0.055,
        ),
        (
            0.02,
            0.05,
            "type = \"slot\"\nwidth = 0.01",
            0.02 * (0.05 - 0.02) / 0.07,
        ),
    ];
    for (width, depth, orifice, offset) in cases {
        let silo =
            format!("type = \"rectangular\"\nwidth = {width}\ndepth = {depth}\nfill_height = 0.1");
        let model = model(&silo, orifice, WALTERS, &friction);
        let h = 0.01 - 1.72 * 0.001;
        let head = (h + offset) / (4.0 * b);
        let expected = model.balance.flow_scale * head.sqrt();
        let tall = model.tall_column_flow_rate(5.0).unwrap();
        assert!(
            rel(tall, expected) < 1e-9,
            "{width} x {depth}: {tall} {expected}"
        );
    }
}

/// Every length times lambda (box, slot, grains, fill): heads and h scale as lambda, Q as
/// lambda^{5/2}, the mass as lambda^3, so the time to empty as sqrt(lambda).
#[test]
fn dimensional_scaling() {
    let build = |lambda: f64| {
        let silo = format!(
            "type = \"rectangular\"\nwidth = {}\ndepth = {}\nplate_friction = 0.1\nfill_height = {}",
            0.08 * lambda,
            0.005 * lambda,
            0.15 * lambda
        );
        let orifice = format!("type = \"slot\"\nwidth = {}", 0.008 * lambda);
        let mut scene = scene(
            &silo,
            &orifice,
            WALTERS,
            "type = \"quasi_static\"\nmu = 0.1\nalpha = 0.25",
        );
        scene.material.grain_diameter *= lambda;
        scene.resolve().unwrap()
    };
    let (one, three) = (build(1.0), build(3.0));
    let q = |m: &Model| m.flow_rate(m.initial_flowing_mass());
    assert!(q(&one) > 0.0);
    let rates = q(&three) / q(&one);
    assert!(rel(rates, 3f64.powf(2.5)) < 1e-13, "{rates}");
    let ratio = time_to_empty(&three) / time_to_empty(&one);
    assert!(rel(ratio, 3f64.sqrt()) < 1e-11, "{ratio}");
}

/// Without dissipation (Eq. 9) dz/dt = -(r A_o/A_s) sqrt(2 g z): sqrt(z) falls linearly, and the
/// thin cell empties in T = (A_s/(r A_o)) sqrt(2 z0/g).
#[test]
fn the_inviscid_slot_empties_by_torricelli() {
    let model = model(
        "type = \"rectangular\"\nwidth = 0.08\ndepth = 0.005\nfill_height = 0.15",
        "type = \"slot\"\nwidth = 0.008\ndensity_ratio = 0.6",
        WALTERS,
        "type = \"none\"",
    );
    let a_s = 0.08 * 0.005;
    let a_o = (0.008 - 1.72 * 0.001) * (0.005 - 0.5 * 1.72 * 0.001); // the plates' layer, §2
    let rate = 0.6 * a_o / a_s * (9.81f64 / 2.0).sqrt();
    let total = 0.15f64.sqrt() / rate;
    let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
    assert!(rel(discharge.discharge_time(), total) < 1e-12);
    for fraction in [0.1, 0.5, 0.9] {
        let t = fraction * total;
        let z = (0.15f64.sqrt() - rate * t).powi(2);
        let expected = 1475.0 * a_s * z;
        assert!(rel(discharge.mass_at(t), expected) < 1e-12, "{t}");
    }
}

/// Hard cases: a cell three grains deep, and a slot all but as wide as the box; both solve to
/// finite numbers and end where their outcome says.
#[test]
fn a_very_thin_cell_and_a_slot_nearly_as_wide_as_the_box() {
    let cases = [
        (
            "type = \"rectangular\"\nwidth = 0.1\ndepth = 0.003\nplate_friction = 0.05\nfill_height = 0.3",
            "type = \"slot\"\nwidth = 0.01",
        ),
        (
            "type = \"rectangular\"\nwidth = 0.02\ndepth = 0.01\nfill_height = 0.1",
            "type = \"slot\"\nwidth = 0.019999",
        ),
    ];
    for (silo, orifice) in cases {
        for alpha in [0.05, 2.5] {
            let friction = format!("type = \"quasi_static\"\nmu = 0.2\nalpha = {alpha}");
            let model = model(silo, orifice, WALTERS, &friction);
            let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap();
            let end = discharge.end();
            let t = discharge.discharge_time();
            assert!(t.is_finite() && t >= 0.0, "{silo} {alpha}: {t}");
            for i in 0..=10 {
                let m = discharge.mass_at(t * f64::from(i) / 10.0);
                assert!(m.is_finite() && m >= 0.0 && m <= model.initial_flowing_mass());
            }
            let q0 = model.flow_rate(model.initial_flowing_mass());
            match end.outcome {
                Outcome::Emptied => assert!(q0 > 0.0 && discharge.residual_mass() == 0.0),
                Outcome::Arrested => assert!(discharge.residual_mass() > 0.0),
                Outcome::NoFlow => assert_eq!(q0, 0.0),
                other => panic!("{silo} {alpha}: {other:?}"),
            }
        }
    }
}

/// The builder makes the same cell as the example's TOML, number for number.
#[test]
fn the_builder_makes_the_example_cell() {
    use siloflow::core::Slot;
    use siloflow::dissipation::QuasiStatic;
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/quasi_2d_slot.toml"
    ))
    .unwrap();
    let (_, from_toml) = Scene::load(&text).unwrap();
    let built = Scene::builder()
        .rectangular_silo(0.08, 0.005)
        .plate_friction(0.15)
        .fill_height(0.15)
        .orifice(Slot::across(0.008))
        .balance(siloflow::core::BalanceOptions {
            head_reach: Some(1.43),
            converging_zone: siloflow::core::ConvergingZoneKind::Orifice,
            ..Default::default()
        })
        .dissipation(QuasiStatic {
            mu: 0.08,
            alpha: 5.003,
        })
        .resolve()
        .unwrap();
    assert_eq!(format!("{built:?}"), format!("{from_toml:?}"));
}
