//! Transient 2.5-D thermal model of the plate (`notes/simulator-physics.md`, "Transient
//! alternative"): explicit finite volumes of `ρ ∂e/∂t = ∇·(k∇T) + Q̇` on a grid of
//! `nx × ny` square cells (`dx = dy`) and `nz` layers through the thickness, with the specific
//! enthalpy `e` as the state (so the EN 1993-1-2 specific-heat peak and the latent heat are
//! exact), face fluxes from the Kirchhoff potential `Φ(T) = ∫k dT` (`k(T)` averaged over the
//! face's temperature range; fluxes are antisymmetric: conduction conserves enthalpy to
//! rounding), the preheat flame as a Gaussian flux on the topmost remaining cell of each column
//! (its projected flux: the plate's top, or the floor of a notch) and convection + radiation
//! from every exposed face — top and bottom, kerf walls, notch floors — each weighted by its
//! view of the room through the slot's mouth (issue 14).
//!
//! What ignition and the camera read as a column's surface temperature is
//! [`PlateParams::surface`]: the top cell's own by default, or its face temperature from the
//! surface flux across the half cell ([`SurfaceModel::HalfCell`]).
//!
//! Cells removed by the cut are *open*: they take no part in conduction, receive no flame heat
//! (it passes through the kerf) and lose nothing. Plate edges are insulated. The layer count is
//! 4 by default (the calibrated grid) or follows a physical layer thickness
//! ([`PlateParams::layer_count`]).
//!
//! Coordinates: `x` along the plate (the cut runs along +x), `y` across it with `y = 0` on the
//! centre row, `z` down from the top surface (layer 0).

use crate::{
    non_negative, positive,
    steel::{Properties, SteelTables, DENSITY, T_MAX},
    unit_interval, SimError,
};

/// Stefan–Boltzmann constant, W/m²·K⁴ (CODATA).
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;

/// The plate and its surroundings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateParams {
    /// `d`, thickness, m (default 0.25 in = 6.35 mm; the paper's plates are 0.250, 0.375,
    /// 0.500 in). Finite and > 0.
    pub thickness: f64,
    /// Plate length along x, m (default 0.1). Finite and > 0.
    pub length: f64,
    /// Plate width across y, m (default 0.03). Finite and > 0.
    pub width: f64,
    /// `dx = dy`, cell size, m (default 0.5 mm: a third of the ≈1.5 mm kerf). Finite and > 0.
    pub cell: f64,
    /// `nz`, layers through the thickness (default 4, the grid the kerf constants were
    /// calibrated on); 0 derives it from [`layer_thickness`](Self::layer_thickness), so that
    /// every plate is layered alike.
    pub layers: usize,
    /// Target layer thickness when `layers` is 0, m (default 1/16 in = 1.5875 mm: four layers
    /// on the 0.25 in plate, six on 0.375 in, eight on 0.5 in; `nz = max(2, round(d/dz))`).
    /// Finite and > 0.
    pub layer_thickness: f64,
    /// Initial plate temperature, °C (default 20).
    pub initial_temperature: f64,
    /// Ambient temperature for losses, °C (default 20).
    pub ambient: f64,
    /// Convection coefficient on both faces, W/m²·K (default 10: natural convection, assumed).
    pub convection: f64,
    /// Surface emissivity (default 0.8: oxidised steel 0.74–0.89, FLIR/Raytek tables), in [0, 1].
    pub emissivity: f64,
    /// Conductivity and specific heat (default EN 1993-1-2).
    pub properties: Properties,
    /// What "the surface temperature" that ignition, melting of the top edge and the camera
    /// read means (default [`SurfaceModel::CellCentre`], the grid the kerf constants were
    /// calibrated on).
    pub surface: SurfaceModel,
}

/// How the temperature of a column's exposed top face is taken from the grid (issue 14,
/// item 1: the top cell's centre lies `dz/2` below the face, so its temperature depends on
/// `dz` wherever the face carries a flux).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurfaceModel {
    /// The topmost remaining cell's own (mean) temperature.
    #[default]
    CellCentre,
    /// The face temperature of the finite-volume boundary half-cell: the net flux through the
    /// face `q″` (the preheat flame's in, convection and radiation out) crosses the half cell
    /// between the cell centre and the face, `T_s = T_P + q″·(dz/2)/k(T_P)` (Patankar,
    /// *Numerical Heat Transfer and Fluid Flow*, 1980, §4.2-5, boundary node with a given
    /// flux; Versteeg & Malalasekera, *An Introduction to CFD*, 2007, §4.3). It converges with
    /// the layer count where the cell-centre value does not (`thermal::tests`).
    HalfCell,
}

impl Default for PlateParams {
    fn default() -> Self {
        Self {
            thickness: 0.25 * 0.0254,
            length: 0.1,
            width: 0.03,
            cell: 0.5e-3,
            layers: 4,
            layer_thickness: 0.0254 / 16.0,
            initial_temperature: 20.0,
            ambient: 20.0,
            convection: 10.0,
            emissivity: 0.8,
            properties: Properties::En1993,
            surface: SurfaceModel::CellCentre,
        }
    }
}

impl PlateParams {
    /// `nz`: `layers`, or `max(2, round(d/layer_thickness))` when `layers` is 0.
    pub fn layer_count(&self) -> usize {
        if self.layers > 0 {
            return self.layers;
        }
        let n = (self.thickness / self.layer_thickness).round();
        if n.is_finite() && n >= 2.0 {
            (n as usize).min(10_000)
        } else {
            2
        }
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("thickness", self.thickness)?;
        positive("length", self.length)?;
        positive("width", self.width)?;
        positive("cell", self.cell)?;
        positive("layer_thickness", self.layer_thickness)?;
        if self.layers > 10_000 {
            return Err(SimError::InvalidParameter {
                field: "layers",
                value: self.layers as f64,
                reason: "must be <= 10000",
            });
        }
        for (field, v) in [
            ("initial_temperature", self.initial_temperature),
            ("ambient", self.ambient),
        ] {
            if !(v.is_finite() && (0.0..T_MAX).contains(&v)) {
                return Err(SimError::InvalidParameter {
                    field,
                    value: v,
                    reason: "must be in [0, 3000) °C",
                });
            }
        }
        non_negative("convection", self.convection)?;
        unit_interval("emissivity", self.emissivity)?;
        if self.thickness / self.layer_thickness > 10_000.0 {
            return Err(SimError::InvalidParameter {
                field: "layer_thickness",
                value: self.layer_thickness,
                reason: "more than 10000 layers",
            });
        }
        let cells =
            (self.length / self.cell) * (self.width / self.cell) * self.layer_count() as f64;
        if cells > 5.0e7 {
            return Err(SimError::InvalidParameter {
                field: "cell",
                value: self.cell,
                reason: "grid larger than 5e7 cells",
            });
        }
        Ok(())
    }
}

/// The preheat flame: a Gaussian surface flux `q(r) = P/(2πσ²)·exp(−r²/2σ²)`
/// (`notes/simulator-physics.md`, "Transient alternative").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flame {
    /// Centre along x, m.
    pub x: f64,
    /// Centre across y, m.
    pub y: f64,
    /// `ηP`, net power into the plate, W.
    pub power: f64,
    /// `σ`, m.
    pub sigma: f64,
}

/// The plate's temperature field and which cells the cut has removed.
#[derive(Debug, Clone)]
pub struct Plate {
    params: PlateParams,
    tables: SteelTables,
    nx: usize,
    ny: usize,
    nz: usize,
    dz: f64,
    e: Vec<f64>,
    temp: Vec<f64>,
    /// Kirchhoff potential `Φ(T)` per cell, W/m.
    phi: Vec<f64>,
    open: Vec<bool>,
    /// Scratch of [`step`](Self::step): the new potentials (the old ones are read until the
    /// step ends), one row's rate of change, one row's x-face fluxes shifted by one.
    phi_next: Vec<f64>,
    acc: Vec<f64>,
    pad: Vec<f64>,
    /// Per column: the layer the preheat flame heats this step (`u32::MAX`: none) and its
    /// power per kilogram, W/kg, set over the columns `flame_cols.0..flame_cols.1`.
    flame_top: Vec<u32>,
    flame_q: Vec<f64>,
    /// The same flame as a flux density into that cell's top face, W/m².
    flame_flux: Vec<f64>,
    flame_cols: (usize, usize),
    /// Per row (`iz·ny + iy`): how many of its cells are open.
    row_open: Vec<u32>,
    /// Per row and block of [`HOT_BLOCK`] columns (`row·blocks + ix/HOT_BLOCK`): at least the
    /// highest temperature of its closed cells, °C (+∞ for a NaN), so that a scan for hot
    /// cells ([`hottest_in_block`](Self::hottest_in_block)) skips the cold plate.
    hot: Vec<f64>,
    /// Scratch: one row's potentials with each end repeated (no flux through a plate edge).
    row_ext: Vec<f64>,
    /// The flame's Gaussian factor per row (for `flame_gy_for`).
    flame_gy: Vec<f64>,
    /// The flame's `(y, σ)` bits that `flame_gy` was computed for: the torch moves along x, so
    /// the row factors rarely change between sub-steps.
    flame_gy_for: Option<(u64, u64)>,
    /// Per cell: exposed face area per kilogram for convection, m²/kg.
    area_conv: Vec<f64>,
    /// Per cell: exposed face area × view factor to the surroundings per kilogram, m²/kg.
    area_rad: Vec<f64>,
    /// Slabs (`ix`) whose exposed faces must be recomputed (a cell opened or closed nearby).
    dirty: Vec<bool>,
    any_dirty: bool,
    /// Scratch of [`super_step`](Self::super_step).
    stages: Stages,
    /// Scratch: a neighbour row with the window's cells masked out.
    ybuf: Vec<f64>,
    time: f64,
}

/// Scratch of [`Plate::super_step`]: the stage before the last one `Y_{j−2}`, and for RKL2 the
/// state the super-step started from `Y_0` and its rate `M(Y_0)`.
#[derive(Debug, Clone, Default)]
struct Stages {
    before: Vec<f64>,
    start: Vec<f64>,
    start_rate: Vec<f64>,
    /// Per cell: what the window took from it through their common faces over its
    /// sub-steps, J/kg ([`Region::Inside`]; 0 away from the window).
    lost: Vec<f64>,
    /// Per cell: the rate of [`Update::Rate`], J/(kg·s).
    rate: Vec<f64>,
    /// The window's neighbour cells ([`Plate::advance_windowed`]).
    ghosts: Vec<Ghost>,
}

/// A cell beside the window while the window is sub-stepped.
#[derive(Debug, Clone, Copy)]
struct Ghost {
    /// Flat index.
    i: usize,
    /// Enthalpy at the start, J/kg.
    e0: f64,
    /// What the kerf added to it since, J/kg.
    added: f64,
    /// Its rate at the start through every face but those to the window (and its losses and
    /// flame), J/(kg·s): the whole rate until the first sub-step has measured the window's part.
    rate: f64,
    /// The enthalpy it was given before the current sub-step's sweep, J/kg.
    set: f64,
}

/// The time integration of the super-step ([`Plate::super_step`]): Runge–Kutta–Legendre
/// stabilised explicit methods (Meyer, Balsara & Aslam, *J. Comput. Phys.* 257, 2014), whose
/// `s` stages reach `s²` explicit steps' worth of time instead of `s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SuperStep {
    /// First order (RKL1, their eq. 12–14): stable for `τ ≤ Δt_FE·(s² + s)/2`.
    Rkl1,
    /// Second order (RKL2, their eq. 16–18): stable for `τ ≤ Δt_FE·(s² + s − 2)/4`, every
    /// mode damped.
    Rkl2,
}

impl SuperStep {
    /// How many forward-Euler steps' worth of time `s` stages reach.
    fn reach(self, s: usize) -> f64 {
        let s = s as f64;
        match self {
            Self::Rkl1 => 0.5 * (s * s + s),
            Self::Rkl2 => 0.25 * (s * s + s - 2.0),
        }
    }

    /// The `s` stages of one super-step of `tau` s ([`Update::Stage`]): RKL1's
    /// `μ_j = (2j − 1)/j`, `ν_j = −(j − 1)/j`, `μ̃_j = μ_j·w₁` with `w₁ = 1/reach(s)`; RKL2's
    /// with their `b_j` and the `κ`, `γ̃` terms of `Y_0`.
    fn stages(self, s: usize, tau: f64) -> Vec<Stage> {
        let w1 = 1.0 / self.reach(s);
        match self {
            Self::Rkl1 => (1..=s)
                .map(|j| {
                    let jf = j as f64;
                    let (mu, nu) = ((2.0 * jf - 1.0) / jf, -(jf - 1.0) / jf);
                    let first = j == 1;
                    Stage {
                        first,
                        mu,
                        nu,
                        kappa: 0.0,
                        mu_t: if first { w1 * tau } else { mu * w1 * tau },
                        gamma_t: 0.0,
                    }
                })
                .collect(),
            Self::Rkl2 => {
                let b = |j: usize| {
                    let jf = j as f64;
                    if j < 2 {
                        1.0 / 3.0
                    } else {
                        (jf * jf + jf - 2.0) / (2.0 * jf * (jf + 1.0))
                    }
                };
                let first = Stage {
                    first: true,
                    mu: 0.0,
                    nu: 0.0,
                    kappa: 0.0,
                    mu_t: b(1) * w1 * tau,
                    gamma_t: 0.0,
                };
                std::iter::once(first)
                    .chain((2..=s).map(|j| {
                        let jf = j as f64;
                        let mu = (2.0 * jf - 1.0) / jf * b(j) / b(j - 1);
                        let nu = -(jf - 1.0) / jf * b(j) / b(j - 2);
                        let mu_t = mu * w1 * tau;
                        Stage {
                            first: false,
                            mu,
                            nu,
                            kappa: 1.0 - mu - nu,
                            mu_t,
                            gamma_t: -(1.0 - b(j - 1)) * mu_t,
                        }
                    }))
                    .collect()
            }
        }
    }

    /// The fewest stages that reach `ratio` forward-Euler steps (at least 2 for RKL2, whose
    /// coefficients need it), at most [`MAX_STAGES`].
    fn stages_for(self, ratio: f64) -> usize {
        let low = match self {
            Self::Rkl1 => 1,
            Self::Rkl2 => 2,
        };
        (low..MAX_STAGES)
            .find(|&s| self.reach(s) >= ratio)
            .unwrap_or(MAX_STAGES)
    }
}

