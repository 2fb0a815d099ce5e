//! Helpers shared by the command-line tests.
#![allow(dead_code)]

use std::path::PathBuf;

use assert_cmd::Command;

/// The `siloflow` binary of this build.
pub fn siloflow() -> Command {
    Command::cargo_bin("siloflow").unwrap()
}

/// A temporary folder of its own, removed when dropped.
pub struct Dir(PathBuf);

impl Dir {
    pub fn new(name: &str) -> Self {
        let path = std::env::temp_dir().join(format!("siloflow-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&path).unwrap();
        Self(path)
    }

    /// The path of `name` in the folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The same path as text, for argument lists.
    pub fn text(&self, name: &str) -> String {
        self.file(name).to_str().unwrap().to_owned()
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
