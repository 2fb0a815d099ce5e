//! 95 % bands of calibrated predictions (docs/model.md §23): the linearised band against a
//! closed form (Torricelli's), against sampling of the fields, and its coverage over refits of
//! synthetic data.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use siloflow::core::Scene;
use siloflow::core::bands::{bands, measures_at};
use siloflow::core::calibration::Calibration;
use siloflow::core::design::Measure;
use siloflow::fit::orifice::{OrificeModel, fit_orifice};

fn calibrated(mut scene: Scene, parameters: &[&str], covariance: Vec<Vec<f64>>, dof: f64) -> Scene {
    scene.calibration = Some(Calibration {
        parameters: parameters.iter().map(|p| (*p).to_owned()).collect(),
        covariance,
        degrees_of_freedom: dof,
        method: "given".into(),
    });
    scene
}

fn inviscid() -> Scene {
    Scene::load(include_str!("../examples/scenes/inviscid.toml"))
        .unwrap()
        .0
}

/// Inviscid: T = 2 rho_b A_s sqrt(z0)/K with K proportional to (D_o - k d)^2, so dT/dk =
/// 2 d T/(D_o - k d) and the band of T is T -+ t 2 d T sigma_k/(D_o - k d) (t of 10^6 degrees of
/// freedom, 1.9599664).
#[test]
fn the_band_of_an_inviscid_discharge_time_is_torricellis() {
    let sigma_k = 0.05;
    let scene = calibrated(
        inviscid(),
        &["orifice.k"],
        vec![vec![sigma_k * sigma_k]],
        1e6,
    );
    let band = bands(&scene, &[Measure::DischargeTime]).unwrap()[0];
    let (d_o, k, d) = (0.006, 1.72, 0.001);
    let stderr = 2.0 * d * band.value * sigma_k / (d_o - k * d);
    assert!(
        (band.stderr / stderr - 1.0).abs() < 1e-6,
        "{band:?} vs {stderr}"
    );
    // z + (z^3 + z)/(4 nu) at nu = 10^6, z = 1.959963985 (Cornish-Fisher).
    let t = 1.959_966_357;
    assert!(
        (band.high - band.value - t * stderr).abs() < 1e-6 * band.value,
        "{band:?}"
    );
    assert!(
        (band.value - band.low - t * stderr).abs() < 1e-6 * band.value,
        "{band:?}"
    );
}

/// A second method: the fields drawn from N(x, C) (Cholesky of C, 4000 draws, seeded), each
/// solved; the measures' sample standard deviations agree with the linearised ones within 5 %
/// for the paper's silo with alpha and k uncertain and correlated (mu is not drawn: the paper's
/// silo stops flowing just above mu = 0.2, §6, where no linearisation holds).
#[test]
fn the_linearised_band_agrees_with_sampling_the_fields() {
    let (s_alpha, s_k, r) = (0.03, 0.04, 0.4);
    let covariance = vec![
        vec![s_alpha * s_alpha, r * s_alpha * s_k],
        vec![r * s_alpha * s_k, s_k * s_k],
    ];
    let fields = ["dissipation.alpha", "orifice.k"];
    let scene = calibrated(Scene::paper(), &fields, covariance, 1e6);
    let measures = [Measure::InitialFlowRate, Measure::DischargeTime];
    let linear = bands(&scene, &measures).unwrap();
    let (alpha, k) = (2.5, 1.72);
    let mut rng = StdRng::seed_from_u64(7);
    let mut sums = [(0.0f64, 0.0f64); 2];
    let draws = 4000;
    for _ in 0..draws {
        let (z1, z2): (f64, f64) = (
            StandardNormal.sample(&mut rng),
            StandardNormal.sample(&mut rng),
        );
        // C = L L^T with L = [[s_alpha, 0], [r s_k, sqrt(1 - r^2) s_k]].
        let x_alpha = alpha + s_alpha * z1;
        let x_k = k + s_k * (r * z1 + (1.0 - r * r).sqrt() * z2);
        let values =
            measures_at(&scene, &[(fields[0], x_alpha), (fields[1], x_k)], &measures).unwrap();
        for (sum, value) in sums.iter_mut().zip(values.clone()) {
            let v = value.unwrap_or_else(|| panic!("{x_alpha} {x_k}: {values:?}"));
            sum.0 += v;
            sum.1 += v * v;
        }
    }
    for (band, (sum, squares)) in linear.iter().zip(sums) {
        let n = f64::from(draws);
        let mean = sum / n;
        let sd = ((squares / n - mean * mean) * n / (n - 1.0)).sqrt();
        assert!(
            (band.stderr / sd - 1.0).abs() < 0.05,
            "{band:?}: sampled {sd}"
        );
    }
}

/// Coverage: Eq. (8) rates of the paper's silo at 12 orifices (4-12 mm, k = 1.72), each with
/// 2 % Gaussian noise, refitted for k over 200 seeds; the band of Q(M0) through a held-out 7.3 mm
/// orifice from each fit's k, standard error and degrees of freedom covers the true rate in
/// 90-97 % of the seeds.
#[test]
fn the_band_covers_the_truth_at_a_held_out_orifice() {
    let paper = Scene::paper();
    let sizes: Vec<f64> = (0..12)
        .map(|i| 0.004 + 0.008 * f64::from(i) / 11.0)
        .collect();
    let rate = |scene: &Scene, size: f64| {
        measures_at(
            scene,
            &[("orifice.diameter", size)],
            &[Measure::InitialFlowRate],
        )
        .unwrap()[0]
            .unwrap()
    };
    let truth: Vec<f64> = sizes.iter().map(|&s| rate(&paper, s)).collect();
    let held_out = rate(&paper, 0.0073);
    let mut covered = 0;
    let seeds = 200;
    for seed in 0..seeds {
        let mut rng = StdRng::seed_from_u64(1000 + seed);
        let noisy: Vec<f64> = truth
            .iter()
            .map(|q| {
                let z: f64 = StandardNormal.sample(&mut rng);
                q * (1.0 + 0.02 * z)
            })
            .collect();
        let fit = fit_orifice(&paper, &sizes, &noisy, OrificeModel::Eq8, false).unwrap();
        let k = fit.parameter("k").unwrap();
        let mut scene = paper
            .with_fields(&["orifice.k", "orifice.diameter"], &[k.value, 0.0073])
            .unwrap();
        scene = calibrated(
            scene,
            &["orifice.k"],
            vec![vec![k.stderr * k.stderr]],
            fit.degrees_of_freedom,
        );
        let band = bands(&scene, &[Measure::InitialFlowRate]).unwrap()[0];
        if band.low <= held_out && held_out <= band.high {
            covered += 1;
        }
    }
    let coverage = f64::from(covered) / seeds as f64;
    assert!((0.90..=0.97).contains(&coverage), "coverage {coverage}");
}
