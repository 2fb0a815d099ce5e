//! A scene from TOML text: the located explanations of the input layer and a material preset's
//! filling of the fields the text leaves out, in front of serde (docs/model.md §17).

use crate::scene_schema::{explain_in_scene, syntax_error};
use crate::{Scene, SceneError, preset_fill};

impl Scene {
    /// Parse a scene from TOML text (shape only: ranges are checked by [`Scene::resolve`]); a
    /// `[material] preset` fills the fields the text leaves out (docs/model.md §17).
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        if let Some(explained) = siloflow_input::explain::array_of_tables(text) {
            return Err(syntax_error(explained, text));
        }
        if let Some(scene) = preset_fill::scene_with_preset(text) {
            return scene;
        }
        toml::from_str(text).map_err(|error| {
            let start = error.span().map(|span| span.start);
            syntax_error(
                explain_in_scene(text, error.message().trim_end(), start),
                text,
            )
        })
    }
}
