//! The synthetic eye-in-hand camera (`notes/simulator-physics.md`, "From temperature to camera
//! RGB"): Planck emission of the plate's surface temperature integrated against Gaussian R/G/B
//! sensitivities, dimmed by the welding visor (shade `N`: `10^(−3(N−1)/7)`, tinted), scaled by
//! the exposure, with shot noise, read noise, PRNU and clipping to RGB8 (EMVA 1288 style); the
//! propane flame's blue inner cones at a fixed image position (the camera rides with the torch);
//! sparks and slag streaks away from the flame. Deterministic for a given seed and frame.
//!
//! The view is orthographic and top-down: image x runs along the plate's +x (the direction of
//! travel), image y along +y, `scale` pixels per metre, the torch axis at `torch_pixel`.

use image::RgbImage;

use crate::{positive, thermal::Plate, SimError};

/// Planck's second radiation constant `c2 = hc/k`, m·K (CODATA).
pub const C2: f64 = 1.438_776_877e-2;

/// Planck's first radiation constant for radiance `2hc²`, W·m²/sr (CODATA).
pub const C1L: f64 = 1.191_042_972e-16;

/// Spectral radiance of a black body, W/(m²·sr·m), at wavelength `lambda` (m) and `t_kelvin`.
///
/// ```
/// use oxycut_sim::camera::planck;
/// assert!(planck(460e-9, 1400.0) > planck(460e-9, 1300.0)); // hotter is brighter
/// assert!(planck(600e-9, 1200.0) > planck(460e-9, 1200.0)); // red before blue
/// ```
pub fn planck(lambda: f64, t_kelvin: f64) -> f64 {
    if t_kelvin <= 0.0 {
        return 0.0;
    }
    C1L / lambda.powi(5) / ((C2 / (lambda * t_kelvin)).exp_m1())
}

/// The propane flame's inner cones as the camera sees them: the preheat flames of a multi-port
/// tip form a ring around the oxygen bore, and the tip hides the part of the ring facing the
/// camera's mount, so the blue layer is a horseshoe open towards the back (−x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlameLook {
    /// Ring radius on the plate, m (default 2.5 mm, *assumed*: a medium cutting tip).
    pub radius: f64,
    /// Ring half-width (Gaussian σ across the ring), m (default 0.8 mm, *calibrated*: sets the
    /// baseline `I_cal`, hence where the controller finds `i* = 0.25`).
    pub half_width: f64,
    /// Half-angle of the hidden part of the ring, rad (default 50°, assumed).
    pub gap: f64,
    /// Peak added signal per channel, DN (default (30, 150, 245): CH 431 nm and C2 516 nm bands,
    /// blue-green).
    pub color: [f64; 3],
}

impl Default for FlameLook {
    fn default() -> Self {
        Self {
            radius: 2.5e-3,
            half_width: 0.8e-3,
            gap: 50f64.to_radians(),
            color: [30.0, 150.0, 245.0],
        }
    }
}

/// Camera, visor and sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraParams {
    /// Image width, px (default 640).
    pub width: u32,
    /// Image height, px (default 480).
    pub height: u32,
    /// Pixels per metre on the plate (default 10 000: 10 px/mm, a 64 × 48 mm view).
    pub scale: f64,
    /// Torch axis in the image as fractions of width and height (default (0.5, 0.5)).
    pub torch_pixel: (f64, f64),
    /// R/G/B sensitivity peaks, m (default 600/535/460 nm, notes).
    pub peaks: [f64; 3],
    /// Sensitivity σ, m (default 35 nm, notes).
    pub bandwidth: f64,
    /// Welding filter shade number `N` (default 5: OSHA 1910.133 allows 3–5 for oxygen cutting).
    pub shade: f64,
    /// Relative spectral tint of the green visor glass at the R/G/B peaks (default
    /// (0.45, 1.0, 0.9), *assumed*: green filter glass passes green best and cuts red).
    pub tint: [f64; 3],
    /// Emissivity of the hot surface (default 0.8, oxidised steel, FLIR/Raytek tables).
    pub emissivity: f64,
    /// Temperature at which the blue channel of a noise-free pixel reaches [`Self::reference_dn`],
    /// °C: sets the exposure (default 950 °C, *calibrated* so that the blue layer of the pool
    /// reaches the flame's horseshoe when the surface under the torch nears ignition, and the
    /// default vision parameters then see `s ≈ s*` at chart cutting speeds).
    pub blue_cutoff_temperature: f64,
    /// The DN the exposure calibration refers to (default 200, the default cutoffs).
    pub reference_dn: f64,
    /// Full-well capacity, e⁻ (default 10 000; 255 DN at full well).
    pub full_well: f64,
    /// Read noise σ, e⁻ (default 3; EMVA 1288: 1–5).
    pub read_noise: f64,
    /// Photo-response non-uniformity σ, relative (default 0.01; EMVA 1288 ≈1 %).
    pub prnu: f64,
    /// Mean sparks and slag streaks per second while the oxygen is on (default 6, assumed).
    pub spark_rate: f64,
    /// The flame's look.
    pub flame: FlameLook,
    /// How far from its walls a slot seen from above still glows like them, m (default 4 mm:
    /// half the widest top opening measured, 15 cells = 7.5 mm on the 3/16 in plate at
    /// 0.2 cm/s with `examples/frame_dump.rs`, so that a kerf glows as a cavity of its walls;
    /// 2 mm left a dark line down the middle of openings of 9 cells, which the thinner plates
    /// cut at chart speeds, and the pool's convexity jumped with the kerf's width by one cell:
    /// SIM_STATUS.md, session 9). Rounded to whole cells of the plate, at least one. Finite, > 0.
    pub slot_reach: f64,
}

