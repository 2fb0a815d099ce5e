//! A seeded hostile stream over the surfaces issue 26 hardened: fits with random `--free` sets
//! on data the model itself wrote (then damaged: noise, cut, shuffled, scaled, duplicated rows,
//! subnormal and huge values), validate on the same, plots with adversarial overlays, decks with
//! random options, and merges of shuffled, dropped, doubled and truncated shards.
//!
//! Every case must end with exit 0 or 2 (never an internal error on a valid request, a panic, a
//! signal or a hang), print no infinity or NaN, and an exit-0 fit must report finite intervals.
//! The suite runs `SILOFLOW_HOSTILE_CASES` cases (48 by default, about 20 s); the long run is
//! the ignored test: `cargo test --release -p siloflow-cli --test hostile_stream -- --ignored`.

use std::path::{Path, PathBuf};

use rand::rngs::StdRng;
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};

mod common;

use common::{Dir, run_for_a_minute, siloflow};

/// The scenes a case starts from: every shipped example.
const SCENES: [&str; 19] = [
    "applied_pressure",
    "cylinder_of_the_cell",
    "dem_16mm",
    "dem_16mm_friction_law",
    "dem_16mm_heap",
    "dem_16mm_orifice_zone",
    "dem_16mm_reach",
    "forced_discharge",
    "friction_table",
    "inviscid",
    "janssen",
    "mu_i",
    "narrow_inertia",
    "overweight",
    "quasi_2d_slot",
    "square",
    "walker",
    "walters_active",
    "wheat_silo",
];

const FREE: [&str; 5] = ["mu", "alpha", "k", "tan_repose", "head_reach"];

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/scenes/{name}.toml"))
}

/// What one case did, for the tally.
#[derive(Default)]
struct Tally {
    cases: usize,
    ok: usize,
    refused: usize,
}

/// Run `args`; the case fails unless it exits 0 or 2 within a minute without a panic or a
/// non-finite number in its output. Returns the exit code and stdout.
fn run(args: &[String], tally: &mut Tally) -> (i32, String) {
    let (code, stdout, stderr) = run_for_a_minute(args);
    assert!(
        matches!(code, Some(0 | 2)),
        "{args:?}: exit {code:?} (a hang, a signal or an internal error)\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let lower = stdout.to_ascii_lowercase();
    assert!(
        !lower.contains("nan") && !lower.contains("inf,") && !lower.contains("inf]"),
        "{args:?}: a non-finite number printed\n{stdout}"
    );
    tally.cases += 1;
    if code == Some(0) {
        tally.ok += 1;
    } else {
        tally.refused += 1;
    }
    (code.unwrap_or(-1), stdout)
}

fn s(text: &str) -> String {
    text.to_owned()
}

/// A discharge the model of `scene` writes, `time,mass`, damaged at random.
fn damaged_discharge(rng: &mut StdRng, scene: &Path, dir: &Dir, name: &str) -> Option<PathBuf> {
    let output = siloflow()
        .args([
            s("discharge"),
            scene.display().to_string(),
            s("--points"),
            s("120"),
        ])
        .output()
        .unwrap();
    if output.status.code() != Some(0) {
        return None;
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let mut rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut cells = l.split(',');
            Some((cells.next()?.parse().ok()?, cells.next()?.parse().ok()?))
        })
        .collect();
    match rng.random_range(0..9) {
        0 => {}
        1 => {
            let scale = 10f64.powi(rng.random_range(-320..300));
            rows.iter_mut().for_each(|r| r.1 *= scale);
        }
        2 => {
            let noise = 10f64.powi(rng.random_range(-6..0));
            let m0 = rows.first().map_or(1.0, |r| r.1);
            rows.iter_mut()
                .for_each(|r| r.1 = (r.1 + noise * m0 * rng.random_range(-1.0..1.0)).max(0.0));
        }
        3 => rows.truncate(rng.random_range(0..6)),
        4 => rows.shuffle(rng),
        5 => {
            let copy = rows.clone();
            rows.extend(copy);
        }
        6 => {
            let at = rng.random_range(0..rows.len().max(1));
            if let Some(r) = rows.get_mut(at) {
                r.1 = [1e308, 5e-324, 0.0, 1e30][rng.random_range(0..4)];
            }
        }
        7 => rows.iter_mut().for_each(|r| r.0 *= 1e-300),
        _ => {
            let keep = rng.random_range(1..rows.len().max(2));
            rows.drain(..keep.min(rows.len()));
        }
    }
    let mut csv = String::from("time,mass\n");
    for (t, m) in rows {
        csv.push_str(&format!("{t:e},{m:e}\n"));
    }
    let path = dir.file(name);
    std::fs::write(&path, csv).unwrap();
    Some(path)
}

