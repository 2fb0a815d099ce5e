//! Every `siloflow` command of the README and the user guide (docs/guide.md) is run, in the
//! order written, from a copy of the repository's root (the examples and the DEM runs linked in,
//! an empty `docs/` for the figures they write); the lines of the `text` block printed under a
//! command block must appear, in their order, in what its commands print. A line of a `sh` block
//! that is not a `siloflow` command, or one that runs until stopped (`serve`), must be one of
//! [`RUN_ELSEWHERE`], which name where it is run.
//! `SILOFLOW_BLESS=1` rewrites each shown line that changed by the printed line of the same words
//! (its numbers aside), for a review with `git diff`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Shell lines of the documents that this test does not run, and what runs them.
const RUN_ELSEWHERE: [(&str, &str); 7] = [
    (
        "cargo run --release -- run",
        "the README's first command: .ci/run runs it",
    ),
    (
        "tools/test-all",
        "the README's second command: .ci/run runs it",
    ),
    (
        "python3 -m venv .venv && . .venv/bin/activate",
        "tools/test-all makes its own virtual environment",
    ),
    (
        "pip install \"./crates/python[pandas,dask]\" matplotlib",
        "tools/test-all installs the package with its test extras",
    ),
    (
        "python examples/python/fig6.py fig6.png",
        "crates/python/tests: test_the_fig6_example_draws_its_figure",
    ),
    (
        "siloflow serve --port 8080",
        "crates/cli/tests/serve.rs starts the server (it runs until interrupted)",
    ),
    (
        "curl --data-binary @examples/scenes/dem_16mm.toml http://127.0.0.1:8080/api/solve",
        "crates/cli/tests/serve.rs: each_route_replies_what_the_command_prints",
    ),
];

/// A `sh` block: its shell lines (comments dropped) and the `text` block printed under it.
struct Example<'a> {
    document: &'a str,
    line: usize,
    commands: Vec<String>,
    output: Vec<String>,
}

/// The `sh` blocks of `text`, each with the `text` block that follows it (blank lines between
/// them allowed), or none.
fn examples<'a>(document: &'a str, text: &str) -> Vec<Example<'a>> {
    let lines: Vec<&str> = text.lines().collect();
    let block = |start: usize| -> (Vec<String>, usize) {
        let end = (start..lines.len())
            .find(|&i| lines[i].starts_with("```"))
            .unwrap_or_else(|| panic!("{document}:{start}: a code block that does not end"));
        (
            lines[start..end].iter().map(|l| l.to_string()).collect(),
            end + 1,
        )
    };
    let mut found = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i] == "```sh" {
            let (shell, next) = block(i + 1);
            let commands = shell
                .iter()
                .map(|l| without_comment(l).to_owned())
                .filter(|l| !l.is_empty())
                .collect();
            let after = (next..lines.len()).find(|&j| !lines[j].trim().is_empty());
            let (output, resume) = match after {
                Some(j) if lines[j] == "```text" => block(j + 1),
                _ => (Vec::new(), next),
            };
            found.push(Example {
                document,
                line: i + 1,
                commands,
                output,
            });
            i = resume;
        } else if lines[i].starts_with("```") {
            i = block(i + 1).1;
        } else {
            i += 1;
        }
    }
    found
}

/// A shell line without its comment: a line that starts with `#`, or what follows two spaces
/// and `#`.
fn without_comment(line: &str) -> &str {
    let line = line.trim();
    if line.starts_with('#') {
        return "";
    }
    line.find("  #").map_or(line, |i| &line[..i]).trim_end()
}

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A working directory that looks like the repository's root to the documents' commands.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for linked in ["examples", "tests", "crates", "tools"] {
        std::os::unix::fs::symlink(root().join(linked), dir.path().join(linked)).unwrap();
    }
    std::fs::create_dir(dir.path().join("docs")).unwrap();
    dir
}