impl Default for CameraParams {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            scale: 10_000.0,
            torch_pixel: (0.5, 0.5),
            peaks: [600e-9, 535e-9, 460e-9],
            bandwidth: 35e-9,
            shade: 5.0,
            tint: [0.45, 1.0, 0.9],
            emissivity: 0.8,
            blue_cutoff_temperature: 950.0,
            reference_dn: 200.0,
            full_well: 10_000.0,
            read_noise: 3.0,
            prnu: 0.01,
            spark_rate: 6.0,
            flame: FlameLook::default(),
            slot_reach: 4e-3,
        }
    }
}

impl CameraParams {
    /// Checks the ranges documented on each field.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.width == 0 || self.height == 0 || self.width > 8192 || self.height > 8192 {
            return Err(SimError::InvalidParameter {
                field: "width/height",
                value: f64::from(self.width.min(self.height)),
                reason: "must be in 1..=8192",
            });
        }
        positive("scale", self.scale)?;
        positive("bandwidth", self.bandwidth)?;
        positive("shade", self.shade)?;
        positive("emissivity", self.emissivity)?;
        positive("blue_cutoff_temperature", self.blue_cutoff_temperature)?;
        positive("reference_dn", self.reference_dn)?;
        positive("full_well", self.full_well)?;
        crate::non_negative("read_noise", self.read_noise)?;
        crate::non_negative("prnu", self.prnu)?;
        crate::non_negative("spark_rate", self.spark_rate)?;
        positive("slot_reach", self.slot_reach)?;
        for (i, (&p, &t)) in self.peaks.iter().zip(&self.tint).enumerate() {
            positive(["peaks.r", "peaks.g", "peaks.b"][i % 3], p)?;
            positive(["tint.r", "tint.g", "tint.b"][i % 3], t)?;
        }
        Ok(())
    }

    /// Luminous transmittance of a welding filter of shade `N`: `10^(−3(N−1)/7)` (notes; shade
    /// 5: 1.9 %).
    ///
    /// ```
    /// use oxycut_sim::camera::CameraParams;
    /// let t = CameraParams { shade: 5.0, ..CameraParams::default() }.shade_transmittance();
    /// assert!((t - 0.0193).abs() < 1e-4);
    /// ```
    pub fn shade_transmittance(&self) -> f64 {
        10f64.powf(-3.0 * (self.shade - 1.0) / 7.0)
    }
}

/// Renders frames of the plate; owns the emission table and the frame buffer.
#[derive(Debug, Clone)]
pub struct Renderer {
    params: CameraParams,
    /// Mean DN per channel at each whole °C, 0..=3000, and the same for the render's lookup.
    table: Vec<[f32; 3]>,
    lerp: Vec<[[f64; 2]; 3]>,
    display: Vec<f32>,
    previous: Vec<f32>,
    /// Temperature of the exposed top face per column (NaN: cut through), and as read.
    exposed: Vec<f32>,
    surface: Vec<f64>,
    cols: Vec<Option<(usize, usize, f32)>>,
    rows: Vec<Option<(usize, usize, f32)>>,
    /// Scratch of `render_into`: per display row, the columns `x0..x1` holding its cells that
    /// can glow without the flame; the column taps of the image columns on the plate; two
    /// display rows interpolated along x, and which rows they are.
    hulls: Vec<(usize, usize)>,
    col_taps: Vec<(usize, usize, f32)>,
    lines: [Vec<f32>; 2],
    line_rows: [usize; 2],
    /// Below this display temperature a pixel without flame light is black, °C.
    dark_below: f32,
    /// Per pixel: the flame's weight (0 outside its horseshoe) and the PRNU factor, both
    /// fixed in the image, computed once per image size.
    flame_weight: Vec<f64>,
    prnu_factor: Vec<f64>,
    /// Per image row: the columns `u0..u1` outside which the flame adds no light (empty when
    /// it does not reach the row).
    flame_spans: Vec<(usize, usize)>,
    /// Scratch of `render_into`: per channel of a row's segment, mean signal × PRNU (NaN: not
    /// drawn) and noise draw.
    row_mean: Vec<f64>,
    row_normal: Vec<f64>,
    seed: u64,
}

/// The wavelength grid of [`channel_signals`] (380–720 nm in 2 nm steps) with each channel's
/// Gaussian sensitivity and `2hc²/λ⁵` at each node: the parts of the integrand that do not
/// depend on the temperature, computed once per camera instead of per temperature.
struct Spectrum {
    /// `(λ, 2hc²/λ⁵, [s_r, s_g, s_b])` per node.
    nodes: Vec<(f64, f64, [f64; 3])>,
}

impl Spectrum {
    fn new(p: &CameraParams) -> Self {
        let step = 2e-9;
        let mut lambda = 380e-9;
        let mut nodes = Vec::new();
        while lambda <= 720e-9 {
            let s = [0, 1, 2].map(|c| {
                p.peaks.get(c).map_or(0.0, |&peak| {
                    (-(lambda - peak).powi(2) / (2.0 * p.bandwidth * p.bandwidth)).exp()
                })
            });
            nodes.push((lambda, C1L / lambda.powi(5), s));
            lambda += step;
        }
        Self { nodes }
    }
}

