//! The closed form for an affine head (docs/model.md §6): sqrt(beta) falls linearly in time.
//!
//! With kappa = 0, beta(z) = (1 - q)(z + p), and dz/dt = -sqrt(beta)/tau gives
//! d sqrt(beta)/dt = -(1 - q)/(2 tau) =: -c. With beta_0 = (1 - q)(z0 + p) and
//! beta_e = (1 - q) p, every difference of square roots is written without subtraction:
//!
//! ```text
//! T    = (sqrt(beta_0) - sqrt(beta_e))/c = (1 - q) z0 / (c (sqrt(beta_0) + sqrt(beta_e)))
//! z(t) = c (T - t) (c (T - t) + 2 sqrt(beta_e)) / (1 - q)
//! t(z) = (1 - q)(z0 - z) / (c (sqrt(beta_0) + sqrt(beta(z))))
//! ```
//!
//! so that a load head p much larger than z0 costs no digits (the textbook difference loses
//! about log10(p/z0) of them).

use super::Trajectory;
use crate::ode::Evaluations;

/// The exact discharge of an affine head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// K = sqrt(2 g) rho_o A_o: Q = K sqrt(beta) (kg/(s m^{1/2})).
    flow_scale: f64,
    one_minus_q: f64,
    initial_height: f64,
    root_head_start: f64,
    root_head_end: f64,
    /// c = (1 - q)/(2 tau) (m^{1/2}/s).
    rate: f64,
    duration: f64,
}

impl Affine {
    /// The closed form for slope `one_minus_q` > 0, load head `load_head`, initial height
    /// `initial_height`, time scale `time_scale` (s/m^{1/2}) and flow scale K.
    pub fn new(
        one_minus_q: f64,
        load_head: f64,
        initial_height: f64,
        time_scale: f64,
        flow_scale: f64,
    ) -> Self {
        let root_head_start = (one_minus_q * (initial_height + load_head)).sqrt();
        let root_head_end = (one_minus_q * load_head).sqrt();
        let rate = one_minus_q / (2.0 * time_scale);
        Self {
            flow_scale,
            one_minus_q,
            initial_height,
            root_head_start,
            root_head_end,
            rate,
            duration: one_minus_q * initial_height / (rate * (root_head_start + root_head_end)),
        }
    }

    /// sqrt(beta) at `time`: it falls linearly from sqrt(beta_0) to sqrt(beta_e).
    fn root_head_at(&self, time: f64) -> f64 {
        self.rate * (self.duration - time).max(0.0) + self.root_head_end
    }
}

impl Trajectory for Affine {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn height_at(&self, time: f64) -> f64 {
        let remaining = self.rate * (self.duration - time).max(0.0);
        remaining * (remaining + 2.0 * self.root_head_end) / self.one_minus_q
    }

    fn time_at(&self, height: f64) -> f64 {
        let root = (height * self.one_minus_q + self.root_head_end * self.root_head_end).sqrt();
        self.one_minus_q * (self.initial_height - height)
            / (self.rate * (self.root_head_start + root))
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.flow_scale * self.root_head_at(time)
    }

    fn evaluations(&self) -> Evaluations {
        Evaluations::default()
    }
}