/// Run `command` (`siloflow ...`, no quotes) in `dir`: what it printed, stdout then stderr. It
/// must succeed, unless the output shown is its error (exit status 2, bad input).
fn run(example: &Example, command: &str, dir: &Path) -> String {
    assert!(
        !command.contains(['"', '\'', '|', '>', '<', '$', '`']),
        "{}:{}: `{command}`: write the example without shell syntax, or run it elsewhere",
        example.document,
        example.line
    );
    let mut words = command.split_whitespace();
    words.next();
    let output = Command::new(env!("CARGO_BIN_EXE_siloflow"))
        .args(words)
        .current_dir(dir)
        .output()
        .unwrap();
    let printed = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let refusal = example
        .output
        .iter()
        .any(|l| l.starts_with("siloflow: error:"));
    let expected = if refusal { Some(2) } else { Some(0) };
    assert!(
        output.status.code() == expected,
        "{}:{}: `{command}` exited with {} (expected {expected:?}):\n{printed}",
        example.document,
        example.line,
        output.status
    );
    printed
}

/// The first non-blank line of `expected` that `printed` lacks after the lines found before it.
fn missing_line<'a>(expected: &'a [String], printed: &str) -> Option<&'a str> {
    let mut printed = printed.lines().map(str::trim_end);
    expected
        .iter()
        .map(|l| l.trim_end())
        .filter(|l| !l.is_empty())
        .find(|line| !printed.any(|p| p == *line))
}

/// A line's words that hold no digit: what a changed number leaves alike.
fn words_of(line: &str) -> Vec<&str> {
    line.split_whitespace()
        .filter(|w| !w.contains(|c: char| c.is_ascii_digit()))
        .collect()
}

/// `expected` with each line `printed` lacks replaced by the next printed line of its words.
fn blessed(expected: &[String], printed: &str) -> Vec<String> {
    let printed: Vec<&str> = printed.lines().map(str::trim_end).collect();
    let mut cursor = 0;
    let mut lines = Vec::new();
    for line in expected {
        let line = line.trim_end();
        let found = (cursor..printed.len())
            .find(|&i| printed[i] == line)
            .or_else(|| (cursor..printed.len()).find(|&i| words_of(printed[i]) == words_of(line)));
        match found {
            Some(i) if !line.is_empty() => {
                lines.push(printed[i].to_owned());
                cursor = i + 1;
            }
            _ => lines.push(line.to_owned()),
        }
    }
    lines
}

#[test]
fn every_command_of_the_readme_and_the_guide_prints_what_they_show() {
    let bless = std::env::var_os("SILOFLOW_BLESS").is_some();
    let dir = workspace();
    let mut ran = 0;
    for document in ["README.md", "docs/guide.md"] {
        let path = root().join(document);
        let text = std::fs::read_to_string(&path).unwrap();
        let mut rewritten = text.clone();
        for example in examples(document, &text) {
            let mut printed = String::new();
            for command in &example.commands {
                let elsewhere = RUN_ELSEWHERE.iter().any(|(line, _)| line == command);
                if !elsewhere && (command.starts_with("siloflow ") || command == "siloflow") {
                    printed.push_str(&run(&example, command, dir.path()));
                    ran += 1;
                } else {
                    assert!(
                        elsewhere,
                        "{}:{}: `{command}` is neither a siloflow command nor run elsewhere",
                        example.document, example.line
                    );
                }
            }
            if bless && !example.output.is_empty() {
                let old = example.output.join("\n");
                let new = blessed(&example.output, &printed).join("\n");
                rewritten = rewritten.replacen(&old, &new, 1);
            } else if let Some(line) = missing_line(&example.output, &printed) {
                panic!(
                    "{}:{}: the output shown under the commands has\n  {line}\nwhich they do not \
                     print (in order; SILOFLOW_BLESS=1 updates it); they print:\n{printed}",
                    example.document, example.line
                );
            }
        }
        if bless && rewritten != text {
            std::fs::write(&path, rewritten).unwrap();
        }
    }
    assert!(ran >= 15, "only {ran} commands found in the documents");
}

