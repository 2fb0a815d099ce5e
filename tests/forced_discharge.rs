//! Forced discharge (`[load]`, docs/model.md §5, §19): the end-of-discharge rate Q_end of the
//! paper's balance and of the footprint closure (`transmission = "footprint"`), each against its
//! closed form written here, the scaling laws they imply (the paper's sqrt(P) h^2, the DEM's
//! sqrt(rho_b P) h^3/D_s), the limit of a vanishing load (the free discharge), the budget, and
//! the load's share of the work.

mod common;

use std::f64::consts::PI;

use common::rel;
use siloflow::core::{DEFAULT_TOLERANCE, Discharge, Outcome, PowerBudget, Scene, Summary};

const G: f64 = 9.81;
const RHO_B: f64 = 1450.0;
/// rho_o/rho_b at the orifice.
const R: f64 = 0.5;

/// A cylinder of `diameter` (m) filled to 3 diameters, a circular orifice of `orifice` (m) with
/// Beverloo's `k`, 1 mm grains, Walters' stresses, mu = 0.2, alpha = 1.5 (q < 1), the converging zone
/// `zone` ("silo" or "orifice"), and `load` (the lines of a `[load]` table, or none).
fn scene(diameter: f64, orifice: f64, k: f64, zone: &str, load: &str) -> Scene {
    let text = format!(
        "[silo]\ndiameter = {diameter}\nfill_height = {}\n[material]\ngrain_diameter = 0.001\n\
         bulk_density = {RHO_B}\n[orifice]\ntype = \"circle\"\ndiameter = {orifice}\nk = {k}\n\
         density_ratio = {R}\n[pressure]\ntype = \"walters\"\ntan_delta = 0.204\n\
         wall_friction = 0.5\n[balance]\nconverging_zone = \"{zone}\"\n[dissipation]\n\
         type = \"quasi_static\"\nmu = 0.2\nalpha = 1.5\n{load}",
        3.0 * diameter
    );
    Scene::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn pressure(p: f64, transmission: &str) -> String {
    format!("[load]\ntype = \"pressure\"\npressure = {p}\ntransmission = \"{transmission}\"\n")
}

fn summary(scene: &Scene) -> Summary {
    let model = scene.resolve().unwrap();
    Summary::new(&Discharge::solve(&model, DEFAULT_TOLERANCE).unwrap())
}

/// Q_end of §6 under a pressure p felt as `share` p by the flowing column (docs/model.md §19):
/// sqrt(2) r rho_b A_o sqrt(share p (1 - q)/rho_b), A_o = pi h^2/4, h = D_o - k d, and
/// q = 2 mu alpha (1 - h/D_s) in the silo's band or 2 mu alpha in the orifice's funnel (§4).
fn end_rate(diameter: f64, orifice: f64, k: f64, zone: &str, p: f64, share: f64) -> f64 {
    let h = orifice - k * 0.001;
    let q = 2.0
        * 0.2
        * 1.5
        * if zone == "silo" {
            1.0 - h / diameter
        } else {
            1.0
        };
    let area = PI * h * h / 4.0;
    2f64.sqrt() * R * RHO_B * area * (share * p * (1.0 - q) / RHO_B).sqrt()
}

/// Both transmissions empty the silo under a load with Q(0) at its closed form: all of P for
/// the paper's balance, P A_f/A_s = P (D_o/D_s)^2 for the footprint's (the nominal hole).
#[test]
fn the_end_rate_is_the_closed_form_of_each_transmission() {
    for (diameter, orifice, k, zone) in [
        (0.016f64, 0.006f64, 1.4f64, "silo"),
        (0.03, 0.008, 1.72, "silo"),
        (0.05, 0.01, 0.0, "orifice"),
    ] {
        for p in [300.0, 3e3, 3e4] {
            for (transmission, share) in
                [("full", 1.0), ("footprint", (orifice / diameter).powi(2))]
            {
                let s = summary(&scene(
                    diameter,
                    orifice,
                    k,
                    zone,
                    &pressure(p, transmission),
                ));
                assert_eq!(s.outcome, Outcome::Emptied);
                let expected = end_rate(diameter, orifice, k, zone, p, share);
                let got = s.end_flow_rate.unwrap();
                assert!(
                    rel(got, expected) < 1e-12,
                    "{transmission} {p}: {got} {expected}"
                );
            }
        }
    }
}

/// The exponents of Q_end in P, h and D_s, from pairs of scenes (the orifice's funnel and k = 0,
/// so that q and h do not move with the sizes): the paper's balance gives 1/2, 2 and 0; the
/// footprint gives the DEM's 1/2, 3 and -1 (Pugnaloni, Madrid & Darias 2025).
#[test]
fn the_footprint_gives_the_dems_scaling_and_the_paper_does_not() {
    let end = |diameter: f64, orifice: f64, p: f64, transmission: &str| {
        summary(&scene(
            diameter,
            orifice,
            0.0,
            "orifice",
            &pressure(p, transmission),
        ))
        .end_flow_rate
        .unwrap()
    };
    let exponent = |a: f64, b: f64, ratio: f64| (b / a).ln() / ratio.ln();
    for (transmission, (in_p, in_h, in_d)) in
        [("full", (0.5, 2.0, 0.0)), ("footprint", (0.5, 3.0, -1.0))]
    {
        let base = end(0.04, 0.006, 2e3, transmission);
        let got_p = exponent(base, end(0.04, 0.006, 8e3, transmission), 4.0);
        let got_h = exponent(base, end(0.04, 0.009, 2e3, transmission), 1.5);
        let got_d = exponent(base, end(0.08, 0.006, 2e3, transmission), 2.0);
        for (got, expected) in [(got_p, in_p), (got_h, in_h), (got_d, in_d)] {
            assert!(
                (got - expected).abs() < 1e-10,
                "{transmission}: {got} {expected}"
            );
        }
    }
}

/// A vanishing load is the free discharge, bit for bit under either transmission (0 of a
/// surcharge is 0 of its share), and continuously: a load head p shortens the Torricelli end
/// by about sqrt(p/z0) of the time (T ~ sqrt(z0 + p) - sqrt(p)), 1.2e-6 for 1e-9 Pa.
#[test]
fn a_vanishing_load_is_the_free_discharge() {
    let free = summary(&scene(0.016, 0.006, 1.4, "silo", ""));
    for transmission in ["full", "footprint"] {
        let zero = summary(&scene(
            0.016,
            0.006,
            1.4,
            "silo",
            &pressure(0.0, transmission),
        ));
        assert_eq!(zero.discharge_time, free.discharge_time, "{transmission}");
        assert_eq!(zero.initial_flow_rate, free.initial_flow_rate);
        let tiny = summary(&scene(
            0.016,
            0.006,
            1.4,
            "silo",
            &pressure(1e-9, transmission),
        ));
        let head = 1e-9 / (RHO_B * G);
        let change = rel(tiny.discharge_time, free.discharge_time);
        assert!(
            change < 2.0 * (head / 0.048).sqrt(),
            "{transmission}: {change}"
        );
        assert!(tiny.discharge_time <= free.discharge_time);
    }
    assert_eq!(free.end_flow_rate, None);
    assert_eq!(free.load_energy_share, None);
}

/// Without a transmission the load is the paper's, bit for bit: `full` written or not.
#[test]
fn the_default_transmission_is_the_papers() {
    let written = summary(&scene(0.016, 0.006, 1.4, "silo", &pressure(2e3, "full")));
    let absent = summary(&scene(
        0.016,
        0.006,
        1.4,
        "silo",
        "[load]\ntype = \"pressure\"\npressure = 2000.0\n",
    ));
    assert_eq!(written, absent);
}

/// The budget closes with the footprint's term, which is the load's work off the footprint,
/// (1 - A_f/A_s) P A_s v, and the load's whole work is booked: P A_s v.
#[test]
fn the_footprint_budget_books_the_whole_load_and_closes() {
    let (diameter, orifice, k, p) = (0.03, 0.008, 1.72, 5e3);
    let model = scene(diameter, orifice, k, "silo", &pressure(p, "footprint"))
        .resolve()
        .unwrap();
    let area = PI * diameter * diameter / 4.0;
    let share = (orifice / diameter).powi(2);
    for mass in [
        model.initial_flowing_mass(),
        0.5 * model.initial_flowing_mass(),
        1e-4,
    ] {
        let b = PowerBudget::at(&model, mass);
        let v = b.flow_rate / (RHO_B * area);
        assert!(rel(b.load_power, p * area * v) < 1e-13);
        assert!(rel(b.dissipated_off_footprint, (1.0 - share) * p * area * v) < 1e-12);
        let input = b.gravity_power + b.load_power;
        let spent = b.outflow_power + b.dissipated_power;
        assert!(
            (input - spent).abs() < 1e-12 * input,
            "{mass}: {input} {spent}"
        );
    }
    let full = scene(diameter, orifice, k, "silo", &pressure(p, "full"))
        .resolve()
        .unwrap();
    assert_eq!(
        PowerBudget::at(&full, full.initial_flowing_mass()).dissipated_off_footprint,
        0.0
    );
}

/// The load's share of the work over an emptying without a heap: P/rho_b against gravity's
/// mean g z0/2, P/(P + rho_b g z0/2).
#[test]
fn the_load_share_of_the_work_is_its_closed_form() {
    let p = 2e3;
    let s = summary(&scene(0.016, 0.006, 1.4, "silo", &pressure(p, "full")));
    let z0 = 0.048;
    let expected = p / (p + RHO_B * G * z0 / 2.0);
    assert!(rel(s.load_energy_share.unwrap(), expected) < 1e-13);
}

/// An unknown transmission is refused, naming the field and the allowed values.
#[test]
fn an_unknown_transmission_is_refused() {
    let text = String::from(
        "[silo]\ndiameter = 0.016\nfill_height = 0.048\n[material]\ngrain_diameter = 0.001\n\
         bulk_density = 1450.0\n[orifice]\ntype = \"circle\"\ndiameter = 0.006\n[pressure]\n\
         type = \"walters\"\ntan_delta = 0.204\nwall_friction = 0.5\n[load]\ntype = \"pressure\"\n\
         pressure = 100.0\ntransmission = \"half\"\n",
    );
    let error = Scene::from_toml(&text).unwrap_err().to_string();
    assert!(error.contains("transmission"), "{error}");
    assert!(error.contains("footprint"), "{error}");
}
