//! Oxidation and the kerf (`notes/simulator-physics.md`, "Mild steel", "Oxy-propane torch"):
//! where the cutting oxygen reaches steel above the ignition temperature the iron burns
//! (Fe → FeO, exothermic), the front recedes down through the layers and the burnt cells are
//! removed; melt and slag that the jet no longer clears creep back into the kerf and either drain
//! or freeze there, re-sealing it.
//!
//! Model, per cell of the [`Plate`]:
//! - **Oxygen exposure** `φ`: `exp(−r²/2r_j²)` around the torch axis (the jet, radius `r_j`,
//!   spreading over the surface); behind it, along the kerf (`|y| ≤ r_j`), the stream deflected
//!   by the front still reaches it with `φ = exp(−(x_t − x)/L_drag)` — the drag of a real cut.
//!   The stream clears melt where `φ ≥ clear_level`.
//! - **Burning**: the topmost remaining cell of an exposed column burns when its temperature is
//!   at or above ignition, its burnt fraction rising at `u_ox·φ/dz` (`u_ox`: the oxygen-limited
//!   speed of the front). Each kilogram of cell burnt releases `f_ox·ΔH_ox`, of which the share
//!   `β` heats the steel (the rest leaves with the slag); that heat goes to the remaining steel
//!   below (weight `downward_weight`) and beside (weight 1 each) the burning cell. A cell burnt through is removed.
//! - **Melt creep**: steel at or above the melting temperature next to the kerf and outside the
//!   jet melts into the kerf (in the jet it keeps burning: liquid iron oxidises). Liquid spreads
//!   into a neighbouring open cell outside the jet every `creep_time`, up to `creep_reach` cells
//!   from its wall, when the opposite wall is molten too within that reach (the two melts meet); liquid that stays above the FeO freezing point
//!   for `drain_time` with the kerf open beneath drains away; liquid that cools below it freezes
//!   and **re-seals** the kerf there.
//!
//! The cut outcome ([`CutOutcome`]) is read after the plate has cooled: a station along the path
//! is cut when its centre-row column is open through every layer.

use super::{non_negative, positive, thermal::Plate, SimError};

/// Oxidation and kerf parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KerfParams {
    /// Ignition (kindling) temperature, °C (default 900: Praxair / AWS, US Army manuals).
    pub ignition: f64,
    /// Temperature at which kerf walls melt, °C (default 1500: mild steel 1450–1520, handbooks).
    pub melt: f64,
    /// Below this the melt and slag in the kerf freeze, °C (default 1377: FeO melting point).
    pub freeze: f64,
    /// `u_ox`, oxygen-limited speed of the burning front, m/s (default 0.25: the notes' supply
    /// limit, 2.5 m³/h O2 at η = 0.7 over the jet's cross-section, f_ox = 0.7). Finite, > 0.
    pub burn_speed: f64,
    /// `r_j`, jet radius, m (default 0.75 mm: the notes' 1.5 mm kerf). Finite, > 0.
    pub jet_radius: f64,
    /// `L_drag`, decay length of the oxygen reaching the front behind the jet, m (default
    /// 1 mm, *calibrated*: drag lines of chart-speed cuts trail the jet by ≈1–2 mm; longer drag
    /// lifts the modelled oxygen-supply limit of the 0.375 in plate above 3.2 cm/s).
    pub drag_length: f64,
    /// `ΔH_ox`, heat of oxidation, J/kg Fe (default 4.87e6: Fe → FeO, thermochemistry tables).
    pub heat_of_oxidation: f64,
    /// `f_ox`, fraction of the removed iron that burns (default 0.7, notes' energy check).
    pub oxidised_fraction: f64,
    /// `β`, share of the reaction heat that stays in the steel (default 0.77, *calibrated*: the
    /// notes' energy check has oxidation supplying most of the cutting heat; fitted so that the
    /// front sustains itself at chart speeds on every plate and at 3.2 cm/s on the 0.25 in plate,
    /// but not at 3.2 cm/s on the thicker two — the notes' oxygen-supply limits, 4.3 / 2.9 /
    /// 2.1 cm/s. The window is narrow: 0.75 loses the thin plate's fast cut part-way, 0.80 keeps
    /// the 0.375 in fast cut to the end).
    pub heat_share: f64,
    /// Weight of the cell below the burning one in sharing the reaction heat, against 1 for each
    /// neighbour beside it (default 3, *calibrated*: the jet drives the melt film, and its heat,
    /// down the front; with equal weights the front does not reach the bottom of a 0.5 in plate
    /// even at chart speeds).
    pub downward_weight: f64,
    /// Time for liquid to drain from the open kerf, s (default 0.5, *calibrated*).
    pub drain_time: f64,
    /// Time for melt to creep one cell along the kerf, s (default 0.1, *calibrated*).
    pub creep_time: f64,
    /// Oxygen exposure `φ` at and above which the stream blows melt out of the kerf (default
    /// 0.2, *calibrated*: melt is left only where the jet and its drag have passed).
    pub clear_level: f64,
    /// How many cells melt creeps from the molten wall it came from (default 2 = 1 mm,
    /// *calibrated*: the melt of one wall cell cannot fill a kerf many cells long).
    pub creep_reach: usize,
}