/// Per stage of `stages`, how many seconds of its rate `M(Y_{j−1})` the super-step's result
/// holds: `Y_s − Y_0 = Σ_j w_j·M(Y_{j−1})`, from the stages' recursion on `Y_j − Y_0` (the
/// weights sum to the super-step's duration).
fn stage_weights(stages: &[Stage]) -> Vec<f64> {
    let n = stages.len();
    // Each `Y_j − Y_0` as its coefficients on the stages' rates.
    let (mut before, mut last) = (vec![0.0; n], vec![0.0; n]);
    for (j, st) in stages.iter().enumerate() {
        let mut next: Vec<f64> = if st.first {
            vec![0.0; n]
        } else {
            last.iter()
                .zip(&before)
                .map(|(&l, &b)| st.mu * l + st.nu * b)
                .collect()
        };
        if let Some(w) = next.get_mut(j) {
            *w += st.mu_t;
        }
        if let Some(w) = next.first_mut().filter(|_| !st.first) {
            *w += st.gamma_t;
        }
        before = std::mem::replace(&mut last, next);
    }
    last
}

/// The most stages of one super-step (a longer duration takes several): `reach(40)` is
/// ≈400–800 explicit steps, and round-off grows with the stage count.
const MAX_STAGES: usize = 40;

/// The longest coupling of the windowed step, in explicit limits ([`Plate::stable_dt`]): one
/// frame of 1/30 s on the default grid is ≈10 (one coupling), 0.1 s frames ≈30 (one); 0.25 mm
/// cells at 30 fps (≈37) and 0.25 s frames on the default grid (≈70) take two and three, and
/// each stays within 20 K of the explicit scheme (`the_windowed_step_is_stable_on_long_frames`);
/// in one coupling of ≈70 or ≈145 limits the cells beside the window overshoot.
const MAX_COUPLING: f64 = 32.0;

/// How [`Plate::sweep`] turns a row's rate `M` into its new enthalpy.
#[derive(Debug, Clone, Copy)]
enum Update {
    /// Forward Euler, `e += M·dt`.
    Euler(f64),
    /// A stage `Y_j = μ·Y_{j−1} + ν·Y_{j−2} + κ·Y_0 + μ̃τ·M(Y_{j−1}) + γ̃τ·M(Y_0)` of the
    /// super-step (the first one `Y_1 = Y_0 + μ̃τ·M(Y_0)`).
    Stage(Stage),
    /// No update: the rate `M` into `Stages::rate` (the window's neighbours' prediction).
    Rate,
}

/// The coefficients of one stage ([`Update::Stage`]).
#[derive(Debug, Clone, Copy)]
struct Stage {
    first: bool,
    mu: f64,
    nu: f64,
    kappa: f64,
    mu_t: f64,
    gamma_t: f64,
}

/// Which cells a sweep ([`Plate::sweep`]) updates.
#[derive(Debug, Clone, Copy)]
enum Region {
    /// The whole plate.
    All,
    /// The kerf's window, columns `a..b` of rows `ya..yb` through the thickness: the cells
    /// beside it are read as they stand (they are not stepped meanwhile), and what the window
    /// gains through each face to one of them, times `dt`, is added to that cell's
    /// `Stages::lost`.
    Inside {
        a: usize,
        b: usize,
        ya: usize,
        yb: usize,
        dt: f64,
    },
    /// Every cell but the window's: no face to the window; the cells beside it lose, at the
    /// constant rate `lost·inv_tau`, what the window took from them.
    Outside {
        a: usize,
        b: usize,
        ya: usize,
        yb: usize,
        inv_tau: f64,
    },
}

impl Region {
    /// The column spans of row `iy` this region updates.
    fn spans(self, iy: usize, nx: usize) -> [Option<Span>; 2] {
        match self {
            Self::All => [Some(Span::new(0, nx, End::Wall, End::Wall)), None],
            Self::Inside { a, b, ya, yb, .. } if (ya..yb).contains(&iy) && a < b => [
                Some(Span::new(
                    a,
                    b.min(nx),
                    if a > 0 { End::Ghost } else { End::Wall },
                    if b < nx { End::Ghost } else { End::Wall },
                )),
                None,
            ],
            Self::Inside { .. } => [None, None],
            Self::Outside { a, b, ya, yb, .. } if (ya..yb).contains(&iy) => [
                (a > 0).then(|| Span::new(0, a.min(nx), End::Wall, End::Source)),
                (b < nx).then(|| Span::new(b, nx, End::Source, End::Wall)),
            ],
            Self::Outside { .. } => [Some(Span::new(0, nx, End::Wall, End::Wall)), None],
        }
    }
}

/// What lies beyond one end of a [`Span`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    /// Nothing (a plate edge): no flux.
    Wall,
    /// A cell that is read, not updated (a window's neighbour).
    Ghost,
    /// The window: no face, the summed window flux as a source instead.
    Source,
}

/// Columns `lo..hi` of every row, and what lies beyond each end.
#[derive(Debug, Clone, Copy)]
struct Span {
    lo: usize,
    hi: usize,
    left: End,
    right: End,
}

impl Span {
    fn new(lo: usize, hi: usize, left: End, right: End) -> Self {
        Self {
            lo,
            hi,
            left,
            right,
        }
    }
}

impl Update {
    /// Updates the row `row` of `e` from its rates `acc` (open cells keep their enthalpy),
    /// then `(T, Φ) = state(e)` into `temp` and `phi_next` (an unchanged `e` gets the `(T, Φ)`
    /// it has: `(T, Φ) = state(e)` holds for every cell at all times).
    #[inline]
    fn apply(
        &self,
        tables: &SteelTables,
        acc: &[f64],
        open: &[bool],
        row: std::ops::Range<usize>,
        (e, temp, phi_next): (&mut [f64], &mut [f64], &mut [f64]),
        stages: &mut Stages,
    ) {
        if let Self::Rate = self {
            if let Some(rate) = stages.rate.get_mut(row) {
                for (x, &r) in rate.iter_mut().zip(acc) {
                    *x = r;
                }
            }
            return;
        }
        let (Some(e), Some(temp), Some(phi_next)) = (
            e.get_mut(row.clone()),
            temp.get_mut(row.clone()),
            phi_next.get_mut(row.clone()),
        ) else {
            return;
        };
        match *self {
            Self::Rate => return,
            Self::Euler(dt) => {
                for ((e, &r), &o) in e.iter_mut().zip(acc).zip(open) {
                    if !o {
                        *e += r * dt;
                    }
                }
            }
            Self::Stage(c) => {
                let Some(before) = stages.before.get_mut(row.clone()) else {
                    return;
                };
                if c.first {
                    // RKL2 keeps `Y_0` and `M(Y_0)` for every later stage.
                    if let (Some(y0), Some(m0)) = (
                        stages.start.get_mut(row.clone()),
                        stages.start_rate.get_mut(row.clone()),
                    ) {
                        for (((y0, m0), &y), &r) in y0.iter_mut().zip(m0).zip(e.iter()).zip(acc) {
                            *y0 = y;
                            *m0 = r;
                        }
                    }
                    for (((y, b), &r), &o) in e.iter_mut().zip(before).zip(acc).zip(open) {
                        *b = *y;
                        if !o {
                            *y += c.mu_t * r;
                        }
                    }
                } else if let (Some(y0), Some(m0)) = (
                    stages.start.get(row.clone()),
                    stages.start_rate.get(row.clone()),
                ) {
                    for (((((y, b), &r), &o), &y0), &m0) in
                        e.iter_mut().zip(before).zip(acc).zip(open).zip(y0).zip(m0)
                    {
                        let last = *y;
                        if !o {
                            *y = c.mu * last
                                + c.nu * *b
                                + c.kappa * y0
                                + c.mu_t * r
                                + c.gamma_t * m0;
                        }
                        *b = last;
                    }
                } else {
                    for (((y, b), &r), &o) in e.iter_mut().zip(before).zip(acc).zip(open) {
                        let last = *y;
                        if !o {
                            *y = c.mu * last + c.nu * *b + c.mu_t * r;
                        }
                        *b = last;
                    }
                }
            }
        }
        tables.states_into(e, temp, phi_next);
    }
}

