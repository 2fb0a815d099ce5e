//! Reading scenes and checking numeric flags.

use std::path::Path;

use siloflow::core::{DEFAULT_SCENE, Model, Scene, SceneError, SolverOptions, TOLERANCE_RANGE};

use crate::args::SolverArgs;
use crate::failure::Failure;

/// The largest scene file read (bytes): a scene is a few hundred.
const MAX_SCENE_BYTES: u64 = 1 << 20;

/// The scene at `path`, or the embedded default scene, resolved.
pub fn load_scene(path: Option<&Path>) -> Result<(Scene, Model), Failure> {
    let (name, text) = match path {
        None => ("<default scene>".to_owned(), DEFAULT_SCENE.to_owned()),
        Some(path) => {
            if let Ok(meta) = std::fs::metadata(path) {
                if meta.len() > MAX_SCENE_BYTES {
                    return Err(Failure::BadInput(format!(
                        "{}: {} bytes is too large for a scene (at most {MAX_SCENE_BYTES})",
                        path.display(),
                        meta.len()
                    )));
                }
            }
            let text = std::fs::read_to_string(path).map_err(|e| {
                Failure::BadInput(format!("{}: cannot read the scene: {e}", path.display()))
            })?;
            (path.display().to_string(), text)
        }
    };
    Scene::load(&text).map_err(|error| scene_failure(&name, &error))
}

fn scene_failure(name: &str, error: &SceneError) -> Failure {
    match error.location() {
        Some(at) => Failure::BadInput(format!("{name}:{at}: {error}")),
        None => Failure::BadInput(format!("{name}: {error}")),
    }
}

/// Every value of `flag` finite and >= 0 (in `unit`), and at least one.
pub fn non_negative_list(flag: &str, values: &[f64], unit: &str) -> Result<(), Failure> {
    match values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(v) => Err(Failure::BadInput(format!(
            "--{flag}: {v} is out of range: each value must be finite and >= 0 ({unit})"
        ))),
        None if values.is_empty() => Err(Failure::BadInput(format!(
            "--{flag}: give at least one value ({unit})"
        ))),
        None => Ok(()),
    }
}

/// A point count >= 1.
pub fn point_count(count: usize) -> Result<usize, Failure> {
    if count >= 1 {
        Ok(count)
    } else {
        Err(Failure::BadInput(
            "--points: 0 is out of range: it must be >= 1".to_owned(),
        ))
    }
}

/// The scene's solver options with the command line's overrides, checked.
pub fn solver_options(scene: &Scene, args: &SolverArgs) -> Result<SolverOptions, Failure> {
    let mut options = scene.solver;
    if let Some(method) = args.method {
        options.method = method;
    }
    if let Some(tolerance) = args.tolerance {
        options.tolerance = check_tolerance(tolerance)?;
    }
    Ok(options)
}

/// A `--tolerance` (or `--tolerances`) value in the solver's range.
pub fn check_tolerance(tolerance: f64) -> Result<f64, Failure> {
    let (lo, hi) = TOLERANCE_RANGE;
    if (lo..=hi).contains(&tolerance) {
        Ok(tolerance)
    } else {
        Err(Failure::BadInput(format!(
            "--tolerance: {tolerance} is out of range: it must be in [{lo:e}, {hi:e}] (relative)"
        )))
    }
}
