//! Regressions from a hostile user's session (issue 11): absurd counts, full and closed streams,
//! endless inputs, special files as outputs, outputs that are inputs, interrupts. One test per
//! defect; each asserts the exit code and that nothing panicked.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};
use std::time::Duration;

use assert_cmd::Command;

fn siloflow() -> Command {
    let mut command = Command::cargo_bin("siloflow").unwrap();
    // A hang is a defect too: no command here may run for long.
    command.timeout(Duration::from_secs(60));
    command
}

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("siloflow")
}

struct Dir(PathBuf);

impl Dir {
    fn new(name: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("siloflow-hostile-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&path).unwrap();
        Self(path)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The temporary files left in the folder.
    fn partials(&self) -> Vec<String> {
        std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".partial"))
            .collect()
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run `args`, expecting exit `code` and no panic; returns standard error.
fn expect(args: &[&str], code: i32) -> String {
    let output = siloflow().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    stderr
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn point_counts_near_2_pow_64_are_refused_not_allocated() {
    for command in ["curve", "discharge", "budget"] {
        let stderr = expect(&[command, "--points", "18446744073709551615"], 2);
        assert!(
            stderr.contains("--points") && stderr.contains("[1, 10000000]"),
            "{stderr}"
        );
        expect(&[command, "--points", "100000000000"], 2);
    }
    expect(
        &[
            "pressure",
            "--mass",
            "0.1",
            "--points",
            "18446744073709551615",
        ],
        2,
    );
}

#[test]
fn sweep_counts_near_2_pow_64_are_refused() {
    let dir = Dir::new("count");
    let out = dir.file("s.csv");
    let stderr = expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.004:0.012:18446744073709551615",
            "--out",
            path(&out),
        ],
        2,
    );
    assert!(stderr.contains("count"), "{stderr}");
    assert!(!out.exists());
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    let full = || std::fs::File::create("/dev/full").unwrap();
    for args in [
        vec!["example"],
        vec!["run"],
        vec!["curve", "--points", "1000"],
        vec!["completions", "zsh"],
        vec![
            "accuracy",
            "--cases",
            "default",
            "--min-time-ms",
            "0",
            "--no-inertial",
        ],
    ] {
        let output = Process::new(binary())
            .args(&args)
            .stdout(full())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("No space left"), "{args:?}: {stderr}");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_standard_error_does_not_panic() {
    let output = Process::new(binary())
        .args(["run", "nope.toml"])
        .stderr(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    // A pipe whose reader has already gone, as after `| head -c 10` once head has its bytes.
    for args in [vec!["completions", "zsh"], vec!["example"], vec!["run"]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let output = Process::new(binary())
            .args(&args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(141), "{args:?}");
        assert!(
            output.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    // A reader that leaves after the first bytes of a long table.
    for args in [
        vec!["curve", "--points", "100000"],
        vec!["discharge", "--points", "100000"],
    ] {
        let mut child = Process::new(binary())
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut head = [0u8; 10];
        child.stdout.take().unwrap().read_exact(&mut head).unwrap();
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(141), "{args:?}");
        assert!(
            output.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
}

#[test]
fn extreme_data_values_are_refused_not_looped_on() {
    let dir = Dir::new("extreme");
    let data = dir.file("d.csv");
    std::fs::write(&data, "mass,flow_rate\n1e308,1\n-1e308,2\n").unwrap();
    for figure in ["flow-vs-mass", "budget"] {
        expect(
            &[
                "plot",
                "--figure",
                figure,
                "--data",
                path(&data),
                "--out",
                path(&dir.file("p.svg")),
            ],
            2,
        );
    }
    let data = dir.file("t.csv");
    std::fs::write(&data, "time,mass\n1e308,1\n-1e308,2\n").unwrap();
    expect(
        &[
            "plot",
            "--figure",
            "mass-vs-time",
            "--data",
            path(&data),
            "--out",
            path(&dir.file("p.svg")),
        ],
        2,
    );
}

#[test]
fn an_endless_accuracy_budget_is_refused() {
    expect(&["accuracy", "--min-time-ms", "18446744073709551615"], 2);
}

#[cfg(unix)]
#[test]
fn endless_inputs_stop_at_a_size_limit() {
    let dir = Dir::new("endless");
    let zero = |name: &str| {
        let link = dir.file(name);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        link
    };
    let (scene, table, shard, run) = (
        zero("z.toml"),
        zero("z.csv"),
        zero("s.csv"),
        zero("r_Do6mm.txt"),
    );
    let out = dir.file("out.svg");
    for args in [
        vec!["run", path(&scene)],
        vec![
            "sweep",
            path(&scene),
            "--vary",
            "orifice.diameter=0.005",
            "--out",
            path(&dir.file("o.csv")),
        ],
        vec!["merge", path(&shard), "--out", path(&dir.file("m.csv"))],
        vec![
            "plot",
            "--figure",
            "flow-vs-mass",
            "--data",
            path(&table),
            "--out",
            path(&out),
        ],
        vec![
            "plot",
            "--figure",
            "flow-vs-mass",
            "--compare",
            path(&scene),
            "--out",
            path(&out),
        ],
        vec!["fit", "orifice", path(&table)],
    ] {
        let stderr = expect(&args, 2);
        assert!(
            stderr.contains("more than") || stderr.contains("longer than"),
            "{args:?}: {stderr}"
        );
    }
    let scene_file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/dem_16mm.toml");
    let stderr = expect(
        &[
            "fit",
            "discharge",
            "--scene",
            path(&scene_file),
            "--dem",
            path(&run),
        ],
        2,
    );
    assert!(stderr.contains("more than"), "{stderr}");
}

#[test]
fn masses_beyond_what_the_scene_can_hold_are_refused_with_the_range() {
    for args in [
        vec!["curve", "--masses", "1e305"],
        vec!["curve", "--masses", "1e307"],
        vec!["budget", "--masses", "1e307"],
        vec!["pressure", "--mass", "1e308"],
    ] {
        let stderr = expect(&args, 2);
        assert!(stderr.contains("must be in [0, "), "{args:?}: {stderr}");
    }
    // A negative mass is a value, not a flag.
    let stderr = expect(&["curve", "--masses", "-0.1"], 2);
    assert!(stderr.contains("-0.1 is out of range"), "{stderr}");
}

#[test]
fn a_shard_of_a_huge_grid_computes_only_its_own_points() {
    let dir = Dir::new("shard");
    let out = dir.file("s.csv");
    expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.004:0.012:1000000000",
            "--shard",
            "1/1000000",
            "--out",
            path(&out),
        ],
        0,
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 1 + 1000);
}

#[test]
fn a_shard_count_near_2_pow_64_keeps_every_row() {
    let dir = Dir::new("shard-count");
    let out = dir.file("s.csv");
    let n = u64::MAX;
    // With N = 2^64 - 1 shards of 3 points, the last shard holds the last point.
    expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.004:0.012:3",
            "--shard",
            &format!("{n}/{n}"),
            "--out",
            path(&out),
        ],
        0,
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 1);
    assert!(rows[0].starts_with("2,3,0.012,"), "{}", rows[0]);
}

#[test]
fn log_sweeps_have_exact_ends_and_survive_subnormal_starts() {
    let dir = Dir::new("log");
    let out = dir.file("s.jsonl");
    expect(
        &[
            "sweep",
            "--vary",
            "dissipation.mu=1e-310:1:3:log",
            "--out",
            path(&out),
        ],
        0,
    );
    let rows: Vec<serde_json::Value> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows[0]["dissipation.mu"], 1e-310);
    assert_eq!(rows[2]["dissipation.mu"], 1.0);
    for row in &rows {
        assert_eq!(row["error"], "", "{row}");
        assert!(row["discharge_time"].as_f64().unwrap().is_finite());
    }
    expect(
        &[
            "sweep",
            "--vary",
            "dissipation.mu=1e-3:1e3:7:log",
            "--out",
            path(&out),
        ],
        0,
    );
    let last: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .last()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(last["dissipation.mu"], 1000.0);
}

#[test]
fn an_unknown_sweep_extension_is_refused() {
    let dir = Dir::new("ext");
    let stderr = expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.005",
            "--out",
            path(&dir.file("s.json")),
        ],
        2,
    );
    assert!(stderr.contains(".csv, .jsonl or .parquet"), "{stderr}");
}

