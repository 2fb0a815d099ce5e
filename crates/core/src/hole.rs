//! The hole an orifice cuts in the base, before any boundary layer (docs/model.md §2): the one
//! description of a shape that the stagnant heap (§15), a load's footprint (§19), the fits' size
//! sweeps and the DEM deck's base mesh read, so that none of them guesses a shape from the
//! scene's field names.

/// The hole's outline, as the heap's closed forms and the deck's base meshes know outlines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outline {
    /// A circle of diameter D_o (m), centred.
    Circle {
        /// D_o (m).
        diameter: f64,
    },
    /// A square of side L (m), centred, its sides along the silo's axes.
    Square {
        /// L (m).
        side: f64,
    },
    /// A slot of width w (m) across the width of a box and length l (m) along its depth.
    Slot {
        /// w (m).
        width: f64,
        /// l (m): the depth for a slot from plate to plate.
        length: f64,
        /// Whether the slot runs from plate to plate (its ends are the plates, docs/model.md §2).
        spans_depth: bool,
    },
    /// Any other outline: the balance takes the shape's own effective orifice, but the heap has
    /// no closed form around it and the deck no mesh for it.
    Other,
}

/// An orifice's nominal hole in the base of a given section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalHole {
    /// The `[orifice]` field that holds the nominal size ("diameter", "side", "width").
    pub size_field: &'static str,
    /// The nominal size (m): the value of that field.
    pub size: f64,
    /// The largest nominal size the base admits (m): the bound the shape's own range check sets.
    pub largest_size: f64,
    /// The hole's area (m^2), without the boundary layer k d: the footprint a load bears on
    /// (docs/model.md §19).
    pub area: f64,
    /// Its outline.
    pub outline: Outline,
}

impl NominalHole {
    /// The size field's path in the scene, `orifice.<field>`.
    pub fn size_path(&self) -> String {
        format!("orifice.{}", self.size_field)
    }

    /// Whether the hole runs across the whole section in one direction (a slot from plate to
    /// plate, or across a periodic depth).
    pub fn spans_section(&self) -> bool {
        matches!(
            self.outline,
            Outline::Slot {
                spans_depth: true,
                ..
            }
        )
    }
}
