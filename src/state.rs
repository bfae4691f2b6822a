//! Heat pool combustion state (paper §5 D): `s = λc + (1 − λ)i`, and its reference `s*`.

/// The combustion state descriptor `s = λc + (1 − λ)i` (paper §5 D).
///
/// `convexity` is `None` when no pool was found: the state then uses `c = 0`.
///
/// ```
/// use oxycut::state::combustion_state;
/// assert_eq!(combustion_state(Some(0.95), 0.25, 0.5), 0.6);
/// assert_eq!(combustion_state(None, 0.4, 0.5), 0.2);
/// ```
pub fn combustion_state(convexity: Option<f64>, intensity: f64, lambda: f64) -> f64 {
    lambda * convexity.unwrap_or(0.0) + (1.0 - lambda) * intensity
}

/// The desired pool features `c*`, `i*` and their weighting `λ` (paper §7: 0.95, 0.25, ½).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct StateReference {
    /// `c*`, desired pool convexity (paper: 0.95).
    pub convexity: f64,
    /// `i*`, desired normalised pool intensity (paper: 0.25).
    pub intensity: f64,
    /// `λ` ∈ [0, 1], the weight of convexity in `s` (paper: ½).
    pub lambda: f64,
}

impl Default for StateReference {
    fn default() -> Self {
        Self {
            convexity: 0.95,
            intensity: 0.25,
            lambda: 0.5,
        }
    }
}

impl StateReference {
    /// `s* = λc* + (1 − λ)i*` (paper §5 D, §6): 0.6 with the paper's values.
    ///
    /// ```
    /// assert_eq!(oxycut::state::StateReference::default().state(), 0.6);
    /// ```
    pub fn state(&self) -> f64 {
        combustion_state(Some(self.convexity), self.intensity, self.lambda)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_extremes_select_one_feature() {
        assert_eq!(combustion_state(Some(0.7), 0.3, 1.0), 0.7);
        assert_eq!(combustion_state(Some(0.7), 0.3, 0.0), 0.3);
        assert_eq!(combustion_state(None, 0.3, 1.0), 0.0);
    }
}
