//! Rosenthal's quasi-steady moving heat source (Rosenthal, Welding Journal 1941; Grong,
//! *Metallurgical Modelling of Welding* ch. 1) and the modified Bessel function `K0` it needs
//! (Abramowitz & Stegun 9.8.1, 9.8.5, 9.8.6). Used to check the finite-difference model.

/// Modified Bessel function of the first kind `I0(x)`, `|x| ≤ 3.75` (A&S 9.8.1, |ε| < 1.6e-7).
fn bessel_i0_small(x: f64) -> f64 {
    let t = (x / 3.75).powi(2);
    1.0 + t
        * (3.515_622_9
            + t * (3.089_942_4
                + t * (1.206_749_2 + t * (0.265_973_2 + t * (0.036_076_8 + t * 0.004_581_3)))))
}

/// Modified Bessel function of the second kind `K0(x)` for `x > 0` (A&S 9.8.5 for `x ≤ 2`,
/// |ε| < 1e-8; 9.8.6 for `x ≥ 2`, relative |ε| < 1.9e-7). Returns `+∞` at 0 and NaN below.
///
/// ```
/// use oxycut_sim::rosenthal::bessel_k0;
/// assert!((bessel_k0(1.0) - 0.42102443824).abs() < 1e-7);
/// ```
pub fn bessel_k0(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::INFINITY;
    }
    if x <= 2.0 {
        let t = (x / 2.0).powi(2);
        -(x / 2.0).ln() * bessel_i0_small(x) - 0.577_215_66
            + t * (0.422_784_20
                + t * (0.230_697_56
                    + t * (0.034_885_90
                        + t * (0.002_626_98 + t * (0.000_107_50 + t * 0.000_007_40)))))
    } else {
        let t = 2.0 / x;
        let p = 1.253_314_14
            + t * (-0.078_323_58
                + t * (0.021_895_68
                    + t * (-0.010_624_46
                        + t * (0.005_878_72 + t * (-0.002_515_40 + t * 0.000_532_08)))));
        p * (-x).exp() / x.sqrt()
    }
}

/// Thin-plate (line source) Rosenthal solution: temperature rise `T − T0` at `(ξ, y)` from a
/// source of net power `q` (W) moving at `v` (m/s) through a plate of thickness `d` (m), with
/// conductivity `k` and diffusivity `alpha`:
/// `q/(2πkd) · exp(−vξ/2α) · K0(v·r/2α)`, `r = √(ξ²+y²)` (`notes/simulator-physics.md`).
///
/// ```
/// use oxycut_sim::rosenthal::thin_plate_rise;
/// let ahead = thin_plate_rise(1000.0, 0.01, 0.006, 30.0, 6e-6, 0.003, 0.0);
/// let behind = thin_plate_rise(1000.0, 0.01, 0.006, 30.0, 6e-6, -0.003, 0.0);
/// assert!(behind > ahead); // the hot tail trails the source
/// ```
pub fn thin_plate_rise(q: f64, v: f64, d: f64, k: f64, alpha: f64, xi: f64, y: f64) -> f64 {
    let r = xi.hypot(y);
    let m = v / (2.0 * alpha);
    q / (std::f64::consts::TAU * k * d) * (-m * xi).exp() * bessel_k0(m * r)
}

/// Thick-plate (point source on the surface) Rosenthal solution:
/// `q/(2πkR) · exp(−v(ξ+R)/2α)`, `R = √(ξ²+y²+z²)` (`notes/simulator-physics.md`).
///
/// ```
/// use oxycut_sim::rosenthal::thick_plate_rise;
/// assert!(thick_plate_rise(1000.0, 0.01, 30.0, 6e-6, -0.002, 0.0, 0.001) > 0.0);
/// ```
pub fn thick_plate_rise(q: f64, v: f64, k: f64, alpha: f64, xi: f64, y: f64, z: f64) -> f64 {
    let r = (xi * xi + y * y + z * z).sqrt();
    q / (std::f64::consts::TAU * k * r) * (-v * (xi + r) / (2.0 * alpha)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        steel::{Properties, DENSITY},
        thermal::{Flame, Plate, PlateParams},
        SimError,
    };

    #[test]
    fn k0_matches_tabulated_values() {
        for (x, k0) in [
            (0.1, 2.427_069_02),
            (1.0, 0.421_024_438_24),
            (2.0, 0.113_893_87),
            (0.5, 0.924_419_07),
            (5.0, 0.003_691_098_3),
        ] {
            let got = bessel_k0(x);
            assert!(((got - k0) / k0).abs() < 2e-7, "K0({x}) = {got}, want {k0}");
        }
        assert!(bessel_k0(-1.0).is_nan());
        assert_eq!(bessel_k0(0.0), f64::INFINITY);
        // 9.8.5 and 9.8.6 agree at their joint.
        assert!((bessel_k0(2.0 - 1e-12) - bessel_k0(2.0 + 1e-12)).abs() < 1e-7);
    }

    /// A moving Gaussian flame on an insulated thin plate (one layer, constant properties,
    /// no losses) approaches the K0 solution off the source.
    #[test]
    fn finite_differences_approach_rosenthal() -> Result<(), SimError> {
        let (k, c, d) = (30.0, 600.0, 0.003);
        let alpha = k / (DENSITY * c);
        let (q, v) = (300.0, 0.005);
        let mut plate = Plate::new(PlateParams {
            thickness: d,
            length: 0.07,
            width: 0.04,
            cell: 0.5e-3,
            layers: 1,
            convection: 0.0,
            emissivity: 0.0,
            properties: Properties::Constant {
                conductivity: k,
                specific_heat: c,
            },
            ..PlateParams::default()
        })?;
        let dt = 0.9 * plate.stable_dt();
        let (x0, travel) = (0.012, 0.04);
        let steps = (travel / v / dt).ceil() as usize;
        let mut x = x0;
        for _ in 0..steps {
            let flame = Flame {
                x: x + 0.5 * v * dt,
                y: 0.0,
                power: q,
                sigma: 0.6e-3,
            };
            plate.step(dt, Some(&flame))?;
            x += v * dt;
        }
        let mut worst: f64 = 0.0;
        for (xi, y) in [
            (-0.003, 0.0),
            (-0.006, 0.0),
            (0.0, 0.003),
            (0.0, -0.005),
            (-0.004, 0.003),
            (0.002, 0.003),
        ] {
            let want = thin_plate_rise(q, v, d, k, alpha, xi, y);
            let (ix, iy) = plate.column_at(x + xi, y).unwrap_or((0, 0));
            let (cx, cy) = plate.cell_center(ix, iy);
            let want_at_center = thin_plate_rise(q, v, d, k, alpha, cx - x, cy);
            let got = plate.surface_temperature(ix, iy).unwrap_or(0.0) - 20.0;
            let err = ((got - want_at_center) / want_at_center).abs();
            assert!(want > 0.0);
            worst = worst.max(err);
            eprintln!("ξ={xi} y={y}: FD {got:.1} K, Rosenthal {want_at_center:.1} K");
            assert!(
                err < 0.10,
                "ξ={xi} y={y}: FD {got:.1} K, Rosenthal {want_at_center:.1} K"
            );
        }
        assert!(worst < 0.10);
        Ok(())
    }
}
