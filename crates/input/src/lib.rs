//! The TOML input layer of siloflow, with nothing of silos in it: text files read within a size
//! limit ([`text_file`]), dotted field paths found in the text ([`mod@locate`]), serde's and toml's
//! parse errors rewritten in the user's words for a document described by a [`Schema`]
//! ([`explain`]), and the names a typetag trait has registered ([`registered_names`]).
//!
//! ```
//! use siloflow_input::{Location, locate};
//! let text = "[silo]\ndiameter = 0.03\n";
//! assert_eq!(locate(text, "silo.diameter"), Some(Location { line: 2, column: 12 }));
//! ```

pub mod explain;
pub mod locate;
mod location;
mod registry;
pub mod text_file;

pub use explain::{Explained, Schema};
pub use locate::locate;
pub use location::Location;
pub use registry::registered_names;
