//! Mild-steel properties (EN 1993-1-2 §3.4) and the enthalpy tables the explicit thermal model
//! uses to go between specific enthalpy and temperature.

use crate::SimError;

/// Density of steel, kg/m³ (EN 1993-1-2 §3.2.2), constant with temperature.
pub const DENSITY: f64 = 7850.0;

/// Solidus of mild steel, °C (handbooks: mild steel melts ≈1450–1520 °C).
pub const SOLIDUS: f64 = 1480.0;

/// Liquidus of mild steel, °C (handbooks, as [`SOLIDUS`]).
pub const LIQUIDUS: f64 = 1520.0;

/// Latent heat of fusion of iron, J/kg (13.8 kJ/mol / 55.85 g/mol; thermochemistry tables).
pub const LATENT_HEAT: f64 = 2.47e5;

/// Highest temperature the tables cover, °C; hotter cells are clamped to it.
pub const T_MAX: f64 = 3000.0;

/// Thermal properties of the plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Properties {
    /// EN 1993-1-2 §3.4.1: `k = 54 − 0.0333·T` W/m·K below 800 °C, 27.3 above; `c(T)` with its
    /// peak at 735 °C, 650 J/kg·K above 900 °C; plus the latent heat of fusion spread over
    /// [`SOLIDUS`]–[`LIQUIDUS`].
    En1993,
    /// Constant properties (for closed-form checks such as Rosenthal's solution).
    Constant {
        /// `k`, W/m·K, finite and > 0.
        conductivity: f64,
        /// `c`, J/kg·K, finite and > 0.
        specific_heat: f64,
    },
}

impl Default for Properties {
    /// [`Properties::En1993`].
    fn default() -> Self {
        Properties::En1993
    }
}

/// Conductivity of carbon steel at `t` °C, W/m·K (EN 1993-1-2 §3.4.1.3).
///
/// ```
/// use oxycut_sim::steel::en1993_conductivity;
/// assert_eq!(en1993_conductivity(20.0), 54.0 - 0.0333 * 20.0);
/// assert_eq!(en1993_conductivity(1000.0), 27.3);
/// ```
pub fn en1993_conductivity(t: f64) -> f64 {
    if t < 800.0 {
        54.0 - 0.0333 * t.max(20.0)
    } else {
        27.3
    }
}

/// Specific heat of carbon steel at `t` °C, J/kg·K (EN 1993-1-2 §3.4.1.2), held at 650 above
/// 1200 °C, without latent heat.
///
/// ```
/// use oxycut_sim::steel::en1993_specific_heat;
/// assert!((en1993_specific_heat(20.0) - 439.8).abs() < 0.1);
/// assert!(en1993_specific_heat(735.0) > 4000.0); // the magnetic transition peak
/// assert_eq!(en1993_specific_heat(1000.0), 650.0);
/// ```
pub fn en1993_specific_heat(t: f64) -> f64 {
    let t = t.max(20.0);
    if t < 600.0 {
        425.0 + 7.73e-1 * t - 1.69e-3 * t * t + 2.22e-6 * t * t * t
    } else if t < 735.0 {
        666.0 + 13002.0 / (738.0 - t)
    } else if t < 900.0 {
        545.0 + 17820.0 / (t - 731.0)
    } else {
        650.0
    }
}

/// Enthalpy and conductivity tables over temperature (1 K steps from 0 °C to [`T_MAX`]) and the
/// inverse temperature-of-enthalpy table (uniform in enthalpy).
#[derive(Debug, Clone)]
pub struct SteelTables {
    /// `e(T)`, J/kg relative to 0 °C, at 1 K steps (as [`Segments`]).
    enthalpy: Segments,
    /// `k(T)`, W/m·K, at 1 K steps.
    conductivity: Segments,
    /// `T(e)` at uniform enthalpy steps of `e_step`.
    temperature: Segments,
    /// `Φ(T) = ∫₀ᵀ k dT`, the Kirchhoff potential, W/m, at 1 K steps.
    kirchhoff: Segments,
    /// `(T, ΔT, Φ, ΔΦ)` at uniform enthalpy steps of `e_step`.
    state: Vec<[f64; 4]>,
    inv_e_step: f64,
    /// Largest `k/(ρc)` over the table, m²/s (the stability limit's α).
    alpha_max: f64,
}