/// Integrated signal (arbitrary units) per channel at `t` °C, before exposure: the sum over
/// the grid of `ε·L_λ(T)·s_c(λ)·Δλ` ([`planck`], evaluated once per node for the three
/// channels).
fn channel_signals(p: &CameraParams, spectrum: &Spectrum, t: f64) -> [f64; 3] {
    let tk = t + 273.15;
    let step = 2e-9;
    let mut sums = [0.0; 3];
    for &(lambda, c1_l5, s) in &spectrum.nodes {
        // `planck(lambda, tk)`, with its temperature-free factor from the grid.
        let radiance = if tk <= 0.0 {
            0.0
        } else {
            c1_l5 / ((C2 / (lambda * tk)).exp_m1())
        };
        for (sum, &s) in sums.iter_mut().zip(&s) {
            *sum += p.emissivity * radiance * s * step;
        }
    }
    let mut out = [0.0; 3];
    for (c, (o, &sum)) in out.iter_mut().zip(&sums).enumerate() {
        if let (Some(_), Some(tint)) = (p.peaks.get(c), p.tint.get(c)) {
            *o = sum * tint * p.shade_transmittance();
        }
    }
    out
}

impl Renderer {
    /// A renderer with its table over temperature (noise seeded by `seed`).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for parameters out of range.
    pub fn new(params: CameraParams, seed: u64) -> Result<Self, SimError> {
        params.validate()?;
        let spectrum = Spectrum::new(&params);
        let reference = channel_signals(&params, &spectrum, params.blue_cutoff_temperature);
        let exposure = params.reference_dn / reference[2].max(f64::MIN_POSITIVE);
        let table: Vec<[f32; 3]> = (0..=3000)
            .map(|t| {
                let s = channel_signals(&params, &spectrum, f64::from(t));
                [
                    (s[0] * exposure) as f32,
                    (s[1] * exposure) as f32,
                    (s[2] * exposure) as f32,
                ]
            })
            .collect();
        // The first whole °C at which a channel reaches the 0.3 DN a pixel needs to be drawn;
        // two kelvin below it every interpolated pixel is black.
        let dark_below = table
            .iter()
            .position(|s: &[f32; 3]| s.iter().any(|&v| f64::from(v) >= 0.3))
            .map_or(0.0, |t| t as f32 - 2.0);
        Ok(Self {
            params,
            lerp: lerp_table(&table),
            table,
            display: Vec::new(),
            previous: Vec::new(),
            exposed: Vec::new(),
            surface: Vec::new(),
            cols: Vec::new(),
            rows: Vec::new(),
            hulls: Vec::new(),
            col_taps: Vec::new(),
            lines: [Vec::new(), Vec::new()],
            line_rows: [usize::MAX; 2],
            dark_below,
            flame_weight: Vec::new(),
            prnu_factor: Vec::new(),
            flame_spans: Vec::new(),
            row_mean: Vec::new(),
            row_normal: Vec::new(),
            seed,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CameraParams {
        &self.params
    }

    /// Mean (noise-free, unclipped) DN per channel of a surface at `t` °C.
    ///
    /// ```
    /// use oxycut_sim::camera::{CameraParams, Renderer};
    /// let r = Renderer::new(CameraParams::default(), 1)?;
    /// let [red, green, blue] = r.mean_signal(950.0);
    /// assert!((blue - 200.0).abs() < 1.0 && green > blue && red > blue);
    /// # Ok::<(), oxycut_sim::SimError>(())
    /// ```
    pub fn mean_signal(&self, t: f64) -> [f64; 3] {
        signal_at(&self.table, t)
    }

    /// The lowest whole °C at which channel `c` (0 R, 1 G, 2 B) exceeds `dn` (noise-free).
    pub fn cutoff_temperature(&self, c: usize, dn: f64) -> Option<f64> {
        self.table
            .iter()
            .position(|s| s.get(c).is_some_and(|&v| f64::from(v) > dn))
            .map(|t| t as f64)
    }

    /// Renders the view of `plate` with the torch axis at plate point `torch` (m) into `out`
    /// (resized to the configured size), for frame number `frame`; `cutting` adds sparks.
    pub fn render_into(
        &mut self,
        plate: &Plate,
        torch: (f64, f64),
        frame: u64,
        cutting: bool,
        out: &mut RgbImage,
    ) {
        let p = self.params;
        if out.dimensions() != (p.width, p.height) {
            *out = RgbImage::new(p.width, p.height);
        }
        self.update_display(plate);
        let (nx, ny, _) = plate.dims();
        let h = plate.params().cell;
        let (u0, v0) = (
            p.torch_pixel.0 * f64::from(p.width),
            p.torch_pixel.1 * f64::from(p.height),
        );
        // Pixel centre → the two cells it interpolates between and the weight of the second,
        // per image column and row (`None`: off the plate, ambient).
        let taps = |f: f64, n: usize| -> Option<(usize, usize, f32)> {
            if !(-0.5..=n as f64 - 0.5).contains(&f) {
                return None;
            }
            let f = f.max(0.0);
            let i = (f as usize).min(n - 1); // `as` truncates: the floor for f ≥ 0
            Some((i, (i + 1).min(n - 1), (f - i as f64).clamp(0.0, 1.0) as f32))
        };
        self.cols.clear();
        self.cols.extend((0..p.width).map(|u| {
            let x = torch.0 + (f64::from(u) - u0) / p.scale;
            taps(x / h - 0.5, nx)
        }));
        self.rows.clear();
        self.rows.extend((0..p.height).map(|v| {
            let y = torch.1 + (f64::from(v) - v0) / p.scale;
            taps(y / h + (ny / 2) as f64, ny)
        }));
        let ambient = plate.params().ambient as f32;
        self.refresh_fixed_layers(out.len() / 3, (u0, v0));
        // Which pixels can show light. A pixel interpolates between at most four cells, and an
        // interpolation between values at or below a threshold stays at or below it, so:
        // * where the flame adds no light, a pixel all of whose cells are at or below `dark`
        //   is black (every channel < 0.3 DN: `mean_signal` is only read above 350 °C, and
        //   two kelvin under `dark_below` the table is < 0.3 DN on both sides of the lerp);
        // * a pixel whose cells are at or below `COLD` gets no glow, only flame light.
        // Per display row, the hull of the cells above `dark`: a pixel outside the hulls of
        // both its rows is black unless the flame lights it, and every pixel of the flame's
        // span is computed in full (a superset of the pixels the flame's test needs, which
        // gives the same bytes: the glow it adds there is the one the test would skip, zero).
        const COLD: f32 = 349.0;
        let dark = self.dark_below.max(COLD);
        let all_hot = ambient > COLD;
        let lit = |t: &f32| *t > dark || all_hot || t.is_nan();
        self.hulls.clear();
        self.hulls.extend(self.display.chunks(nx.max(1)).map(|row| {
            match (row.iter().position(lit), row.iter().rposition(lit)) {
                (Some(a), Some(b)) => (a, b + 1),
                _ => (0, 0),
            }
        }));
        // The image columns on the plate are one run (`taps` is monotone in the column), and
        // along it both taps are non-decreasing: a display range maps to a run of columns.
        let us0 = self.cols.iter().position(Option::is_some).unwrap_or(0);
        self.col_taps.clear();
        self.col_taps
            .extend(self.cols.iter().skip(us0).map_while(|&c| c));
        let gain = 255.0 / p.full_well;
        let seed = self.seed ^ frame.wrapping_mul(0xA24B_AED4_963E_E407);
        let flame = p.flame;
        let width = p.width as usize;
        let (flame_weight, prnu_factor, flame_spans) =
            (&self.flame_weight, &self.prnu_factor, &self.flame_spans);
        let (col_taps, hulls, lerp, display) =
            (&self.col_taps, &self.hulls, &self.lerp, &self.display);
        let at = |x: usize, y: usize| display.get(y * nx + x).copied().unwrap_or(ambient);
        let read2 = p.read_noise * p.read_noise;
        // Per pixel, its channels' mean signal × PRNU, NaN where the mean is below the 0.3 DN a
        // channel needs to be drawn (the sensor pass turns a NaN into 0, the black the image is
        // filled with; a drawn channel's value is a number: a finite mean ≥ 0.3 times a finite
        // factor). `t`: the interpolated display temperature (`None`: no glow, off the plate).
        let signal = |k: usize, t: Option<f32>| -> [f64; 3] {
            let w = flame_weight.get(k).copied().unwrap_or(0.0);
            let mut s = match t {
                Some(t) if f64::from(t) > 350.0 => {
                    if w == 0.0 && t <= dark {
                        return [f64::NAN; 3]; // black (see above), without the lookup
                    }
                    signal_from(lerp, f64::from(t))
                }
                _ => [0.0; 3],
            };
            // The flame's inner cones (additive light, fixed in the image).
            if w != 0.0 {
                for (sc, fc) in s.iter_mut().zip(flame.color) {
                    *sc += fc * w;
                }
            }
            let prnu = prnu_factor.get(k).copied().unwrap_or(1.0);
            s.map(|mean| if mean < 0.3 { f64::NAN } else { mean * prnu })
        };
        // The display rows interpolated along x at every plate column of the image, two at a
        // time (by parity: an image row reads rows `iy` and `iy + 1`), each computed once per
        // frame instead of once per image row: the same operations as the bilinear formula's
        // `top` and `bottom`, so the same values.
        let (lines, line_rows) = (&mut self.lines, &mut self.line_rows);
        *line_rows = [usize::MAX; 2];
        let (row_mean, row_normal) = (&mut self.row_mean, &mut self.row_normal);
        // Every byte is written below once: black outside each row's segment, the sensor's DN
        // inside it (no whole-image fill first, which wrote the lit bytes twice).
        let image: &mut [u8] = out;
        for v in 0..p.height as usize {
            let row = self.rows.get(v).copied().flatten();
            let (f0, f1) = flame_spans.get(v).copied().unwrap_or((0, width));
            let (mut a, mut b) = (0, 0);
            if let Some((iy, jy, _)) = row {
                let (h0, h1) = (
                    hulls.get(iy).copied().unwrap_or((0, nx)),
                    hulls.get(jy).copied().unwrap_or((0, nx)),
                );
                let (x0, x1) = match (h0.0 < h0.1, h1.0 < h1.1) {
                    (true, true) => (h0.0.min(h1.0), h0.1.max(h1.1)),
                    (true, false) => h0,
                    (false, true) => h1,
                    (false, false) => (0, 0),
                };
                if x0 < x1 {
                    a = us0 + col_taps.partition_point(|&(_, j, _)| j < x0);
                    b = us0 + col_taps.partition_point(|&(i, _, _)| i < x1);
                }
                if f0 < f1 || a < b {
                    for y in [iy, jy] {
                        if let (Some(line), Some(key)) =
                            (lines.get_mut(y % 2), line_rows.get_mut(y % 2))
                        {
                            if *key != y {
                                line.clear();
                                line.extend(
                                    col_taps.iter().map(|&(ix, jx, ax)| {
                                        at(ix, y) + (at(jx, y) - at(ix, y)) * ax
                                    }),
                                );
                                *key = y;
                            }
                        }
                    }
                }
            }
            let row_lines =
                row.and_then(|(iy, jy, ay)| Some((lines.get(iy % 2)?, lines.get(jy % 2)?, ay)));
            let base = v * width;
            // Only the flame's span of the line and the run of columns that can glow, as one
            // segment (the columns between them, if any, give black: a superset, as above);
            // every other pixel is black.
            let (lo, hi) = match (f0 < f1, a < b) {
                (true, true) => (f0.min(a), f1.max(b)),
                (true, false) => (f0, f1),
                (false, true) => (a, b),
                (false, false) => {
                    if let Some(row) = image.get_mut(3 * base..3 * (base + width)) {
                        row.fill(0);
                    }
                    continue;
                }
            };
            row_mean.clear();
            row_normal.clear();
            for u in lo..hi {
                let t = row_lines.and_then(|(top, bottom, ay)| {
                    let i = u.checked_sub(us0)?;
                    let (top, bottom) = (*top.get(i)?, *bottom.get(i)?);
                    Some(top + (bottom - top) * ay)
                });
                let k = base + u;
                row_mean.extend(signal(k, t));
                // Each channel's noise draw, fixed by the seed, frame, pixel and channel (so
                // the same whether the channel is drawn or not).
                row_normal.extend([1, 2, 3].map(|c| normal(hash(seed, k as u64, c))));
            }
            // Shot and read noise, gain and rounding (EMVA 1288 style), straight into the
            // segment's bytes.
            if let Some(bytes) = image.get_mut(3 * (base + lo)..3 * (base + hi)) {
                sensor_dn(row_mean, row_normal, (gain, read2), bytes);
                for range in [
                    3 * base..3 * (base + lo),
                    3 * (base + hi)..3 * (base + width),
                ] {
                    if let Some(black) = image.get_mut(range) {
                        black.fill(0);
                    }
                }
            } else if let Some(row) = image.get_mut(3 * base..3 * (base + width)) {
                row.fill(0);
            }
        }
        if cutting {
            self.draw_sparks(out, frame, (u0, v0));
        }
    }

    /// Computes the per-pixel layers fixed in the image (flame weight, PRNU) for `pixels`
    /// pixels, once per image size: the same values the per-pixel formulas give every frame.
    fn refresh_fixed_layers(&mut self, pixels: usize, (u0, v0): (f64, f64)) {
        if self.prnu_factor.len() == pixels {
            return;
        }
        let p = self.params;
        let flame = p.flame;
        let flame_reach = flame.radius + 4.0 * flame.half_width;
        let width = (p.width as usize).max(1);
        self.flame_spans = vec![(0, 0); pixels / width];
        self.flame_weight = (0..pixels)
            .map(|k| {
                let (u, v) = (k % width, k / width);
                let (du, dv) = ((u as f64 - u0) / p.scale, (v as f64 - v0) / p.scale);
                let r = if du.abs() < flame_reach && dv.abs() < flame_reach {
                    du.hypot(dv)
                } else {
                    f64::INFINITY
                };
                if r >= flame_reach {
                    return 0.0;
                }
                let angle = dv.atan2(-du).abs(); // 0 towards −x
                if angle <= flame.gap {
                    return 0.0;
                }
                (-(r - flame.radius).powi(2) / (2.0 * flame.half_width * flame.half_width)).exp()
            })
            .collect();
        for (k, &w) in self.flame_weight.iter().enumerate() {
            if w != 0.0 {
                if let Some(span) = self.flame_spans.get_mut(k / width) {
                    let u = k % width;
                    *span = if span.0 < span.1 {
                        (span.0.min(u), span.1.max(u + 1))
                    } else {
                        (u, u + 1)
                    };
                }
            }
        }
        self.prnu_factor = (0..pixels)
            .map(|k| 1.0 + p.prnu * normal(hash(self.seed ^ 0x5555, k as u64, 0)))
            .collect();
    }

    /// Display temperature per column: the topmost remaining cell; a column cut through shows
    /// the glow of its kerf walls (a narrow slot radiates at about the mean temperature of the
    /// walls around it, up to [`CameraParams::slot_reach`] away). Each fill pass reads only the
    /// previous pass, so a hot spot cannot smear along the slot.
    fn update_display(&mut self, plate: &Plate) {
        // A length, not a cell count, so that the slot looks the same on every grid.
        let passes = (self.params.slot_reach / plate.params().cell)
            .round()
            .max(1.0) as usize;
        let (nx, ny, _) = plate.dims();
        let ambient = plate.params().ambient as f32;
        // A column whose top cell is gone is a slot or notch seen from above: it glows like the
        // walls around it (filled below), or like what is left at its bottom if that is hotter.
        // Each column's exposed top face (`Plate::surface_temperature`); the display starts
        // from the columns whose top layer is still there.
        let plane = nx * ny;
        plate.surface_temperatures_into(&mut self.surface);
        self.exposed.clear();
        self.exposed.extend(self.surface.iter().map(|&t| t as f32));
        self.display.clear();
        self.display.extend(
            self.exposed
                .iter()
                .zip(plate.open_cells())
                .take(plane)
                .map(|(&t, &o)| if o { f32::NAN } else { t }),
        );
        for _ in 0..passes {
            self.previous.clone_from(&self.display);
            let previous = &self.previous;
            let at = |x: usize, y: usize| {
                (x < nx && y < ny)
                    .then(|| previous.get(y * nx + x).copied())
                    .flatten()
                    .filter(|t| !t.is_nan())
            };
            let mut changed = false;
            for (k, d) in self.display.iter_mut().enumerate() {
                if !d.is_nan() {
                    continue;
                }
                let (ix, iy) = (k % nx, k / nx);
                let walls = [
                    at(ix.wrapping_sub(1), iy),
                    at(ix + 1, iy),
                    at(ix, iy.wrapping_sub(1)),
                    at(ix, iy + 1),
                ];
                let (sum, n) = walls
                    .iter()
                    .flatten()
                    .fold((0.0f32, 0u32), |(s, n), &t| (s + t, n + 1));
                if n > 0 {
                    *d = sum / n as f32;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        for (d, &e) in self.display.iter_mut().zip(&self.exposed) {
            // NaN compares false: a through slot keeps its walls' glow, a notch the hotter one.
            if d.is_nan() || e > *d {
                *d = e;
            }
            if d.is_nan() {
                *d = ambient;
            }
        }
    }

    /// Sparks (white, blue class) and slag streaks (orange) away from the flame: Poisson in
    /// number, one frame long, seeded by the frame number.
    fn draw_sparks(&self, out: &mut RgbImage, frame: u64, center: (f64, f64)) {
        let p = self.params;
        let fps = 30.0;
        let mean = p.spark_rate / fps;
        let mut h = hash(self.seed ^ 0x5A5A, frame, 7);
        // Poisson by inversion.
        let u = unit(h);
        let mut count = 0u32;
        let mut term = (-mean).exp();
        let mut cum = term;
        while u > cum && count < 20 {
            count += 1;
            term *= mean / f64::from(count);
            cum += term;
        }
        for n in 0..count {
            h = hash(h, u64::from(n), 11);
            let angle = unit(h) * std::f64::consts::TAU;
            let dist = (9.0 + 14.0 * unit(hash(h, 1, 1))) * 1e-3 * p.scale;
            let len = (2.0 + 5.0 * unit(hash(h, 2, 2))) * 1e-3 * p.scale;
            let dir = unit(hash(h, 3, 3)) * std::f64::consts::TAU;
            let slag = unit(hash(h, 4, 4)) < 0.4;
            let color = if slag {
                [255, 170, 60]
            } else {
                [255, 250, 235]
            };
            let (x0, y0) = (center.0 + dist * angle.cos(), center.1 + dist * angle.sin());
            let steps = len.ceil() as u32;
            for k in 0..=steps {
                let (x, y) = (x0 + f64::from(k) * dir.cos(), y0 + f64::from(k) * dir.sin());
                if x >= 0.0 && y >= 0.0 && x < f64::from(out.width()) && y < f64::from(out.height())
                {
                    out.put_pixel(x as u32, y as u32, image::Rgb(color));
                }
            }
        }
    }
}

/// The sensor's DN per channel from its mean signal × PRNU and its standard normal number
/// (`(gain, read²)`): shot and read noise, gain, rounding half up and clipping to a byte; a NaN
/// mean (a channel not drawn) gives 0.
///
/// A flat loop of divisions and square roots that vectorises; compiled twice and chosen once at
/// run time (`multiversion`), because AVX2 holds four lanes where SSE2 holds two. The same
/// IEEE operations in the same order in both (no contraction to FMA), so the same bytes.
#[multiversion::multiversion(targets("x86_64+avx2"))]
#[allow(
    clippy::manual_clamp,
    reason = "`clamp` keeps a NaN, which then needs `as`"
)]
fn sensor_dn(means: &[f64], normals: &[f64], (gain, read2): (f64, f64), out: &mut [u8]) {
    for ((o, &mean_prnu), &n) in out.iter_mut().zip(means).zip(normals) {
        let electrons = mean_prnu / gain;
        let sigma = (electrons + read2).sqrt();
        let e = electrons + sigma * n;
        // Round half up: `(y + 0.5)` clipped to [0, 255] and truncated, as
        // `clamp(0.0, 255.0) as i32 as u8` did. `max` then `min` give the same value for every
        // input (a NaN goes to 0 here as through the saturating `as` there), and `floor_byte`
        // truncates without the `as`, which the compiler turns into one conversion at a time.
        *o = floor_byte((e * gain + 0.5).max(0.0).min(255.0));
    }
}

/// `y as u8` for `y` in [0, 255] (not NaN), in operations that vectorise with SSE2 alone.
///
/// Exact: in [2⁵², 2⁵³) the f64 spacing is 1, so `big = y + 2⁵²` is `2⁵² + r` with `r` the
/// integer nearest `y` (no other rounding: both terms and the sum are exact but for that one),
/// its low mantissa bits are `r` (≤ 255, so the low byte), and `r` is `⌊y⌋` or `⌊y⌋ + 1`, the
/// latter exactly when `r > y`.
#[inline(always)]
fn floor_byte(y: f64) -> u8 {
    const BIG: f64 = 4_503_599_627_370_496.0; // 2⁵²
    let big = y + BIG;
    // `as u8` keeps the low byte of the bits (truncation, by definition of `as`).
    (big.to_bits() as u8).wrapping_sub(u8::from(big - BIG > y))
}

/// The emission table of [`signal_at`] in f64, each whole degree with the step to the next
/// (`[a, b − a]` per channel, both computed as `signal_at` computes them), so that the
/// render's lookup is a load, a multiply and an add per channel instead of two conversions
/// and a subtraction more.
fn lerp_table(table: &[[f32; 3]]) -> Vec<[[f64; 2]; 3]> {
    table
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let next = table.get(i + 1);
            [0, 1, 2].map(|c| {
                let a = a.get(c).copied().map_or(0.0, f64::from);
                // The last degree has no step: `signal_at` returns it as it is.
                let d = next
                    .and_then(|b| b.get(c))
                    .map_or(0.0, |&b| f64::from(b) - a);
                [a, d]
            })
        })
        .collect()
}

/// [`signal_at`] from [`lerp_table`]: the same values to the bit.
#[inline]
fn signal_from(lerp: &[[[f64; 2]; 3]], t: f64) -> [f64; 3] {
    let x = t.clamp(0.0, 3000.0);
    let i = x as i32 as usize; // as in `signal_at`
    let f = x - i as f64;
    match lerp.get(i) {
        // The last degree (3000 °C, f = 0) as it is, as `signal_at` returns it, not `a + 0·0`
        // (which would turn a −0 into +0).
        Some(&e) if i + 1 < lerp.len() => e.map(|[a, d]| a + d * f),
        Some(&e) => e.map(|[a, _]| a),
        None => [0.0; 3],
    }
}

/// The emission table at `t` °C, linear between whole degrees (clamped to 0–3000 °C).
#[inline]
fn signal_at(table: &[[f32; 3]], t: f64) -> [f64; 3] {
    let x = t.clamp(0.0, 3000.0);
    // `as` truncates, the floor for x ≥ 0 (NaN gives 0, as `floor` then `as` did), and is no
    // libm call: this runs for every lit pixel.
    let i = x as i32 as usize; // x in [0, 3000] or NaN: the same as `x as usize`, cheaper
    let f = x - i as f64;
    let lerp = |a: f32, b: f32| {
        let (a, b) = (f64::from(a), f64::from(b));
        a + (b - a) * f
    };
    match (table.get(i), table.get(i + 1)) {
        (Some(&[a0, a1, a2]), Some(&[b0, b1, b2])) => [lerp(a0, b0), lerp(a1, b1), lerp(a2, b2)],
        (Some(a), None) => a.map(f64::from),
        _ => [0.0; 3],
    }
}

/// splitmix64 of three words.
fn hash(a: u64, b: u64, c: u64) -> u64 {
    let mut z = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ c.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// An approximately standard normal number (bounded at ±2√3) for the words `a, b, c`: the
/// sensor's draw, for other streams of the simulator.
pub(crate) fn standard_normal(a: u64, b: u64, c: u64) -> f64 {
    normal(hash(a, b, c))
}

/// A uniform number in [0, 1) for the words `a, b, c`, for other streams of the simulator.
pub(crate) fn uniform(a: u64, b: u64, c: u64) -> f64 {
    unit(hash(a, b, c))
}

/// A uniform number in [0, 1) from a hash.
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// An approximately standard normal number from a hash (Irwin–Hall of four 16-bit uniforms).
fn normal(h: u64) -> f64 {
    // The four 16-bit words summed as integers, then scaled: the same number as the sum of the
    // four scaled words (each `x/65536` and every partial sum is exact in an f64).
    let words = (h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48);
    let s = words as f64 / 65536.0;
    (s - 2.0) * 3f64.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::thermal::PlateParams;

    /// The per-channel integral written the plain way (a wavelength loop per channel calling
    /// `planck`), which the grid of `Spectrum` must reproduce to the bit.
    fn plain_channel_signals(p: &CameraParams, t: f64) -> [f64; 3] {
        let tk = t + 273.15;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let (peak, tint) = (p.peaks[c], p.tint[c]);
            let mut sum = 0.0;
            let step = 2e-9;
            let mut lambda = 380e-9;
            while lambda <= 720e-9 {
                let s = (-(lambda - peak).powi(2) / (2.0 * p.bandwidth * p.bandwidth)).exp();
                sum += p.emissivity * planck(lambda, tk) * s * step;
                lambda += step;
            }
            *o = sum * tint * p.shade_transmittance();
        }
        out
    }

    #[test]
    fn the_spectral_grid_gives_the_plain_integral_to_the_bit() {
        let p = CameraParams::default();
        let spectrum = Spectrum::new(&p);
        for t in [-273.15, 0.0, 20.0, 350.5, 950.0, 1400.0, 3000.0] {
            let (a, b) = (
                channel_signals(&p, &spectrum, t),
                plain_channel_signals(&p, t),
            );
            assert_eq!(
                a.map(f64::to_bits),
                b.map(f64::to_bits),
                "{t} °C: {a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn the_render_lookup_gives_the_tables_values_to_the_bit() -> Result<(), SimError> {
        let r = Renderer::new(CameraParams::default(), 0)?;
        let lerp = lerp_table(&r.table);
        let temps = (-40..=30_400).map(|k| f64::from(k) * 0.1).chain([
            0.0,
            -0.0,
            2999.999,
            3000.0,
            3000.5,
            1e9,
            f64::NAN,
            f64::INFINITY,
        ]);
        for t in temps {
            assert_eq!(
                signal_from(&lerp, t).map(f64::to_bits),
                signal_at(&r.table, t).map(f64::to_bits),
                "{t} °C"
            );
        }
        Ok(())
    }

    #[test]
    fn the_sensor_pass_matches_its_formula_to_the_bit() {
        let (gain, read2) = (255.0 / 10_000.0, 9.0);
        // Means from black to past full well (the clip), normals of both signs.
        let means: Vec<f64> = (0..1000).map(|k| f64::from(k) * 0.37).collect();
        let normals: Vec<f64> = (0..1000).map(|k| normal(hash(5, k, 1))).collect();
        let mut out = vec![7; means.len()];
        sensor_dn(&means, &normals, (gain, read2), &mut out);
        let mut nan = [7];
        sensor_dn(&[f64::NAN], &[0.5], (gain, read2), &mut nan);
        assert_eq!(nan, [0]);
        for ((&m, &n), &dn) in means.iter().zip(&normals).zip(&out) {
            let electrons = m / gain;
            let e = electrons + (electrons + read2).sqrt() * n;
            assert_eq!(dn, (e * gain + 0.5).clamp(0.0, 255.0) as u8);
        }
    }

    #[test]
    #[allow(clippy::manual_clamp, reason = "the sensor pass's clip")]
    fn floor_byte_truncates_like_as() {
        let halves = (0..=510).map(|k| f64::from(k) * 0.5);
        let near = (0..=255).flat_map(|k| {
            let k = f64::from(k);
            [
                k.next_down(),
                k.next_up(),
                k + 0.5f64.next_down(),
                k + 0.5f64.next_up(),
            ]
        });
        let fine = (0..=255_000).map(|k| f64::from(k) * 1e-3);
        for y in halves.chain(near).chain(fine).chain([0.0, -0.0, 255.0]) {
            let y = y.max(0.0).min(255.0);
            assert_eq!(floor_byte(y), y as u8, "{y}");
        }
    }

    #[test]
    fn normal_sums_the_four_words() {
        for h in [0u64, u64::MAX, 0x0123_4567_89AB_CDEF, 0xFFFF_0000_FFFF_0001] {
            let plain: f64 = (0..4)
                .map(|k| ((h >> (16 * k)) & 0xFFFF) as f64 / 65536.0)
                .sum();
            assert_eq!(normal(h).to_bits(), ((plain - 2.0) * 3f64.sqrt()).to_bits());
        }
    }

    #[test]
    fn emission_is_monotone_and_blue_crosses_last() -> Result<(), SimError> {
        let r = Renderer::new(CameraParams::default(), 0)?;
        let mut prev = r.mean_signal(300.0);
        for t in 301..3000 {
            let s = r.mean_signal(f64::from(t));
            for c in 0..3 {
                assert!(s[c] > prev[c], "channel {c} at {t} °C");
            }
            prev = s;
        }
        let cut = |c| r.cutoff_temperature(c, 200.0).unwrap_or(f64::NAN);
        let (red, green, blue) = (cut(0), cut(1), cut(2));
        assert!(red < green && green < blue, "{red} {green} {blue}");
        assert!((blue - 950.0).abs() <= 1.0);
        Ok(())
    }

    #[test]
    fn rendered_frames_are_monotone_deterministic_and_show_the_flame() -> Result<(), SimError> {
        let params = CameraParams {
            width: 160,
            height: 120,
            prnu: 0.0,
            read_noise: 0.0,
            ..CameraParams::default()
        };
        let mut plate = Plate::new(PlateParams {
            length: 0.03,
            width: 0.02,
            layers: 1,
            ..PlateParams::default()
        })?;
        let mut r = Renderer::new(params, 3)?;
        let mut a = RgbImage::new(1, 1);
        r.render_into(&plate, (0.015, 0.0), 0, false, &mut a);
        let mut b = RgbImage::new(1, 1);
        r.render_into(&plate, (0.015, 0.0), 0, false, &mut b);
        assert_eq!(a, b);
        // The horseshoe: blue on its far side (+x), dark in the gap (−x) and far away.
        let ring = (params.flame.radius * params.scale) as u32;
        assert!(a.get_pixel(80 + ring, 60)[2] > 200);
        assert!(a.get_pixel(80 - ring, 60)[2] < 50);
        assert_eq!(a.get_pixel(5, 5).0, [0, 0, 0]);
        // Hotter plate → every channel at least as bright, pixel by pixel (noise-free sensor,
        // same seed: shot noise grows, so compare the means over the hot area).
        let n = plate.dims();
        for i in 0..n.0 * n.1 * n.2 {
            plate.set_open(i, false, Some(950.0));
        }
        let mut hot = RgbImage::new(1, 1);
        r.render_into(&plate, (0.015, 0.0), 0, false, &mut hot);
        for i in 0..n.0 * n.1 * n.2 {
            plate.set_open(i, false, Some(1000.0));
        }
        let mut hotter = RgbImage::new(1, 1);
        r.render_into(&plate, (0.015, 0.0), 0, false, &mut hotter);
        for c in 0..3 {
            let mean = |img: &RgbImage| {
                img.pixels().map(|p| f64::from(p[c])).sum::<f64>()
                    / f64::from(img.width() * img.height())
            };
            assert!(mean(&hotter) >= mean(&hot), "channel {c}");
            assert!(mean(&hot) > mean(&a), "channel {c}");
        }
        Ok(())
    }

    /// A through slot 4.5 mm wide (9 cells, the kerf's top opening at chart speeds) glows like
    /// its walls across its whole width; with the old 2 mm reach its middle line stayed dark,
    /// and the pool's convexity jumped with the kerf's width (SIM_STATUS.md, session 9).
    #[test]
    fn a_kerf_as_wide_as_the_experiments_glows_across_its_middle() -> Result<(), SimError> {
        let frame = |slot_reach: f64| -> Result<RgbImage, SimError> {
            let params = CameraParams {
                width: 160,
                height: 120,
                prnu: 0.0,
                read_noise: 0.0,
                spark_rate: 0.0,
                slot_reach,
                ..CameraParams::default()
            };
            let mut plate = Plate::new(PlateParams {
                length: 0.03,
                width: 0.02,
                layers: 2,
                ..PlateParams::default()
            })?;
            let (nx, ny, nz) = plate.dims();
            let mid = plate.center_row();
            for ix in 0..nx {
                for iy in 0..ny {
                    for iz in 0..nz {
                        let slot = ix < nx / 2 && iy.abs_diff(mid) <= 4;
                        if let Some(i) = plate.index(ix, iy, iz) {
                            plate.set_open(i, slot, Some(1000.0));
                        }
                    }
                }
            }
            let mut img = RgbImage::new(1, 1);
            Renderer::new(params, 3)?.render_into(&plate, (0.015, 0.0), 0, false, &mut img);
            Ok(img)
        };
        // 6.5 mm behind the torch (image x 15), clear of the flame: the slot's middle row, a
        // wall 3.5 mm beside it.
        let (middle, wall) = (
            |img: &RgbImage| img.get_pixel(15, 60)[0],
            |img: &RgbImage| img.get_pixel(15, 95)[0],
        );
        let now = frame(CameraParams::default().slot_reach)?;
        assert!(wall(&now) > 100, "the walls glow: {}", wall(&now));
        assert!(
            middle(&now).abs_diff(wall(&now)) <= wall(&now) / 4,
            "middle {} against wall {}",
            middle(&now),
            wall(&now)
        );
        let old = frame(2e-3)?;
        assert!(
            middle(&old) < 20,
            "2 mm: a dark middle line, {}",
            middle(&old)
        );
        Ok(())
    }
}