#[cfg(unix)]
#[test]
fn special_files_as_outputs_are_written_not_replaced() {
    use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
    let dir = Dir::new("special");
    let sweep = |out: &Path| {
        expect(
            &[
                "sweep",
                "--vary",
                "orifice.diameter=0.004,0.005",
                "--out",
                path(out),
            ],
            0,
        );
    };
    // A device stays a device.
    sweep(Path::new("/dev/null"));
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    // A FIFO is written into.
    let fifo = dir.file("f.csv");
    assert!(
        Process::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    sweep(&fifo);
    assert_eq!(reader.join().unwrap().lines().count(), 3);
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // A symbolic link stays a link; its target gets the rows.
    let target = dir.file("t.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.file("l.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    sweep(&link);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap().lines().count(), 3);
    // Hard links all see the new rows; the mode is kept.
    let first = dir.file("h1.csv");
    let second = dir.file("h2.csv");
    std::fs::write(&first, "old\n").unwrap();
    std::fs::hard_link(&first, &second).unwrap();
    std::fs::set_permissions(&first, std::fs::Permissions::from_mode(0o600)).unwrap();
    sweep(&first);
    assert_eq!(std::fs::read_to_string(&second).unwrap().lines().count(), 3);
    let meta = std::fs::metadata(&first).unwrap();
    assert_eq!(meta.nlink(), 2);
    assert_eq!(meta.permissions().mode() & 0o777, 0o600);
    assert!(dir.partials().is_empty());
}

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_kept() {
    let dir = Dir::new("same");
    let scene = dir.file("scene.csv");
    let default = String::from_utf8(siloflow().arg("example").output().unwrap().stdout).unwrap();
    std::fs::write(&scene, &default).unwrap();
    let stderr = expect(
        &[
            "sweep",
            path(&scene),
            "--vary",
            "orifice.diameter=0.005",
            "--out",
            path(&scene),
        ],
        2,
    );
    assert!(stderr.contains("also an input"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), default);
    let (a, b) = (dir.file("a.csv"), dir.file("b.csv"));
    expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.005",
            "--out",
            path(&a),
        ],
        0,
    );
    expect(
        &[
            "sweep",
            "--vary",
            "orifice.diameter=0.005",
            "--out",
            path(&b),
        ],
        0,
    );
    let before = std::fs::read(&a).unwrap();
    expect(&["merge", path(&a), path(&b), "--out", path(&a)], 2);
    assert_eq!(std::fs::read(&a).unwrap(), before);
    let data = dir.file("d.csv");
    std::fs::write(&data, "mass,flow_rate\n0.1,0.001\n").unwrap();
    expect(
        &[
            "plot",
            "--figure",
            "flow-vs-mass",
            "--data",
            path(&data),
            "--out",
            path(&data),
        ],
        2,
    );
    assert_eq!(
        std::fs::read_to_string(&data).unwrap(),
        "mass,flow_rate\n0.1,0.001\n"
    );
    let toml = dir.file("scene.toml");
    std::fs::write(&toml, &default).unwrap();
    expect(
        &[
            "fit",
            "pressure",
            path(&data),
            "--scene",
            path(&toml),
            "--plot",
            path(&toml),
        ],
        2,
    );
    assert_eq!(std::fs::read_to_string(&toml).unwrap(), default);
}

