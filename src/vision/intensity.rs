//! Heat pool intensity (paper §5 C): colour weights times a Gaussian decay around the flame
//! centroid, summed over the frame, scaled by the calibration baseline and saturated.
//!
//! `I = Σ_p g(p)·w(p)` with `g(p) = exp(−(x−x_c)²/2σx² − (y−y_c)²/2σy²)` (eq. 1, 2). The Gaussian is
//! separable, `g = gx(x)·gy(y)`, so two 1-D tables give it for every pixel; `I` is then
//! `Σ_y gy(y) · Σ_x gx(x)·w(x, y)`, summed serially in row order (deterministic). It differs
//! from a per-pixel `exp` only by rounding (relative ~1e-15).

use super::{
    segment::{ClassMap, PoolClass},
    Centroid,
};

/// Colour weights `w_R < w_G < w_B` (paper §5 C, eq. 2); black weighs 0.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ColorWeights {
    /// `w_R`, weight of a red pixel (paper: 0.01).
    pub red: f64,
    /// `w_G`, weight of a green pixel (paper: 0.04).
    pub green: f64,
    /// `w_B`, weight of a blue pixel (paper: 0.16).
    pub blue: f64,
}

impl Default for ColorWeights {
    /// The paper's weights (§5 C): (0.01, 0.04, 0.16).
    fn default() -> Self {
        Self {
            red: 0.01,
            green: 0.04,
            blue: 0.16,
        }
    }
}

impl ColorWeights {
    /// `w(p)` for each class, indexed by [`PoolClass::index`].
    pub fn table(&self) -> [f64; 4] {
        [0.0, self.red, self.green, self.blue]
    }

    /// `w(p)` of one class (eq. 2).
    pub fn weight(&self, class: PoolClass) -> f64 {
        match class {
            PoolClass::Black => 0.0,
            PoolClass::Red => self.red,
            PoolClass::Green => self.green,
            PoolClass::Blue => self.blue,
        }
    }
}

/// Fills `out` with the 1-D Gaussian decay `exp(−(k − center)² / 2σ²)` for `k = 0..len`
/// (one factor of eq. 1).
pub fn gaussian_table_into(center: f64, sigma: f64, len: u32, out: &mut Vec<f64>) {
    out.clear();
    // In units of sigma: finite for every sigma > 0 (1 / 2σ² would overflow for tiny sigmas and
    // turn the centre pixel's 0 · ∞ into NaN).
    out.extend((0..len).map(|k| {
        let z = (f64::from(k) - center) / sigma;
        (-0.5 * z * z).exp()
    }));
}

/// `Σ_y gy[y] · Σ_x gx[x]·value(x, y)` over rows of values: the separable Gaussian-weighted sum.
pub(crate) fn separable_sum<'a, T: Copy + 'a>(
    rows: impl Iterator<Item = &'a [T]>,
    gx: &[f64],
    gy: &[f64],
    value: impl Fn(T) -> f64,
) -> f64 {
    rows.zip(gy)
        .map(|(row, &wy)| {
            let row_sum: f64 = row.iter().zip(gx).map(|(&v, &wx)| wx * value(v)).sum();
            wy * row_sum
        })
        .sum()
}

/// The unscaled intensity `I = Σ_p g(p)·w(p)` over the whole segmented frame (paper §5 C, step 3).
///
/// `sigma_x`, `sigma_y` in px (paper: 30). The centroid may lie off the frame.
///
/// ```
/// use oxycut::vision::{intensity::{raw_intensity, ColorWeights}, segment::{ClassMap, PoolClass}, Centroid};
/// let mut map = ClassMap::new(3, 3);
/// map.set(1, 1, PoolClass::Blue);
/// let i = raw_intensity(&map, Centroid::new(1.0, 1.0), 30.0, 30.0, &ColorWeights::default());
/// assert_eq!(i, 0.16); // one blue pixel at the centroid: g = 1
/// ```
pub fn raw_intensity(
    map: &ClassMap,
    centroid: Centroid,
    sigma_x: f64,
    sigma_y: f64,
    weights: &ColorWeights,
) -> f64 {
    let (mut gx, mut gy) = (Vec::new(), Vec::new());
    gaussian_table_into(centroid.x, sigma_x, map.width(), &mut gx);
    gaussian_table_into(centroid.y, sigma_y, map.height(), &mut gy);
    raw_intensity_with_tables(map, &gx, &gy, weights)
}