impl SteelTables {
    /// Builds the tables for `properties` (EN 1993-1-2 or constant).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a non-positive constant property.
    pub fn new(properties: Properties) -> Result<Self, SimError> {
        let (k_of, c_of): (Property, Property) = match properties {
            Properties::En1993 => (
                Box::new(en1993_conductivity),
                Box::new(|t| {
                    let latent = if (SOLIDUS..LIQUIDUS).contains(&t) {
                        LATENT_HEAT / (LIQUIDUS - SOLIDUS)
                    } else {
                        0.0
                    };
                    en1993_specific_heat(t) + latent
                }),
            ),
            Properties::Constant {
                conductivity,
                specific_heat,
            } => {
                crate::positive("properties.conductivity", conductivity)?;
                crate::positive("properties.specific_heat", specific_heat)?;
                (
                    Box::new(move |_| conductivity),
                    Box::new(move |_| specific_heat),
                )
            }
        };
        let n = T_MAX as usize + 1;
        let mut enthalpy = Vec::with_capacity(n);
        let mut conductivity = Vec::with_capacity(n);
        let mut kirchhoff = Vec::with_capacity(n);
        let mut phi = 0.0;
        let mut e = 0.0;
        let mut alpha_max: f64 = 0.0;
        for i in 0..n {
            let t = i as f64;
            if i > 0 {
                // Midpoint rule over [t − 1, t].
                e += c_of(t - 0.5);
            }
            enthalpy.push(e);
            let k = k_of(t);
            if i > 0 {
                phi += k_of(t - 0.5); // Φ(T) = ∫₀ᵀ k dT, midpoint rule like e
            }
            kirchhoff.push(phi);
            conductivity.push(k);
            alpha_max = alpha_max.max(k / (DENSITY * c_of(t)));
        }
        // Inverse table: e is strictly increasing (c > 0), so T(e) is well defined.
        let e_max = e;
        let steps = 20_000usize;
        let e_step = e_max / steps as f64;
        let mut temperature = Vec::with_capacity(steps + 1);
        let mut j = 0usize;
        for s in 0..=steps {
            let target = s as f64 * e_step;
            while j + 2 < n && enthalpy.get(j + 1).is_some_and(|&v| v < target) {
                j += 1;
            }
            let (e0, e1) = (
                enthalpy.get(j).copied().unwrap_or(0.0),
                enthalpy.get(j + 1).copied().unwrap_or(e_max),
            );
            let f = if e1 > e0 {
                ((target - e0) / (e1 - e0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            temperature.push(j as f64 + f);
        }
        // The state table: T and Φ at each enthalpy node, as segments, one cache line per cell.
        let kirchhoff_t = segments(&kirchhoff);
        let phi_at: Vec<f64> = temperature
            .iter()
            .map(|&t| lerp_table(&kirchhoff_t, t))
            .collect();
        let state = segments(&temperature)
            .iter()
            .zip(segments(&phi_at))
            .map(|(&[t, dt], [p, dp])| [t, dt, p, dp])
            .collect();
        Ok(Self {
            state,
            inv_e_step: 1.0 / e_step,
            kirchhoff: kirchhoff_t,
            enthalpy: segments(&enthalpy),
            conductivity: segments(&conductivity),
            temperature: segments(&temperature),
            alpha_max,
        })
    }

    /// Specific enthalpy at `t` °C, J/kg (linear between 1 K nodes; clamped to [0, `T_MAX`]).
    pub fn enthalpy(&self, t: f64) -> f64 {
        lerp_table(&self.enthalpy, t.clamp(0.0, T_MAX))
    }

    /// Temperature at specific enthalpy `e`, °C (linear between nodes; clamped to the table).
    pub fn temperature(&self, e: f64) -> f64 {
        lerp_table(&self.temperature, (e * self.inv_e_step).max(0.0))
    }

    /// Temperature (°C) and Kirchhoff potential `Φ` (W/m) at specific enthalpy `e`, from one
    /// table row: the thermal step's per-cell lookup. `T` equals [`temperature`](Self::temperature).
    pub fn state(&self, e: f64) -> (f64, f64) {
        let x = (e * self.inv_e_step).max(0.0);
        let last = self.state.len().saturating_sub(1);
        let i = (x as usize).min(last);
        let f = (x - i as f64).clamp(0.0, 1.0);
        self.state
            .get(i)
            .map_or((0.0, 0.0), |&[t, dt, p, dp]| (t + dt * f, p + dp * f))
    }

    /// [`state`](Self::state) of every `e` into `t` and `phi` (the thermal step's per-row
    /// lookup): the same numbers, with the segment index clamped in floating point first and
    /// floored without a float-to-integer conversion (`floor_from`), so that it needs no
    /// saturation fix-ups (it runs for every cell every step).
    #[inline]
    pub fn states_into(&self, e: &[f64], t: &mut [f64], phi: &mut [f64]) {
        let Some(last) = self.state.len().checked_sub(1) else {
            t.fill(0.0);
            phi.fill(0.0);
            return;
        };
        // The table has 20 001 rows: `last` is exact in an f64 and fits an i32 (`floor_from`).
        let last_f = last as f64;
        let one = |e: f64| {
            let x = (e * self.inv_e_step).max(0.0);
            // x ≥ 0 and not NaN (`max`), so `min(x, last)` truncated is `min(⌊x⌋, last)`.
            let i = x.min(last_f) as i32;
            let f = (x - f64::from(i)).clamp(0.0, 1.0);
            let [t0, dt, p0, dp] = self.state.get(i as usize).copied().unwrap_or([0.0; 4]);
            (t0 + dt * f, p0 + dp * f)
        };
        let n = e.len().min(t.len()).min(phi.len());
        let (e, t, phi) = (&e[..n], &mut t[..n], &mut phi[..n]);
        // Four cells at a time: the index arithmetic in vector registers.
        let mut ec = e.chunks_exact(4);
        let mut tc = t.chunks_exact_mut(4);
        let mut pc = phi.chunks_exact_mut(4);
        for ((e4, t4), p4) in (&mut ec).zip(&mut tc).zip(&mut pc) {
            let (Ok(e4), Ok(t4), Ok(p4)) = (
                <&[f64; 4]>::try_from(e4),
                <&mut [f64; 4]>::try_from(t4),
                <&mut [f64; 4]>::try_from(p4),
            ) else {
                continue;
            };
            let x = e4.map(|e| (e * self.inv_e_step).max(0.0));
            let xc = x.map(|x| x.min(last_f));
            let big = xc.map(|x| x + FLOOR_BIG);
            let mut i = [0i32; 4];
            let mut f = [0.0; 4];
            for k in 0..4 {
                i[k] = floor_from(xc[k], big[k]);
                f[k] = (x[k] - f64::from(i[k])).clamp(0.0, 1.0);
            }
            let rows = i.map(|i| self.state.get(i as usize).copied().unwrap_or([0.0; 4]));
            for k in 0..4 {
                t4[k] = rows[k][0] + rows[k][1] * f[k];
                p4[k] = rows[k][2] + rows[k][3] * f[k];
            }
        }
        for ((&e, t), p) in ec
            .remainder()
            .iter()
            .zip(tc.into_remainder())
            .zip(pc.into_remainder())
        {
            (*t, *p) = one(e);
        }
    }

    /// The Kirchhoff potential `Φ(T) = ∫₀ᵀ k(T′) dT′` at `t` °C, W/m: conduction between two
    /// cells at `T_i`, `T_j` carries `(Φ_j − Φ_i)/Δx` per unit area, the exact steady flux
    /// through a slab with `k(T)` (Carslaw & Jaeger §1.7; Özişik, *Heat Conduction*, §11).
    pub fn kirchhoff(&self, t: f64) -> f64 {
        lerp_table(&self.kirchhoff, t.clamp(0.0, T_MAX))
    }

    /// Conductivity at `t` °C, W/m·K.
    pub fn conductivity(&self, t: f64) -> f64 {
        lerp_table(&self.conductivity, t.clamp(0.0, T_MAX))
    }

    /// The largest diffusivity `k/(ρc)` over the table, m²/s.
    pub fn alpha_max(&self) -> f64 {
        self.alpha_max
    }
}

/// 2⁵², for [`floor_from`].
const FLOOR_BIG: f64 = 4_503_599_627_370_496.0;

/// `⌊x⌋` for `x` in [0, 2³¹) (not NaN) from `big = x + 2⁵²`, without a float-to-integer
/// conversion (whose saturation takes a NaN test and a clamp per cell: this runs for every
/// cell every step), and without a branch (`r > x` is a coin toss from cell to cell).
///
/// Exact: in [2⁵², 2⁵³) the f64 spacing is 1, so `big` is `2⁵² + r` with `r` the integer
/// nearest `x` (the sum's one rounding), `big − 2⁵²` is `r` exactly, the bits of `big` minus
/// those of 2⁵² are `r` (the mantissa), and `⌊x⌋` is `r − 1` exactly when `r > x`.
#[inline(always)]
fn floor_from(x: f64, big: f64) -> i32 {
    let r = big - FLOOR_BIG;
    let above = i64::from(r > x);
    // `r < 2³¹`, so the difference of the bits fits an i32.
    (big.to_bits() as i64 - FLOOR_BIG.to_bits() as i64 - above) as i32
}

/// A property as a function of temperature.
type Property = Box<dyn Fn(f64) -> f64>;

/// A table sampled at integer positions, stored as `(v_i, v_{i+1} − v_i)` per node (the last
/// node's difference 0): one cache line per lookup instead of two, and the same arithmetic as
/// interpolating between the two samples.
type Segments = Vec<[f64; 2]>;

fn segments(table: &[f64]) -> Segments {
    table
        .iter()
        .enumerate()
        .map(|(i, &a)| [a, table.get(i + 1).map_or(0.0, |&b| b - a)])
        .collect()
}

/// Linear interpolation in a table sampled at integer positions; clamps outside.
fn lerp_table(table: &[[f64; 2]], x: f64) -> f64 {
    let last = table.len().saturating_sub(1);
    // `as` truncates, which is the floor for x ≥ 0 (NaN saturates to 0) and, unlike
    // `f64::floor` on baseline x86-64, is not a libm call: this runs for every cell every step.
    let i = (x.max(0.0) as usize).min(last);
    let f = (x - i as f64).clamp(0.0, 1.0);
    table.get(i).map_or(0.0, |&[a, d]| a + d * f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_from_is_the_truncation() {
        // The integers up to past the table's end, their neighbours, the half-integers (where
        // the sum rounds to even) and a grid of fractions.
        for n in 0..20_010u32 {
            let k = f64::from(n);
            let mut xs = vec![
                k,
                k + 0.5,
                k.next_up(),
                (k + 1.0).next_down(),
                (k + 0.5).next_up(),
            ];
            if n > 0 {
                xs.push(k.next_down());
                xs.push((k + 0.5).next_down());
            }
            xs.extend((1..10).map(|j| k + f64::from(j) * 0.1));
            for x in xs {
                assert_eq!(floor_from(x, x + FLOOR_BIG), x as i32, "x = {x}");
            }
        }
        assert_eq!(floor_from(-0.0, -0.0 + FLOOR_BIG), 0);
    }

    #[test]
    fn the_row_lookup_is_the_cell_lookup() -> Result<(), SimError> {
        let tables = SteelTables::new(Properties::En1993)?;
        let e_max = tables.enthalpy(T_MAX);
        let mut e: Vec<f64> = (0..20_000)
            .map(|k| e_max * (k as f64 / 19_000.0) - 1e3)
            .collect();
        e.extend([
            0.0,
            -0.0,
            -1e300,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            e_max,
        ]);
        let (mut t, mut phi) = (vec![0.0; e.len()], vec![0.0; e.len()]);
        tables.states_into(&e, &mut t, &mut phi);
        for ((&e, &t), &p) in e.iter().zip(&t).zip(&phi) {
            let (t0, p0) = tables.state(e);
            assert_eq!(
                (t.to_bits(), p.to_bits()),
                (t0.to_bits(), p0.to_bits()),
                "e = {e}"
            );
        }
        Ok(())
    }

    #[test]
    fn tables_invert_each_other() -> Result<(), SimError> {
        let tables = SteelTables::new(Properties::En1993)?;
        for t in [20.0, 300.5, 734.0, 736.0, 900.0, 1490.0, 1600.0, 2500.0] {
            let back = tables.temperature(tables.enthalpy(t));
            assert!((back - t).abs() < 0.05, "{t} -> {back}");
        }
        // Diffusivity is largest when cold: 54/(7850·440) ≈ 1.56e-5 m²/s.
        assert!((tables.alpha_max() - 1.56e-5).abs() < 0.02e-5);
        Ok(())
    }

    #[test]
    fn constant_properties_are_linear() -> Result<(), SimError> {
        let tables = SteelTables::new(Properties::Constant {
            conductivity: 30.0,
            specific_heat: 600.0,
        })?;
        assert!((tables.enthalpy(100.0) - 60_000.0).abs() < 1e-6);
        assert!((tables.temperature(60_000.0) - 100.0).abs() < 1e-6);
        assert!(SteelTables::new(Properties::Constant {
            conductivity: 0.0,
            specific_heat: 600.0
        })
        .is_err());
        Ok(())
    }
}
