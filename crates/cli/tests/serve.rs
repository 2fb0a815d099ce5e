//! `siloflow serve` by HTTP on loopback: the page stands alone; each route's JSON is the command's
//! `--format json` for the same scene; every bad scene of the fixtures is a 400 whose message, field and place are
//! the command line's; bodies too large, unknown routes, bad queries and random bytes get JSON
//! errors, never a dropped connection; 200 concurrent solves all succeed.

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use common::siloflow;

/// A server on a port of the system's choosing, stopped when dropped.
struct Server {
    child: Child,
    address: SocketAddr,
}

impl Server {
    fn start() -> Self {
        let mut child = Command::new(assert_cmd::cargo::cargo_bin("siloflow"))
            .args(["serve", "--port", "0"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        // "siloflow: serving http://127.0.0.1:PORT/ (Ctrl-C stops)"
        let address = line
            .split("http://")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .parse()
            .unwrap();
        Self { child, address }
    }

    /// POST `body` to `path` with `content_type`: the status and the body.
    fn post(&self, path: &str, content_type: &str, body: &[u8]) -> (u16, String) {
        self.request("POST", path, content_type, body)
    }

    /// GET `path`: the status and the body.
    fn get(&self, path: &str) -> (u16, String) {
        self.request("GET", path, "text/plain", b"")
    }

    fn request(&self, method: &str, path: &str, content_type: &str, body: &[u8]) -> (u16, String) {
        let mut stream = TcpStream::connect(self.address).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: {content_type}\r\n\
             Content-Length: {}\r\nConnection: close\r\n\r\n",
            body.len()
        );
        stream.write_all(head.as_bytes()).unwrap();
        // A server that refuses early may close before it has read everything.
        let _ = stream.write_all(body);
        let mut reply = Vec::new();
        stream.read_to_end(&mut reply).unwrap();
        let reply = String::from_utf8(reply).unwrap();
        let (head, body) = reply
            .split_once("\r\n\r\n")
            .unwrap_or_else(|| panic!("no reply head: {reply:?}"));
        let status = head.split(' ').nth(1).unwrap().parse().unwrap();
        (status, body.to_owned())
    }

    fn scene(&self, path: &str, scene: &Path) -> (u16, serde_json::Value) {
        let (status, body) = self.post(path, "text/plain", &std::fs::read(scene).unwrap());
        (status, serde_json::from_str(&body).unwrap())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The command's JSON for `args`.
fn command_json(args: &[&str]) -> serde_json::Value {
    let output = siloflow().args(args).output().unwrap();
    assert!(output.status.success(), "{args:?}");
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn each_route_replies_what_the_command_prints() {
    let server = Server::start();
    for name in [
        "dem_16mm.toml",
        "dem_16mm_hopper.toml",
        "dem_16mm_heap.toml",
        "quasi_2d_slot.toml",
        "mu_i.toml",
    ] {
        let scene = root().join("examples/scenes").join(name);
        let path = scene.to_str().unwrap();
        let (status, solved) = server.scene("/api/solve", &scene);
        assert_eq!(status, 200, "{name}: {solved}");
        assert_eq!(
            solved,
            command_json(&["run", path, "--format", "json"]),
            "{name}"
        );
        let (status, rows) = server.scene("/api/discharge?points=7", &scene);
        assert_eq!(status, 200, "{name}: {rows}");
        let expected = command_json(&["discharge", path, "--points", "7", "--format", "json"]);
        assert_eq!(rows, expected, "{name}");
        if name != "dem_16mm_hopper.toml" {
            let (status, rows) = server.scene("/api/curve?points=5", &scene);
            assert_eq!(status, 200, "{name}: {rows}");
            let expected = command_json(&["curve", path, "--points", "5", "--format", "json"]);
            assert_eq!(rows, expected, "{name}");
        }
    }
    // The same scene's tables as JSON.
    let toml_text = std::fs::read_to_string(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    let tables: toml::Value = toml::from_str(&toml_text).unwrap();
    let (status, body) = server.post(
        "/api/solve",
        "application/json",
        serde_json::to_string(&tables).unwrap().as_bytes(),
    );
    assert_eq!(status, 200, "{body}");
    let from_json: serde_json::Value = serde_json::from_str(&body).unwrap();
    let (_, from_toml) = server.scene("/api/solve", &root().join("examples/scenes/dem_16mm.toml"));
    assert_eq!(from_json, from_toml);
}

/// `/api/validate` is `siloflow validate --dem RUN` (or `--data TABLE`) `--format json` for a
/// run sent as text, the scene as TOML or as JSON tables; what is not a scene and one run is a
/// JSON error.
#[test]
fn a_run_sent_is_validated_as_the_command_validates_its_file() {
    let server = Server::start();
    for (scene, run) in [
        (
            "examples/scenes/dem_16mm_orifice_zone.toml",
            "tests/data/dem/liggghts_mu0.5_Do6mm.txt",
        ),
        (
            "examples/scenes/dem_16mm_hopper.toml",
            "tests/data/dem/hopper/cone15deg_Do6mm/liggghts_mu0.5_Do6mm.txt",
        ),
    ] {
        let (scene, run) = (root().join(scene), root().join(run));
        let body = serde_json::json!({
            "scene": std::fs::read_to_string(&scene).unwrap(),
            "dem": std::fs::read_to_string(&run).unwrap(),
            "name": run.file_name().unwrap().to_str().unwrap(),
        });
        let (status, reply) = server.post(
            "/api/validate",
            "application/json",
            body.to_string().as_bytes(),
        );
        assert_eq!(status, 200, "{reply}");
        let expected = command_json(&[
            "validate",
            scene.to_str().unwrap(),
            "--dem",
            run.to_str().unwrap(),
            "--format",
            "json",
        ]);
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&reply).unwrap(),
            expected
        );
    }
    // A time,mass table (the default scene's own M(t), as `discharge` writes it), and the scene
    // as JSON tables.
    let dir = std::env::temp_dir().join(format!("siloflow-serve-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("run.csv");
    let rows = siloflow()
        .args(["discharge", "--points", "60", "--format", "csv"])
        .output()
        .unwrap()
        .stdout;
    std::fs::write(&table, &rows).unwrap();
    let default = siloflow().arg("example").output().unwrap().stdout;
    let tables: toml::Value = toml::from_str(std::str::from_utf8(&default).unwrap()).unwrap();
    let body = serde_json::json!({
        "scene": tables,
        "data": String::from_utf8(rows).unwrap(),
        "name": "run.csv",
    });
    let (status, reply) = server.post(
        "/api/validate",
        "application/json",
        body.to_string().as_bytes(),
    );
    assert_eq!(status, 200, "{reply}");
    let scene_file = dir.join("default.toml");
    std::fs::write(&scene_file, &default).unwrap();
    let expected = command_json(&[
        "validate",
        scene_file.to_str().unwrap(),
        "--data",
        table.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(
        serde_json::from_str::<serde_json::Value>(&reply).unwrap(),
        expected
    );
    let _ = std::fs::remove_dir_all(&dir);
    let scene = std::fs::read_to_string(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    for body in [
        serde_json::json!({"scene": scene, "dem": "not a run"}).to_string(),
        serde_json::json!({"scene": scene, "dem": "0 1 0 0 0 0", "data": "time,mass"}).to_string(),
        serde_json::json!({"scene": scene, "data": "time,mass\n0,1\n"}).to_string(),
        serde_json::json!({"scene": "x =", "dem": ""}).to_string(),
        serde_json::json!({"scene": scene}).to_string(),
        "{".to_owned(),
    ] {
        let (status, reply) = server.post("/api/validate", "application/json", body.as_bytes());
        assert_eq!(status, 400, "{body}: {reply}");
        let value: serde_json::Value = serde_json::from_str(&reply).unwrap();
        assert_eq!(value["error"]["kind"], "bad_input");
    }
    let (status, _) = server.post("/api/validate", "application/json", &vec![b' '; 33 << 20]);
    assert_eq!(status, 413);
}

/// `/api/figure` is `siloflow plot --figure`'s SVG, byte for byte, for one scene and for two
/// compared with their labels; an unknown figure or too many labels is a JSON error.
#[test]
fn a_figure_is_the_command_lines_svg() {
    let server = Server::start();
    let dir = std::env::temp_dir().join(format!("siloflow-serve-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (
        root().join("examples/scenes/dem_16mm.toml"),
        root().join("examples/scenes/dem_16mm_reach.toml"),
    );
    let text = |p: &Path| std::fs::read_to_string(p).unwrap();
    for figure in ["flow-vs-mass", "mass-vs-time", "pressure-profile"] {
        let out = dir.join(format!("{figure}.svg"));
        let status = siloflow()
            .args([
                "plot",
                a.to_str().unwrap(),
                "--compare",
                b.to_str().unwrap(),
            ])
            .args(["--label", "A", "--label", "B", "--figure", figure, "--out"])
            .arg(&out)
            .output()
            .unwrap()
            .status;
        assert!(status.success());
        let body = serde_json::json!({"scenes": [text(&a), text(&b)], "labels": ["A", "B"]});
        let (status, svg) = server.post(
            &format!("/api/figure?name={figure}"),
            "application/json",
            body.to_string().as_bytes(),
        );
        assert_eq!(status, 200, "{svg}");
        assert_eq!(svg, std::fs::read_to_string(&out).unwrap(), "{figure}");
    }
    let (status, reply) = server.post("/api/figure?name=nope", "text/plain", text(&a).as_bytes());
    assert_eq!(status, 400);
    assert!(reply.contains("flow-vs-mass"), "{reply}");
    let body = serde_json::json!({"scenes": [text(&a)], "labels": ["A", "B"]});
    let (status, _) = server.post(
        "/api/figure?name=budget",
        "application/json",
        body.to_string().as_bytes(),
    );
    assert_eq!(status, 400);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The page is one document with no resource from elsewhere; it starts from the default scene
/// (`siloflow example`) and builds its form from `/api/fields`.
#[test]
fn the_page_stands_alone_and_its_form_has_the_scenes_fields() {
    let server = Server::start();
    let (status, page) = server.get("/");
    assert_eq!(status, 200);
    assert!(page.starts_with("<!doctype html>"));
    for outside in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "@import",
        "url(http",
    ] {
        assert!(!page.contains(outside), "{outside}");
    }
    // The names a scene's named fields take: what the scene's own messages list.
    let (status, choices) = server.get("/api/choices");
    assert_eq!(status, 200);
    let choices: serde_json::Value = serde_json::from_str(&choices).unwrap();
    let bad_law = b"[pressure]\ntype = \"nope\"\n";
    let (_, refused) = server.post("/api/solve", "text/plain", bad_law);
    for name in choices["pressure.type"].as_array().unwrap() {
        assert!(
            refused.contains(name.as_str().unwrap()),
            "{name} not in {refused}"
        );
    }
    assert_eq!(choices["material.preset"][0], "glass_beads");
    let (status, default) = server.get("/api/default");
    assert_eq!(status, 200);
    let example = siloflow().arg("example").output().unwrap().stdout;
    assert_eq!(default.as_bytes(), example.as_slice());
    let text = std::fs::read_to_string(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    let bad = text.replacen("diameter = 0.006", "diameter = -1.0", 1);
    assert_ne!(bad, text);
    let (status, fields) =
        server.scene("/api/fields", &root().join("examples/scenes/dem_16mm.toml"));
    assert_eq!(status, 200);
    let diameter = fields
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["field"] == "orifice.diameter")
        .unwrap();
    assert_eq!(diameter["unit"], "m");
    assert_eq!(diameter["value"], 0.006);
    // Its range is the one the command line states when the value is out of it.
    let allowed = diameter["allowed"].as_str().unwrap();
    let (status, refused) = server.post("/api/solve", "text/plain", bad.as_bytes());
    assert_eq!(status, 400);
    assert!(refused.contains(allowed), "{allowed} not in {refused}");
    // A value out of range is still listed (the solve refuses it, at its field).
    let (status, fields) = server.post("/api/fields", "text/plain", bad.as_bytes());
    assert_eq!(status, 200, "{fields}");
    assert!(fields.contains("\"value\":-1.0"), "{fields}");
}

/// Every bad scene of `tests/fixtures/bad/scenes` is refused with the command line's message
/// (what follows `NAME.toml:LINE:COLUMN: ` in its `.expected`, or the solver's message), at the
/// same line and column.
#[test]
fn bad_scenes_are_refused_with_the_command_lines_message() {
    let server = Server::start();
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad/scenes");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() > 50);
    for case in &cases {
        let expected = std::fs::read_to_string(case.with_extension("expected")).unwrap();
        let name = case.file_name().unwrap().to_str().unwrap();
        let printed = expected
            .lines()
            .find_map(|l| l.strip_prefix("siloflow: error: "))
            .unwrap_or_else(|| panic!("{name}: {expected}"));
        let (status, reply) = server.scene("/api/solve", case);
        assert_eq!(status, 400, "{name}: {reply}");
        let error = &reply["error"];
        assert_eq!(error["kind"], "bad_input", "{name}");
        let message = error["message"].as_str().unwrap();
        // A scene error is located in its file; a solver's (the scene loaded) is not.
        let place = match (error["line"].as_u64(), error["column"].as_u64()) {
            (Some(line), Some(column)) => format!("{name}:{line}:{column}: "),
            _ if printed.starts_with(&format!("{name}: ")) => format!("{name}: "),
            _ => String::new(),
        };
        assert_eq!(format!("{place}{message}"), printed, "{name}");
        if let Some(field) = error["field"].as_str() {
            assert!(message.contains(field), "{name}: {field} not in {message}");
        }
    }
}

#[test]
fn what_is_not_a_scene_gets_a_json_error() {
    let server = Server::start();
    let error = |path: &str, body: &[u8]| {
        let (status, reply) = server.post(path, "text/plain", body);
        let value: serde_json::Value =
            serde_json::from_str(&reply).unwrap_or_else(|_| panic!("{path}: {reply:?}"));
        (status, value["error"]["kind"].as_str().unwrap().to_owned())
    };
    let scene = std::fs::read(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    assert_eq!(
        error("/api/solve", &vec![b'a'; 2 << 20]),
        (413, "too_large".into())
    );
    assert_eq!(error("/api/nothing", &scene), (404, "not_found".into()));
    assert_eq!(
        error("/api/curve?points=0", &scene),
        (400, "bad_input".into())
    );
    assert_eq!(
        error("/api/curve?points=1e9", &scene),
        (400, "bad_input".into())
    );
    assert_eq!(
        error("/api/curve?rows=5", &scene),
        (400, "bad_input".into())
    );
    assert_eq!(
        error("/api/solve", &[0xff, 0xfe, 0]),
        (400, "bad_input".into())
    );
    assert_eq!(
        error("/api/solve", &vec![0; 4096]),
        (400, "bad_input".into())
    );
    let (status, reply) = server.post("/api/solve", "application/json", b"[1, null]");
    assert_eq!(status, 400, "{reply}");
    // A hopper's curve is refused by field, as the command refuses it.
    let hopper = root().join("examples/scenes/dem_16mm_hopper.toml");
    let (status, reply) = server.scene("/api/curve", &hopper);
    assert_eq!(status, 400);
    assert!(
        reply["error"]["message"]
            .as_str()
            .unwrap()
            .contains("hopper.half_angle")
    );
}

/// Random bodies (mutations of a scene: bytes cut, repeated, flipped; as text or said to be JSON)
/// to every route are each a reply with a status of 200, 400 or 413 and a JSON body (an SVG for a
/// figure drawn); the server answers a valid scene afterwards.
#[test]
fn random_bodies_never_break_the_server() {
    use rand::{Rng, SeedableRng};
    let server = Server::start();
    let scene = std::fs::read(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(34);
    for _ in 0..600 {
        let mut body = scene.clone();
        for _ in 0..rng.random_range(1..8) {
            let at = rng.random_range(0..body.len());
            match rng.random_range(0..3) {
                0 => body[at] = rng.random(),
                1 => body.truncate(at.max(1)),
                _ => {
                    let piece = body[at..].to_vec();
                    body.extend_from_slice(&piece);
                }
            }
        }
        let path = [
            "/api/solve",
            "/api/discharge?points=3",
            "/api/curve?points=3",
            "/api/fields",
            "/api/figure?name=budget",
            "/api/validate",
        ][rng.random_range(0..6)];
        // Now and then the same bytes said to be JSON, or a scene's JSON with a byte flipped.
        let (content_type, body) = match rng.random_range(0..3) {
            0 => ("text/plain", body),
            1 => ("application/json", body),
            _ => {
                let mut json = serde_json::json!({
                    "scene": String::from_utf8_lossy(&body),
                    "dem": "0 10 0 0 0 0\n1 5 0 0 0 0\n2 0 0 0 0 0\n",
                })
                .to_string()
                .into_bytes();
                let at = rng.random_range(0..json.len());
                json[at] = rng.random();
                ("application/json", json)
            }
        };
        let (status, reply) = server.post(path, content_type, &body);
        assert!(
            [200, 400, 413].contains(&status),
            "{path} {status}: {reply}"
        );
        if !reply.starts_with("<svg") {
            let _: serde_json::Value =
                serde_json::from_str(&reply).unwrap_or_else(|_| panic!("{status}: {reply:?}"));
        }
    }
    let (status, _) = server.post("/api/solve", "text/plain", &scene);
    assert_eq!(status, 200);
}

/// 200 solves at once on loopback: every one succeeds, with the same flow rate.
#[test]
fn two_hundred_concurrent_solves_all_succeed() {
    let server = Server::start();
    let scene = std::fs::read(root().join("examples/scenes/dem_16mm.toml")).unwrap();
    let rates: Vec<f64> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..200)
            .map(|_| {
                scope.spawn(|| {
                    let (status, body) = server.post("/api/solve", "text/plain", &scene);
                    assert_eq!(status, 200, "{body}");
                    let value: serde_json::Value = serde_json::from_str(&body).unwrap();
                    value["initial_flow_rate"].as_f64().unwrap()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(rates.len(), 200);
    assert!(rates.iter().all(|&r| r == rates[0] && r > 0.0));
}