/// [`raw_intensity`] with precomputed Gaussian tables (`gx` per column, `gy` per row).
pub(crate) fn raw_intensity_with_tables(
    map: &ClassMap,
    gx: &[f64],
    gy: &[f64],
    weights: &ColorWeights,
) -> f64 {
    let table = weights.table();
    let rows = (0..map.height()).map(|y| map.row(y));
    separable_sum(rows, gx, gy, |c: PoolClass| {
        table.get(c.index()).copied().unwrap_or(0.0)
    })
}

/// `Ĩ = I / I_cal` (paper §5 C, step 4): intensity relative to the calibration baseline,
/// 1 = as bright as the flame alone.
pub fn relative_intensity(raw: f64, baseline: f64) -> f64 {
    raw / baseline
}

/// `i = min(Ĩ_sat, Ĩ) / Ĩ_sat` (paper §5 C, step 4): the normalised pool intensity in [0, 1].
///
/// ```
/// use oxycut::vision::intensity::normalized_intensity;
/// assert_eq!(normalized_intensity(2.5, 10.0), 0.25);
/// assert_eq!(normalized_intensity(40.0, 10.0), 1.0);
/// ```
pub fn normalized_intensity(relative: f64, saturation: f64) -> f64 {
    relative.min(saturation) / saturation
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_table_values() {
        let mut t = Vec::new();
        gaussian_table_into(1.0, 2.0, 4, &mut t);
        assert_eq!(t.len(), 4);
        assert_eq!(t[1], 1.0);
        assert_eq!(t[0], (-1.0f64 / 8.0).exp());
        assert_eq!(t[3], (-4.0f64 / 8.0).exp());
    }

    #[test]
    fn hand_computed_intensity() {
        // Red at (0,0), green at (2,0), blue at (1,1); centroid (1,1), sigma 1:
        // I = 0.01·e^-1 + 0.04·e^-1 + 0.16·1.
        let mut map = ClassMap::new(3, 2);
        map.set(0, 0, PoolClass::Red);
        map.set(2, 0, PoolClass::Green);
        map.set(1, 1, PoolClass::Blue);
        let w = ColorWeights::default();
        let got = raw_intensity(&map, Centroid::new(1.0, 1.0), 1.0, 1.0, &w);
        let want = 0.01 * (-1.0f64).exp() + 0.04 * (-1.0f64).exp() + 0.16;
        assert!((got - want).abs() <= 1e-15 * want, "{got} vs {want}");
    }

    #[test]
    fn anisotropic_sigmas_apply_per_axis() {
        let mut map = ClassMap::new(5, 5);
        map.set(4, 2, PoolClass::Blue); // 2 px right of the centroid
        map.set(2, 4, PoolClass::Blue); // 2 px below
        let w = ColorWeights {
            red: 0.0,
            green: 0.0,
            blue: 1.0,
        };
        let got = raw_intensity(&map, Centroid::new(2.0, 2.0), 2.0, 1.0, &w);
        let want = (-4.0f64 / 8.0).exp() + (-4.0f64 / 2.0).exp();
        assert!((got - want).abs() <= 1e-15);
    }

    #[test]
    fn normalisation_saturates() {
        assert_eq!(relative_intensity(3.0, 2.0), 1.5);
        assert_eq!(normalized_intensity(0.0, 10.0), 0.0);
        assert_eq!(normalized_intensity(10.0, 10.0), 1.0);
    }

    #[test]
    fn empty_map_has_zero_intensity() {
        let map = ClassMap::new(0, 0);
        let w = ColorWeights::default();
        assert_eq!(
            raw_intensity(&map, Centroid::new(0.0, 0.0), 30.0, 30.0, &w),
            0.0
        );
    }
}