/// `fit discharge` with a random free set and window on damaged model data.
fn fit_case(rng: &mut StdRng, dir: &Dir, tally: &mut Tally) {
    let name = *SCENES.choose(rng).unwrap();
    let scene = scene_path(name);
    let Some(data) = damaged_discharge(rng, &scene, dir, "fit.csv") else {
        return;
    };
    let mut free: Vec<&str> = FREE
        .iter()
        .copied()
        .filter(|_| rng.random_bool(0.35))
        .collect();
    if free.is_empty() {
        free.push(FREE.choose(rng).unwrap());
    }
    let mut args = vec![
        s("fit"),
        s("discharge"),
        s("--scene"),
        scene.display().to_string(),
        data.display().to_string(),
        s("--free"),
        free.join(","),
        s("--format"),
        s("json"),
    ];
    if rng.random_bool(0.3) {
        let high: f64 = rng.random_range(0.0..1.2);
        let low: f64 = high * rng.random_range(-0.2..1.1);
        args.extend([s("--window"), format!("{high},{low}")]);
    }
    let (code, stdout) = run(&args, tally);
    if code == 0 {
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        for (parameter, p) in v["parameters"].as_object().unwrap() {
            for end in p["interval95"].as_array().unwrap() {
                assert!(
                    end.as_f64().is_some_and(f64::is_finite),
                    "{args:?}: {parameter}: {p}"
                );
            }
        }
    }
}

/// `validate` on damaged model data, with the figures.
fn validate_case(rng: &mut StdRng, dir: &Dir, tally: &mut Tally) {
    let scene = scene_path(SCENES.choose(rng).unwrap());
    let Some(data) = damaged_discharge(rng, &scene, dir, "validate.csv") else {
        return;
    };
    let format = ["text", "csv", "json"].choose(rng).unwrap();
    run(
        &[
            s("validate"),
            scene.display().to_string(),
            s("--data"),
            data.display().to_string(),
            s("--format"),
            s(format),
            s("--plot"),
            dir.text("v.svg"),
        ],
        tally,
    );
}

/// A figure with an overlay of adversarial values on a random scale.
fn plot_case(rng: &mut StdRng, dir: &Dir, tally: &mut Tally) {
    let (figure, columns) = *[
        ("flow-vs-mass", "mass,flow_rate"),
        ("mass-vs-time", "time,mass"),
        ("pressures-vs-mass", "mass,sigma_zz_bottom"),
    ]
    .choose(rng)
    .unwrap();
    let values = [
        0.0, 1e-315, 5e-324, 1e-300, 1e-3, 0.5, 1.0, 1e30, 1e99, -1.0, -1e-310,
    ];
    let mut csv = format!("{columns}\n");
    for _ in 0..rng.random_range(0..300) {
        csv.push_str(&format!(
            "{:e},{:e}\n",
            values.choose(rng).unwrap() * rng.random_range(0.5..2.0),
            values.choose(rng).unwrap() * rng.random_range(0.5..2.0)
        ));
    }
    std::fs::write(dir.file("overlay.csv"), csv).unwrap();
    let scale = ["linear", "log", "auto"];
    let out = if rng.random_bool(0.2) {
        "p.png"
    } else {
        "p.svg"
    };
    run(
        &[
            s("plot"),
            s("--figure"),
            s(figure),
            s("--data"),
            dir.text("overlay.csv"),
            s("--x-scale"),
            s(scale.choose(rng).unwrap()),
            s("--y-scale"),
            s(scale.choose(rng).unwrap()),
            s("--out"),
            dir.text(out),
        ],
        tally,
    );
}

