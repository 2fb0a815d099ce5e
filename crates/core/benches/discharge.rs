//! Benchmarks of record for siloflow's speed claims (`cargo bench -p siloflow-core`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use siloflow_core::{DEFAULT_TOLERANCE, Discharge, Method, Model, Scene, SolverOptions};

/// One Q(M) evaluation on the default scene.
fn flow_rate(c: &mut Criterion) {
    let model = Scene::paper().resolve().unwrap();
    let m0 = model.initial_flowing_mass();
    c.bench_function("flow_rate/default", |b| {
        let mut mass = 0.5 * m0;
        b.iter(|| {
            mass = if mass > 0.1 * m0 {
                mass * 0.999
            } else {
                0.9 * m0
            };
            black_box(model.flow_rate(black_box(mass)))
        })
    });
}

/// The end point, the discharge time and M(t) at 100 times of `model`, default method: the
/// sum of the masses.
fn solve_and_sample(model: &Model) -> f64 {
    let discharge = Discharge::solve(black_box(model), DEFAULT_TOLERANCE).unwrap();
    let t = discharge.discharge_time();
    (0..100)
        .map(|i| discharge.mass_at(t * i as f64 / 99.0))
        .sum()
}

/// End point, discharge time and M(t) at 100 times, default scene, default method.
fn full_solve(c: &mut Criterion) {
    let model = Scene::paper().resolve().unwrap();
    c.bench_function("full_solve/default", |b| {
        b.iter(|| black_box(solve_and_sample(&model)))
    });
}

/// The discharge time alone with the default method and tolerance (what a sweep row needs).
fn time_only(c: &mut Criterion) {
    let model = Scene::paper().resolve().unwrap();
    c.bench_function("time_only/default", |b| {
        b.iter(|| {
            black_box(
                Discharge::solve(black_box(&model), DEFAULT_TOLERANCE)
                    .unwrap()
                    .discharge_time(),
            )
        })
    });
}

/// The default scene with `[balance] inertia = true` at tolerance 1e-12, default method.
fn inertial(c: &mut Criterion) {
    let mut scene = Scene::paper();
    scene.balance.inertia = true;
    let model = scene.resolve().unwrap();
    c.bench_function("inertial/default", |b| {
        b.iter(|| {
            black_box(
                Discharge::solve(black_box(&model), DEFAULT_TOLERANCE)
                    .unwrap()
                    .discharge_time(),
            )
        })
    });
}

/// The discharge time alone, per method, at tolerance 1e-10.
fn methods(c: &mut Criterion) {
    let model = Scene::paper().resolve().unwrap();
    let mut group = c.benchmark_group("discharge_time");
    for method in [
        Method::Quadrature,
        Method::Regularised,
        Method::DormandPrince,
        Method::FixedStep,
    ] {
        let options = SolverOptions {
            method,
            tolerance: 1e-10,
            ..SolverOptions::default()
        };
        group.bench_function(method.to_string(), |b| {
            b.iter(|| {
                black_box(
                    Discharge::solve_with(black_box(&model), options)
                        .unwrap()
                        .discharge_time(),
                )
            })
        });
    }
    group.finish();
}

/// One sweep row: vary the orifice, rebuild the scene, resolve it and solve its discharge.
fn sweep_row(c: &mut Criterion) {
    let grid = siloflow_core::sweep::Grid::new(
        &Scene::paper(),
        vec!["orifice.diameter=0.004:0.012:100000".parse().unwrap()],
    )
    .unwrap();
    let mut i = 0;
    let mut values = Vec::new();
    c.bench_function("sweep/row", |b| {
        b.iter(|| {
            i = (i + 7919) % grid.len();
            grid.point_into(i, &mut values);
            black_box(grid.run_at(&values).unwrap().discharge_time)
        })
    });
}

/// A hopper's solve against the flat base's (docs/model.md §24): the 16 mm silo of the DEM runs
/// under the chosen closure, flat, with a 15 degree cone (mass flow), and with a 75 degree cone
/// keeping a heap (funnel flow, `tan_repose` 0.5); the discharge time and M(t) at 100 times.
fn hopper(c: &mut Criterion) {
    let flat = Scene::from_toml(include_str!(
        "../../../examples/scenes/dem_16mm_orifice_zone.toml"
    ))
    .unwrap();
    let mut cone = flat.clone();
    cone.hopper = Some(siloflow_core::hopper::HopperSpec {
        half_angle: 15.0,
        ..siloflow_core::hopper::HopperSpec::flat()
    });
    let mut shallow = cone.clone();
    shallow.hopper = Some(siloflow_core::hopper::HopperSpec {
        half_angle: 75.0,
        ..siloflow_core::hopper::HopperSpec::flat()
    });
    shallow.material.tan_repose = Some(0.5);
    let mut group = c.benchmark_group("hopper");
    for (name, scene) in [
        ("flat_base", flat),
        ("cone_15deg", cone),
        ("cone_75deg_heap", shallow),
    ] {
        let model = scene.resolve().unwrap();
        group.bench_function(name, |b| b.iter(|| black_box(solve_and_sample(&model))));
    }
    group.finish();
}

criterion_group!(
    benches, flow_rate, time_only, full_solve, inertial, methods, sweep_row, hopper
);
criterion_main!(benches);