#[test]
fn unwritable_output_paths_are_the_users_error_and_named() {
    let dir = Dir::new("unwritable");
    for out in [
        "/nonexistent-siloflow/x.csv".to_owned(),
        path(&dir.0).to_owned(),
    ] {
        let stderr = expect(
            &["sweep", "--vary", "orifice.diameter=0.005", "--out", &out],
            2,
        );
        assert!(
            stderr.contains(&format!("{out}: cannot write the output")),
            "{stderr}"
        );
        assert!(!stderr.contains(".partial"), "{stderr}");
    }
}

#[cfg(unix)]
#[test]
fn an_interrupted_sweep_leaves_no_temporary_file() {
    let dir = Dir::new("interrupt");
    let out = dir.file("big.csv");
    std::fs::write(&out, "old\n").unwrap();
    for signal in ["-INT", "-TERM"] {
        let mut child = Process::new(binary())
            .args([
                "sweep",
                "--vary",
                "orifice.diameter=0.004:0.012:50000000",
                "--out",
                path(&out),
            ])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the temporary file exists, then interrupt.
        for _ in 0..200 {
            if !dir.partials().is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(
            !dir.partials().is_empty(),
            "the sweep never started writing"
        );
        let sent = Process::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{signal}");
        assert!(dir.partials().is_empty(), "{signal}: {:?}", dir.partials());
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    }
}
