//! The closed form for an affine head (model notes §6): sqrt(beta) falls linearly in time.
//!
//! With kappa = 0, beta(z) = (1 - q)(z + p), and dz/dt = -sqrt(beta)/tau gives
//! d sqrt(beta)/dt = -(1 - q)/(2 tau) =: -c, so T = (sqrt(beta0) - sqrt(beta_e))/c with
//! beta_e = p (1 - q), and z(t) = (sqrt(beta) - sqrt(beta_e))(sqrt(beta) + sqrt(beta_e))/(1 - q).

/// The exact discharge of an affine head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    one_minus_q: f64,
    root_head_start: f64,
    root_head_end: f64,
    /// c = (1 - q)/(2 tau) (m^{1/2}/s).
    rate: f64,
}

impl Affine {
    /// The closed form for slope `one_minus_q` > 0, load head `load_head`, initial height
    /// `initial_height` and time scale `time_scale` (s/m^{1/2}).
    pub fn new(one_minus_q: f64, load_head: f64, initial_height: f64, time_scale: f64) -> Self {
        Self {
            one_minus_q,
            root_head_start: (one_minus_q * (initial_height + load_head)).sqrt(),
            root_head_end: (one_minus_q * load_head).sqrt(),
            rate: one_minus_q / (2.0 * time_scale),
        }
    }

    /// The discharge time (s).
    pub fn discharge_time(&self) -> f64 {
        (self.root_head_start - self.root_head_end) / self.rate
    }

    /// The column height at time `time` in (0, T) (m).
    pub fn height_at(&self, time: f64) -> f64 {
        let root = (self.root_head_start - self.rate * time).max(self.root_head_end);
        (root - self.root_head_end) * (root + self.root_head_end) / self.one_minus_q
    }

    /// The time at which the column height is `height` (s).
    pub fn time_at(&self, height: f64) -> f64 {
        let root = (height * self.one_minus_q + self.root_head_end * self.root_head_end).sqrt();
        (self.root_head_start - root) / self.rate
    }
}
