//! Bad scenes and data files as fixture files, each beside the exit code and message a user sees
//! (`tests/fixtures/bad/`); good scenes at the edges of the ranges (`tests/fixtures/good/`); the
//! exit codes; and outputs that survive a failed or killed run.

use std::path::{Path, PathBuf};
use std::process::Command as Process;

mod common;

use assert_cmd::Command;
use common::siloflow;

/// The fixtures: `bad/scenes/NAME.toml` (run with `siloflow run`), `bad/data/NAME.args` (the
/// arguments of one command, run in that folder) and `good/*.toml`.
fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn dir(name: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("siloflow-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&path).unwrap();
    path
}

/// What a user sees: the exit code, then standard error.
fn seen(output: &std::process::Output) -> String {
    format!(
        "exit {}\n{}",
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// The cases of `folder` with extension `ext`, sorted, each with its expected output
/// `NAME.expected`; with `SILOFLOW_BLESS=1` the expected files are rewritten, for review in the
/// diff.
fn check_cases(folder: &str, ext: &str, command: impl Fn(&Path) -> Command) {
    let folder = fixtures().join(folder);
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    cases.sort();
    assert!(!cases.is_empty(), "no cases in {}", folder.display());
    let bless = std::env::var_os("SILOFLOW_BLESS").is_some();
    let mut wrong = Vec::new();
    for case in &cases {
        let output = command(case).current_dir(&folder).output().unwrap();
        let got = seen(&output);
        let expected_path = case.with_extension("expected");
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        let expected = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got != expected || output.status.code() != Some(2) {
            wrong.push(format!(
                "{}:\n  expected: {expected:?}\n  got:      {got:?}",
                case.display()
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} cases differ:\n{}",
        wrong.len(),
        cases.len(),
        wrong.join("\n")
    );
}

#[test]
fn bad_scenes_have_clear_messages() {
    check_cases("bad/scenes", "toml", |case| {
        let mut command = siloflow();
        command.arg("run").arg(case.file_name().unwrap());
        command
    });
}

#[test]
fn bad_data_have_clear_messages() {
    check_cases("bad/data", "args", |case| {
        let args = std::fs::read_to_string(case).unwrap();
        let mut command = siloflow();
        command.args(args.split_whitespace());
        command
    });
}

/// Every good scene (the fixtures and the shipped examples) solves, with finite numbers only.
#[test]
fn good_scenes_solve_with_finite_outputs() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes");
    let mut scenes = Vec::new();
    for folder in [fixtures().join("good"), examples] {
        for entry in std::fs::read_dir(folder).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                scenes.push(path);
            }
        }
    }
    scenes.sort();
    for scene in &scenes {
        let output = siloflow()
            .args(["run", "--format", "json"])
            .arg(scene)
            .output()
            .unwrap();
        assert_eq!(
            output.status.code(),
            Some(0),
            "{}: {}",
            scene.display(),
            seen(&output)
        );
        let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        for (field, value) in summary.as_object().unwrap() {
            assert!(
                !value.is_null() && value.as_f64().is_none_or(f64::is_finite),
                "{}: {field} = {value}",
                scene.display()
            );
        }
    }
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
    // An output path that cannot be written (a missing folder) is the user's error: exit 2,
    // naming the path given.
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
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("/nonexistent-siloflow-dir/x.svg: cannot write the output"),
        "{stderr}"
    );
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