#[test]
fn a_shown_line_the_command_does_not_print_is_found() {
    let shown = vec!["b".to_owned(), "a".to_owned()];
    assert_eq!(missing_line(&shown, "a\nb\n"), Some("a"));
    assert_eq!(missing_line(&shown, "x\nb \na\n"), None);
    let parsed = examples(
        "doc",
        "```sh\nsiloflow run  # hi\n# note\n```\n\n```text\nout\n```\n```sh\nsiloflow x\n```\n",
    );
    assert_eq!(parsed.len(), 2);
    assert_eq!(parsed[0].commands, ["siloflow run"]);
    assert_eq!(parsed[0].output, ["out"]);
    assert!(parsed[1].output.is_empty());
    let changed = blessed(
        &["x = 1.0 kg".to_owned(), "y = 2".to_owned()],
        "x = 1.5 kg\ny = 2\n",
    );
    assert_eq!(changed, ["x = 1.5 kg", "y = 2"]);
}

#[test]
fn the_guides_output_table_gives_every_fields_unit() {
    use siloflow::core::Summary;
    let guide = std::fs::read_to_string(root().join("docs/guide.md")).unwrap();
    let section = guide
        .split("## Output of `run --format json`")
        .nth(1)
        .unwrap();
    for (field, unit) in Summary::FIELDS.iter().zip(Summary::UNITS) {
        let row = section
            .lines()
            .find(|l| l.starts_with(&format!("| `{field}` |")))
            .unwrap_or_else(|| panic!("the guide's output table has no row for {field}"));
        let shown = row.split('|').nth(2).unwrap().trim();
        match unit {
            Some(unit) => assert_eq!(shown, unit, "{field}"),
            None => assert!(shown == "(flag)" || shown == "(name)", "{field}: {shown}"),
        }
    }
}

#[test]
fn the_guides_accuracy_excerpt_is_the_reports() {
    // Each row of the guide's excerpt at tolerance 1e-12 is a row of docs/accuracy.md, as
    // `siloflow accuracy` wrote it.
    let guide = std::fs::read_to_string(root().join("docs/guide.md")).unwrap();
    let report = std::fs::read_to_string(root().join("docs/accuracy.md")).unwrap();
    let excerpt = guide.split("### Speed against error").nth(1).unwrap();
    let rows: Vec<&str> = excerpt
        .lines()
        .take_while(|l| !l.starts_with("The table was last rerun"))
        .filter(|l| l.starts_with("| ") && l.contains(" | 1e-12 | "))
        .collect();
    assert!(rows.len() >= 8, "{} rows", rows.len());
    for row in rows {
        assert!(
            report.lines().any(|l| l == row),
            "not in docs/accuracy.md: {row}"
        );
    }
}

/// The GitHub anchor of a heading: lower case, spaces as hyphens, other punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

#[test]
fn every_link_of_the_readme_and_the_guide_resolves() {
    // A relative link names a file of the repository; a #fragment a heading of its document.
    for document in ["README.md", "docs/guide.md"] {
        let path = root().join(document);
        let text = std::fs::read_to_string(&path).unwrap();
        let base = path.parent().unwrap().to_path_buf();
        let headings = |text: &str| -> Vec<String> {
            let mut inside = false;
            text.lines()
                .filter(|l| {
                    if l.starts_with("```") {
                        inside = !inside;
                    }
                    !inside && l.starts_with('#')
                })
                .map(|l| anchor(l.trim_start_matches('#')))
                .collect()
        };
        let mut checked = 0;
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.starts_with("http") || target.contains(' ') {
                continue;
            }
            let (file, fragment) = target.split_once('#').unwrap_or((target, ""));
            let linked = if file.is_empty() {
                path.clone()
            } else {
                base.join(file)
            };
            assert!(
                linked.exists(),
                "{document}: a link to {target}: no such file"
            );
            if !fragment.is_empty() && linked.extension().is_some_and(|e| e == "md") {
                let linked_text = std::fs::read_to_string(&linked).unwrap();
                assert!(
                    headings(&linked_text).iter().any(|h| h == fragment),
                    "{document}: a link to {target}: no such heading"
                );
            }
            checked += 1;
        }
        assert!(checked > 5, "{document}: {checked} links");
    }
}