impl Plate {
    /// A plate at its initial temperature.
    ///
    /// ```
    /// use oxycut_sim::thermal::{Plate, PlateParams};
    /// let plate = Plate::new(PlateParams { length: 0.02, width: 0.01, ..PlateParams::default() })?;
    /// assert_eq!(plate.dims(), (40, 21, 4)); // ny is odd so that a row lies on y = 0
    /// # Ok::<(), oxycut_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for parameters out of range.
    pub fn new(params: PlateParams) -> Result<Self, SimError> {
        params.validate()?;
        let tables = SteelTables::new(params.properties)?;
        let nx = ((params.length / params.cell).round() as usize).max(1);
        let ny = ((params.width / params.cell).round() as usize).max(1) | 1;
        let nz = params.layer_count();
        let n = nx * ny * nz;
        let e0 = tables.enthalpy(params.initial_temperature);
        let t0 = tables.temperature(e0);
        let (_, phi0) = tables.state(e0);
        Ok(Self {
            dz: params.thickness / nz as f64,
            params,
            tables,
            nx,
            ny,
            nz,
            e: vec![e0; n],
            temp: vec![t0; n],
            phi: vec![phi0; n],
            open: vec![false; n],
            phi_next: vec![phi0; n],
            acc: vec![0.0; nx],
            pad: vec![0.0; nx + 1],
            flame_top: vec![u32::MAX; nx * ny],
            flame_q: vec![0.0; nx * ny],
            flame_flux: vec![0.0; nx * ny],
            flame_cols: (0, 0),
            row_open: vec![0; ny * nz],
            hot: vec![t0; ny * nz * nx.div_ceil(HOT_BLOCK)],
            row_ext: vec![0.0; nx + 2],
            flame_gy: Vec::new(),
            flame_gy_for: None,
            area_conv: vec![0.0; n],
            area_rad: vec![0.0; n],
            dirty: vec![true; nx],
            any_dirty: true,
            stages: Stages::default(),
            ybuf: Vec::new(),
            time: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PlateParams {
        &self.params
    }

    /// `(nx, ny, nz)`.
    pub fn dims(&self) -> (usize, usize, usize) {
        (self.nx, self.ny, self.nz)
    }

    /// Layer thickness `dz = d/nz`, m.
    pub fn dz(&self) -> f64 {
        self.dz
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The enthalpy tables.
    pub fn tables(&self) -> &SteelTables {
        &self.tables
    }

    /// Flat index of cell `(ix, iy, iz)`, if inside the grid.
    pub fn index(&self, ix: usize, iy: usize, iz: usize) -> Option<usize> {
        (ix < self.nx && iy < self.ny && iz < self.nz).then(|| (iz * self.ny + iy) * self.nx + ix)
    }

    /// Centre of column `(ix, iy)`, m (x from the plate's left edge, y from the centre row).
    pub fn cell_center(&self, ix: usize, iy: usize) -> (f64, f64) {
        let h = self.params.cell;
        (
            (ix as f64 + 0.5) * h,
            (iy as f64 - (self.ny / 2) as f64) * h,
        )
    }

    /// The column containing plate point `(x, y)` (m), if on the plate.
    pub fn column_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let h = self.params.cell;
        let fx = (x / h).floor();
        let fy = (y / h + 0.5).floor() + (self.ny / 2) as f64;
        if fx < 0.0 || fy < 0.0 || fx >= self.nx as f64 || fy >= self.ny as f64 {
            return None;
        }
        Some((fx as usize, fy as usize))
    }

    /// The centre row index (`y = 0`).
    pub fn center_row(&self) -> usize {
        self.ny / 2
    }

    /// Temperature of a cell, °C (`None` outside the grid).
    pub fn temperature(&self, ix: usize, iy: usize, iz: usize) -> Option<f64> {
        self.index(ix, iy, iz)
            .and_then(|i| self.temp.get(i).copied())
    }

    /// Temperature of cell `i`, °C.
    pub fn temperature_at(&self, i: usize) -> f64 {
        self.temp.get(i).copied().unwrap_or(self.params.ambient)
    }

    /// All cell temperatures, °C, indexed by [`index`](Self::index).
    pub fn temperatures(&self) -> &[f64] {
        &self.temp
    }

    /// Temperature of the exposed top face of a column (its topmost remaining cell's face
    /// that looks up), °C, per [`PlateParams::surface`]; `None` if the column is cut through
    /// or outside the grid.
    pub fn surface_temperature(&self, ix: usize, iy: usize) -> Option<f64> {
        (0..self.nz)
            .filter_map(|iz| self.index(ix, iy, iz))
            .find(|&i| !self.is_open(i))
            .map(|i| self.face_temperature(i))
    }

    /// The temperature cell `i` shows to what acts on its top: its exposed face's temperature
    /// ([`PlateParams::surface`]) when it is the topmost remaining cell of its column, else
    /// its own, °C.
    pub fn face_temperature(&self, i: usize) -> f64 {
        let t = self.temperature_at(i);
        if self.params.surface == SurfaceModel::CellCentre {
            return t;
        }
        let plane = self.nx * self.ny;
        let (col, iz) = (i % plane.max(1), i / plane.max(1));
        let covered = (0..iz).any(|z| !self.is_open(z * plane + col));
        if covered {
            return t;
        }
        let p = &self.params;
        let flame = match (self.flame_top.get(col), self.flame_flux.get(col)) {
            (Some(&top), Some(&q)) if top == iz as u32 => q,
            _ => 0.0,
        };
        // The face's own losses (its view of the room taken as the plate top's).
        let (tk, ta) = (t + 273.15, p.ambient + 273.15);
        let loss = p.convection * (t - p.ambient)
            + p.emissivity * STEFAN_BOLTZMANN * (tk * tk * tk * tk - ta * ta * ta * ta);
        let k = self.tables.conductivity(t).max(f64::MIN_POSITIVE);
        t + (flame - loss) * 0.5 * self.dz / k
    }

    /// [`surface_temperature`](Self::surface_temperature) of every column, row-major
    /// `ny × nx`, into `out` (NaN where the column is cut through).
    pub fn surface_temperatures_into(&self, out: &mut Vec<f64>) {
        let plane = self.nx * self.ny;
        out.clear();
        out.resize(plane, f64::NAN);
        for (iz, (layer_t, layer_o)) in self
            .temp
            .chunks_exact(plane.max(1))
            .zip(self.open.chunks_exact(plane.max(1)))
            .enumerate()
        {
            for (col, ((x, &t), &o)) in out.iter_mut().zip(layer_t).zip(layer_o).enumerate() {
                if x.is_nan() && !o {
                    *x = if self.params.surface == SurfaceModel::CellCentre {
                        t
                    } else {
                        self.face_temperature(iz * plane + col)
                    };
                }
            }
        }
    }

    /// Mean temperature of the remaining cells of a column, °C (`None` if cut through).
    pub fn column_mean_temperature(&self, ix: usize, iy: usize) -> Option<f64> {
        let mut sum = 0.0;
        let mut n = 0usize;
        for i in (0..self.nz).filter_map(|iz| self.index(ix, iy, iz)) {
            if !self.is_open(i) {
                sum += self.temperature_at(i);
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f64)
    }

    /// Whether any cell has been removed.
    pub fn any_open(&self) -> bool {
        self.row_open.iter().any(|&n| n > 0)
    }

    /// Which cells have been removed, indexed by [`index`](Self::index).
    pub fn open_cells(&self) -> &[bool] {
        &self.open
    }

    /// Whether cell `i` has been removed.
    pub fn is_open(&self, i: usize) -> bool {
        self.open.get(i).copied().unwrap_or(true)
    }

    /// At least the highest temperature of the closed cells in columns
    /// `block·HOT_BLOCK..(block + 1)·HOT_BLOCK` of row `(iy, iz)`, °C (+∞ for a NaN among them,
    /// −∞ for none; +∞ off the grid): a scan for cells at or above some temperature can skip
    /// a block below it.
    pub fn hottest_in_block(&self, iy: usize, iz: usize, block: usize) -> f64 {
        let blocks = self.nx.div_ceil(HOT_BLOCK);
        if iy >= self.ny || iz >= self.nz || block >= blocks {
            return f64::INFINITY;
        }
        self.hot
            .get((iz * self.ny + iy) * blocks + block)
            .copied()
            .unwrap_or(f64::INFINITY)
    }

    /// Raises cell `i`'s block bound ([`hottest_in_block`](Self::hottest_in_block)) to its
    /// temperature, if closed.
    fn bump_hot(&mut self, i: usize) {
        let blocks = self.nx.div_ceil(HOT_BLOCK);
        let (row, ix) = (i / self.nx.max(1), i % self.nx.max(1));
        if self.open.get(i).copied().unwrap_or(true) {
            return;
        }
        let t = hot_value(self.temp.get(i).copied().unwrap_or(f64::NAN));
        if let Some(h) = self.hot.get_mut(row * blocks + ix / HOT_BLOCK) {
            *h = h.max(t);
        }
    }

    /// Removes (`true`) or restores (`false`) cell `i`. A restored cell keeps the enthalpy it
    /// had, or takes `temperature` (°C) when given.
    pub fn set_open(&mut self, i: usize, open: bool, temperature: Option<f64>) {
        if let Some(o) = self.open.get_mut(i) {
            if *o != open {
                // Its own faces and its neighbours' change; so do the slot widths that the
                // neighbouring slabs' view factors use.
                let ix = i % self.nx;
                for d in self.dirty.iter_mut().skip(ix.saturating_sub(1)).take(3) {
                    *d = true;
                }
                self.any_dirty = true;
                if let Some(n) = self.row_open.get_mut(i / self.nx) {
                    *n = if open { *n + 1 } else { n.saturating_sub(1) };
                }
            }
            *o = open;
        }
        if let Some(t) = temperature {
            let e = self.tables.enthalpy(t);
            self.set_enthalpy(i, e);
        }
        self.bump_hot(i);
    }

    /// Specific enthalpy of cell `i`, J/kg (0 for an index off the grid).
    pub fn enthalpy_at(&self, i: usize) -> f64 {
        self.e.get(i).copied().unwrap_or(0.0)
    }

    /// Adds `de` J/kg to cell `i` (a heat source applied between conduction steps).
    pub fn add_energy(&mut self, i: usize, de: f64) {
        if let Some(&e) = self.e.get(i) {
            self.set_enthalpy(i, e + de);
        }
    }

    fn set_enthalpy(&mut self, i: usize, e: f64) {
        let (t, phi) = self.tables.state(e);
        if let (Some(ei), Some(ti), Some(pi)) =
            (self.e.get_mut(i), self.temp.get_mut(i), self.phi.get_mut(i))
        {
            *ei = e;
            *ti = t;
            *pi = phi;
        }
        self.bump_hot(i);
    }

    /// Total enthalpy of the remaining cells, J (relative to 0 °C).
    pub fn total_enthalpy(&self) -> f64 {
        let mass = DENSITY * self.params.cell * self.params.cell * self.dz;
        self.e
            .iter()
            .zip(&self.open)
            .filter(|(_, &o)| !o)
            .map(|(e, _)| e)
            .sum::<f64>()
            * mass
    }

    /// The explicit scheme's stability limit `dt ≤ 1/(2α_max(1/dx² + 1/dy² + 1/dz²))`, s
    /// (the `1/dz²` term only with more than one layer; `notes/simulator-physics.md`).
    pub fn stable_dt(&self) -> f64 {
        let h2 = self.params.cell * self.params.cell;
        let z = if self.nz > 1 {
            1.0 / (self.dz * self.dz)
        } else {
            0.0
        };
        1.0 / (2.0 * self.tables.alpha_max() * (2.0 / h2 + z))
    }

    /// Advances by `duration` s in equal sub-steps within the stability limit (the flame fixed).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite duration.
    pub fn advance(&mut self, duration: f64, flame: Option<&Flame>) -> Result<(), SimError> {
        non_negative("duration", duration)?;
        let limit = self.stable_dt();
        let n = (duration / (0.95 * limit)).ceil().max(1.0) as usize;
        let dt = duration / n as f64;
        for _ in 0..n {
            self.step(dt, flame)?;
        }
        Ok(())
    }

    /// One explicit step of `dt` s: conduction, flame, surface losses.
    ///
    /// ```
    /// use oxycut_sim::thermal::{Plate, PlateParams};
    /// let mut plate = Plate::new(PlateParams { length: 0.01, width: 0.01, ..PlateParams::default() })?;
    /// assert!(plate.step(10.0 * plate.stable_dt(), None).is_err());
    /// plate.step(plate.stable_dt(), None)?;
    /// # Ok::<(), oxycut_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::UnstableStep`] when `dt` exceeds [`stable_dt`](Self::stable_dt);
    /// [`SimError::InvalidParameter`] for a negative or non-finite `dt`.
    pub fn step(&mut self, dt: f64, flame: Option<&Flame>) -> Result<(), SimError> {
        non_negative("dt", dt)?;
        let limit = self.stable_dt();
        if dt > limit {
            return Err(SimError::UnstableStep { dt, limit });
        }
        self.refresh_surfaces();
        self.place_flame(flame);
        self.sweep(Update::Euler(dt), Region::All);
        self.time += dt;
        Ok(())
    }

    /// Advances by `duration` s in one super-step of the heat balance (conduction, the flame
    /// fixed, surface losses) with [`SuperStep::Rkl1`] (first order in time, like the explicit
    /// step): `s` evaluations where
    /// [`advance`](Self::advance) needs `s²/2`, for any `duration` (a duration within the
    /// explicit limit is one explicit step; one longer than 40 stages reach is split into
    /// several super-steps). What changes the cells in between (the kerf) is applied outside it
    /// (operator splitting), so that it keeps its own time step.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite duration.
    pub fn super_step(&mut self, duration: f64, flame: Option<&Flame>) -> Result<(), SimError> {
        self.super_step_with(SuperStep::Rkl1, duration, flame)
    }

    /// [`super_step`](Self::super_step) with the scheme `scheme`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite duration.
    pub fn super_step_with(
        &mut self,
        scheme: SuperStep,
        duration: f64,
        flame: Option<&Flame>,
    ) -> Result<(), SimError> {
        non_negative("duration", duration)?;
        self.refresh_surfaces();
        self.place_flame(flame);
        self.super_sweeps(scheme, duration, Region::All);
        self.time += duration;
        Ok(())
    }

    /// Advances by `duration` s with a window — `columns` of `rows` (`iy`) through the
    /// thickness, the kerf's — and the rest of the plate on their own time steps (multirate
    /// operator splitting): the window in `n` equal sub-steps (explicit, or super-stepped with
    /// `scheme` where a sub-step is longer than [`stable_dt`](Self::stable_dt)), the flame at
    /// `flame_at(t)` (`t` from the start, the sub-step's middle), each followed by
    /// `between(plate, k)` (the kerf's sub-step `k`, which sees the window's temperatures at
    /// its own time); then the rest in one super-step with `scheme` (the flame at
    /// mid-interval). While the window is sub-stepped the cells beside it follow their rate at
    /// the start through their other faces, less what the window has taken from them so far
    /// (they are only read, not stepped); what crosses the faces between them is summed and taken
    /// from those cells at a constant rate during the super-step, so conduction still
    /// conserves enthalpy to rounding. A duration longer than 32 explicit limits is split into
    /// as many such couplings as it needs (the window's and the rest's exchange overshoots
    /// beyond). A window covering the plate in explicit sub-steps is the explicit
    /// [`advance`](Self::advance) (with `between`); an empty one a plain super-step after the
    /// `between` calls.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite duration or `n = 0`; any
    /// error of `between`.
    pub fn advance_windowed(
        &mut self,
        scheme: SuperStep,
        duration: f64,
        n: usize,
        window: (std::ops::Range<usize>, std::ops::Range<usize>),
        flame_at: &dyn Fn(f64) -> Option<Flame>,
        between: &mut dyn FnMut(&mut Plate, usize) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        non_negative("duration", duration)?;
        if n == 0 {
            return Err(SimError::InvalidParameter {
                field: "n",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        let dt = duration / n as f64;
        let limit = self.stable_dt();
        // The window and the rest exchange heat once per coupling: longer than
        // `MAX_COUPLING` explicit limits, a coupling lets the cells on either side of the
        // window's edge overshoot each other (`the_windowed_step_is_stable_on_long_frames`).
        let couplings = ((duration / (MAX_COUPLING * limit)).ceil().max(1.0) as usize).min(n);
        for c in 0..couplings {
            let (k0, k1) = (c * n / couplings, (c + 1) * n / couplings);
            let t0 = k0 as f64 * dt;
            self.advance_coupled(
                scheme,
                (k1 - k0) as f64 * dt,
                k1 - k0,
                window.clone(),
                &|t| flame_at(t0 + t),
                &mut |plate, k| between(plate, k0 + k),
            )?;
        }
        Ok(())
    }

    /// One coupling of [`advance_windowed`](Self::advance_windowed): the window's `n`
    /// sub-steps, then the super-step of the rest.
    fn advance_coupled(
        &mut self,
        scheme: SuperStep,
        duration: f64,
        n: usize,
        (columns, rows): (std::ops::Range<usize>, std::ops::Range<usize>),
        flame_at: &dyn Fn(f64) -> Option<Flame>,
        between: &mut dyn FnMut(&mut Plate, usize) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        let dt = duration / n.max(1) as f64;
        let limit = self.stable_dt();
        let (nx, ny, nz) = (self.nx, self.ny, self.nz);
        let a = columns.start.min(nx);
        let b = columns.end.clamp(a, nx);
        let ya = rows.start.min(ny);
        let yb = rows.end.clamp(ya, ny);
        let (a, b) = if ya < yb { (a, b) } else { (0, 0) };
        self.stages.lost.clear();
        self.stages.lost.resize(self.e.len(), 0.0);
        // The cells beside the window are not stepped with it, only read by the window's faces
        // to them. Meanwhile each follows its rate at the start through its other faces, and
        // takes at once what the window takes from it (so that it answers within the frame:
        // taken only after the frame, a frame long against the cell's diffusion time `h²/α`
        // swapped the two cells' temperatures, frame by frame, and grew). Before the super-step
        // each is put back to its start with the kerf's changes; the super-step then steps its
        // other faces and takes, at a constant rate, what the window took.
        self.stages.ghosts.clear();
        if a < b {
            self.refresh_surfaces();
            self.place_flame(flame_at(0.0).as_ref());
            self.stages.rate.resize(self.e.len(), 0.0);
            let beside = [
                (a.wrapping_sub(1), a, ya, yb),
                (b, b + 1, ya, yb),
                (a, b, ya.wrapping_sub(1), ya),
                (a, b, yb, yb + 1),
            ];
            for (x0, x1, y0, y1) in beside {
                if x0 >= x1 || x1 > nx || y0 >= y1 || y1 > ny {
                    continue;
                }
                let region = Region::Inside {
                    a: x0,
                    b: x1,
                    ya: y0,
                    yb: y1,
                    dt: 0.0,
                };
                self.sweep(Update::Rate, region);
                for iz in 0..nz {
                    for iy in y0..y1 {
                        for ix in x0..x1 {
                            let i = (iz * ny + iy) * nx + ix;
                            let e0 = self.enthalpy_at(i);
                            let rate = self.stages.rate.get(i).copied().unwrap_or(0.0);
                            self.stages.ghosts.push(Ghost {
                                i,
                                e0,
                                added: 0.0,
                                rate,
                                set: e0,
                            });
                        }
                    }
                }
            }
        }
        let mut ghosts = std::mem::take(&mut self.stages.ghosts);
        for k in 0..n {
            if a < b {
                let t = k as f64 * dt;
                for g in ghosts.iter_mut() {
                    if !self.is_open(g.i) {
                        let lost = self.stages.lost.get(g.i).copied().unwrap_or(0.0);
                        g.set = g.e0 + g.added + g.rate * t - lost;
                        self.set_enthalpy(g.i, g.set);
                    }
                }
                self.refresh_surfaces();
                // The sweep reads the flame in the window only, and (at the cell centre) so
                // does the kerf.
                let flame = flame_at((k as f64 + 0.5) * dt);
                if self.params.surface == SurfaceModel::CellCentre {
                    self.place_flame_within(flame.as_ref(), (a..b, ya..yb));
                } else {
                    self.place_flame(flame.as_ref());
                }
                let inside = Region::Inside { a, b, ya, yb, dt };
                if dt <= limit {
                    self.sweep(Update::Euler(dt), inside);
                } else {
                    // Longer sub-steps than the explicit limit (a kerf step fixed in time on
                    // a fine grid): the window is super-stepped between them.
                    self.super_sweeps(scheme, dt, inside);
                }
                if k == 0 && dt > 0.0 {
                    // The first sweep's take is the window faces' part of the start rate (a
                    // step of no duration takes nothing, and has no rate to learn).
                    for g in ghosts.iter_mut() {
                        g.rate += self.stages.lost.get(g.i).copied().unwrap_or(0.0) / dt;
                    }
                }
                between(self, k)?;
                // The sweep leaves the neighbours as set above: any change is the kerf's.
                for g in ghosts.iter_mut() {
                    if !self.is_open(g.i) {
                        g.added += self.enthalpy_at(g.i) - g.set;
                    }
                }
            } else {
                between(self, k)?;
            }
        }
        for g in &ghosts {
            if !self.is_open(g.i) {
                self.set_enthalpy(g.i, g.e0 + g.added);
            }
        }
        self.stages.ghosts = ghosts;
        if !(a == 0 && b == nx && ya == 0 && yb == ny) {
            self.refresh_surfaces();
            self.place_flame(flame_at(0.5 * duration).as_ref());
            let inv_tau = if duration > 0.0 { 1.0 / duration } else { 0.0 };
            let region = if a < b {
                Region::Outside {
                    a,
                    b,
                    ya,
                    yb,
                    inv_tau,
                }
            } else {
                Region::All
            };
            self.super_sweeps(scheme, duration, region);
        }
        self.time += duration;
        Ok(())
    }

    /// The sweeps of a super-step of `duration` s over `region` (surfaces and flame placed).
    fn super_sweeps(&mut self, scheme: SuperStep, duration: f64, region: Region) {
        // The explicit rule of `advance`: 5 % below the limit.
        let limit = 0.95 * self.stable_dt();
        if duration <= limit {
            self.sweep(Update::Euler(duration), region);
            return;
        }
        let chunks = (duration / (limit * scheme.reach(MAX_STAGES)))
            .ceil()
            .max(1.0);
        let tau = duration / chunks;
        let s = scheme.stages_for(tau / limit);
        let n = self.e.len();
        self.stages.before.resize(n, 0.0);
        let keep_start = if scheme == SuperStep::Rkl2 { n } else { 0 };
        self.stages.start.resize(keep_start, 0.0);
        self.stages.start_rate.resize(keep_start, 0.0);
        let stages = scheme.stages(s, tau);
        // Inside a window, what each stage's faces carry to the cells beside it counts by the
        // share of the super-step that stage's rate has in the result, so that they lose what
        // the window gained.
        let weights = stage_weights(&stages);
        for _ in 0..chunks as usize {
            for (&stage, &w) in stages.iter().zip(&weights) {
                let region = match region {
                    Region::Inside { a, b, ya, yb, .. } => Region::Inside {
                        a,
                        b,
                        ya,
                        yb,
                        dt: w,
                    },
                    other => other,
                };
                self.sweep(Update::Stage(stage), region);
            }
        }
    }

    /// One evaluation of the heat balance (conduction, losses, the placed flame) from the
    /// current state ([`sweep_body`](Self::sweep_body)), compiled for AVX2 too ([`sweep`]).
    fn sweep(&mut self, update: Update, region: Region) {
        sweep(self, update, region);
    }

    /// [`sweep`](Self::sweep): row by row, each row updated as soon as its rate is complete
    /// ([`Update`]). Always inlined, so that each of [`sweep`]'s versions compiles it for its
    /// own target.
    #[inline(always)]
    fn sweep_body(&mut self, update: Update, region: Region) {
        let (nx, ny, nz) = (self.nx, self.ny, self.nz);
        let plane = nx * ny;
        let h = self.params.cell;
        let inv_h2 = 1.0 / (DENSITY * h * h);
        let inv_z2 = 1.0 / (DENSITY * self.dz * self.dz);
        let p = self.params;
        let ta = p.ambient + 273.15;
        let ta4 = ta * ta * ta * ta;
        let (hc, es) = (p.convection, p.emissivity * STEFAN_BOLTZMANN);
        let Self {
            tables,
            e,
            temp,
            phi,
            phi_next,
            open,
            area_conv,
            area_rad,
            acc,
            pad,
            flame_top,
            flame_q,
            flame_cols,
            row_open,
            hot,
            row_ext,
            stages,
            ybuf,
            ..
        } = self;
        row_ext.resize(nx + 2, 0.0);
        let rows = ny * nz;
        phi_next.resize(phi.len(), 0.0);
        acc.resize(nx, 0.0);
        pad.resize(nx + 1, 0.0);
        stages.lost.resize(phi.len(), 0.0);
        ybuf.resize(nx, 0.0);
        let (flame_lo, flame_hi) = *flame_cols;
        let (lost_dt, inv_tau, window) = match region {
            Region::All => (0.0, 0.0, None),
            Region::Inside {
                a, b, ya, yb, dt, ..
            } => (dt, 0.0, Some((a, b, ya, yb))),
            Region::Outside {
                a,
                b,
                ya,
                yb,
                inv_tau,
            } => (0.0, inv_tau, Some((a, b, ya, yb))),
        };
        let outside = matches!(region, Region::Outside { .. });
        // One pass over the plate, row by row: a row's rate of change is complete once its own
        // faces are summed (each face from the old potentials, in the same order and with the
        // same operations as a face-by-face sweep, so the result is the same to the bit), and
        // the row is then updated at once; the new potentials go to `phi_next`, since the next
        // rows' faces still need the old ones. Every loop runs over equal-length row slices
        // without bounds checks or branches, so that it vectorises: this is most of the
        // simulator's time.
        for iz in 0..nz {
            for iy in 0..ny {
                let r = iz * ny + iy;
                for span in region
                    .spans(iy, nx)
                    .iter()
                    .flatten()
                    .filter(|s| s.lo < s.hi)
                {
                    let m = span.hi - span.lo;
                    let a = r * nx + span.lo;
                    let row = a..a + m;
                    let (Some(po), Some(oo)) = (phi.get(row.clone()), open.get(row.clone())) else {
                        continue;
                    };
                    let (Some(acc), Some(pad), Some(row_ext)) = (
                        acc.get_mut(..m),
                        pad.get_mut(..=m),
                        row_ext.get_mut(..m + 2),
                    ) else {
                        continue;
                    };
                    // The cells beyond a ghost end (read as they stand), for the x faces.
                    let ghost = |end: End, k: usize| {
                        if end == End::Ghost {
                            phi.get(k).copied().zip(open.get(k).copied())
                        } else {
                            None
                        }
                    };
                    let left = ghost(span.left, a.wrapping_sub(1));
                    let right = ghost(span.right, a + m);
                    // A row whose cells and neighbours are all closed (most of the plate):
                    // every face conducts, and a face that does not exist (a plate edge) is one
                    // between the cell and itself, whose flux `Φ − Φ = 0` changes no sum.
                    let clean = [
                        Some(r),
                        r.checked_sub(ny),
                        (r + ny < rows).then_some(r + ny),
                        (iy > 0).then(|| r - 1),
                        (iy + 1 < ny).then_some(r + 1),
                    ]
                    .iter()
                    .flatten()
                    .all(|&k| row_open.get(k).is_some_and(|&n| n == 0));
                    // Outside a window, the row beside it has no faces to it: there its
                    // neighbour row reads as the row itself (flux 0).
                    let masked = match window {
                        Some((wa, wb, ya, yb)) if outside && wa < wb => {
                            if iy + 1 == ya && iy + 1 < ny {
                                Some((a + nx, wa, wb))
                            } else if iy == yb && iy > 0 {
                                Some((a - nx, wa, wb))
                            } else {
                                None
                            }
                        }
                        _ => None,
                    };
                    if let Some((b, wa, wb)) = masked {
                        if let (Some(buf), Some(pb)) = (ybuf.get_mut(..m), phi.get(b..b + m)) {
                            buf.copy_from_slice(pb);
                            if let (Some(to), Some(from)) =
                                (buf.get_mut(wa..wb.min(m)), po.get(wa..wb.min(m)))
                            {
                                to.copy_from_slice(from);
                            }
                        }
                    }
                    let ybuf = &*ybuf;
                    let neighbour = |ok: bool, b: usize| {
                        if !ok {
                            po
                        } else if masked.is_some_and(|(k, ..)| k == b) {
                            ybuf.get(..m).unwrap_or(po)
                        } else {
                            phi.get(b..b + m).unwrap_or(po)
                        }
                    };
                    // What the span's first and last cells gain through their outer x faces,
                    // per unit mass and time.
                    let (mut gain_left, mut gain_right) = (0.0, 0.0);
                    if clean {
                        let up = neighbour(iz > 0, a.wrapping_sub(plane));
                        let before = neighbour(iy > 0, a.wrapping_sub(nx));
                        let after = neighbour(iy + 1 < ny, a + nx);
                        let down = neighbour(iz + 1 < nz, a + plane);
                        if let (Some(&first), Some(&last)) = (po.first(), po.last()) {
                            let outer_left = left.map_or(first, |(g, _)| g);
                            let outer_right = right.map_or(last, |(g, _)| g);
                            row_ext.fill(outer_right);
                            if let Some(x) = row_ext.first_mut() {
                                *x = outer_left;
                            }
                            if let Some(mid) = row_ext.get_mut(1..=m) {
                                mid.copy_from_slice(po);
                            }
                            gain_left = -((first - outer_left) * inv_h2);
                            gain_right = (outer_right - last) * inv_h2;
                        }
                        conduct_clean(
                            acc,
                            po,
                            [up, before, after, down],
                            row_ext,
                            (inv_h2, inv_z2),
                        );
                        let near_window = window.is_some_and(|(_, _, ya, yb)| {
                            (ya.saturating_sub(1)..=yb).contains(&iy)
                        });
                        if iz > 0 && iz + 1 < nz && !near_window {
                            // Interior, no open cell in reach: no exposed face, no flame.
                            update.apply(
                                tables,
                                acc,
                                oo,
                                row.clone(),
                                (
                                    e.as_mut_slice(),
                                    temp.as_mut_slice(),
                                    phi_next.as_mut_slice(),
                                ),
                                stages,
                            );
                            continue;
                        }
                    } else {
                        acc.fill(0.0);
                        // The faces to the layer above and the row before: what they gain, this
                        // row loses (`(Φ_j − Φ_i)/Δ²` per unit volume, Kirchhoff form).
                        if iz > 0 {
                            let b = a - plane;
                            if let (Some(pb), Some(ob)) = (phi.get(b..b + m), open.get(b..b + m)) {
                                lose(acc, (pb, po), (ob, oo), inv_z2);
                            }
                        }
                        if iy > 0 {
                            let b = a - nx;
                            if let Some(ob) = open.get(b..b + m) {
                                lose(acc, (neighbour(true, b), po), (ob, oo), inv_h2);
                            }
                        }
                        // Along x: cell ix gains f(ix) through its right face and loses
                        // f(ix − 1); `pad` holds f shifted by one, zero beyond both ends (or the
                        // face to the ghost cell there).
                        if let (Some(out), Some(p1), Some(o1)) =
                            (pad.get_mut(1..m), po.get(1..), oo.get(1..))
                        {
                            face_fluxes(out, (po, p1), (oo, o1), inv_h2);
                        }
                        let (first, last) = (
                            po.first().copied().zip(oo.first().copied()),
                            po.last().copied().zip(oo.last().copied()),
                        );
                        if let Some(x) = pad.last_mut() {
                            *x = match (last, right) {
                                (Some((pc, oc)), Some((pg, og))) => {
                                    face_flux(pc, pg, oc | og) * inv_h2
                                }
                                _ => 0.0,
                            };
                            gain_right = *x;
                        }
                        if let Some(x) = pad.first_mut() {
                            *x = match (left, first) {
                                (Some((pg, og)), Some((pc, oc))) => {
                                    face_flux(pg, pc, og | oc) * inv_h2
                                }
                                _ => 0.0,
                            };
                            gain_left = -*x;
                        }
                        let (left, right) = (
                            pad.get(..m).unwrap_or_default(),
                            pad.get(1..).unwrap_or_default(),
                        );
                        for ((r, &f), &l) in acc.iter_mut().zip(right).zip(left) {
                            *r += f - l;
                        }
                        // The faces to the next row and the layer below: this row gains their
                        // flux.
                        if iy + 1 < ny {
                            let b = a + nx;
                            if let Some(ob) = open.get(b..b + m) {
                                gain(acc, (po, neighbour(true, b)), (oo, ob), inv_h2);
                            }
                        }
                        if iz + 1 < nz {
                            let b = a + plane;
                            if let (Some(pb), Some(ob)) = (phi.get(b..b + m), open.get(b..b + m)) {
                                gain(acc, (po, pb), (oo, ob), inv_z2);
                            }
                        }
                    }
                    if lost_dt != 0.0 {
                        // Inside the window: what it takes from each cell beside it.
                        let lost = &mut stages.lost;
                        if let Some(x) = lost.get_mut(a.wrapping_sub(1)).filter(|_| left.is_some())
                        {
                            *x += gain_left * lost_dt;
                        }
                        if let Some(x) = lost.get_mut(a + m).filter(|_| right.is_some()) {
                            *x += gain_right * lost_dt;
                        }
                        if let Some((_, _, ya, yb)) = window {
                            for (ok, b) in [
                                (iy == ya && iy > 0, a.wrapping_sub(nx)),
                                (iy + 1 == yb && iy + 1 < ny, a + nx),
                            ] {
                                if !ok {
                                    continue;
                                }
                                if let (Some(pb), Some(ob), Some(to)) = (
                                    phi.get(b..b + m),
                                    open.get(b..b + m),
                                    lost.get_mut(b..b + m),
                                ) {
                                    for (((x, &pb), &ob), (&pc, &oc)) in
                                        to.iter_mut().zip(pb).zip(ob).zip(po.iter().zip(oo))
                                    {
                                        *x += face_flux(pc, pb, oc | ob) * inv_h2 * lost_dt;
                                    }
                                }
                            }
                        }
                    }
                    let (Some(tr), Some(ac), Some(ar)) = (
                        temp.get(row.clone()),
                        area_conv.get(row.clone()),
                        area_rad.get(row.clone()),
                    ) else {
                        continue;
                    };
                    // Losses from every exposed face (top and bottom, kerf walls, notch
                    // floors), each weighted by its view of the surroundings
                    // (`refresh_surfaces`), from the temperature at the start of the step. Open
                    // cells have no exposed faces.
                    for (((r, &t), &ac), &ar) in acc.iter_mut().zip(tr.iter()).zip(ac).zip(ar) {
                        let tk = t + 273.15;
                        *r -= ac * hc * (t - p.ambient) + ar * es * (tk * tk * tk * tk - ta4);
                    }
                    // The preheat flame on the topmost remaining cell of each column.
                    let (c0, c1) = (flame_lo.max(span.lo), flame_hi.min(span.hi));
                    if c0 < c1 {
                        let cols = iy * nx + c0..iy * nx + c1;
                        if let (Some(tops), Some(qs), Some(rs)) = (
                            flame_top.get(cols.clone()),
                            flame_q.get(cols),
                            acc.get_mut(c0 - span.lo..c1 - span.lo),
                        ) {
                            for ((r, &top), &q) in rs.iter_mut().zip(tops).zip(qs) {
                                if top == iz as u32 {
                                    *r += q;
                                }
                            }
                        }
                    }
                    // Outside a window: the cells beside it lose, at a constant rate over the
                    // super-step, what the window's sub-steps took from them.
                    let near_window = window
                        .is_some_and(|(_, _, ya, yb)| (ya.saturating_sub(1)..=yb).contains(&iy));
                    if outside && near_window {
                        if let Some(lost) = stages.lost.get(row.clone()) {
                            for (x, &l) in acc.iter_mut().zip(lost) {
                                *x -= l * inv_tau;
                            }
                        }
                    }
                    update.apply(
                        tables,
                        acc,
                        oo,
                        row.clone(),
                        (
                            e.as_mut_slice(),
                            temp.as_mut_slice(),
                            phi_next.as_mut_slice(),
                        ),
                        stages,
                    );
                }
                // The new temperatures' block bounds, for the scans for hot cells.
                if !matches!(update, Update::Rate) {
                    let blocks = nx.div_ceil(HOT_BLOCK);
                    for span in region.spans(iy, nx).iter().flatten() {
                        for block in span.lo / HOT_BLOCK..span.hi.div_ceil(HOT_BLOCK) {
                            let cells = r * nx + block * HOT_BLOCK
                                ..r * nx + ((block + 1) * HOT_BLOCK).min(nx);
                            if let (Some(ts), Some(os), Some(h)) = (
                                temp.get(cells.clone()),
                                open.get(cells),
                                hot.get_mut(r * blocks + block),
                            ) {
                                *h = block_hottest(ts, os);
                            }
                        }
                    }
                }
            }
        }
        if matches!(update, Update::Rate) {
            // Nothing changed.
        } else if let Region::Outside { a, b, ya, yb, .. } = region {
            // Most of the plate changed: the window's (unchanged) potentials into `phi_next`,
            // then the swap.
            for iz in 0..nz {
                for iy in ya..yb.min(ny) {
                    let cells = (iz * ny + iy) * nx + a..(iz * ny + iy) * nx + b.min(nx);
                    if let (Some(to), Some(from)) =
                        (phi_next.get_mut(cells.clone()), phi.get(cells))
                    {
                        to.copy_from_slice(from);
                    }
                }
            }
            std::mem::swap(phi, phi_next);
        } else if matches!(region, Region::All) {
            std::mem::swap(phi, phi_next);
        } else {
            // Only the spans changed: copy their new potentials back.
            for r in 0..rows {
                for span in region
                    .spans(r % ny, nx)
                    .iter()
                    .flatten()
                    .filter(|s| s.lo < s.hi)
                {
                    let cells = r * nx + span.lo..r * nx + span.hi;
                    if let (Some(to), Some(from)) =
                        (phi.get_mut(cells.clone()), phi_next.get(cells))
                    {
                        to.copy_from_slice(from);
                    }
                }
            }
        }
    }

    /// Where the preheat flame's flux `q(r) = P/(2πσ²)·exp(−r²/2σ²)` goes this step: into
    /// the topmost remaining cell of each column it reaches (within 4σ), J/(kg·s).
    fn place_flame(&mut self, flame: Option<&Flame>) {
        self.place_flame_within(flame, (0..usize::MAX, 0..usize::MAX));
    }

    /// [`place_flame`](Self::place_flame) over the columns `cols` of the rows `rows` only (a
    /// window's sub-step, whose sweep reads no other).
    fn place_flame_within(
        &mut self,
        flame: Option<&Flame>,
        (cols, rows): (std::ops::Range<usize>, std::ops::Range<usize>),
    ) {
        let (nx, ny) = (self.nx, self.ny);
        let (lo, hi) = self.flame_cols;
        for iy in 0..ny {
            if let Some(tops) = self.flame_top.get_mut(iy * nx + lo..iy * nx + hi) {
                tops.fill(u32::MAX);
            }
        }
        self.flame_cols = (0, 0);
        let Some(f) = flame else { return };
        if !(f.sigma > 0.0 && f.power.is_finite()) {
            return;
        }
        let per_kg = 1.0 / (DENSITY * self.dz);
        let q0 = f.power / (std::f64::consts::TAU * f.sigma * f.sigma);
        let reach = 4.0 * f.sigma;
        let h = self.params.cell;
        let lo_x = (((f.x - reach) / h).floor().max(0.0) as usize).max(cols.start);
        let hi_x = (((f.x + reach) / h).ceil().max(0.0) as usize)
            .min(nx)
            .min(cols.end);
        // The Gaussian is separable: one exponential per row and per column, not per cell.
        let two_s2 = 2.0 * f.sigma * f.sigma;
        let mut gy = std::mem::take(&mut self.flame_gy);
        let key = Some((f.y.to_bits(), f.sigma.to_bits()));
        if self.flame_gy_for != key || gy.len() != ny {
            gy.clear();
            gy.extend((0..ny).map(|iy| {
                let (_, y) = self.cell_center(0, iy);
                (-(y - f.y).powi(2) / two_s2).exp()
            }));
            self.flame_gy_for = key;
        }
        for ix in lo_x..hi_x {
            let (x, _) = self.cell_center(ix, 0);
            let dx2 = (x - f.x).powi(2);
            let gx = (-dx2 / two_s2).exp();
            // Only the rows `rows` (a window's sub-step reads no other): the same cells, in the
            // same order, as testing every row.
            let (y0, y1) = (rows.start.min(ny), rows.end.min(ny));
            for (iy, &g) in gy.iter().enumerate().take(y1).skip(y0) {
                let (_, y) = self.cell_center(ix, iy);
                if dx2 + (y - f.y).powi(2) > reach * reach {
                    continue;
                }
                let q = q0 * gx * g;
                let top = (0..self.nz).find(|&iz| {
                    !self
                        .open
                        .get((iz * ny + iy) * nx + ix)
                        .copied()
                        .unwrap_or(true)
                });
                let col = iy * nx + ix;
                if let (Some(iz), Some(t), Some(fq), Some(ff)) = (
                    top,
                    self.flame_top.get_mut(col),
                    self.flame_q.get_mut(col),
                    self.flame_flux.get_mut(col),
                ) {
                    *t = iz as u32;
                    *fq = q * per_kg;
                    *ff = q;
                }
            }
        }
        self.flame_gy = gy;
        self.flame_cols = (lo_x.min(hi_x), hi_x);
    }
}

impl Plate {
    /// Recomputes the exposed faces of the dirty slabs: per cell, the area of its faces that
    /// border an open cell or the outside, and that area times its view factor to the
    /// surroundings. Kerf walls and notch floors see the room only through the slot's mouth:
    /// for a long slot of width `w` (crossed strings, Hottel; Modest, *Radiative Heat
    /// Transfer*, §4.4) a wall strip at depth `a` below the mouth sees `½(1 − a/√(a² + w²))` of
    /// it, a floor at depth `a` sees `(√(w² + a²) − a)/w`; a slot cut through sees out of both
    /// ends; a cavity closed above and below (a sealed kerf) sees nothing. Convection acts on
    /// the faces that see out. Plate edges stay insulated.
    fn refresh_surfaces(&mut self) {
        if !self.any_dirty {
            return;
        }
        let (nx, ny, nz) = (self.nx, self.ny, self.nz);
        let (h, dz) = (self.params.cell, self.dz);
        let mass = DENSITY * h * h * dz;
        let open = |ix: usize, iy: usize, iz: usize| -> bool {
            self.open
                .get((iz * ny + iy) * nx + ix)
                .copied()
                .unwrap_or(false)
        };
        // Slabs `ix − 1 ..= ix + 1` of the dirty slab `ix`, each as its open runs
        // (`OpenRuns`): a face's view needs its slot's width and whether it is open to the top
        // or the bottom, and scanning for them cell by cell made this O(nz²) per column.
        let runs = |ix: usize| OpenRuns::of(&self.open, (nx, ny, nz), ix);
        let width = |r: &OpenRuns, iy: usize, iz: usize| r.width(iy, iz) as f64 * h;
        let wall = |a: f64, w: f64| 0.5 * (1.0 - a / (a * a + w * w).sqrt());
        let floor = |a: f64, w: f64| ((w * w + a * a).sqrt() - a) / w;
        let (area_conv, area_rad) = (&mut self.area_conv, &mut self.area_rad);
        let mut set = |i: usize, c: f64, r: f64| {
            if let (Some(ac), Some(ar)) = (area_conv.get_mut(i), area_rad.get_mut(i)) {
                *ac = c;
                *ar = r;
            }
        };
        for ix in (0..nx).filter(|&ix| self.dirty.get(ix).copied().unwrap_or(false)) {
            let here = runs(ix);
            let (left, right) = (
                ix.checked_sub(1).map(runs),
                (ix + 1 < nx).then(|| runs(ix + 1)),
            );
            for iz in 0..nz {
                for iy in 0..ny {
                    let i = (iz * ny + iy) * nx + ix;
                    if open(ix, iy, iz) {
                        set(i, 0.0, 0.0);
                        continue;
                    }
                    // Inside the plate with no open neighbour: no exposed face.
                    let inside = iz > 0 && iz + 1 < nz;
                    if inside
                        && !((ix > 0 && open(ix - 1, iy, iz))
                            || (ix + 1 < nx && open(ix + 1, iy, iz))
                            || (iy > 0 && open(ix, iy - 1, iz))
                            || (iy + 1 < ny && open(ix, iy + 1, iz))
                            || open(ix, iy, iz - 1)
                            || open(ix, iy, iz + 1))
                    {
                        set(i, 0.0, 0.0);
                        continue;
                    }
                    let (mut conv, mut rad) = (0.0, 0.0);
                    let mut face = |area: f64, view: f64| {
                        if view > 0.0 {
                            conv += area;
                            rad += area * view;
                        }
                    };
                    // Top and bottom faces.
                    if iz == 0 {
                        face(h * h, 1.0);
                    } else if here.open_above(iy, iz - 1) {
                        face(h * h, floor(iz as f64 * dz, width(&here, iy, iz - 1)));
                    }
                    if iz + 1 == nz {
                        face(h * h, 1.0);
                    } else if here.open_below(iy, iz + 1) {
                        face(
                            h * h,
                            floor((nz - 1 - iz) as f64 * dz, width(&here, iy, iz + 1)),
                        );
                    }
                    // Side faces bordering an open cell (a kerf wall, the cut front).
                    let sides = [
                        (ix.checked_sub(1), left.as_ref(), Some(iy)),
                        ((ix + 1 < nx).then_some(ix + 1), right.as_ref(), Some(iy)),
                        (Some(ix), Some(&here), iy.checked_sub(1)),
                        (Some(ix), Some(&here), (iy + 1 < ny).then_some(iy + 1)),
                    ];
                    for (jx, slab, jy) in sides {
                        let (Some(jx), Some(slab), Some(jy)) = (jx, slab, jy) else {
                            continue;
                        };
                        if !open(jx, jy, iz) {
                            continue;
                        }
                        let w = width(slab, jy, iz);
                        let (a, b) = ((iz as f64 + 0.5) * dz, (nz as f64 - iz as f64 - 0.5) * dz);
                        let mut view = 0.0;
                        if slab.open_above(jy, iz) {
                            view += wall(a, w);
                        }
                        if slab.open_below(jy, iz) {
                            view += wall(b, w);
                        }
                        face(h * dz, view);
                    }
                    set(i, conv / mass, rad / mass);
                }
            }
        }
        self.dirty.fill(false);
        self.any_dirty = false;
    }
}

/// One slab `ix` of the plate (its `(iy, iz)` cells) as open runs, for the view factors of
/// [`Plate::refresh_surfaces`].
struct OpenRuns {
    ny: usize,
    nz: usize,
    /// Per row `iy`: how many cells from the top are open in a row.
    from_top: Vec<usize>,
    /// Per row `iy`: how many cells from the bottom are open in a row.
    from_bottom: Vec<usize>,
    /// Per cell `iz·ny + iy`: the length along y of the open run through it (0: closed).
    run: Vec<usize>,
}

impl OpenRuns {
    fn of(open: &[bool], (nx, ny, nz): (usize, usize, usize), ix: usize) -> Self {
        let at =
            |iy: usize, iz: usize| open.get((iz * ny + iy) * nx + ix).copied().unwrap_or(false);
        let from_top = (0..ny)
            .map(|iy| (0..nz).take_while(|&iz| at(iy, iz)).count())
            .collect();
        let from_bottom = (0..ny)
            .map(|iy| (0..nz).rev().take_while(|&iz| at(iy, iz)).count())
            .collect();
        let mut run = vec![0; ny * nz];
        for iz in 0..nz {
            let mut iy = 0;
            while iy < ny {
                let len = (iy..ny).take_while(|&y| at(y, iz)).count();
                if let Some(cells) = run.get_mut(iz * ny + iy..iz * ny + iy + len) {
                    cells.fill(len);
                }
                iy += len.max(1);
            }
        }
        Self {
            ny,
            nz,
            from_top,
            from_bottom,
            run,
        }
    }

    /// Whether cells `0..=iz` of row `iy` are all open.
    fn open_above(&self, iy: usize, iz: usize) -> bool {
        self.from_top.get(iy).is_some_and(|&k| iz < k)
    }

    /// Whether cells `iz..nz` of row `iy` are all open.
    fn open_below(&self, iy: usize, iz: usize) -> bool {
        self.from_bottom
            .get(iy)
            .is_some_and(|&k| iz < self.nz && self.nz - iz <= k)
    }

    /// The open run along y through cell `(iy, iz)`, in cells (0 if it is closed).
    fn width(&self, iy: usize, iz: usize) -> usize {
        self.run.get(iz * self.ny + iy).copied().unwrap_or(0)
    }
}

/// The columns of one block of [`Plate::hottest_in_block`].
pub const HOT_BLOCK: usize = 16;

/// A temperature for a block bound: a NaN counts as +∞ (a scan must not skip it).
fn hot_value(t: f64) -> f64 {
    if t.is_nan() {
        f64::INFINITY
    } else {
        t
    }
}

/// The highest temperature of the closed cells of `ts` (`os`: open), NaN as +∞, −∞ for none.
fn block_hottest(ts: &[f64], os: &[bool]) -> f64 {
    // Eight lanes without branches, so that it vectorises (it runs after every row a sweep
    // updates); a NaN is marked, not compared.
    let (mut lanes, mut nan) = ([f64::NEG_INFINITY; 8], false);
    let (tc, oc) = (ts.chunks_exact(8), os.chunks_exact(8));
    let (tr, or) = (tc.remainder(), oc.remainder());
    for (t8, o8) in tc.zip(oc) {
        for ((m, &t), &o) in lanes.iter_mut().zip(t8).zip(o8) {
            let t = if o { f64::NEG_INFINITY } else { t };
            nan |= t.is_nan();
            *m = if t > *m { t } else { *m };
        }
    }
    for ((m, &t), &o) in lanes.iter_mut().zip(tr).zip(or) {
        let t = if o { f64::NEG_INFINITY } else { t };
        nan |= t.is_nan();
        *m = if t > *m { t } else { *m };
    }
    if nan {
        f64::INFINITY
    } else {
        lanes.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
    }
}

/// [`Plate::sweep_body`] compiled twice and chosen once at run time (`multiversion`): its row
/// loops vectorise, and AVX2 holds four lanes where SSE2 holds two. The same IEEE operations in
/// the same order in both (Rust contracts nothing to FMA), so the same numbers.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn sweep(plate: &mut Plate, update: Update, region: Region) {
    plate.sweep_body(update, region);
}

/// `f_i = face_flux(a_i, b_i)·scale` for the faces between two equally long rows `a` and `b`
/// (written so that the loop vectorises: equal-length slices, no branch).
#[inline]
fn face_fluxes(
    out: &mut [f64],
    (pa, pb): (&[f64], &[f64]),
    (oa, ob): (&[bool], &[bool]),
    scale: f64,
) {
    let n = out
        .len()
        .min(pa.len())
        .min(pb.len())
        .min(oa.len())
        .min(ob.len());
    let (out, pa, pb, oa, ob) = (&mut out[..n], &pa[..n], &pb[..n], &oa[..n], &ob[..n]);
    for i in 0..n {
        out[i] = face_flux(pa[i], pb[i], oa[i] | ob[i]) * scale;
    }
}

/// The conduction sums of a row with no open cell in reach (`acc`, per unit mass), in the
/// order of the face-by-face sweep: minus the faces to the layer above and the row before,
/// plus the x faces (right minus left), plus the faces to the row after and the layer below.
/// `near` holds the rows above, before, after and below (the row itself where there is none);
/// `ext` the row with each end repeated.
#[inline]
fn conduct_clean(
    acc: &mut [f64],
    own: &[f64],
    near: [&[f64]; 4],
    ext: &[f64],
    (inv_h2, inv_z2): (f64, f64),
) {
    let n = own.len();
    let [up, before, after, down] = near;
    let (Some(acc), Some(up), Some(before), Some(after), Some(down), Some(left), Some(right)) = (
        acc.get_mut(..n),
        up.get(..n),
        before.get(..n),
        after.get(..n),
        down.get(..n),
        ext.get(..n),
        ext.get(2..n + 2),
    ) else {
        return;
    };
    for i in 0..n {
        let c = own[i];
        let mut r = 0.0;
        r -= (c - up[i]) * inv_z2;
        r -= (c - before[i]) * inv_h2;
        r += (right[i] - c) * inv_h2 - (c - left[i]) * inv_h2;
        r += (after[i] - c) * inv_h2;
        r += (down[i] - c) * inv_z2;
        acc[i] = r;
    }
}

/// `acc_i −= face_flux(a_i, b_i)·scale`: the row `b` loses what flows into the row `a` before
/// it (equal-length slices, no branch, so that the loop vectorises).
#[inline]
fn lose(acc: &mut [f64], (pa, pb): (&[f64], &[f64]), (oa, ob): (&[bool], &[bool]), scale: f64) {
    for ((((r, &a), &b), &oa), &ob) in acc.iter_mut().zip(pa).zip(pb).zip(oa).zip(ob) {
        *r -= face_flux(a, b, oa | ob) * scale;
    }
}

/// `acc_i += face_flux(a_i, b_i)·scale`: the row `a` gains what flows in from the row `b`
/// after it.
#[inline]
fn gain(acc: &mut [f64], (pa, pb): (&[f64], &[f64]), (oa, ob): (&[bool], &[bool]), scale: f64) {
    for ((((r, &a), &b), &oa), &ob) in acc.iter_mut().zip(pa).zip(pb).zip(oa).zip(ob) {
        *r += face_flux(a, b, oa | ob) * scale;
    }
}

/// Heat flux density factor through one face, `Φ_j − Φ_i` (Kirchhoff potentials: the flux of
/// `k(T)` conduction across the face); nothing crosses a face of an open (removed) cell.
#[inline]
fn face_flux(pi: f64, pj: f64, closed: bool) -> f64 {
    if closed {
        0.0
    } else {
        pj - pi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The thermal step as it was before the one-pass rewrite (face by face into a rate
    /// array, then the surface terms, then the update): the new step must give the same
    /// plate to the bit.
    fn reference_step(plate: &mut Plate, dt: f64, flame: Option<&Flame>) -> Result<(), SimError> {
        let this = plate;
        non_negative("dt", dt)?;
        let limit = this.stable_dt();
        if dt > limit {
            return Err(SimError::UnstableStep { dt, limit });
        }
        let (nx, ny, nz) = (this.nx, this.ny, this.nz);
        let h = this.params.cell;
        let inv_h2 = 1.0 / (DENSITY * h * h);
        let inv_z2 = 1.0 / (DENSITY * this.dz * this.dz);
        let mut rate_v = vec![0.0; this.e.len()];
        let mut flux_v = vec![0.0; this.nx];
        let (phi, open, rate) = (&this.phi, &this.open, &mut rate_v);
        let plane = nx * ny;
        let flux = &mut flux_v;
        flux.resize(nx, 0.0);
        // Conduction, each face once: what one side gains the other loses, `(Φ_j − Φ_i)/Δ²`
        // per unit volume (Kirchhoff form: no conductivity per face, one subtraction). Row
        // slices zipped without bounds checks or branches, so that the loops vectorise: this is
        // most of the simulator's time.
        for iz in 0..nz {
            for iy in 0..ny {
                let a = (iz * ny + iy) * nx;
                let row = a..a + nx;
                let (Some(pa), Some(oa)) = (phi.get(row.clone()), open.get(row.clone())) else {
                    continue;
                };
                // Along x: cell ix gains f(ix) through its right face, loses f(ix − 1); the
                // last cell has no right face.
                let (p1, o1) = (
                    pa.get(1..).unwrap_or_default(),
                    oa.get(1..).unwrap_or_default(),
                );
                face_fluxes(flux, (pa, p1), (oa, o1), inv_h2);
                if let Some(last) = flux.get_mut(nx - 1) {
                    *last = 0.0;
                }
                if let Some(ra) = rate.get_mut(row.clone()) {
                    let mut left = 0.0;
                    for (r, &f) in ra.iter_mut().zip(flux.iter()) {
                        *r += f - left;
                        left = f;
                    }
                }
                for (offset, scale, exists) in
                    [(nx, inv_h2, iy + 1 < ny), (plane, inv_z2, iz + 1 < nz)]
                {
                    if !exists {
                        continue;
                    }
                    let b = a + offset;
                    let (Some(pb), Some(ob)) = (phi.get(b..b + nx), open.get(b..b + nx)) else {
                        continue;
                    };
                    let (low, high) = rate.split_at_mut(b);
                    let (Some(ra), Some(rb)) = (low.get_mut(row.clone()), high.get_mut(..nx))
                    else {
                        continue;
                    };
                    exchange(ra, rb, (pa, pb), (oa, ob), scale);
                }
            }
        }
        reference_surface_terms(this, &mut rate_v, flame);
        let tables = &this.tables;
        for ((((e, r), &o), t), p) in this
            .e
            .iter_mut()
            .zip(&rate_v)
            .zip(&this.open)
            .zip(this.temp.iter_mut())
            .zip(this.phi.iter_mut())
        {
            let next = if o { *e } else { *e + r * dt };
            // An unchanged enthalpy (much of the cold plate) keeps its temperature and
            // potential (`(t, Φ) = state(e)` holds for every cell at all times).
            if next != *e {
                *e = next;
                (*t, *p) = tables.state(next);
            }
        }
        for i in 0..this.e.len() {
            this.bump_hot(i);
        }
        this.time += dt;
        Ok(())
    }

    fn reference_surface_terms(this: &mut Plate, rate: &mut [f64], flame: Option<&Flame>) {
        let p = this.params;
        let per_kg = 1.0 / (DENSITY * this.dz);
        let ta = p.ambient + 273.15;
        let ta4 = ta * ta * ta * ta;
        let (hc, es) = (p.convection, p.emissivity * STEFAN_BOLTZMANN);
        this.refresh_surfaces();
        // Losses from every exposed face (top and bottom, kerf walls, notch floors), each
        // weighted by its view of the surroundings (`refresh_surfaces`). Open cells have no
        // exposed faces.
        for (((r, &t), &ac), &ar) in rate
            .iter_mut()
            .zip(&this.temp)
            .zip(&this.area_conv)
            .zip(&this.area_rad)
        {
            let tk = t + 273.15;
            *r -= ac * hc * (t - p.ambient) + ar * es * (tk * tk * tk * tk - ta4);
        }
        let Some(f) = flame else { return };
        if !(f.sigma > 0.0 && f.power.is_finite()) {
            return;
        }
        let q0 = f.power / (std::f64::consts::TAU * f.sigma * f.sigma);
        let reach = 4.0 * f.sigma;
        let h = p.cell;
        let lo_x = ((f.x - reach) / h).floor().max(0.0) as usize;
        let hi_x = (((f.x + reach) / h).ceil().max(0.0) as usize).min(this.nx);
        // The Gaussian is separable: one exponential per row and per column, not per cell.
        let two_s2 = 2.0 * f.sigma * f.sigma;
        let gy: Vec<f64> = (0..this.ny)
            .map(|iy| {
                let (_, y) = this.cell_center(0, iy);
                (-(y - f.y).powi(2) / two_s2).exp()
            })
            .collect();
        for ix in lo_x..hi_x {
            let (x, _) = this.cell_center(ix, 0);
            let dx2 = (x - f.x).powi(2);
            let gx = (-dx2 / two_s2).exp();
            for (iy, &g) in gy.iter().enumerate() {
                let (_, y) = this.cell_center(ix, iy);
                if dx2 + (y - f.y).powi(2) > reach * reach {
                    continue;
                }
                let q = q0 * gx * g;
                let top = (0..this.nz)
                    .map(|iz| (iz * this.ny + iy) * this.nx + ix)
                    .find(|&i| !this.open.get(i).copied().unwrap_or(true));
                if let Some(r) = top.and_then(|i| rate.get_mut(i)) {
                    *r += q * per_kg;
                }
            }
        }
    }

    /// Conduction between two equally long rows `a` and `b`: `a` gains what `b` loses.
    #[inline]
    fn exchange(
        ra: &mut [f64],
        rb: &mut [f64],
        (pa, pb): (&[f64], &[f64]),
        (oa, ob): (&[bool], &[bool]),
        scale: f64,
    ) {
        let n = ra
            .len()
            .min(rb.len())
            .min(pa.len())
            .min(pb.len())
            .min(oa.len())
            .min(ob.len());
        let (ra, rb, pa, pb, oa, ob) = (
            &mut ra[..n],
            &mut rb[..n],
            &pa[..n],
            &pb[..n],
            &oa[..n],
            &ob[..n],
        );
        for i in 0..n {
            let f = face_flux(pa[i], pb[i], oa[i] | ob[i]) * scale;
            ra[i] += f;
            rb[i] -= f;
        }
    }

    /// The exposed areas cell by cell, as `refresh_surfaces` found them before it read the
    /// slabs as open runs (session 23): its reference.
    fn reference_areas(this: &Plate) -> (Vec<f64>, Vec<f64>) {
        let (nx, ny, nz) = (this.nx, this.ny, this.nz);
        let (h, dz) = (this.params.cell, this.dz);
        let mass = DENSITY * h * h * dz;
        let open = |ix: usize, iy: usize, iz: usize| -> bool {
            this.open
                .get((iz * ny + iy) * nx + ix)
                .copied()
                .unwrap_or(false)
        };
        // Width of the open run along y through an open cell, m.
        let width = |ix: usize, iy: usize, iz: usize| -> f64 {
            let up = (iy + 1..ny).take_while(|&y| open(ix, y, iz)).count();
            let down = (0..iy).rev().take_while(|&y| open(ix, y, iz)).count();
            (1 + up + down) as f64 * h
        };
        let open_above = |ix: usize, iy: usize, iz: usize| (0..=iz).all(|z| open(ix, iy, z));
        let open_below = |ix: usize, iy: usize, iz: usize| (iz..nz).all(|z| open(ix, iy, z));
        let wall = |a: f64, w: f64| 0.5 * (1.0 - a / (a * a + w * w).sqrt());
        let floor = |a: f64, w: f64| ((w * w + a * a).sqrt() - a) / w;
        let mut updates: Vec<(usize, f64, f64)> = Vec::new();
        for ix in 0..nx {
            for iz in 0..nz {
                for iy in 0..ny {
                    let i = (iz * ny + iy) * nx + ix;
                    if open(ix, iy, iz) {
                        updates.push((i, 0.0, 0.0));
                        continue;
                    }
                    let (mut conv, mut rad) = (0.0, 0.0);
                    let mut face = |area: f64, view: f64| {
                        if view > 0.0 {
                            conv += area;
                            rad += area * view;
                        }
                    };
                    // Top and bottom faces.
                    if iz == 0 {
                        face(h * h, 1.0);
                    } else if open_above(ix, iy, iz - 1) {
                        face(h * h, floor(iz as f64 * dz, width(ix, iy, iz - 1)));
                    }
                    if iz + 1 == nz {
                        face(h * h, 1.0);
                    } else if open_below(ix, iy, iz + 1) {
                        face(
                            h * h,
                            floor((nz - 1 - iz) as f64 * dz, width(ix, iy, iz + 1)),
                        );
                    }
                    // Side faces bordering an open cell (a kerf wall, the cut front).
                    let sides = [
                        (ix.checked_sub(1), Some(iy)),
                        ((ix + 1 < nx).then_some(ix + 1), Some(iy)),
                        (Some(ix), iy.checked_sub(1)),
                        (Some(ix), (iy + 1 < ny).then_some(iy + 1)),
                    ];
                    for (jx, jy) in sides {
                        let (Some(jx), Some(jy)) = (jx, jy) else {
                            continue;
                        };
                        if !open(jx, jy, iz) {
                            continue;
                        }
                        let w = width(jx, jy, iz);
                        let (a, b) = ((iz as f64 + 0.5) * dz, (nz as f64 - iz as f64 - 0.5) * dz);
                        let mut view = 0.0;
                        if open_above(jx, jy, iz) {
                            view += wall(a, w);
                        }
                        if open_below(jx, jy, iz) {
                            view += wall(b, w);
                        }
                        face(h * dz, view);
                    }
                    updates.push((i, conv / mass, rad / mass));
                }
            }
        }
        let (mut conv, mut rad) = (vec![0.0; this.e.len()], vec![0.0; this.e.len()]);
        for (i, c, r) in updates {
            if let (Some(ac), Some(ar)) = (conv.get_mut(i), rad.get_mut(i)) {
                *ac = c;
                *ar = r;
            }
        }
        (conv, rad)
    }

    /// Random slots, notches and holes, on 1–5 layers: the exposed areas from the open runs
    /// equal the cell-by-cell reference's to the bit, refreshed at once or slab by slab as
    /// cells open and close.
    #[test]
    fn the_exposed_areas_equal_the_cell_by_cell_reference() -> Result<(), SimError> {
        use proptest::test_runner::{Config, TestRunner};
        let mut runner = TestRunner::new(Config::with_cases(48));
        let cases = (1usize..6, proptest::collection::vec(0u32..1000, 1..400));
        runner
            .run(&cases, |(layers, picks)| {
                let mut plate = Plate::new(PlateParams {
                    length: 0.006,
                    width: 0.004,
                    layers,
                    ..PlateParams::default()
                })
                .map_err(|e| proptest::test_runner::TestCaseError::fail(e.to_string()))?;
                let n = plate.e.len();
                for (k, &pick) in picks.iter().enumerate() {
                    // Mostly opening, some closing again, clustered along a kerf.
                    let i = (pick as usize * 7919 + k) % n;
                    plate.set_open(i, pick % 5 != 0, None);
                    if k % 37 == 0 {
                        plate.refresh_surfaces();
                    }
                }
                plate.refresh_surfaces();
                let (conv, rad) = reference_areas(&plate);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                proptest::prop_assert_eq!(bits(&plate.area_conv), bits(&conv));
                proptest::prop_assert_eq!(bits(&plate.area_rad), bits(&rad));
                Ok(())
            })
            .map_err(|e| SimError::InvalidParameter {
                field: "proptest",
                value: 0.0,
                reason: Box::leak(e.to_string().into_boxed_str()),
            })
    }

    /// A block's bound holds every closed cell's temperature through steps, super-steps,
    /// windowed steps and the kerf's changes, and a sweep makes it the block's hottest
    /// closed cell; a NaN is +∞, open cells do not count.
    #[test]
    fn the_block_bounds_hold_the_hottest_closed_cell() -> Result<(), SimError> {
        let mut plate = Plate::new(small(3))?;
        let (nx, ny, nz) = plate.dims();
        let blocks = nx.div_ceil(HOT_BLOCK);
        let check = |plate: &Plate, tight: bool| {
            for iz in 0..nz {
                for iy in 0..ny {
                    for b in 0..blocks {
                        let hottest = (b * HOT_BLOCK..((b + 1) * HOT_BLOCK).min(nx))
                            .filter_map(|ix| plate.index(ix, iy, iz))
                            .filter(|&i| !plate.is_open(i))
                            .map(|i| plate.temperature_at(i))
                            .fold(f64::NEG_INFINITY, f64::max);
                        let bound = plate.hottest_in_block(iy, iz, b);
                        assert!(bound >= hottest, "{bound} < {hottest} at {iy} {iz} {b}");
                        if tight {
                            assert_eq!(bound, hottest, "at {iy} {iz} {b}");
                        }
                    }
                }
            }
        };
        let flame = Flame {
            x: 0.004,
            y: 0.0,
            power: 2000.0,
            sigma: 0.001,
        };
        check(&plate, true);
        for k in 0..20 {
            plate.step(0.5 * plate.stable_dt(), Some(&flame))?;
            if let Some(i) = plate.index(10 + k, plate.center_row(), 0) {
                plate.set_open(i, true, None);
            }
            if let Some(i) = plate.index(20, 3, 1) {
                plate.add_energy(i, 5e5);
            }
            check(&plate, false);
        }
        plate.step(0.5 * plate.stable_dt(), Some(&flame))?;
        check(&plate, true);
        plate.super_step(0.05, Some(&flame))?;
        check(&plate, true);
        let limit = plate.stable_dt();
        plate.advance_windowed(
            SuperStep::Rkl1,
            20.0 * limit,
            25,
            (5..15, 2..9),
            &|_| Some(flame),
            &mut |p: &mut Plate, k| {
                if let Some(i) = p.index(5 + k % 10, 4, 0) {
                    p.set_open(i, k % 2 == 0, Some(1600.0));
                }
                Ok(())
            },
        )?;
        check(&plate, false);
        assert_eq!(
            block_hottest(&[1.0, f64::NAN, 3.0], &[false; 3]),
            f64::INFINITY
        );
        assert_eq!(block_hottest(&[1.0, 9.0, 3.0], &[false, true, false]), 3.0);
        assert_eq!(block_hottest(&[9.0; 11], &[true; 11]), f64::NEG_INFINITY);
        for n in 0..20 {
            let mut ts: Vec<f64> = (0..n).map(|k| k as f64).collect();
            ts.reverse();
            assert_eq!(
                block_hottest(&ts, &vec![false; n]),
                ts.first().copied().unwrap_or(f64::NEG_INFINITY)
            );
        }
        assert_eq!(plate.hottest_in_block(ny, 0, 0), f64::INFINITY);
        Ok(())
    }

    fn small(layers: usize) -> PlateParams {
        PlateParams {
            length: 0.012,
            width: 0.008,
            layers,
            ..PlateParams::default()
        }
    }

    /// The one-pass step equals the face-by-face step to the bit: a rough field over the
    /// c(T) peak and the melting range, a slot cut to different depths (walls, floors, a
    /// through part), a moving flame, 1, 3 and 4 layers.
    #[test]
    fn the_one_pass_step_equals_the_face_by_face_step_to_the_bit() -> Result<(), SimError> {
        for layers in [1, 3, 4] {
            let mut plate = Plate::new(small(layers))?;
            let (nx, ny, nz) = plate.dims();
            let c = plate.center_row();
            for iz in 0..nz {
                for iy in 0..ny {
                    for ix in 0..nx {
                        let Some(i) = plate.index(ix, iy, iz) else {
                            continue;
                        };
                        let t = 20.0 + ((i * 7919) % 1700) as f64;
                        let depth = (ix / 4) % (nz + 1);
                        let slot = iy.abs_diff(c) <= 1 && ix > 3 && iz < depth;
                        plate.set_open(i, slot, Some(t));
                    }
                }
            }
            let mut reference = plate.clone();
            let dt = 0.9 * plate.stable_dt();
            for k in 0..40 {
                let flame = Flame {
                    x: 0.002 + 2e-4 * f64::from(k),
                    y: 1e-4,
                    power: 1500.0,
                    sigma: 0.002,
                };
                let flame = (k % 7 != 3).then_some(&flame);
                plate.step(dt, flame)?;
                reference_step(&mut reference, dt, flame)?;
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&plate.e),
                    bits(&reference.e),
                    "e, {layers} layers, step {k}"
                );
                assert_eq!(bits(&plate.temp), bits(&reference.temp), "T, step {k}");
                assert_eq!(bits(&plate.phi), bits(&reference.phi), "Φ, step {k}");
            }
        }
        Ok(())
    }

    #[test]
    fn insulated_plate_conserves_enthalpy() -> Result<(), SimError> {
        let mut plate = Plate::new(PlateParams {
            convection: 0.0,
            emissivity: 0.0,
            ..small(3)
        })?;
        // A rough field spanning the c(T) peak and the melting range.
        let n = plate.dims();
        for i in 0..n.0 * n.1 * n.2 {
            let t = 20.0 + ((i * 7919) % 1700) as f64;
            plate.set_open(i, false, Some(t));
        }
        plate.set_open(5, true, None); // an open cell must not leak either
        let before = plate.total_enthalpy();
        plate.advance(0.5, None)?;
        let after = plate.total_enthalpy();
        assert!(
            ((after - before) / before).abs() < 1e-9,
            "{before} -> {after}"
        );
        Ok(())
    }

    /// A preheated plate with a notch cut into its top two layers along the centre row.
    fn notched() -> Result<Plate, SimError> {
        let mut plate = Plate::new(PlateParams {
            length: 0.03,
            width: 0.012,
            ..PlateParams::default()
        })?;
        let flame = Flame {
            x: 0.012,
            y: 0.0,
            power: 1500.0,
            sigma: 0.004,
        };
        plate.advance(0.5, Some(&flame))?;
        let c = plate.center_row();
        for ix in 16..28 {
            for iy in c - 1..=c + 1 {
                for iz in 0..2 {
                    if let Some(i) = plate.index(ix, iy, iz) {
                        plate.set_open(i, true, None);
                    }
                }
            }
        }
        Ok(plate)
    }

    /// Fifteen frames (1/30 s) of the rig's loop on the notched plate — the flame moving at
    /// 2 cm/s, a stand-in for the kerf's reaction heat dropped under it each sub-step — with
    /// the kerf's window sub-stepped and the rest super-stepped, against the explicit scheme:
    /// the largest difference anywhere on the plate (20–600 °C) stays below 4 K (measured:
    /// 3.1 K with RKL1, 1.6 K with RKL2; the largest in the top layer next to the window,
    /// inside the flame's spot); the plain super-step (no window, RKL1) frame by frame through
    /// 1 s of preheat differs by < 1 K (measured 0.68 K).
    #[test]
    fn the_multirate_step_matches_the_explicit_scheme() -> Result<(), SimError> {
        let frame = 1.0 / 30.0;
        let speed = 0.02;
        let flame_at = |x0: f64| moving_flame(x0, speed);
        // The kerf's stand-in: 20 kJ/kg into the layer-2 cell under the flame per sub-step.
        let heat = |plate: &mut Plate, x: f64| kerf_stand_in(plate, x, 2e4);
        for scheme in [SuperStep::Rkl1, SuperStep::Rkl2] {
            let mut explicit = notched()?;
            let mut multirate = explicit.clone();
            let n = (frame / (0.95 * explicit.stable_dt())).ceil() as usize;
            let dt = frame / n as f64;
            let h = explicit.params().cell;
            for f in 0..15 {
                let x0 = 0.01 + speed * frame * f64::from(f);
                let at = flame_at(x0);
                for k in 0..n {
                    let t = (k as f64 + 0.5) * dt;
                    explicit.step(dt, at(t).as_ref())?;
                    heat(&mut explicit, x0 + speed * t);
                }
                let a = ((x0 - 0.005) / h).floor() as usize;
                let b = ((x0 + 0.005) / h).ceil() as usize;
                let c = multirate.center_row();
                let window = (a..b, c - 6..c + 7);
                multirate.advance_windowed(scheme, frame, n, window, &at, &mut |p, k| {
                    heat(p, x0 + speed * (k as f64 + 0.5) * dt);
                    Ok(())
                })?;
            }
            let worst = explicit
                .temperatures()
                .iter()
                .zip(multirate.temperatures())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let hottest = explicit
                .temperatures()
                .iter()
                .fold(0.0f64, |m, &t| m.max(t));
            eprintln!("{scheme:?}: largest difference {worst} K (hottest cell {hottest} °C)");
            assert!(worst < 4.0, "{scheme:?}: {worst} K");
            assert!((explicit.time() - multirate.time()).abs() < 1e-12);
        }
        // The plain super-step, frame by frame, through 1 s of preheat.
        let flame = Flame {
            x: 0.006,
            y: 0.0,
            power: 1500.0,
            sigma: 0.004,
        };
        let mut explicit = Plate::new(small(4))?;
        let mut sup = explicit.clone();
        for _ in 0..30 {
            explicit.advance(frame, Some(&flame))?;
            sup.super_step(frame, Some(&flame))?;
        }
        let worst = explicit
            .temperatures()
            .iter()
            .zip(sup.temperatures())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("super-step: largest difference {worst} K");
        assert!(worst < 1.0, "{worst} K");
        Ok(())
    }

    /// With kerf steps four explicit limits long (the window super-stepped between them) the
    /// windowed step stays near the explicit scheme (3.7 K; 8 K allowed, where explicit
    /// sub-steps give 2–4 K), the kerf's stand-in giving the same power in a quarter as many
    /// steps; and the super-steps' weights sum to their duration.
    #[test]
    fn a_window_super_stepped_between_long_kerf_steps_follows_the_explicit_scheme(
    ) -> Result<(), SimError> {
        for scheme in [SuperStep::Rkl1, SuperStep::Rkl2] {
            for s in [1, 2, 3, 7, 40] {
                if scheme == SuperStep::Rkl2 && s < 2 {
                    continue;
                }
                let w = stage_weights(&scheme.stages(s, 0.25));
                let sum: f64 = w.iter().sum();
                assert!((sum - 0.25).abs() < 1e-12, "{scheme:?} {s}: {sum}");
            }
        }
        let frame = 1.0 / 30.0;
        let speed = 0.02;
        let flame_at = |x0: f64| moving_flame(x0, speed);
        let heat = kerf_stand_in;
        let mut explicit = notched()?;
        let mut long = explicit.clone();
        let n = 4 * (frame / (4.0 * 0.95 * explicit.stable_dt())).ceil() as usize;
        let dt = frame / n as f64;
        let h = explicit.params().cell;
        // 15 frames with the source, then one without: the last pulses are compared once
        // they have spread, not at the instant each scheme adds its own.
        for f in 0..16 {
            let power = if f < 15 { 2e4 } else { 0.0 };
            let x0 = 0.01 + speed * frame * f64::from(f);
            let at = flame_at(x0);
            for k in 0..n {
                let t = (k as f64 + 0.5) * dt;
                explicit.step(dt, at(t).as_ref())?;
                heat(&mut explicit, x0 + speed * t, power);
            }
            let a = ((x0 - 0.005) / h).floor() as usize;
            let b = ((x0 + 0.005) / h).ceil() as usize;
            let c = long.center_row();
            let window = (a..b, c - 6..c + 7);
            long.advance_windowed(SuperStep::Rkl1, frame, n / 4, window, &at, &mut |p, k| {
                heat(p, x0 + speed * (k as f64 + 0.5) * 4.0 * dt, 4.0 * power);
                Ok(())
            })?;
        }
        let worst = explicit
            .temperatures()
            .iter()
            .zip(long.temperatures())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("kerf steps of 4 limits: largest difference {worst} K");
        assert!(worst < 8.0, "{worst} K");
        assert!((explicit.time() - long.time()).abs() < 1e-12);
        Ok(())
    }

    /// A 1.5 kW flame (σ = 4 mm) on the centre line, at `x0 + speed·t` at time `t`.
    fn moving_flame(x0: f64, speed: f64) -> impl Fn(f64) -> Option<Flame> {
        move |t| {
            Some(Flame {
                x: x0 + speed * t,
                y: 0.0,
                power: 1500.0,
                sigma: 0.004,
            })
        }
    }

    /// The kerf's stand-in in the multirate tests: `de` J/kg into the centre row's layer-2
    /// cell at `x`.
    fn kerf_stand_in(plate: &mut Plate, x: f64, de: f64) {
        let c = plate.center_row();
        if let Some(i) = plate
            .column_at(x, 0.0)
            .and_then(|(ix, _)| plate.index(ix, c, 2))
        {
            plate.add_energy(i, de);
        }
    }

    /// The windowed step against the explicit one with the same sub-steps, over `frames`
    /// frames of `frame` s on a `cell` grid: a 1 kW source (the kerf's reaction heat, in
    /// size) in layer 1 within 1 mm of the centre row under a flame moving at 2 mm/s, the
    /// window 4 mm either side of the centre row. The largest difference anywhere, K.
    fn windowed_error(cell: f64, frame: f64, frames: u32) -> Result<f64, SimError> {
        let speed = 0.002;
        let mut explicit = Plate::new(PlateParams {
            length: 0.03,
            width: 0.016,
            cell,
            ..PlateParams::default()
        })?;
        let flame = |x0: f64| {
            move |t: f64| {
                Some(Flame {
                    x: x0 + speed * t,
                    y: 0.0,
                    power: 700.0,
                    sigma: 0.004,
                })
            }
        };
        explicit.advance(0.5, flame(0.01)(0.0).as_ref())?;
        let mut windowed = explicit.clone();
        let n = (frame / (0.95 * explicit.stable_dt())).ceil() as usize;
        let dt = frame / n as f64;
        let mass = DENSITY * cell * cell * explicit.dz();
        let (c, half) = (explicit.center_row(), (1e-3 / cell).round() as usize);
        let heat = |plate: &mut Plate, x: f64| {
            let Some((ix, _)) = plate.column_at(x, 0.0) else {
                return;
            };
            let cells = (c - half..=c + half).filter_map(|iy| plate.index(ix, iy, 1));
            let cells: Vec<usize> = cells.collect();
            for &i in &cells {
                plate.add_energy(i, 1000.0 * dt / mass / cells.len() as f64);
            }
        };
        let rows = (4e-3 / cell).round() as usize;
        for f in 0..frames {
            let x0 = 0.01 + speed * frame * f64::from(f);
            let at = flame(x0);
            for k in 0..n {
                let t = (k as f64 + 0.5) * dt;
                explicit.step(dt, at(t).as_ref())?;
                heat(&mut explicit, x0 + speed * t);
            }
            let a = ((x0 - 0.005) / cell).floor() as usize;
            let b = ((x0 + 0.005) / cell).ceil() as usize;
            let window = (a..b, c - rows..c + rows + 1);
            windowed.advance_windowed(SuperStep::Rkl1, frame, n, window, &at, &mut |p, k| {
                heat(p, x0 + speed * (k as f64 + 0.5) * dt);
                Ok(())
            })?;
        }
        Ok(explicit
            .temperatures()
            .iter()
            .zip(windowed.temperatures())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max))
    }

    /// The windowed step stays close to the explicit one when a frame is long against a
    /// cell's diffusion time `h²/α` (a finer grid, or a longer frame): the cells beside the
    /// window answer what the window sends them within the frame, instead of all at once
    /// after it, which swapped their temperatures frame by frame and grew (before: 0.69 /
    /// 1053 / 1882 K in the first three cases), and a frame longer than `MAX_COUPLING`
    /// explicit limits is split (0.25 s frames gave 1178 K without; 0.125 mm cells at 30 fps,
    /// too slow for the default test, 1902 K, with the split 0.35 K). Measured: 1.24 / 7.5 /
    /// 4.1 / 5.7 K.
    #[test]
    fn the_windowed_step_is_stable_on_long_frames() -> Result<(), SimError> {
        let cases = [
            (0.5e-3, 1.0 / 30.0, 90),
            (0.5e-3, 0.1, 30),
            (0.25e-3, 1.0 / 30.0, 90),
            (0.5e-3, 0.25, 12),
        ];
        let mut worst = Vec::new();
        for (cell, frame, frames) in cases {
            let w = windowed_error(cell, frame, frames)?;
            eprintln!("cell {cell} m, frame {frame} s: largest difference {w} K");
            worst.push(w);
        }
        assert!(worst.iter().all(|&w| w < 20.0), "{worst:?} K");
        Ok(())
    }

    /// Insulated, a rough field over the c(T) peak and the melting range, open cells inside
    /// the window, at its edge and outside it: the multirate step and the super-step conserve
    /// enthalpy (the window's end fluxes go, summed, to its neighbours).
    #[test]
    fn the_multirate_step_conserves_enthalpy_when_insulated() -> Result<(), SimError> {
        for scheme in [SuperStep::Rkl1, SuperStep::Rkl2] {
            let mut plate = Plate::new(PlateParams {
                convection: 0.0,
                emissivity: 0.0,
                ..small(3)
            })?;
            let (nx, ny, nz) = plate.dims();
            for i in 0..nx * ny * nz {
                let t = 20.0 + ((i * 7919) % 1700) as f64;
                plate.set_open(i, false, Some(t));
            }
            for (ix, iy, iz) in [
                (10, 5, 0),
                (7, 5, 0),
                (6, 5, 1),
                (20, 3, 2),
                (10, 2, 1),
                (11, 12, 0),
                (8, 11, 2),
            ] {
                if let Some(i) = plate.index(ix, iy, iz) {
                    plate.set_open(i, true, None);
                }
            }
            let before = plate.total_enthalpy();
            let n = (0.1 / (0.95 * plate.stable_dt())).ceil() as usize;
            // Explicit sub-steps, then sub-steps of about 8 limits (the window super-stepped).
            for m in [n, n, n, n / 8, n / 8] {
                let window = (7..15, 3..12);
                plate.advance_windowed(scheme, 0.1, m, window, &|_| None, &mut |_, _| Ok(()))?;
            }
            plate.super_step_with(scheme, 0.3, None)?;
            let after = plate.total_enthalpy();
            assert!(
                ((after - before) / before).abs() < 1e-9,
                "{scheme:?}: {before} -> {after}"
            );
        }
        Ok(())
    }

    /// A windowed step of no duration changes nothing and stays finite, on any number of
    /// sub-steps (a zero-length sub-step has no rate to learn from the window's faces).
    #[test]
    fn a_windowed_step_of_no_duration_changes_nothing() -> Result<(), SimError> {
        let mut plate = Plate::new(small(3))?;
        let (nx, ny, nz) = plate.dims();
        for i in 0..nx * ny * nz {
            plate.set_open(i, false, Some(20.0 + ((i * 7919) % 1700) as f64));
        }
        let before = plate.temperatures().to_vec();
        for n in [1, 2, 5] {
            plate.advance_windowed(
                SuperStep::Rkl1,
                0.0,
                n,
                (7..15, 3..12),
                &|_| None,
                &mut |_, _| Ok(()),
            )?;
            assert!(plate.total_enthalpy().is_finite(), "n = {n}");
            assert_eq!(plate.temperatures(), &before[..], "n = {n}");
        }
        Ok(())
    }

    #[test]
    fn unstable_steps_are_refused_and_advance_substeps() -> Result<(), SimError> {
        let mut plate = Plate::new(small(2))?;
        let limit = plate.stable_dt();
        assert!(matches!(
            plate.step(1.01 * limit, None),
            Err(SimError::UnstableStep { .. })
        ));
        plate.advance(20.0 * limit, None)?;
        assert!((plate.time() - 20.0 * limit).abs() < 1e-12);
        // 2-D limit of the notes when nz = 1: dx²/(4α).
        let flat = Plate::new(small(1))?;
        let h = flat.params().cell;
        assert!((flat.stable_dt() - h * h / (4.0 * flat.tables().alpha_max())).abs() < 1e-15);
        Ok(())
    }

    #[test]
    fn the_flame_heats_and_the_losses_cool() -> Result<(), SimError> {
        let mut plate = Plate::new(small(2))?;
        let flame = Flame {
            x: 0.006,
            y: 0.0,
            power: 500.0,
            sigma: 0.002,
        };
        plate.advance(0.5, Some(&flame))?;
        let (cx, cy) = plate.column_at(0.006, 0.0).unwrap_or((0, 0));
        let hot = plate.surface_temperature(cx, cy).unwrap_or(0.0);
        assert!(hot > 100.0, "{hot}");
        let e = plate.total_enthalpy();
        plate.advance(0.5, None)?;
        assert!(plate.total_enthalpy() < e);
        Ok(())
    }

    #[test]
    fn layers_follow_the_physical_layer_thickness() {
        let plate = |d_in: f64, layers| PlateParams {
            thickness: d_in * 0.0254,
            layers,
            ..PlateParams::default()
        };
        assert_eq!(plate(0.25, 0).layer_count(), 4);
        assert_eq!(plate(0.375, 0).layer_count(), 6);
        assert_eq!(plate(0.5, 0).layer_count(), 8);
        assert_eq!(plate(0.05, 0).layer_count(), 2);
        assert_eq!(plate(0.5, 4).layer_count(), 4);
    }

    /// Open a slot through the middle rows: its walls lose heat (they see out of both ends),
    /// the same slot closed at the top and bottom (a sealed cavity) loses nothing through them.
    #[test]
    fn kerf_walls_lose_heat_unless_the_kerf_is_sealed() -> Result<(), SimError> {
        let hot = |cavity: bool| -> Result<f64, SimError> {
            let mut plate = Plate::new(PlateParams {
                convection: 0.0,
                ..small(4)
            })?;
            let (nx, ny, nz) = plate.dims();
            let c = plate.center_row();
            for iz in 0..nz {
                for iy in 0..ny {
                    for ix in 0..nx {
                        let Some(i) = plate.index(ix, iy, iz) else {
                            continue;
                        };
                        let slot = iy.abs_diff(c) <= 1 && !(cavity && (iz == 0 || iz + 1 == nz));
                        plate.set_open(i, slot, Some(1200.0));
                    }
                }
            }
            // Only the wall faces differ between the two plates: compare the loss of a wall
            // cell in the middle layers.
            let wall = plate.index(nx / 2, c + 2, 1).unwrap_or(0);
            let e = plate.enthalpy_at(wall);
            plate.step(plate.stable_dt(), None)?;
            Ok(e - plate.enthalpy_at(wall))
        };
        let (open_slot, sealed) = (hot(false)?, hot(true)?);
        assert!(open_slot > 0.0, "{open_slot}");
        assert!(
            sealed.abs() < 1e-9 * open_slot.abs().max(1.0),
            "{sealed} vs {open_slot}"
        );
        Ok(())
    }

    /// A 0.5 in plate after 1 s of the 1.5 kW flame at its centre, on the grid of `cell` and
    /// `layers`, and the column under the flame (the convergence tests' setup).
    fn preheated(
        cell: f64,
        layers: usize,
        surface: SurfaceModel,
    ) -> Result<(Plate, (usize, usize)), SimError> {
        let mut plate = Plate::new(PlateParams {
            thickness: 0.0127,
            length: 0.032,
            width: 0.02,
            cell,
            layers,
            surface,
            ..PlateParams::default()
        })?;
        let flame = Flame {
            x: 0.016,
            y: 0.0,
            power: 1500.0,
            sigma: 4e-3,
        };
        plate.advance(1.0, Some(&flame))?;
        let column = plate.column_at(0.016, 0.0).unwrap_or((0, 0));
        Ok((plate, column))
    }

    /// Grid convergence of the thermal field (the fast variant of a convergence test): 1 s of
    /// preheat on a 0.5 in plate, the mean temperature through the thickness under the flame at
    /// the experiment's grid and at half the cell size and half the layer thickness. (The top
    /// layer's own temperature does not converge: its centre sits `dz/2` below the surface —
    /// the face temperature of [`SurfaceModel::HalfCell`] does, see
    /// `the_surface_temperature_converges_with_the_grid`.)
    #[test]
    fn the_preheat_field_converges_with_the_grid() -> Result<(), SimError> {
        let run = |cell: f64, layers: usize| -> Result<(f64, f64), SimError> {
            let (plate, (ix, iy)) = preheated(cell, layers, SurfaceModel::default())?;
            let top = plate.surface_temperature(ix, iy).unwrap_or(f64::NAN);
            let mean = plate.column_mean_temperature(ix, iy).unwrap_or(f64::NAN);
            Ok((top, mean))
        };
        let (coarse, fine) = (run(0.5e-3, 4)?, run(0.25e-3, 8)?);
        let rel = |a: f64, b: f64| (a - b).abs() / (b - 20.0);
        eprintln!("top, mean: coarse {coarse:?}, fine {fine:?}");
        assert!(rel(coarse.1, fine.1) < 0.03, "{coarse:?} {fine:?}");
        Ok(())
    }

    /// The surface temperature converges with the grid where the top cell's does not: 1 s of
    /// preheat on a 0.5 in plate, the face under the flame with 4, 8 and 16 layers (and half
    /// the cell size with 8). Measured: cell centre 534 / 714 / 850 °C, half-cell face
    /// 1185 / 1103 / 1066 °C (32 layers: 1055).
    #[test]
    fn the_surface_temperature_converges_with_the_grid() -> Result<(), SimError> {
        let run = |cell: f64, layers: usize, surface| -> Result<f64, SimError> {
            let (plate, (ix, iy)) = preheated(cell, layers, surface)?;
            Ok(plate.surface_temperature(ix, iy).unwrap_or(f64::NAN) - 20.0)
        };
        let half = SurfaceModel::HalfCell;
        let (t4, t8, t8_fine, t16) = (
            run(0.5e-3, 4, half)?,
            run(0.5e-3, 8, half)?,
            run(0.25e-3, 8, half)?,
            run(0.5e-3, 16, half)?,
        );
        let centre = (
            run(0.5e-3, 4, SurfaceModel::CellCentre)?,
            run(0.5e-3, 8, SurfaceModel::CellCentre)?,
        );
        eprintln!("face rise 4/8/8 fine/16 layers: {t4} {t8} {t8_fine} {t16}; centre {centre:?}");
        // Halving the layer thickness changes the face by < 10 %, and less each time; halving
        // the cell as well changes nothing that matters; the cell centre moves by 25 %.
        assert!((t4 - t8).abs() < 0.1 * t8, "{t4} {t8}");
        assert!((t8 - t16).abs() < 0.6 * (t4 - t8).abs(), "{t4} {t8} {t16}");
        assert!((t8 - t8_fine).abs() < 0.01 * t8, "{t8} {t8_fine}");
        assert!((centre.0 - centre.1).abs() > 0.2 * centre.1, "{centre:?}");
        Ok(())
    }

    #[test]
    fn rejects_bad_parameters() {
        for p in [
            PlateParams {
                thickness: 0.0,
                ..PlateParams::default()
            },
            PlateParams {
                layers: 0,
                layer_thickness: 0.0,
                ..PlateParams::default()
            },
            PlateParams {
                emissivity: 1.5,
                ..PlateParams::default()
            },
        ] {
            assert!(Plate::new(p).is_err());
        }
    }
}