impl Default for KerfParams {
    fn default() -> Self {
        Self {
            ignition: 900.0,
            melt: 1500.0,
            freeze: 1377.0,
            burn_speed: 0.25,
            jet_radius: 0.75e-3,
            drag_length: 1.0e-3,
            heat_of_oxidation: 4.87e6,
            oxidised_fraction: 0.7,
            heat_share: 0.77,
            downward_weight: 3.0,
            drain_time: 0.5,
            creep_time: 0.1,
            creep_reach: 2,
            clear_level: 0.2,
        }
    }
}

impl KerfParams {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("ignition", self.ignition)?;
        positive("melt", self.melt)?;
        positive("freeze", self.freeze)?;
        positive("burn_speed", self.burn_speed)?;
        positive("jet_radius", self.jet_radius)?;
        positive("drag_length", self.drag_length)?;
        non_negative("heat_of_oxidation", self.heat_of_oxidation)?;
        for (field, v) in [
            ("oxidised_fraction", self.oxidised_fraction),
            ("heat_share", self.heat_share),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(SimError::InvalidParameter {
                    field,
                    value: v,
                    reason: "must be in [0, 1]",
                });
            }
        }
        non_negative("downward_weight", self.downward_weight)?;
        non_negative("drain_time", self.drain_time)?;
        non_negative("clear_level", self.clear_level)?;
        non_negative("creep_time", self.creep_time)?;
        Ok(())
    }
}

/// Where the cutting oxygen is: the torch axis on the plate and whether the bypass is open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    /// Torch axis x on the plate, m.
    pub x: f64,
    /// Torch axis y on the plate, m.
    pub y: f64,
    /// Whether the cutting oxygen flows.
    pub oxygen: bool,
}

const SOLID: u8 = 0;
const LIQUID: u8 = 1;
const SEALED: u8 = 2;

/// The kerf state of every cell of a plate.
#[derive(Debug, Clone)]
pub struct Kerf {
    params: KerfParams,
    state: Vec<u8>,
    burnt: Vec<f64>,
    since: Vec<f64>,
    creep_at: Vec<f64>,
    /// How many cells this liquid has crept from the molten wall it came from (0: the wall).
    generation: Vec<u8>,
    /// Reaction heat released into the steel so far, J.
    reaction_heat: f64,
    /// Steel burnt so far, kg.
    burnt_mass: f64,
}

/// One station along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Position along the plate, m.
    pub x: f64,
    /// Whether the kerf goes through the whole thickness on the path.
    pub through: bool,
    /// Width of the through kerf around the path, m (0 when not through).
    pub width: f64,
    /// Whether the kerf was re-sealed here by frozen melt.
    pub sealed: bool,
}

/// The cut as inspected after cooling (paper §7, Fig. 7: backlit plates).
#[derive(Debug, Clone, PartialEq)]
pub struct CutOutcome {
    /// One station per cell column between the path's start and end.
    pub stations: Vec<Station>,
}

impl CutOutcome {
    /// The paper's cut success ratio: the fraction of the path length that is cut through.
    pub fn success_ratio(&self) -> f64 {
        if self.stations.is_empty() {
            return 0.0;
        }
        self.stations.iter().filter(|s| s.through).count() as f64 / self.stations.len() as f64
    }

