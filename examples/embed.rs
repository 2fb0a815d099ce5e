//! Embedding siloflow: build a scene in code, ask for Q(M), the time to empty, and M(t) on a grid.
//!
//! Run: `cargo run --release --example embed`

use siloflow::core::{Circle, DEFAULT_TOLERANCE, Discharge, Scene};
use siloflow::dissipation::QuasiStatic;
use siloflow::pressure::Walters;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A 10 cm silo of 2 mm glass-like beads, filled to 40 cm, with a 15 mm orifice.
    let model = Scene::builder()
        .silo_diameter(0.10)
        .fill_height(0.40)
        .grain_diameter(0.002)
        .bulk_density(1500.0)
        .orifice(Circle::new(0.015))
        .pressure(Walters::new(0.204, 0.5))
        .dissipation(QuasiStatic {
            mu: 0.2,
            alpha: 2.5,
        })
        .resolve()?;

    // Q(M) needs no integration: Eq. (8) at any mass.
    let m0 = model.initial_flowing_mass();
    println!("M0 = {m0:.4} kg, Q(M0) = {:.6e} kg/s", model.flow_rate(m0));
    println!("Beverloo: {:.6e} kg/s", model.beverloo_flow_rate());

    // The discharge: end point, time to empty, M(t).
    let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE)?;
    let end = discharge.discharge_time();
    println!(
        "outcome: {}, time to empty: {end:.3} s",
        discharge.end().outcome
    );
    println!("time [s], mass [kg], flow rate [kg/s]");
    for i in 0..=10 {
        let t = end * f64::from(i) / 10.0;
        println!(
            "{t:10.3}, {:.6}, {:.6e}",
            discharge.mass_at(t),
            discharge.flow_rate_at(t)
        );
    }
    Ok(())
}