/// A deck with random options: all five files or none.
fn deck_case(rng: &mut StdRng, dir: &Dir, tally: &mut Tally) {
    let scene = scene_path(SCENES.choose(rng).unwrap());
    let out = dir.file(&format!("deck{}", rng.random_range(0..1_000_000)));
    let friction = [0.0, 1e-9, 1e-5, 0.3, 0.5, 10.0, 11.0, -1.0][rng.random_range(0..8)];
    let (code, _) = run(
        &[
            s("dem-deck"),
            scene.display().to_string(),
            s("--out"),
            out.display().to_string(),
            s("--friction"),
            format!("{friction}"),
        ],
        tally,
    );
    let written = std::fs::read_dir(&out).map_or(0, |d| d.count());
    assert!(
        written == 0 || (code == 0 && written == 5),
        "{}: {written} files after exit {code}",
        out.display()
    );
}

/// Shards of one sweep, shuffled, dropped, doubled or truncated, merged: the unsplit file byte
/// for byte, or a refusal.
fn merge_case(rng: &mut StdRng, dir: &Dir, tally: &mut Tally) {
    let extension = ["csv", "jsonl", "parquet"].choose(rng).unwrap();
    let vary = s("orifice.diameter=0.004:0.012:7");
    let whole = dir.text(&format!("whole.{extension}"));
    run(
        &[
            s("sweep"),
            s("--vary"),
            vary.clone(),
            s("--out"),
            whole.clone(),
        ],
        tally,
    );
    let n = rng.random_range(1..5);
    let mut shards: Vec<String> = (1..=n)
        .map(|k| {
            let path = dir.text(&format!("part{k}.{extension}"));
            run(
                &[
                    s("sweep"),
                    s("--vary"),
                    vary.clone(),
                    s("--shard"),
                    format!("{k}/{n}"),
                    s("--out"),
                    path.clone(),
                ],
                tally,
            );
            path
        })
        .collect();
    let damaged = match rng.random_range(0..4) {
        0 => false,
        1 => {
            shards.remove(rng.random_range(0..shards.len()));
            true
        }
        2 => {
            let again = shards[rng.random_range(0..shards.len())].clone();
            shards.push(again);
            true
        }
        _ => {
            let victim = &shards[rng.random_range(0..shards.len())];
            let bytes = std::fs::read(victim).unwrap();
            let cut = rng.random_range(0..bytes.len().max(1));
            std::fs::write(victim, &bytes[..cut]).unwrap();
            true
        }
    };
    shards.shuffle(rng);
    let merged = dir.text(&format!("merged.{extension}"));
    let mut args = vec![s("merge")];
    args.extend(shards.iter().cloned());
    args.extend([s("--out"), merged.clone()]);
    let (code, _) = run(&args, tally);
    if code == 0 && *extension != "parquet" {
        assert_eq!(
            std::fs::read(&merged).unwrap(),
            std::fs::read(&whole).unwrap(),
            "{args:?}: merged differs from the unsplit sweep"
        );
    }
    if !damaged {
        assert_eq!(code, 0, "{args:?}: intact shards refused");
    }
    let _ = std::fs::remove_file(&merged);
}

fn stream(cases: usize, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let dir = Dir::new(&format!("hostile-stream-{seed}"));
    let mut tally = Tally::default();
    for _ in 0..cases {
        match rng.random_range(0..5) {
            0 => fit_case(&mut rng, &dir, &mut tally),
            1 => validate_case(&mut rng, &dir, &mut tally),
            2 => plot_case(&mut rng, &dir, &mut tally),
            3 => deck_case(&mut rng, &dir, &mut tally),
            _ => merge_case(&mut rng, &dir, &mut tally),
        }
    }
    eprintln!(
        "hostile stream (seed {seed}): {} commands, {} succeeded, {} refused as bad input, 0 \
         internal errors, panics, hangs or non-finite outputs",
        tally.cases, tally.ok, tally.refused
    );
}

#[test]
fn a_hostile_stream_gets_answers_or_named_refusals() {
    let cases = std::env::var("SILOFLOW_HOSTILE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48);
    stream(cases, 26);
}

#[test]
#[ignore = "the long run: minutes"]
fn a_hostile_stream_gets_answers_or_named_refusals_long_run() {
    stream(3000, 2026);
}