    /// Mean through-kerf width over the stations that are cut, m (0 if none).
    pub fn mean_width(&self) -> f64 {
        let cut: Vec<f64> = self
            .stations
            .iter()
            .filter(|s| s.through)
            .map(|s| s.width)
            .collect();
        if cut.is_empty() {
            0.0
        } else {
            cut.iter().sum::<f64>() / cut.len() as f64
        }
    }

    /// Fraction of the path re-sealed by frozen melt.
    pub fn sealed_ratio(&self) -> f64 {
        if self.stations.is_empty() {
            return 0.0;
        }
        self.stations.iter().filter(|s| s.sealed).count() as f64 / self.stations.len() as f64
    }
}

impl Kerf {
    /// An uncut plate's kerf state.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for parameters out of range.
    pub fn new(params: KerfParams, plate: &Plate) -> Result<Self, SimError> {
        params.validate()?;
        let (nx, ny, nz) = plate.dims();
        let n = nx * ny * nz;
        Ok(Self {
            params,
            state: vec![SOLID; n],
            burnt: vec![0.0; n],
            since: vec![0.0; n],
            creep_at: vec![f64::NEG_INFINITY; n],
            generation: vec![0; n],
            reaction_heat: 0.0,
            burnt_mass: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &KerfParams {
        &self.params
    }

    /// Reaction heat released into the steel so far, J.
    pub fn reaction_heat(&self) -> f64 {
        self.reaction_heat
    }

    /// Steel burnt so far, kg.
    pub fn burnt_mass(&self) -> f64 {
        self.burnt_mass
    }

    /// Whether cell `i` holds liquid melt in the kerf.
    pub fn is_liquid(&self, i: usize) -> bool {
        self.state.get(i) == Some(&LIQUID)
    }

    /// Whether any cell holds liquid melt.
    pub fn any_liquid(&self) -> bool {
        self.state.contains(&LIQUID)
    }

    /// Whether cell `i` is frozen melt re-sealing the kerf.
    pub fn is_sealed(&self, i: usize) -> bool {
        self.state.get(i) == Some(&SEALED)
    }

    /// Oxygen exposure `φ` of a column centred at `(x, y)` (module docs).
    pub fn exposure(&self, jet: &Jet, x: f64, y: f64) -> f64 {
        if !jet.oxygen {
            return 0.0;
        }
        let (dx, dy) = (x - jet.x, y - jet.y);
        let r = self.params.jet_radius;
        // The jet's oxygen spreads over the surface around the axis (Gaussian, σ = r_j) ...
        let spread = (-(dx * dx + dy * dy) / (2.0 * r * r)).exp();
        // ... and, deflected by the front, runs back along the kerf (drag).
        let drag = if dx < 0.0 && dy.abs() <= r {
            (dx / self.params.drag_length).exp()
        } else {
            0.0
        };
        spread.max(drag)
    }

    /// Whether the oxygen stream clears melt at `(x, y)`: exposure at or above `clear_level`.
    fn in_jet(&self, jet: &Jet, x: f64, y: f64) -> bool {
        self.exposure(jet, x, y) >= self.params.clear_level
    }

    /// Advances the oxidation and the kerf by `dt` s at time `t` (s), after a thermal step.
    ///
    /// ```
    /// use oxycut::sim::{kerf::{Jet, Kerf, KerfParams}, thermal::{Plate, PlateParams}};
    /// let mut plate = Plate::new(PlateParams { length: 0.01, width: 0.006, ..PlateParams::default() })?;
    /// let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
    /// kerf.step(&mut plate, 1e-3, 0.0, &Jet { x: 0.005, y: 0.0, oxygen: true })?; // cold: no burning
    /// assert_eq!(kerf.burnt_mass(), 0.0);
    /// # Ok::<(), oxycut::sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite `dt`.
    pub fn step(&mut self, plate: &mut Plate, dt: f64, t: f64, jet: &Jet) -> Result<(), SimError> {
        non_negative("dt", dt)?;
        self.burn(plate, dt, jet);
        self.melt_and_creep(plate, t, jet);
        Ok(())
    }

    fn burn(&mut self, plate: &mut Plate, dt: f64, jet: &Jet) {
        if !jet.oxygen {
            return;
        }
        let p = self.params;
        let (nx, ny, nz) = plate.dims();
        let h = plate.params().cell;
        let cell_mass = super::steel::DENSITY * h * h * plate.dz();
        let reach_back = 8.0 * p.drag_length;
        let lo = (((jet.x - reach_back) / h).floor().max(0.0)) as usize;
        let hi = ((((jet.x + p.jet_radius) / h).ceil().max(0.0)) as usize).min(nx);
        let rate = p.burn_speed * dt / plate.dz();
        let heat_per_burnt = p.heat_share * p.oxidised_fraction * p.heat_of_oxidation;
        for ix in lo..hi {
            for iy in 0..ny {
                let (x, y) = plate.cell_center(ix, iy);
                let phi = self.exposure(jet, x, y);
                if phi <= 1e-4 {
                    continue;
                }
                let Some((iz, i)) = (0..nz)
                    .filter_map(|iz| plate.index(ix, iy, iz).map(|i| (iz, i)))
                    .find(|&(_, i)| !plate.is_open(i))
                else {
                    continue;
                };
                match self.state.get(i).copied() {
                    // Melt, and frozen melt, that the jet reaches burns like the steel it came
                    // from (the jet re-cuts dross).
                    Some(LIQUID | SEALED) if self.in_jet(jet, x, y) => {
                        if let Some(s) = self.state.get_mut(i) {
                            *s = SOLID;
                        }
                    }
                    Some(SOLID) => {}
                    _ => continue,
                }
                if plate.temperature_at(i) < p.ignition {
                    continue;
                }
                let left = 1.0 - self.burnt.get(i).copied().unwrap_or(1.0);
                let db = (rate * phi).min(left);
                if db <= 0.0 {
                    continue;
                }
                if let Some(b) = self.burnt.get_mut(i) {
                    *b += db;
                }
                self.burnt_mass += db * cell_mass;
                let heat = heat_per_burnt * db; // J per kg of this cell
                self.reaction_heat += heat * cell_mass;
                // The reaction's melt film runs down and along the front: the heat goes to the
                // steel below and beside the burning cell, which itself is being removed; to the
                // cell alone when nothing else is left.
                let below = plate.index(ix, iy, iz + 1);
                let neighbours = [
                    (below, p.downward_weight),
                    (None, 0.0),
                    (
                        (ix + 1 < nx).then(|| plate.index(ix + 1, iy, iz)).flatten(),
                        1.0,
                    ),
                    (ix.checked_sub(1).and_then(|x| plate.index(x, iy, iz)), 1.0),
                    (
                        (iy + 1 < ny).then(|| plate.index(ix, iy + 1, iz)).flatten(),
                        1.0,
                    ),
                    (iy.checked_sub(1).and_then(|y| plate.index(ix, y, iz)), 1.0),
                ];
                let total: f64 = neighbours
                    .iter()
                    .filter_map(|&(j, w)| j.filter(|&j| !plate.is_open(j)).map(|_| w))
                    .sum();
                if total > 0.0 {
                    for (j, w) in neighbours {
                        if let Some(j) = j.filter(|&j| !plate.is_open(j)) {
                            plate.add_energy(j, heat * w / total);
                        }
                    }
                } else {
                    // The last sliver of a column: nothing is left to hold it or to take the
                    // heat, the jet blows it out with the slag.
                    self.open(plate, i);
                    continue;
                }
                if self.burnt.get(i).copied().unwrap_or(0.0) >= 1.0 - 1e-12 {
                    self.open(plate, i);
                }
            }
        }
    }

    fn open(&mut self, plate: &mut Plate, i: usize) {
        plate.set_open(i, true, None);
        if let Some(s) = self.state.get_mut(i) {
            *s = SOLID;
        }
        if let Some(b) = self.burnt.get_mut(i) {
            *b = 1.0;
        }
    }

    fn melt_and_creep(&mut self, plate: &mut Plate, t: f64, jet: &Jet) {
        let p = self.params;
        let (nx, ny, nz) = plate.dims();
        let hot = p.melt.min(p.freeze);
        for iz in 0..nz {
            for iy in 0..ny {
                for ix in 0..nx {
                    let Some(i) = plate.index(ix, iy, iz) else {
                        continue;
                    };
                    if plate.is_open(i) {
                        continue;
                    }
                    let temp = plate.temperature_at(i);
                    let mut state = self.state.get(i).copied().unwrap_or(SEALED);
                    if (state == SEALED && temp < p.melt) || (state == SOLID && temp < hot) {
                        continue;
                    }
                    if state == SEALED {
                        // Frozen melt heated past the melting point melts again.
                        self.set_liquid(i, t, 0);
                        state = LIQUID;
                    }
                    let (x, y) = plate.cell_center(ix, iy);
                    let side = [
                        (ix + 1 < nx).then(|| plate.index(ix + 1, iy, iz)).flatten(),
                        ix.checked_sub(1).and_then(|x| plate.index(x, iy, iz)),
                        (iy + 1 < ny).then(|| plate.index(ix, iy + 1, iz)).flatten(),
                        iy.checked_sub(1).and_then(|y| plate.index(ix, y, iz)),
                    ];
                    match state {
                        SOLID => {
                            // A wall at the melting point next to the kerf melts.
                            // (In the jet it keeps burning instead: liquid iron oxidises.)
                            if temp >= p.melt
                                && !self.in_jet(jet, x, y)
                                && side.iter().flatten().any(|&j| plate.is_open(j))
                            {
                                self.set_liquid(i, t, 0);
                            }
                        }
                        _ => {
                            // Liquid: freeze, blow out, drain or creep.
                            if temp < p.freeze {
                                if let Some(s) = self.state.get_mut(i) {
                                    *s = SEALED;
                                }
                                continue;
                            }
                            let above = iz.checked_sub(1).and_then(|z| plate.index(ix, iy, z));
                            let below = plate.index(ix, iy, iz + 1);
                            let held = side
                                .iter()
                                .chain([&above, &below])
                                .flatten()
                                .any(|&j| !plate.is_open(j));
                            if !held || self.in_jet(jet, x, y) {
                                // Blown out, or nothing left to hold it: it falls out.
                                self.open(plate, i);
                                continue;
                            }
                            let below_open = iz + 1 == nz
                                || plate
                                    .index(ix, iy, iz + 1)
                                    .is_some_and(|j| plate.is_open(j));
                            if below_open
                                && t - self.since.get(i).copied().unwrap_or(t) >= p.drain_time
                            {
                                self.open(plate, i);
                                continue;
                            }
                            let generation = self.generation.get(i).copied().unwrap_or(u8::MAX);
                            if usize::from(generation) < p.creep_reach
                                && t - self.creep_at.get(i).copied().unwrap_or(t) >= p.creep_time
                            {
                                for j in side.into_iter().flatten() {
                                    let (jx, jy) = (j % nx, (j / nx) % ny);
                                    let (cx, cy) = plate.cell_center(jx, jy);
                                    let bridges =
                                        self.opposite_wall_molten(plate, (ix, iy, iz), (jx, jy));
                                    if plate.is_open(j) && bridges && !self.in_jet(jet, cx, cy) {
                                        plate.set_open(j, false, Some(temp));
                                        self.set_liquid(j, t, generation.saturating_add(1));
                                    }
                                }
                                if let Some(c) = self.creep_at.get_mut(i) {
                                    *c = t;
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// Whether, looking from liquid cell `from` across the open cell `to`, the kerf's opposite
    /// wall lies within `creep_reach` further cells and is molten too: only then can the melt of
    /// the two walls meet and bridge the kerf.
    fn opposite_wall_molten(
        &self,
        plate: &Plate,
        from: (usize, usize, usize),
        to: (usize, usize),
    ) -> bool {
        let (fx, fy, iz) = from;
        let (sx, sy) = (to.0 as i64 - fx as i64, to.1 as i64 - fy as i64);
        for k in 1..=self.params.creep_reach as i64 {
            let (mx, my) = (to.0 as i64 + k * sx, to.1 as i64 + k * sy);
            if mx < 0 || my < 0 {
                return false;
            }
            let Some(m) = plate.index(mx as usize, my as usize, iz) else {
                return false;
            };
            if !plate.is_open(m) {
                return self.is_liquid(m) || plate.temperature_at(m) >= self.params.melt;
            }
        }
        false
    }

    fn set_liquid(&mut self, i: usize, t: f64, generation: u8) {
        if let Some(g) = self.generation.get_mut(i) {
            *g = generation;
        }
        if let Some(s) = self.state.get_mut(i) {
            *s = LIQUID;
        }
        if let Some(s) = self.since.get_mut(i) {
            *s = t;
        }
        if let Some(c) = self.creep_at.get_mut(i) {
            *c = t;
        }
    }

    /// Freezes whatever liquid is left (the plate has cooled).
    pub fn freeze_all(&mut self) {
        for s in &mut self.state {
            if *s == LIQUID {
                *s = SEALED;
            }
        }
    }

    /// The cut along the centre row between plate positions `x_start` and `x_end` (m).
    pub fn outcome(&self, plate: &Plate, x_start: f64, x_end: f64) -> CutOutcome {
        let (nx, ny, nz) = plate.dims();
        let h = plate.params().cell;
        let row = plate.center_row();
        let through = |ix: usize, iy: usize| {
            (0..nz)
                .filter_map(|iz| plate.index(ix, iy, iz))
                .all(|i| plate.is_open(i))
        };
        let sealed = |ix: usize, iy: usize| {
            (0..nz)
                .filter_map(|iz| plate.index(ix, iy, iz))
                .any(|i| self.is_sealed(i))
        };
        let stations = (0..nx)
            .filter_map(|ix| {
                let (x, _) = plate.cell_center(ix, row);
                (x >= x_start && x <= x_end).then(|| {
                    let cut = through(ix, row);
                    let width = if cut {
                        let up = (row + 1..ny).take_while(|&iy| through(ix, iy)).count();
                        let down = (0..row).rev().take_while(|&iy| through(ix, iy)).count();
                        (1 + up + down) as f64 * h
                    } else {
                        0.0
                    };
                    Station {
                        x,
                        through: cut,
                        width,
                        sealed: sealed(ix, row),
                    }
                })
            })
            .collect();
        CutOutcome { stations }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::thermal::PlateParams;

    fn plate() -> Result<Plate, SimError> {
        Plate::new(PlateParams {
            length: 0.01,
            width: 0.006,
            layers: 2,
            ..PlateParams::default()
        })
    }

    #[test]
    fn hot_steel_in_the_jet_burns_through_and_heats() -> Result<(), SimError> {
        let mut plate = plate()?;
        let n = plate.dims();
        for i in 0..n.0 * n.1 * n.2 {
            plate.set_open(i, false, Some(1000.0));
        }
        let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
        let jet = Jet {
            x: 0.005,
            y: 0.0,
            oxygen: true,
        };
        for k in 0..200 {
            kerf.step(&mut plate, 1e-3, f64::from(k) * 1e-3, &jet)?;
        }
        let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
        let out = kerf.outcome(&plate, 0.0045, 0.0055);
        assert_eq!(out.success_ratio(), 1.0, "{out:?}");
        assert!(kerf.reaction_heat() > 0.0);
        assert!(plate.temperature(ix + 2, iy, 0).unwrap_or(0.0) > 1000.0);
        Ok(())
    }

    #[test]
    fn cold_steel_or_no_oxygen_does_not_burn() -> Result<(), SimError> {
        let mut plate = plate()?;
        let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
        let jet = Jet {
            x: 0.005,
            y: 0.0,
            oxygen: true,
        };
        kerf.step(&mut plate, 0.1, 0.0, &jet)?;
        assert_eq!(kerf.burnt_mass(), 0.0);
        Ok(())
    }

    #[test]
    fn liquid_freezes_into_a_seal_when_the_walls_are_cold() -> Result<(), SimError> {
        let mut plate = plate()?;
        let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
        let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
        let top = plate.index(ix, iy, 0).unwrap_or(0);
        let below = plate.index(ix, iy, 1).unwrap_or(0);
        plate.set_open(below, true, None);
        plate.set_open(top, false, Some(1450.0));
        kerf.set_liquid(top, 0.0, 0);
        let jet = Jet {
            x: 0.0,
            y: 0.0,
            oxygen: false,
        };
        for k in 0..100 {
            plate.step(0.9 * plate.stable_dt(), None)?;
            kerf.step(&mut plate, 1e-3, f64::from(k) * 1e-3, &jet)?;
        }
        assert!(kerf.is_sealed(top));
        Ok(())
    }
}
