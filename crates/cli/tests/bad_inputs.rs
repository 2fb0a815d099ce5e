//! Bad scenes and data files, each with the message the user sees, as one reviewed snapshot
//! (insta); and the exit codes 0, 1 and 2; and outputs that survive a failed or killed run.

use std::path::{Path, PathBuf};
use std::process::Command as Process;

use assert_cmd::Command;

fn siloflow() -> Command {
    Command::cargo_bin("siloflow").unwrap()
}

const DEFAULT: &str = include_str!("../../core/scenes/default.toml");

fn dir(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("siloflow-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&path).unwrap();
    path
}

/// (name, scene text) pairs: the default scene with one thing wrong.
fn bad_scenes() -> Vec<(&'static str, String)> {
    let edit = |from: &str, to: &str| DEFAULT.replacen(from, to, 1);
    vec![
        ("negative silo diameter", edit("diameter = 0.030 ", "diameter = -0.030 ")),
        ("zero fill", edit("fill_height = 0.30 ", "fill_height = 0.0 ")),
        ("both fills", edit("fill_height = 0.30 ", "fill_height = 0.30\ninitial_mass = 1.0 ")),
        ("no fill", edit("fill_height = 0.30 ", "")),
        ("nan grain", edit("grain_diameter = 0.001 ", "grain_diameter = nan ")),
        ("infinite density", edit("bulk_density = 1475.0 ", "bulk_density = inf ")),
        ("particles lighter than the bulk", edit("particle_density = 2500.0 ", "particle_density = 1000.0 ")),
        ("zero gravity", edit("gravity = 9.81 ", "gravity = 0.0 ")),
        ("orifice too wide", edit("diameter = 0.006 ", "diameter = 0.031 ")),
        ("negative k", edit("k = 1.72 ", "k = -1.0 ")),
        ("density ratio above 1", edit("density_ratio = 0.5 ", "density_ratio = 1.5 ")),
        ("zero tan_delta", edit("tan_delta = 0.204 ", "tan_delta = 0.0 ")),
        ("negative wall friction", edit("wall_friction = 0.5 ", "wall_friction = -0.5 ")),
        ("negative mu", edit("mu = 0.2 ", "mu = -0.2 ")),
        ("huge alpha", edit("alpha = 2.5 ", "alpha = 1e300 ")),
        ("misspelled key", edit("grain_diameter", "grain_diamter")),
        ("misspelled table", edit("[material]", "[materials]")),
        ("unknown pressure type", edit("type = \"walters\"", "type = \"walter\"")),
        ("unknown orifice type", edit("type = \"circle\"", "type = \"triangle\"")),
        ("unknown dissipation type", edit("type = \"quasi_static\"", "type = \"quasistatic\"")),
        ("text for a number", edit("diameter = 0.030 ", "diameter = \"wide\" ")),
        ("text for a number in a model table", edit("tan_delta = 0.204 ", "tan_delta = \"steep\" ")),
        ("missing table", DEFAULT.replace("[pressure]\ntype = \"walters\"            # Walters' dynamic stresses (Eq. 12)\ntan_delta = 0.204           # tan of the effective internal friction angle (> 0)\nwall_friction = 0.5         # grain-wall friction coefficient (>= 0; 0 is a frictionless wall)\n", "")),
        ("not toml", "[silo\ndiameter = ".to_owned()),
        ("square too wide", edit("type = \"circle\"             # \"circle\" (diameter = ... m) or \"square\" (side = ... m)\ndiameter = 0.006 ", "type = \"square\"\nside = 0.025 ")),
        ("negative load", format!("{DEFAULT}\n[load]\ntype = \"overweight\"\nmass = -1.0\n")),
        ("bad solver tolerance", format!("{DEFAULT}\n[solver]\ntolerance = 0.5\n")),
        ("unknown solver method", format!("{DEFAULT}\n[solver]\nmethod = \"euler\"\n")),
        ("janssen without lateral ratio", edit("type = \"walters\" ", "type = \"janssen\" ")),
        ("mu_i preset and values", edit("type = \"quasi_static\"       # constant effective friction (Eq. 5); or \"none\" (inviscid, Eq. 9)\nmu = 0.2 ", "type = \"mu_i\"\npreset = \"glass_beads\"\nmu_s = 0.3 ")),
        ("friction table out of range", edit("type = \"quasi_static\"       # constant effective friction (Eq. 5); or \"none\" (inviscid, Eq. 9)\nmu = 0.2 ", "type = \"friction_table\"\ntable = [[0.1, 0.12], [0.4, 0.2]]\nparticle_friction = 0.9\n#")),
        ("friction table not increasing", edit("type = \"quasi_static\"       # constant effective friction (Eq. 5); or \"none\" (inviscid, Eq. 9)\nmu = 0.2 ", "type = \"friction_table\"\ntable = [[0.4, 0.12], [0.1, 0.2]]\nparticle_friction = 0.2\n#")),
    ]
}

/// (name, command-line arguments after the data file, data text).
fn bad_data() -> Vec<(&'static str, &'static [&'static str], &'static str)> {
    vec![
        (
            "one point",
            &["fit", "orifice"],
            "orifice_size,flow_rate\n0.006,0.003\n",
        ),
        (
            "nan rate",
            &["fit", "orifice"],
            "orifice_size,flow_rate\n0.006,nan\n0.008,0.008\n",
        ),
        (
            "wrong columns",
            &["fit", "orifice"],
            "size,rate\n0.006,0.003\n0.008,0.008\n",
        ),
        (
            "negative rate",
            &["fit", "orifice"],
            "orifice_size,flow_rate\n0.006,-0.003\n0.008,0.008\n",
        ),
        (
            "unsorted times",
            &["fit", "discharge"],
            "time,mass\n0,0.3\n2,0.2\n1,0.25\n",
        ),
        (
            "negative mass",
            &["fit", "discharge"],
            "time,mass\n0,0.3\n1,-0.2\n2,0.1\n",
        ),
        (
            "ragged rows",
            &["fit", "discharge"],
            "time,mass\n0,0.3\n1\n",
        ),
        (
            "no stress column",
            &["fit", "pressure"],
            "mass,pressure\n0.1,100\n0.2,200\n",
        ),
    ]
}

fn message(output: &std::process::Output, dir: &Path) -> String {
    let text = String::from_utf8_lossy(&output.stderr).replace(dir.to_str().unwrap(), "<dir>");
    format!(
        "exit {}: {}",
        output.status.code().unwrap_or(-1),
        text.trim()
    )
}

#[test]
fn bad_inputs_have_clear_messages() {
    let dir = dir("bad-inputs");
    let mut report = String::new();
    for (name, text) in bad_scenes() {
        let path = dir.join(format!("{}.toml", name.replace(' ', "_")));
        std::fs::write(&path, text).unwrap();
        let output = siloflow().arg("run").arg(&path).output().unwrap();
        assert_eq!(output.status.code(), Some(2), "{name}");
        report.push_str(&format!("{name}\n  {}\n", message(&output, &dir)));
    }
    for (name, args, text) in bad_data() {
        let path = dir.join(format!("{}.csv", name.replace(' ', "_")));
        std::fs::write(&path, text).unwrap();
        let output = siloflow().args(args).arg(&path).output().unwrap();
        assert_eq!(output.status.code(), Some(2), "{name}");
        report.push_str(&format!("{name}\n  {}\n", message(&output, &dir)));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    insta::assert_snapshot!(report);
}

#[test]
fn exit_codes() {
    assert_eq!(
        siloflow().arg("run").output().unwrap().status.code(),
        Some(0)
    );
    assert_eq!(
        siloflow()
            .args(["run", "--tolerance", "7"])
            .output()
            .unwrap()
            .status
            .code(),
        Some(2)
    );
    // An output that cannot be written is siloflow's failure, not the user's input: exit 1.
    let out = siloflow()
        .args([
            "plot",
            "--figure",
            "flow-vs-mass",
            "--out",
            "/nonexistent-siloflow-dir/x.svg",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("internal error"));
}

#[test]
fn failed_and_killed_runs_leave_the_old_output_intact() {
    let dir = dir("atomic");
    let out = dir.join("sweep.csv");
    std::fs::write(&out, "old contents\n").unwrap();
    // A run that fails on bad input.
    let failed = siloflow()
        .args(["sweep", "--vary", "orifice.diameter=0.1:0.2:0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(failed.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old contents\n");
    // A run killed while it works: a grid far too large to finish in the time we give it.
    let binary = assert_cmd::cargo::cargo_bin("siloflow");
    let mut child = Process::new(binary)
        .args([
            "sweep",
            "--vary",
            "orifice.diameter=0.004:0.012:50000000",
            "--out",
        ])
        .arg(&out)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old contents\n");
    std::fs::remove_dir_all(&dir).unwrap();
}
