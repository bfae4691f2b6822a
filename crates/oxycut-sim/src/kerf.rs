//! Oxidation and the kerf (`notes/simulator-physics.md`, "Mild steel", "Oxy-propane torch"):
//! where the cutting oxygen reaches steel above the ignition temperature the iron burns
//! (Fe → FeO, exothermic), the front recedes down through the layers and the burnt cells are
//! removed; steel of the kerf's top edge that melts where the stream no longer clears it runs
//! back and down the kerf and either drains through or freezes there, re-sealing it.
//!
//! Model, per cell of the [`Plate`]:
//! - **Oxygen exposure** `φ`: `exp(−r²/2r_j²)` around the torch axis (the jet, radius `r_j`,
//!   spreading over the surface); behind it, along the kerf (`|y| ≤ r_j`, each column in the
//!   share of its width inside that band), the stream deflected by the front still reaches it
//!   with `φ = exp(−(x_t − x)/L_drag)` — the drag of a real cut.
//!   The stream clears melt where `φ ≥ clear_level`, and behind the front across the whole
//!   kerf (`|y| ≤ swept_half_width`) as far back as the drag reaches that level.
//! - **Burning**: the topmost remaining cell of an exposed column burns when its temperature is
//!   at or above ignition, its burnt fraction rising at `u_ox·φ/dz` (`u_ox`: the oxygen-limited
//!   speed of the front). Each kilogram of cell burnt releases `f_ox·ΔH_ox`, of which the share
//!   `β` heats the steel (the rest leaves with the slag); that heat goes to the remaining steel
//!   below (weight `downward_weight`) and beside (weight 1 each) the burning cell, the next
//!   cell or, with `reaction_depth` / `reaction_reach`, the cells that far; with
//!   `reaction_film` the next cell beside holds its share in a film at its face, thinner than
//!   the cell, which leaves as a molten layer once it reaches the melting point. A cell burnt
//!   through is removed; so is the last sliver of a column (nothing holds it). Frozen melt that
//!   the stream reaches is re-cut like steel.
//! - **Oxygen supply** (opt-in, `oxygen_flow` > 0; notes, "oxygen-supply limit"): the jet can
//!   oxidise at most `η_O2·ṁ_O2/s_O` kg of iron per second. Oxygen enters the kerf at the top,
//!   so each step the front burns layer by layer from the top down with what the layers above
//!   left; a layer that gets less than it would burn burns in proportion. The limit is a mass
//!   rate, independent of the grid, and `v_max ∝ 1/d` follows from it.
//! - **Runoff** ("too slow: top edge melts, slag re-welds to the kerf", notes): a top-layer cell
//!   beside the kerf at the melting point and outside the stream's reach leaves the wall. It
//!   creeps `creep_back` along the kerf, behind the torch, and runs down the kerf wall there
//!   (from the layer below, or with `descent_as_curtain` from every depth of its own);
//!   in each layer below it gives the wall the share `1 − exp(−dz/chill_length)` of its
//!   enthalpy excess over that wall. Where its enthalpy falls below the FeO freezing point it
//!   freezes onto that layer; off the bottom it drains away. Frozen runoff collects per station
//!   and layer (spread along the kerf over 1 mm either side: ¼, ½, ¼ over three stations on
//!   the default grid); when the frozen melt of a window at least `bridge_skin` (or
//!   `bridge_depth`) deep amounts to a skin `bridge_skin` thick across the open gap around the
//!   middle row, the gap there is **sealed** (one layer is such a window on the default grid;
//!   thinner layers pool theirs). So a hot plate (thin, slow) drains its melt and widens its
//!   kerf, a plate whose lower walls are cold (thick, slow) re-seals, and at chart speeds the
//!   top edge does not melt outside the stream's reach at all. With `physical_runoff` every
//!   layer's molten wall steel outside the stream runs off the same way, a wall whose face
//!   melted sheds its molten layer (a volume, not a whole cell), and the melt meets the walls'
//!   face temperature (the calibrated model melts the top layer only, whose thickness `d/4`
//!   then sets the melt volume, and chills on the wall cells' mean temperature).
//! - **Slag** (opt-in, `slag_runoff`): what burns outside the stream's reach — the oxygen's
//!   tail beside and ahead of the jet — is not blown out; its slag runs into the kerf behind
//!   the torch like runoff and freezes on cold walls (FeO, `SLAG_SWELL` × the steel's volume).
//!   With `slag_ahead_blown_out` the slag of the tail ahead of the jet's axis, in the
//!   stream's path, is blown out too; with `clear_by_share` the split is the share of each
//!   burning cell's face outside the reach, not its centre. With `seal_at_inspection` the
//!   seal is read from all the frozen melt after the cut, against the kerf's mean gap over
//!   `freeze_spread`, instead of closing cells during it; with `melt_drop` that melt is drops,
//!   and each plug `freeze_spread` long seals where its Poisson count of them (drawn from the
//!   run's seed) makes the skin.
//!
//! The cut outcome ([`CutOutcome`]) is read after the plate has cooled: a station along the path
//! is cut when its centre-row column is open through every layer.

use crate::{
    non_negative, positive,
    thermal::{Plate, HOT_BLOCK},
    unit_interval, SimError,
};

/// Oxidation and kerf parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KerfParams {
    /// Ignition (kindling) temperature, °C (default 900: Praxair / AWS, US Army manuals).
    pub ignition: f64,
    /// Temperature at which kerf walls melt, °C (default 1500: mild steel 1450–1520, handbooks).
    pub melt: f64,
    /// Below this the melt and slag in the kerf freeze, °C (default 1377: FeO melting point).
    pub freeze: f64,
    /// `u_ox`, oxygen-limited speed of the burning front, m/s (default 0.31, *calibrated*: the
    /// notes' supply limit over the jet's cross-section at η = 0.7, f_ox = 0.7 is 0.25 at
    /// 2.5 m³/h O2, so 0.31 is ≈3.1 m³/h; fitted with `heat_share` and `creep_back` in
    /// session 8 so that the fast cuts of the thicker plates are lost part-way, as in the
    /// paper — SIM_STATUS.md). Finite, > 0.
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
    /// `β`, share of the reaction heat that stays in the steel (default 0.797, *calibrated*:
    /// the notes' energy check has oxidation supplying most of the cutting heat; fitted so that
    /// the front sustains itself at chart speeds on every plate and at 3.2 cm/s on the 0.25 in
    /// plate, and at 3.2 cm/s on the thicker two only part of the way — the paper's 0.8 / 0.6.
    /// There the front can only just sustain itself, and where it goes out moves with a
    /// fraction of a percent of this share or of `burn_speed`: the paper's ratios hold as a
    /// distribution over runs (`SimRigParams::burn_spread`), not for every nearby constant.
    /// 0.77 (sessions 2–7) lost the fast cuts at 0.41 / 0.26; 0.80 keeps the 0.375 in one to
    /// the end on most runs).
    pub heat_share: f64,
    /// Weight of the cell below the burning one in sharing the reaction heat, against 1 for each
    /// neighbour beside it (default 3, *calibrated*: the jet drives the melt film, and its heat,
    /// down the front; with equal weights the front does not reach the bottom of a 0.5 in plate
    /// even at chart speeds).
    pub downward_weight: f64,
    /// Oxygen exposure `φ` at and above which the stream blows melt out of the kerf (default
    /// 0.2, *calibrated*: melt is left only where the jet and its drag have passed).
    pub clear_level: f64,
    /// Half-width of the kerf the deflected stream sweeps behind the front, m (default 1.5 mm:
    /// the notes' 1.5–3 mm kerf; the stream fills the kerf, not just the jet's width).
    pub swept_half_width: f64,
    /// Depth over which melt running down a kerf wall gives up `1 − 1/e` of its enthalpy
    /// excess over the wall, m (default 12 mm, *calibrated*: an estimate from the slow-cut wall
    /// temperatures puts it between ≈7 mm, where the runoff would freeze on the 0.25 in plate's
    /// hot walls, and ≈25 mm, where it would drain through the 0.5 in plate's cold lower walls;
    /// 11 mm also seals 1 mm at the start of the 0.5 in controlled cut, 13 mm leaves the slow
    /// 0.5 in cut at 0.89).
    pub chill_length: f64,
    /// How far behind its origin the melt creeps along the kerf before it runs down, m
    /// (default 4 mm, *calibrated*: the notes' re-seal estimate takes the wall 3 mm behind the
    /// torch, and 3 mm re-sealed the slow 0.5 in cut as the paper's 0.4 with `heat_share` 0.77;
    /// the hotter front of 0.797 keeps the walls molten longer, and 3–3.5 mm leave that cut at
    /// 0.8–0.9, 4 mm at 0.42 — SIM_STATUS.md, session 8).
    pub creep_back: f64,
    /// Thickness of the frozen skin that bridges the kerf, m (default 1 mm, two cells,
    /// *calibrated*: with one cell, isolated stations seal every other one and so does the
    /// start of the 0.5 in controlled cut).
    pub bridge_skin: f64,
    /// Depth of kerf over which frozen melt pools towards one bridge, m (default 0: as deep as
    /// `bridge_skin` is thick, the calibrated model). The pool is `⌈depth/dz⌉` layers, so it
    /// is as deep on grids whose layers divide it: with a skin thinner than a layer it would
    /// otherwise pool one layer, a depth that halves with the layer.
    pub bridge_depth: f64,
    /// How far along the kerf frozen runoff spreads either side of where it lands, m
    /// (triangular weights; default 1 mm: ¼, ½, ¼ over three stations on the default grid,
    /// the calibrated model). The seal compares the frozen melt of a station with the skin its
    /// gap needs, so this length sets how much of the runoff's station-to-station scatter
    /// reaches the seal: in session 10's grid-consistent configuration the slow 0.5 in cut
    /// seals every other station at 1 mm and in one stretch at 3 mm (SIM_STATUS.md). Finite,
    /// > 0.
    pub freeze_spread: f64,
    /// Cutting-oxygen flow, normal m³/h (default 0: unlimited, the calibrated model). When
    /// positive, the jet can oxidise at most `oxygen_use · ρ_O2 · flow / s_O` kg of iron per
    /// second (`s_O` = 0.287 kg O per kg Fe for FeO), taken from the top of the kerf down: the
    /// stream reaches the lower layers with what the upper ones left (notes, "oxygen-supply
    /// limit": `v_max ∝ 1/d`).
    pub oxygen_flow: f64,
    /// `η_O2`, share of the jet's oxygen that can react at the front (default 0.7, notes).
    pub oxygen_use: f64,
    /// Grid-consistent runoff (default false, the calibrated model: only the top layer's wall
    /// steel melts and runs off, and the melt exchanges heat with the wall cells' own
    /// temperatures). When true, molten wall steel of every layer runs off outside the stream,
    /// and the melt running down meets the wall's face temperature (extrapolated from the
    /// first two wall cells); and a wall whose face has melted sheds its molten layer — a
    /// volume, the cell's depth past the melting point with the temperature linear across
    /// it — before its mean is molten (runoff in physical volumes, not whole cells;
    /// SIM_STATUS.md, session 6, for what that does and does not change on a finer grid).
    pub physical_runoff: bool,
    /// Temperature at which the burnt steel leaves the kerf as slag, °C (default 0: off, the
    /// calibrated model, where a burnt cell takes whatever enthalpy it holds when it is
    /// removed). When positive, every kilogram burnt carries away the steel's enthalpy at
    /// this temperature (the tables', liquid above the melting range) and nothing else: what
    /// the burning cell held beyond that goes, with the reaction heat, to the steel below and
    /// beside it. How much heat the slag takes is then a mass times a physical enthalpy,
    /// independent of the grid, where a removed cell's own enthalpy depends on how much of
    /// the front's heat its width let it collect (SIM_STATUS.md, session 7). ≈1700 °C:
    /// molten slag, an estimate; with it `heat_share` 1 is the physical balance.
    pub slag_temperature: f64,
    /// Whether the stream clears a melting wall cell by the share of its top face inside the
    /// stream's reach (default false: by whether the cell's *centre* is inside, the calibrated
    /// model). The reach (`φ ≥ clear_level`, and the swept kerf behind the front) ends at a
    /// radius that a cell's centre resolves only to the cell: melt from the cut's front, just
    /// outside it, is most of a slow cut's runoff and differed 1.5× between grids
    /// (SIM_STATUS.md, session 10). With the share, that part of the melt leaves with the slag
    /// and the rest runs off, so the boundary is resolved to a fixed physical length
    /// (`CLEAR_SAMPLE`) on every grid. With `slag_runoff` the slag a burning cell leaves in the
    /// kerf is resolved the same way: the share of its top face outside the reach (and, with
    /// `slag_ahead_blown_out`, behind the jet's axis).
    pub clear_by_share: bool,
    /// Purity of the cutting oxygen as it leaves the tip, a fraction (default 0: off, the
    /// calibrated model, where the front burns at `u_ox·φ` wherever `φ > 1e-4`). When
    /// positive, `φ` is read as the share of jet gas in what reaches the steel, the rest air,
    /// so the oxygen there is `φ·P0 + 0.21·(1 − φ)` pure, and the front burns at
    /// `u_ox·max(0, 1 − 15·(P0 − purity))`: one point of purity lost costs ≈15 % of the
    /// cutting speed (AWS Welding Handbook, as quoted in SIM_STATUS.md, session 11), and,
    /// extrapolated linearly, nothing burns below ≈93 % (the handbook: below 95 % the cutting
    /// action disappears). An experiment: it confines burning to the jet's core, so
    /// `jet_radius` must be refitted with it.
    pub oxygen_purity: f64,
    /// Whether the stream blows out molten wall steel inside its reach (default false: the
    /// calibrated model, where molten steel in the stream stays until it burns). Without it,
    /// under `oxygen_purity` — which burns only in the jet's core — steel inside the reach but
    /// outside the core stays in place above the melting point (2000–2200 °C ahead of a slow
    /// ½ in cut, SIM_STATUS.md, session 11) and melts the steel beyond it. With it that melt
    /// leaves with the slag's heat: the melt-and-wash action of impure oxygen (AWS Welding
    /// Handbook).
    pub blow_out_melt: bool,
    /// Whether the slag of steel burnt outside the stream's reach runs into the kerf (default
    /// false: the calibrated model, where every kilogram burnt leaves the plate as it burns).
    /// Needs `slag_temperature`. The stream blows out only what it reaches; slag produced in
    /// the oxygen's tail beside and ahead of it — most of what a 0.2 cm/s cut burns, and a
    /// mass that agrees between the grids within 5 % on the 0.5 in plate (SIM_STATUS.md,
    /// session 11) — flows into the kerf behind the torch like runoff, at the slag's
    /// temperature, and freezes where the walls are cold: the notes' "slag re-welds to the
    /// kerf" and the re-seal the paper attributes to "creeping deposits of heated steel".
    /// It freezes as FeO and the iron blown out with it (`SLAG_SWELL` × the steel's volume).
    pub slag_runoff: bool,
    /// Whether, with `slag_runoff`, the slag of steel burnt **ahead** of the jet's axis is
    /// blown out too (default false: all slag outside the reach runs into the kerf). The
    /// oxygen's tail ahead of the axis lies in the stream's path: the jet arrives there
    /// within `r_j / v` and blows out what it finds, so only slag burnt beside and behind the
    /// axis — the tail the stream has passed — is left to run down the kerf. At 1.4 cm/s on
    /// the cold ½ in plate the slag of the tail ahead was enough to seal a controlled cut
    /// (SIM_STATUS.md, session 12).
    pub slag_ahead_blown_out: bool,
    /// Whether the seal is read from the frozen melt only when the cut is inspected (default
    /// false: the calibrated model, where a station seals during the cut as soon as its frozen
    /// melt amounts to the bridge, and the sealed cells then catch the melt that follows).
    /// When true the frozen melt collects over the whole cut and a station counts as sealed if
    /// it bridges the final kerf (same window and skin): the seal is then a smooth function of
    /// where the melt froze, without the feedback of an early seal — what the backlit plate
    /// shows, not when it closed.
    pub seal_at_inspection: bool,
    /// Whether melt and slag start down the wall from the middle of the layer they left
    /// (default false: from the layer below it, the calibrated model). A parcel leaves a cell
    /// over its whole height, so on average from its middle; starting it at the layer below
    /// skips the lower half of its own layer's wall — 0.6 mm with 1.15 mm layers, 0.4 mm with
    /// 0.79 mm ones — so a coarser grid's melt could freeze deeper. Measured, it moves the slow ½ in
    /// cut's seal by less than 0.01 (SIM_STATUS.md, session 13).
    pub descent_from_mid_layer: bool,
    /// Whether melt and slag run down the wall as a curtain over the height of the layer they
    /// left (default false): the parcel is split into equal parts about `DEPTH_BIN` high,
    /// each starting from its own depth in that layer, so where they freeze does not depend
    /// on where the grid puts the layer's middle or its bottom. It replaces
    /// `descent_from_mid_layer`.
    pub descent_as_curtain: bool,
    /// Whether, with `seal_at_inspection`, the bridge's window is exactly `bridge_depth` (or
    /// `bridge_skin`) deep (default false: `⌈depth/dz⌉` whole layers). The plate's layers are
    /// its thickness over a whole number, so a depth meant as whole layers on one grid is
    /// not on another: 2.38 mm is 3 layers of 1.15 mm — 3.46 mm — on a ½ in plate with
    /// 1.19 mm layers asked for, and the frozen melt a window holds grows with its depth
    /// (SIM_STATUS.md, session 13). With it the window ends at a layer's bottom, and its top
    /// layer counts by the share of it inside the depth, in the melt held and in the mean gap.
    pub exact_bridge_depth: bool,
    /// Whether, with `seal_at_inspection`, the gap the bridge must span counts what has
    /// burnt or run off of its two wall cells (default false: whole open cells). A kerf's
    /// width on the grid is a whole number of cells — 11 cells, 4.13 mm, on 0.375 mm cells
    /// where 0.25 mm cells give 15, 3.75 mm, for the same slow ½ in cut — while the part-burnt
    /// walls hold the rest of it. Measured, they add only ≈0.1 mm to that gap (SIM_STATUS.md,
    /// session 13).
    pub sub_cell_gap: bool,
    /// Whether, with `physical_runoff`, the wall's face temperature that runoff and slag meet
    /// is extrapolated from the first three wall cells (a quadratic; default false: a line
    /// through two). Beside a kerf the wall is heated at its face and the profile into it
    /// curves, so the line reads the face colder the coarser the cells, and the melt could
    /// freeze sooner on a coarse grid. Measured, it changes the slow ½ in cut's frozen melt by
    /// 1 % on 0.375 mm cells (SIM_STATUS.md, session 13).
    pub quadratic_face: bool,
    /// Whether, with a slag temperature, the burning steel holds no more than the slag's
    /// enthalpy (default false: the calibrated model, unbounded). A burning cell keeps its
    /// whole heat capacity until it burns through, over `dz / u_ox`, and its neighbours, which
    /// take the reaction heat, heat it all that time. So it can hold far more than liquid
    /// steel at the front's temperature, and it passes that on to the cells that burn next:
    /// a reservoir of heat that travels with the front and whose size the cell sets. In the
    /// slow ½ in cut the cells held 5.8 MJ/kg on average where they burnt through on
    /// 0.375 mm cells and 4.3 on 0.25 mm cells; steel at 1700 °C holds 1.41, and 2.25 at the
    /// tables' 3000 °C end (SIM_STATUS.md, session 14). Liquid steel above the slag's
    /// temperature is washed out by the stream with the slag: with this, each step a cell
    /// burns, what it holds above the slag's enthalpy leaves with the slag.
    pub front_at_slag_temperature: bool,
    /// Whether wall steel that melts leaves at the melting point's enthalpy (default false:
    /// with the cell's, or its molten layer's, mean). A cell beside a burning one takes
    /// 0.15–0.45 MJ/kg of reaction heat in one step on 0.79 mm layers, enough to carry it
    /// tens of degrees past the melting point before the step lets it go; the step is the
    /// grid's, so the melt of the top 2 mm left at 1530–1541 °C on 0.25 mm cells and
    /// 1509–1519 °C on 0.1875 mm cells, and froze 0.37 mm deeper (SIM_STATUS.md, session 17).
    /// With this the overshoot stays in the wall: a cell's in the cell behind it (or with the
    /// melt if there is none), a molten layer's in the rest of its cell.
    pub melt_at_melting_point: bool,
    /// Whether a cell at the kerf's edge also sheds the molten layer at its top face, the face
    /// the preheat flame heats (default false: only at its face toward the kerf; needs
    /// `physical_runoff` and the plate's `SurfaceModel::HalfCell`, whose face temperature
    /// `T_s` it reads). The flame's flux makes the top cell's temperature linear from `T_s` at
    /// its top to its mean at its middle, so the layer `½·(T_s − T_melt)/(T_s − T1)` of the
    /// cell deep has melted; the deeper of the two faces' layers leaves. Without it the top
    /// face melts only when the cell's mean does, and a thinner top cell's mean lies nearer
    /// the face: the front's top 1 mm ran off 83 / 105 / 149 mm³ on 0.375 / 0.25 / 0.1875 mm
    /// cells, most of it as whole cells (SIM_STATUS.md, session 18).
    pub top_face_melts: bool,
    /// Whether, with `top_face_melts`, a cell whose side and top faces have both melted sheds
    /// the two layers' union, `a + b − a·b` of the cell for layers `a` and `b` deep, the
    /// corner counted once (default false: the deeper of the two). A coarse cell's corner at
    /// the kerf's top edge is where both faces melt. The layers are taken as slabs across the
    /// cell (the corner the two linear profiles melt is smaller), and the union leaves with
    /// the deeper face's mean enthalpy. Needs `top_face_melts`.
    pub top_face_union: bool,
    /// Whether the stream's reach over a melting wall cell is read at the face the melt would
    /// leave through (default false: at the cell's centre, the calibrated model). The kerf's
    /// front advances a column at a time; the face it exposes lies half a cell closer to the
    /// jet than that column's centre, and the stream flowing down the front clears what melts
    /// on that face. Read at the centre, the column just exposed ahead of the front lies
    /// outside the reach for a moment on coarse cells, and its molten face runs off: the slow
    /// ½ in cut's front melt was 968 mm³ on 0.375 mm cells against 722 on 0.25 mm cells, 138
    /// of it from the front's middle (`|y| < 1 mm`), where the finer grid melted none
    /// (SIM_STATUS.md, session 14). With `clear_by_share` the share is taken along the face.
    pub reach_at_face: bool,
    /// Whether, with `seal_at_inspection`, the edge of the gap the bridge must span lies where
    /// the columns' burn depth reaches each layer (default false: at the face of the first
    /// solid cell, a whole number of cells). The oxygen burns each column down at its own
    /// rate, so how deep it burnt falls smoothly away from the kerf, and the same on every
    /// grid; the cells resolve where that depth reaches the bottom only to a cell, and the
    /// kerf's bottom width in steps of two: 4.13 mm on 0.375 mm cells where 0.25 mm cells give
    /// 3.75 mm in the slow ½ in cut, for a skin 10 % thicker (SIM_STATUS.md, session 14).
    /// With this each side's edge in a layer is where the burn depth, interpolated (log-linear)
    /// between the last open column and the first solid one, reaches the middle of the layer's
    /// part in the window. A column cut through goes on counting what the oxygen would burn of
    /// it. It replaces `sub_cell_gap`.
    pub edge_from_burn_depth: bool,
    /// Whether, with `seal_at_inspection`, frozen melt is held at the depth where it froze
    /// and the bridge's window of `bridge_depth` lies at any depth (default false: in the
    /// layer it froze in, and windows of whole layers). A parcel freezes where its enthalpy,
    /// falling towards each layer's wall, crosses the freezing point: a depth inside the
    /// layer. Binned by layer, a deposit that peaks within 1–2 mm is averaged over layers of
    /// 1.15 mm on a ½ in plate with 0.375 mm cells and resolved by layers of 0.79 mm with
    /// 0.25 mm cells, so the fullest window held 5.3 against 5.5 mm² per mm in the slow ½ in
    /// cut (SIM_STATUS.md, session 15). With this the deposit is kept in bins about
    /// `DEPTH_BIN` deep, the window slides a bin at a time, and each bin's gap is read at its
    /// own depth (with `edge_from_burn_depth`, the burn depth's edge there). It replaces
    /// `exact_bridge_depth`.
    pub deposit_at_freezing_depth: bool,
    /// How far beside a burning cell its reaction heat reaches, m (default 0: the next cell
    /// each way, the calibrated model). The film of burning steel passes its heat to the
    /// steel it wets, over a distance that is the flow's, not the grid's; given to the next
    /// cell alone, the heat reaches 0.375 mm into the wall on 0.375 mm cells and 0.19 mm on
    /// 0.1875 mm cells, and the columns beside a slow ½ in cut's kerf stall for want of
    /// ignition on the finer grid (SIM_STATUS.md, session 15). With this each way's share is
    /// spread evenly over the cells within the reach, up to the first open one. Finite, ≥ 0.
    pub reaction_reach: f64,
    /// How far below a burning cell its reaction heat reaches, m (default 0: the next cell
    /// down, the calibrated model); as `reaction_reach`, down the column. Finite, ≥ 0.
    pub reaction_depth: f64,
    /// How thick the film at a wall's face is that takes the reaction heat of a cell burning
    /// beside it, m (default 0: the heat goes into the cell's mean, the calibrated model).
    /// While a cell burns its heat is conducted only about `√(α·dz/u_ox)` ≈ 0.1–0.15 mm into
    /// the wall, thinner than every grid (SIM_STATUS.md, session 16), so what melts there is
    /// decided below the cell size. With this the heat each face neighbour takes is held in a
    /// film this thick at the face toward the burning cell, relaxing into the cell over
    /// `δ²/α`; when, at a burn beside it, the film has reached the melting point it leaves as a
    /// molten layer does (the stream blows out its share at that face, the rest runs off). The
    /// heat runoff gives a wall goes into its film too. A cell holds one film, whichever face
    /// the heat came through (a simplification: most cells have one face open). Needs
    /// `physical_runoff`. Finite, ≥ 0.
    pub reaction_film: f64,
    /// Volume of one drop of the melt that re-seals the kerf, m³ (default 0: the frozen melt
    /// is an even deposit, and a station seals exactly where it makes the skin). Melt runs
    /// down a kerf wall in drops, not as a film, and a plug of frozen melt is a few of them:
    /// a steady deposit near the skin it needs then seals a cut in patches, and how much of
    /// the path is sealed changes smoothly with the deposit instead of all at once where it
    /// crosses the skin (SIM_STATUS.md, session 19). With this and `seal_at_inspection`, a
    /// station's window seals where a Poisson number of drops, of mean its deposit per length
    /// times `freeze_spread`, makes its skin over the same length. Each plug `freeze_spread`
    /// long draws one quantile from the run's seed ([`Kerf::with_drop_seed`]) at its place
    /// along the plate, the same on every grid, which all its stations and windows share: an
    /// even deposit seals a plug whole, a deposit that varies along it may seal part of it.
    /// Needs `seal_at_inspection`. Finite, ≥ 0.
    pub melt_drop: f64,
}

impl Default for KerfParams {
    fn default() -> Self {
        Self {
            ignition: 900.0,
            melt: 1500.0,
            freeze: 1377.0,
            burn_speed: 0.31,
            jet_radius: 0.75e-3,
            drag_length: 1.0e-3,
            heat_of_oxidation: 4.87e6,
            oxidised_fraction: 0.7,
            heat_share: 0.797,
            downward_weight: 3.0,
            clear_level: 0.2,
            swept_half_width: 1.5e-3,
            chill_length: 12e-3,
            creep_back: 4e-3,
            bridge_skin: 1.0e-3,
            bridge_depth: 0.0,
            freeze_spread: 1.0e-3,
            oxygen_flow: 0.0,
            oxygen_use: 0.7,
            physical_runoff: false,
            slag_temperature: 0.0,
            clear_by_share: false,
            oxygen_purity: 0.0,
            blow_out_melt: false,
            slag_runoff: false,
            slag_ahead_blown_out: false,
            seal_at_inspection: false,
            descent_from_mid_layer: false,
            descent_as_curtain: false,
            exact_bridge_depth: false,
            sub_cell_gap: false,
            quadratic_face: false,
            front_at_slag_temperature: false,
            melt_at_melting_point: false,
            top_face_melts: false,
            top_face_union: false,
            reach_at_face: false,
            edge_from_burn_depth: false,
            deposit_at_freezing_depth: false,
            reaction_reach: 0.0,
            reaction_depth: 0.0,
            reaction_film: 0.0,
            melt_drop: 0.0,
        }
    }
}

impl KerfParams {
    /// How deep the bridge's window is, m: `bridge_depth`, or `bridge_skin` without one.
    fn window_depth(&self) -> f64 {
        if self.bridge_depth > 0.0 {
            self.bridge_depth
        } else {
            self.bridge_skin
        }
    }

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
        unit_interval("oxidised_fraction", self.oxidised_fraction)?;
        unit_interval("heat_share", self.heat_share)?;
        non_negative("downward_weight", self.downward_weight)?;
        non_negative("clear_level", self.clear_level)?;
        non_negative("swept_half_width", self.swept_half_width)?;
        positive("chill_length", self.chill_length)?;
        non_negative("creep_back", self.creep_back)?;
        positive("bridge_skin", self.bridge_skin)?;
        non_negative("bridge_depth", self.bridge_depth)?;
        positive("freeze_spread", self.freeze_spread)?;
        non_negative("oxygen_flow", self.oxygen_flow)?;
        unit_interval("oxygen_use", self.oxygen_use)?;
        non_negative("slag_temperature", self.slag_temperature)?;
        unit_interval("oxygen_purity", self.oxygen_purity)?;
        non_negative("reaction_reach", self.reaction_reach)?;
        non_negative("reaction_depth", self.reaction_depth)?;
        non_negative("reaction_film", self.reaction_film)?;
        non_negative("melt_drop", self.melt_drop)?;
        // The switches that act at the slag's temperature need one.
        if self.reaction_film > 0.0 && !self.physical_runoff {
            // Films shed part-cells at every depth, as molten layers do only with it.
            return Err(SimError::InvalidParameter {
                field: "reaction_film",
                value: self.reaction_film,
                reason: "needs physical_runoff",
            });
        }
        if self.melt_drop > 0.0 && !self.seal_at_inspection {
            // The drops are counted where the seal is read from the melt after the cut.
            return Err(SimError::InvalidParameter {
                field: "melt_drop",
                value: self.melt_drop,
                reason: "needs seal_at_inspection",
            });
        }
        if self.top_face_union && !self.top_face_melts {
            return Err(SimError::InvalidParameter {
                field: "top_face_union",
                value: 1.0,
                reason: "needs top_face_melts",
            });
        }
        if self.top_face_melts && !self.physical_runoff {
            // The top face's layer is a molten layer, which only physical runoff sheds.
            return Err(SimError::InvalidParameter {
                field: "top_face_melts",
                value: 1.0,
                reason: "needs physical_runoff",
            });
        }
        let needs_slag = [
            ("slag_runoff", self.slag_runoff),
            ("front_at_slag_temperature", self.front_at_slag_temperature),
        ];
        if let Some(&(field, _)) = needs_slag
            .iter()
            .find(|&&(_, on)| on && self.slag_temperature <= 0.0)
        {
            return Err(SimError::InvalidParameter {
                field,
                value: 1.0,
                reason: "needs a positive slag_temperature",
            });
        }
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

/// kg of oxygen per kg of iron burnt to FeO (stoichiometry, notes).
const OXYGEN_PER_IRON: f64 = 0.287;
/// Density of oxygen at 0 °C and 1 atm, kg/m³ (normal cubic metres).
const OXYGEN_DENSITY: f64 = 1.429;

const SOLID: u8 = 0;
const SEALED: u8 = 2;

/// The depth resolution, m, of frozen melt held at the depth where it froze
/// (`deposit_at_freezing_depth`): the bins are the largest no deeper than this that divide the
/// bridge's depth.
pub const DEPTH_BIN: f64 = 0.05e-3;

/// The smallest molten layer, as a fraction of the cell, that leaves a wall at once
/// (`physical_runoff`): thinner ones wait until they are this thick, so that every layer of a
/// slowly melting face does not run down as its own parcel.
const MIN_LAYER: f64 = 0.1;

/// The depth resolution, m, of [`Kerf::front_runoff_by_depth`].
pub const FRONT_DEPTH_BIN: f64 = 1e-3;

/// Oxygen's share of air, the gas the jet mixes with outside its core.
const AIR_OXYGEN: f64 = 0.21;
/// Cutting speed lost per unit of oxygen purity lost: 15 % per point (AWS Welding Handbook).
const SPEED_LOSS_PER_PURITY: f64 = 15.0;

/// Volume of frozen slag per volume of steel removed by burning (`slag_runoff`): the share
/// `f_ox` = 0.7 burnt to FeO (71.85 / 55.85 kg per kg Fe, density 5745 kg/m³: iron(II) oxide)
/// and the rest blown out as iron (7850 kg/m³): 0.7·1.2865·7850/5745 + 0.3.
const SLAG_SWELL: f64 = 0.7 * (71.85 / 55.85) * (7850.0 / 5745.0) + 0.3;

/// Spacing of the points at which `clear_by_share` samples a cell's top face, m: the stream's
/// reach is resolved to this length on every grid (10 × 10 points on 0.5 mm cells).
const CLEAR_SAMPLE: f64 = 50e-6;

/// Where a parcel runs down the wall ([`Kerf::descend`]): the station and the side of the
/// kerf, the layer it left, the first layer it passes, and in its own layer (chill, top, span).
#[derive(Debug, Clone, Copy)]
struct Descent {
    station: usize,
    side: std::cmp::Ordering,
    layer: usize,
    first: usize,
    own: (f64, f64, f64),
}

/// A cell of the burning front: column, layer, flat index and the fraction burning this step.
#[derive(Debug, Clone, Copy)]
struct Burning {
    ix: usize,
    iy: usize,
    iz: usize,
    i: usize,
    db: f64,
    /// Whether the column's centre lies outside the stream's clearing reach.
    outside: bool,
    /// The share of its slag left to run into the kerf (`slag_runoff`), 0 to 1.
    stays: f64,
}

/// The kerf state of every cell of a plate.
#[derive(Debug, Clone)]
pub struct Kerf {
    params: KerfParams,
    state: Vec<u8>,
    burnt: Vec<f64>,
    /// Frozen runoff collected per layer and station (`iz·nx + ix`), m³.
    frozen: Vec<f64>,
    /// With `deposit_at_freezing_depth`, the same per station and depth bin
    /// (`ix·depth_bins + k`), m³, and the bins' depth, m.
    frozen_at_depth: Vec<f64>,
    depth_bins: usize,
    depth_bin: f64,
    /// `nz`, the plate's layers (the rows of `frozen`).
    layers: usize,
    /// Wall cells that melted and ran off so far (whole cells opened by runoff).
    runoff_cells: u64,
    /// Melt that ran off so far, m³ (whole cells and, with `physical_runoff`, molten layers).
    runoff_volume: f64,
    /// The same by face.
    runoff_faces: RunoffFaces,
    /// Reaction heat released into the steel so far, J.
    reaction_heat: f64,
    /// The plate's cell size, m (the drag band's share of each column).
    cell: f64,
    /// Steel burnt so far, kg.
    burnt_mass: f64,
    /// Of it, burnt where the column's centre is outside the stream's clearing reach, kg.
    burnt_outside_reach: f64,
    /// Molten wall steel the stream blew out instead of letting it run off, m³.
    blown_out_volume: f64,
    /// Enthalpy the burnt steel carried out of the plate so far, J.
    slag_heat: f64,
    /// Of it, what burning cells held above the slag's enthalpy (`front_at_slag_temperature`), J.
    front_excess: f64,
    /// Enthalpy (J) and mass (kg) of the cells when they burnt through.
    through_enthalpy: f64,
    through_mass: f64,
    /// How deep the oxygen has burnt each column (`iy·nx + ix`), m: what burnt of its cells,
    /// and once it is through what the oxygen would have burnt of it since
    /// (`edge_from_burn_depth`).
    burn_depth: Vec<f64>,
    /// The seed the plugs of `melt_drop` draw their drops from.
    drop_seed: u64,
    /// Scratch: the cells burning this step (with an oxygen supply).
    front: Vec<Burning>,
    /// Scratch: the columns cut through under the oxygen this step, and the depth it would burn.
    through_columns: Vec<(usize, f64)>,
    /// Scratch: the cells that take a burning cell's reaction heat, and their weights.
    sharers: Vec<(usize, f64)>,
    /// Scratch: the heat a curtain of runoff gives the walls (`descent_as_curtain`).
    curtain_heat: Vec<(usize, f64)>,
    /// The front's runoff by the depth it left from ([`Kerf::front_runoff_by_depth`]).
    front_by_depth: FrontRunoff,
    /// Frozen melt deposited so far, m³ (before any seal used it).
    deposited: f64,
    /// With `reaction_film`, the reaction heat each cell holds in the film at its face, J per
    /// kg of the cell (part of its enthalpy), as of `film_time`; empty without a film.
    film: Vec<f64>,
    /// When each cell's film was last updated, s of kerf time.
    film_time: Vec<f64>,
    /// The kerf's own clock, s: the sum of its steps.
    time: f64,
    /// The current step's length, s.
    dt: f64,
}

/// The solid cells that take the reaction heat of the cell burning at `(ix, iy, iz)`, with
/// their weights (module docs): below, `downward_weight` in all, and beside, 1 each way; each
/// way's weight spread evenly over the cells within `reaction_depth` / `reaction_reach` of it
/// (at least the next cell), up to the first open one or the plate's edge.
fn reaction_sharers(
    plate: &Plate,
    (ix, iy, iz): (usize, usize, usize),
    p: &KerfParams,
    sharers: &mut Vec<(usize, f64)>,
) {
    sharers.clear();
    let (nx, ny, nz) = plate.dims();
    let (h, dz) = (plate.params().cell, plate.dz());
    // (step in x, y, z; the weight of the way; its reach; the cells' spacing)
    let ways = [
        ((0, 0, 1), p.downward_weight, p.reaction_depth, dz),
        ((1, 0, 0), 1.0, p.reaction_reach, h),
        ((-1, 0, 0), 1.0, p.reaction_reach, h),
        ((0, 1, 0), 1.0, p.reaction_reach, h),
        ((0, -1, 0), 1.0, p.reaction_reach, h),
    ];
    for ((sx, sy, sz), weight, reach, spacing) in ways {
        let cells = if reach > spacing {
            (reach / spacing - 1e-9).ceil() as usize
        } else {
            1
        };
        for k in 1..=cells {
            let at = |c: usize, s: isize, n: usize| {
                c.checked_add_signed(s * k as isize).filter(|&c| c < n)
            };
            let Some(j) = at(ix, sx, nx)
                .zip(at(iy, sy, ny))
                .zip(at(iz, sz, nz))
                .and_then(|((x, y), z)| plate.index(x, y, z))
                .filter(|&j| !plate.is_open(j))
            else {
                break;
            };
            // The share of the reach this cell's span covers.
            let share = if cells == 1 {
                1.0
            } else {
                ((k as f64 * spacing).min(reach) - (k - 1) as f64 * spacing) / reach
            };
            sharers.push((j, weight * share));
        }
    }
}

/// Melt that ran off the kerf, m³, by the face of the cell it left through: the first of its
/// neighbours ahead (+x), behind (−x), beside (±y) and above that is open (SIM_STATUS.md,
/// session 10: at 0.2 cm/s most of it comes from the cut's front).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunoffFaces {
    /// From a cell with the kerf behind it (−x): the cut's front, ahead of the stream's reach.
    pub front: f64,
    /// From a cell with the kerf ahead of it (+x): the kerf's start.
    pub start: f64,
    /// From a cell with the kerf beside it (±y): the kerf's walls.
    pub walls: f64,
    /// From a cell with the kerf above it: the floor of a notch not yet through.
    pub floor: f64,
}

/// Melt that ran off the cut's front ([`RunoffFaces::front`]) by the depth it left from, in
/// bins [`FRONT_DEPTH_BIN`] deep from the top; each parcel is spread over the bins its layer
/// spans, so the bins mean the same on every grid. Volumes in m³.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrontRunoff {
    /// All of it.
    pub ran_off: Vec<f64>,
    /// Of it, what left as whole cells (the cell's mean molten) rather than molten layers.
    pub whole_cells: Vec<f64>,
    /// Of it, what froze in the kerf (its share of the parcels' frozen melt).
    pub froze: Vec<f64>,
}

impl FrontRunoff {
    fn new(depth: f64) -> Self {
        let bins = ((depth / FRONT_DEPTH_BIN - 1e-9).ceil().max(1.0)) as usize;
        Self {
            ran_off: vec![0.0; bins],
            whole_cells: vec![0.0; bins],
            froze: vec![0.0; bins],
        }
    }

    /// A parcel of `volume` from the depths `(top, bottom)`, m, of which `froze` froze.
    fn add(&mut self, (top, bottom): (f64, f64), volume: f64, froze: f64, whole: bool) {
        let span = bottom - top;
        if span <= 0.0 {
            return;
        }
        let first = (top / FRONT_DEPTH_BIN) as usize;
        let last = ((bottom / FRONT_DEPTH_BIN).ceil() as usize).min(self.ran_off.len());
        for k in first..last {
            let (lo, hi) = (k as f64 * FRONT_DEPTH_BIN, (k + 1) as f64 * FRONT_DEPTH_BIN);
            let share = (hi.min(bottom) - lo.max(top)).max(0.0) / span;
            let bins = [
                (self.ran_off.get_mut(k), volume),
                (self.froze.get_mut(k), froze),
                (
                    self.whole_cells.get_mut(k),
                    if whole { volume } else { 0.0 },
                ),
            ];
            for (bin, v) in bins {
                if let Some(bin) = bin {
                    *bin += share * v;
                }
            }
        }
    }
}

impl RunoffFaces {
    /// All of it, m³ (equals [`Kerf::runoff_volume`]).
    pub fn total(&self) -> f64 {
        self.front + self.start + self.walls + self.floor
    }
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
    /// How deep the kerf is open from the top on the path, m: the plate's thickness where it
    /// is open through every layer, whether or not frozen melt bridges it at inspection.
    /// A station that is not through for want of depth failed to penetrate, not re-sealed.
    pub depth: f64,
}

/// The frozen melt a station holds in a window of layers and the skin that bridges its kerf
/// there ([`Kerf::bridges`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bridge {
    /// Frozen melt collected in the window, m³.
    pub held: f64,
    /// The skin `bridge_skin` thick across the window's mean gap, one station long, m³.
    pub skin: f64,
}

impl Bridge {
    /// `held / skin`: at least 1 bridges the kerf (0 with no gap to bridge).
    pub fn margin(&self) -> f64 {
        if self.skin > 0.0 {
            self.held / self.skin
        } else {
            0.0
        }
    }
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

    /// Std / mean of the through-kerf width over the stations that are cut (0 if none).
    pub fn width_cv(&self) -> f64 {
        let mean = self.mean_width();
        let cut: Vec<f64> = self
            .stations
            .iter()
            .filter(|s| s.through)
            .map(|s| s.width)
            .collect();
        if cut.is_empty() || mean <= 0.0 {
            return 0.0;
        }
        let var = cut.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / cut.len() as f64;
        var.sqrt() / mean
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
    /// The same kerf whose plugs of melt draw their drops (`melt_drop`) from `seed`: the
    /// rig's seed, so that each run of a rig re-seals in its own patches.
    #[must_use]
    pub fn with_drop_seed(mut self, seed: u64) -> Self {
        self.drop_seed = seed;
        self
    }

    /// An uncut plate's kerf state.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for parameters out of range.
    pub fn new(params: KerfParams, plate: &Plate) -> Result<Self, SimError> {
        params.validate()?;
        if params.top_face_melts
            && plate.params().surface == crate::thermal::SurfaceModel::CellCentre
        {
            // Without a face temperature the top face is the cell's mean: nothing to read.
            return Err(SimError::InvalidParameter {
                field: "top_face_melts",
                value: 1.0,
                reason: "needs the plate's half-cell surface (SurfaceModel::HalfCell)",
            });
        }
        let (nx, ny, nz) = plate.dims();
        let n = nx * ny * nz;
        let film_cells = if params.reaction_film > 0.0 { n } else { 0 };
        let depth = params.window_depth();
        let depth_bin = depth / (depth / DEPTH_BIN).ceil().max(1.0);
        let depth_bins = if params.deposit_at_freezing_depth {
            ((nz as f64 * plate.dz() / depth_bin - 1e-9).ceil().max(1.0)) as usize
        } else {
            0
        };
        Ok(Self {
            params,
            state: vec![SOLID; n],
            burnt: vec![0.0; n],
            frozen: vec![0.0; nx * nz],
            frozen_at_depth: vec![0.0; nx * depth_bins],
            depth_bins,
            depth_bin,
            layers: nz,
            runoff_cells: 0,
            runoff_volume: 0.0,
            runoff_faces: RunoffFaces::default(),
            reaction_heat: 0.0,
            burnt_mass: 0.0,
            burnt_outside_reach: 0.0,
            blown_out_volume: 0.0,
            slag_heat: 0.0,
            front_excess: 0.0,
            through_enthalpy: 0.0,
            through_mass: 0.0,
            cell: plate.params().cell,
            burn_depth: vec![0.0; nx * ny],
            drop_seed: 0,
            front: Vec::new(),
            through_columns: Vec::new(),
            sharers: Vec::new(),
            curtain_heat: Vec::new(),
            front_by_depth: FrontRunoff::new(nz as f64 * plate.dz()),
            deposited: 0.0,
            film: vec![0.0; film_cells],
            film_time: vec![0.0; film_cells],
            time: 0.0,
            dt: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &KerfParams {
        &self.params
    }

    /// Wall cells that melted and ran off down the kerf so far.
    pub fn runoff_cells(&self) -> u64 {
        self.runoff_cells
    }

    /// Melt that ran off down the kerf so far, m³: whole cells and, with
    /// [`KerfParams::physical_runoff`], the molten layers of walls whose face melted.
    pub fn runoff_volume(&self) -> f64 {
        self.runoff_volume
    }

    /// [`runoff_volume`](Self::runoff_volume) by the face it left through.
    pub fn runoff_faces(&self) -> RunoffFaces {
        self.runoff_faces
    }

    /// The front's part of [`runoff_faces`](Self::runoff_faces) by the depth it left from,
    /// and how much of it froze: a probe of where the grids part (SIM_STATUS.md, session 18).
    pub fn front_runoff_by_depth(&self) -> &FrontRunoff {
        &self.front_by_depth
    }

    /// Reaction heat released into the steel so far, J.
    pub fn reaction_heat(&self) -> f64 {
        self.reaction_heat
    }

    /// Steel burnt so far, kg.
    pub fn burnt_mass(&self) -> f64 {
        self.burnt_mass
    }

    /// Of [`burnt_mass`](Self::burnt_mass), what burnt where the column's centre lies outside
    /// the stream's clearing reach (`φ < clear_level`: the oxygen's Gaussian tail ahead of
    /// and beside the jet), kg. A probe: the slag of that steel is produced where the stream
    /// does not blow it out.
    pub fn burnt_outside_reach(&self) -> f64 {
        self.burnt_outside_reach
    }

    /// Molten wall steel the stream blew out with the slag instead of letting it run off, m³:
    /// the share of a melting cell inside the reach ([`KerfParams::clear_by_share`]), and with
    /// [`KerfParams::blow_out_melt`] molten cells wholly inside it.
    pub fn blown_out_volume(&self) -> f64 {
        self.blown_out_volume
    }

    /// Enthalpy the burnt steel carried out of the plate so far, J: each removed cell's own
    /// (the calibrated model) or, with [`KerfParams::slag_temperature`], the slag's; and where
    /// a column's last sliver burns with no steel left beside or below it, that sliver's
    /// enthalpy and its reaction heat, both blown out (so that the plate gains
    /// [`reaction_heat`](Self::reaction_heat) less this).
    pub fn slag_heat(&self) -> f64 {
        self.slag_heat
    }

    /// Of [`slag_heat`](Self::slag_heat), what the burning cells held above the slag's
    /// enthalpy and washed out with it, J (0 unless
    /// [`KerfParams::front_at_slag_temperature`]).
    pub fn front_excess_heat(&self) -> f64 {
        self.front_excess
    }

    /// Mean specific enthalpy the burning cells held when they burnt through, J/kg (0 before
    /// any has): what a removed cell passes on to its neighbours with a slag temperature, or
    /// takes out without one.
    pub fn burnt_through_enthalpy(&self) -> f64 {
        if self.through_mass > 0.0 {
            self.through_enthalpy / self.through_mass
        } else {
            0.0
        }
    }

    /// Frozen runoff collected and not yet used by a seal, m³.
    pub fn frozen_volume(&self) -> f64 {
        self.frozen.iter().sum()
    }

    /// [`frozen_volume`](Self::frozen_volume) by layer, from the top, m³: where the runoff
    /// froze (a probe of the seal's grid dependence, SIM_STATUS.md session 10).
    pub fn frozen_by_layer(&self) -> Vec<f64> {
        let nx = self.frozen.len() / self.layers.max(1);
        self.frozen
            .chunks(nx.max(1))
            .map(|layer| layer.iter().sum())
            .collect()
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
        // ... and, deflected by the front, runs back along the kerf (drag) over a band
        // `2·r_j` wide: each column in the share of its width inside the band, so that the band
        // is as wide on every grid (at 0.5 mm cells every column is wholly in or out of it).
        let h = self.cell;
        let inside = ((r - (dy.abs() - 0.5 * h)) / h).clamp(0.0, 1.0);
        // Rounding must not split a column that lies on the band's edge.
        let inside = if inside > 1.0 - 1e-9 { 1.0 } else { inside };
        let drag = if dx < 0.0 && inside > 1e-9 {
            inside * (dx / self.params.drag_length).exp()
        } else {
            0.0
        };
        spread.max(drag)
    }

    /// Whether the oxygen stream clears melt at `(x, y)`: exposure at or above `clear_level`.
    fn in_jet(&self, jet: &Jet, x: f64, y: f64) -> bool {
        self.in_reach(jet, x, y, self.exposure(jet, x, y))
    }

    /// [`in_jet`](Self::in_jet) with the exposure `phi` at `(x, y)` already known.
    fn in_reach(&self, jet: &Jet, x: f64, y: f64, phi: f64) -> bool {
        if !jet.oxygen {
            return false;
        }
        let p = &self.params;
        let (dx, dy) = (x - jet.x, y - jet.y);
        // Behind the front the deflected stream fills the kerf, wider than the jet.
        let swept = dx < 0.0
            && dy.abs() <= p.swept_half_width
            && (dx / p.drag_length).exp() >= p.clear_level;
        swept || phi >= p.clear_level
    }

    /// The front's oxidation rate at exposure `phi`, as a share of `u_ox`: `φ` itself, or
    /// with [`KerfParams::oxygen_purity`] the purity law.
    fn oxidation_factor(&self, phi: f64) -> f64 {
        let p0 = self.params.oxygen_purity;
        if p0 <= 0.0 {
            return phi;
        }
        let purity = phi * p0 + AIR_OXYGEN * (1.0 - phi);
        (1.0 - SPEED_LOSS_PER_PURITY * (p0 - purity)).clamp(0.0, 1.0)
    }

    /// The share of column `(ix, iy)`'s top face that the stream clears (`clear_by_share`):
    /// points `CLEAR_SAMPLE` apart, each inside the reach when its own exposure — the jet's
    /// Gaussian, or behind the front the drag within the swept kerf — is at or above
    /// `clear_level`. Without `clear_by_share`, 1 or 0 by the column's centre.
    fn cleared_share(&self, plate: &Plate, jet: &Jet, ix: usize, iy: usize) -> f64 {
        let (x, y) = plate.cell_center(ix, iy);
        if !self.params.clear_by_share {
            return if self.in_jet(jet, x, y) { 1.0 } else { 0.0 };
        }
        if !jet.oxygen {
            return 0.0;
        }
        self.face_share(x, y, |px, py| self.point_in_reach(jet, px, py))
    }

    /// The share of column `(ix, iy)` the stream clears where molten steel leaves through
    /// `face`: at that face with `reach_at_face`, else over the column's top.
    fn cleared_at(&self, plate: &Plate, jet: &Jet, ix: usize, iy: usize, face: usize) -> f64 {
        if self.params.reach_at_face {
            self.cleared_face_share(plate, jet, ix, iy, face)
        } else {
            self.cleared_share(plate, jet, ix, iy)
        }
    }

    /// [`cleared_share`](Self::cleared_share) read at the exposed face `face` of column
    /// `(ix, iy)` (`reach_at_face`; `face` as in `melt_and_run_off`: ahead, behind, the two
    /// sides, above): at the face's midpoint, or with `clear_by_share` the share of points
    /// `CLEAR_SAMPLE` apart along it. The face above is the column's top face.
    fn cleared_face_share(
        &self,
        plate: &Plate,
        jet: &Jet,
        ix: usize,
        iy: usize,
        face: usize,
    ) -> f64 {
        let (x, y) = plate.cell_center(ix, iy);
        let h = self.cell;
        // The face's midpoint, and the direction along it.
        let ((fx, fy), along) = match face {
            0 => ((x + 0.5 * h, y), (0.0, 1.0)),
            1 => ((x - 0.5 * h, y), (0.0, 1.0)),
            2 => ((x, y + 0.5 * h), (1.0, 0.0)),
            3 => ((x, y - 0.5 * h), (1.0, 0.0)),
            _ => return self.cleared_share(plate, jet, ix, iy),
        };
        if !self.params.clear_by_share {
            return if self.in_jet(jet, fx, fy) { 1.0 } else { 0.0 };
        }
        if !jet.oxygen {
            return 0.0;
        }
        let k = self.samples().count();
        let hits = self
            .samples()
            .filter(|&s| self.point_in_reach(jet, fx + s * along.0, fy + s * along.1))
            .count();
        hits as f64 / k as f64
    }

    /// Whether the point `(px, py)` of the surface lies inside the stream's reach: the jet's
    /// Gaussian at or above `clear_level`, or behind the front the drag within the swept kerf.
    fn point_in_reach(&self, jet: &Jet, px: f64, py: f64) -> bool {
        let p = &self.params;
        let r = p.jet_radius;
        let band = p.swept_half_width.max(r);
        let (dx, dy) = (px - jet.x, py - jet.y);
        let spread = (-(dx * dx + dy * dy) / (2.0 * r * r)).exp();
        let drag = dx < 0.0 && dy.abs() <= band && (dx / p.drag_length).exp() >= p.clear_level;
        drag || spread >= p.clear_level
    }

    /// The share of the top face of the column centred at `(x, y)` where `test` holds, on
    /// points `CLEAR_SAMPLE` apart (at most 64 × 64).
    fn face_share(&self, x: f64, y: f64, test: impl Fn(f64, f64) -> bool) -> f64 {
        let k = self.samples().count();
        let hits = self
            .samples()
            .flat_map(|a| self.samples().map(move |b| (a, b)))
            .filter(|&(a, b)| test(x + a, y + b))
            .count();
        hits as f64 / (k * k) as f64
    }

    /// Offsets across a cell from its centre, m: the midpoints of at most 64 equal parts about
    /// `CLEAR_SAMPLE` long, the points the stream's reach is sampled at.
    fn samples(&self) -> impl Iterator<Item = f64> + Clone {
        let h = self.cell;
        let k = ((h / CLEAR_SAMPLE).ceil() as usize).clamp(1, 64);
        let step = h / k as f64;
        (0..k).map(move |a| -0.5 * h + (a as f64 + 0.5) * step)
    }

    /// The share of a burning column's slag left to run into the kerf (`slag_runoff`): none
    /// inside the stream's reach or, with `slag_ahead_blown_out`, ahead of the jet's axis —
    /// by the column's centre (`outside` it is outside the reach), or with `clear_by_share` by
    /// the share of its top face, so that the split is resolved to `CLEAR_SAMPLE` on every
    /// grid.
    fn slag_left(&self, jet: &Jet, x: f64, y: f64, outside: bool) -> f64 {
        let p = &self.params;
        if !p.slag_runoff {
            return 0.0;
        }
        let left_at = |px: f64| !(p.slag_ahead_blown_out && px > jet.x);
        if !p.clear_by_share {
            return if outside && left_at(x) { 1.0 } else { 0.0 };
        }
        self.face_share(x, y, |px, py| {
            left_at(px) && !self.point_in_reach(jet, px, py)
        })
    }

    /// Advances the oxidation and the kerf by `dt` s, after a thermal step.
    ///
    /// ```
    /// use oxycut_sim::{kerf::{Jet, Kerf, KerfParams}, thermal::{Plate, PlateParams}};
    /// let mut plate = Plate::new(PlateParams { length: 0.01, width: 0.006, ..PlateParams::default() })?;
    /// let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
    /// kerf.step(&mut plate, 1e-3, &Jet { x: 0.005, y: 0.0, oxygen: true })?; // cold: no burning
    /// assert_eq!(kerf.burnt_mass(), 0.0);
    /// # Ok::<(), oxycut_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite `dt`.
    pub fn step(&mut self, plate: &mut Plate, dt: f64, jet: &Jet) -> Result<(), SimError> {
        non_negative("dt", dt)?;
        self.time += dt;
        self.dt = dt;
        self.burn(plate, dt, jet);
        self.melt_and_run_off(plate, jet);
        Ok(())
    }

    fn burn(&mut self, plate: &mut Plate, dt: f64, jet: &Jet) {
        if !jet.oxygen {
            return;
        }
        let p = self.params;
        let (nx, ny, nz) = plate.dims();
        let h = plate.params().cell;
        let cell_mass = crate::steel::DENSITY * h * h * plate.dz();
        let reach_back = 8.0 * p.drag_length;
        let lo = (((jet.x - reach_back) / h).floor().max(0.0)) as usize;
        let hi = ((((jet.x + p.jet_radius) / h).ceil().max(0.0)) as usize).min(nx);
        let rate = p.burn_speed * dt / plate.dz();
        let heat_per_burnt = p.heat_share * p.oxidised_fraction * p.heat_of_oxidation;
        // With an oxygen supply the step's front is gathered first and burns from the top
        // down; without one each column burns as it is found (the calibrated model's order).
        let limited = p.oxygen_flow > 0.0;
        let mut front = std::mem::take(&mut self.front);
        front.clear();
        let mut through_columns = std::mem::take(&mut self.through_columns);
        through_columns.clear();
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
                    if p.edge_from_burn_depth {
                        let depth = rate * self.oxidation_factor(phi) * plate.dz();
                        through_columns.push((iy * nx + ix, depth));
                    }
                    continue;
                };
                match self.state.get(i).copied() {
                    // Melt, and frozen melt, that the jet reaches burns like the steel it came
                    // from (the jet re-cuts dross).
                    Some(SEALED) if self.in_reach(jet, x, y, phi) => {
                        if let Some(s) = self.state.get_mut(i) {
                            *s = SOLID;
                        }
                    }
                    Some(SOLID) => {}
                    _ => continue,
                }
                if plate.face_temperature(i) < p.ignition {
                    continue;
                }
                let left = 1.0 - self.burnt.get(i).copied().unwrap_or(1.0);
                let outside = !self.in_reach(jet, x, y, phi);
                let burning = Burning {
                    ix,
                    iy,
                    iz,
                    i,
                    db: (rate * self.oxidation_factor(phi)).min(left),
                    outside,
                    stays: self.slag_left(jet, x, y, outside),
                };
                if limited {
                    front.push(burning);
                } else {
                    self.burn_cell(plate, jet, burning, heat_per_burnt, cell_mass);
                }
            }
        }
        if limited {
            // The oxygen reaches the front from the top: each layer burns with what the
            // layers above left, a layer short of it in proportion to each cell's demand.
            front.sort_by_key(|b| b.iz);
            let oxygen_per_burnt = p.oxidised_fraction * OXYGEN_PER_IRON * cell_mass;
            let mut oxygen = p.oxygen_use * OXYGEN_DENSITY * p.oxygen_flow / 3600.0 * dt;
            let mut deepest_share = 1.0;
            for layer in front.chunk_by_mut(|a, b| a.iz == b.iz) {
                let need = layer.iter().map(|b| b.db).sum::<f64>() * oxygen_per_burnt;
                let share = if need > oxygen { oxygen / need } else { 1.0 };
                oxygen = (oxygen - need).max(0.0);
                deepest_share = share;
                for b in layer {
                    b.db *= share;
                }
            }
            for &burning in &front {
                self.burn_cell(plate, jet, burning, heat_per_burnt, cell_mass);
            }
            // A column cut through would burn deeper at the rate the deepest layer burnt.
            for (_, depth) in &mut through_columns {
                *depth *= deepest_share;
            }
        }
        for &(column, depth) in &through_columns {
            if let Some(d) = self.burn_depth.get_mut(column) {
                *d += depth;
            }
        }
        self.front = front;
        self.through_columns = through_columns;
    }

    /// Burns the fraction `db` of one cell: its reaction heat (`heat_per_burnt` J per kg of
    /// the cell burnt) goes to the steel below and beside it (module docs); a cell burnt
    /// through is removed. With a slag temperature the burnt part leaves with the slag's
    /// enthalpy, and a cell burnt through leaves its own to the same neighbours.
    fn burn_cell(
        &mut self,
        plate: &mut Plate,
        jet: &Jet,
        b: Burning,
        heat_per_burnt: f64,
        cell_mass: f64,
    ) {
        let Burning {
            ix,
            iy,
            iz,
            i,
            db,
            outside,
            stays,
        } = b;
        if db <= 0.0 || plate.is_open(i) {
            return;
        }
        let (nx, _, _) = plate.dims();
        let p = self.params;
        if let Some(burnt) = self.burnt.get_mut(i) {
            *burnt += db;
        }
        if let Some(d) = self.burn_depth.get_mut(iy * nx + ix) {
            *d += db * plate.dz();
        }
        let through = self.burnt.get(i).copied().unwrap_or(0.0) >= 1.0 - 1e-12;
        self.burnt_mass += db * cell_mass;
        if outside {
            self.burnt_outside_reach += db * cell_mass;
        }
        let released = heat_per_burnt * db; // J per kg of this cell
        let mut heat = released;
        self.reaction_heat += released * cell_mass;
        let mut e_cell = plate.enthalpy_at(i);
        if p.front_at_slag_temperature {
            // Steel above the slag's temperature at the front is liquid in the stream: it
            // leaves with the slag.
            let cap = plate.tables().enthalpy(p.slag_temperature);
            if e_cell > cap {
                plate.add_energy(i, cap - e_cell);
                self.slag_heat += (e_cell - cap) * cell_mass;
                self.front_excess += (e_cell - cap) * cell_mass;
                e_cell = cap;
            }
        }
        if through {
            self.through_enthalpy += e_cell * cell_mass;
            self.through_mass += cell_mass;
        }
        // J per kg of this cell that leave the plate with the slag.
        let slag = if p.slag_temperature > 0.0 {
            let slag = plate.tables().enthalpy(p.slag_temperature) * db;
            heat += if through { e_cell - slag } else { -slag };
            slag
        } else if through {
            e_cell
        } else {
            0.0
        };
        // The reaction's melt film runs down and along the front: the heat goes to the steel
        // below and beside the burning cell, which itself is being removed; to the cell alone
        // when nothing else is left.
        let mut sharers = std::mem::take(&mut self.sharers);
        reaction_sharers(plate, (ix, iy, iz), &p, &mut sharers);
        let total: f64 = sharers.iter().map(|&(_, w)| w).sum();
        if total > 0.0 {
            for &(j, w) in &sharers {
                plate.add_energy(j, heat * w / total);
            }
        }
        // With a film, the face neighbours beside hold their share at the face toward this
        // cell (`face` as in `melt_and_run_off`, seen from the neighbour).
        let mut films = [None; 4];
        if !self.film.is_empty() && total > 0.0 {
            let (nx, ny, _) = plate.dims();
            let beside = [
                ((ix + 1 < nx).then_some(ix + 1).map(|x| (x, iy)), 1),
                (ix.checked_sub(1).map(|x| (x, iy)), 0),
                ((iy + 1 < ny).then_some(iy + 1).map(|y| (ix, y)), 3),
                (iy.checked_sub(1).map(|y| (ix, y)), 2),
            ];
            for (slot, (at, face)) in films.iter_mut().zip(beside) {
                let Some((jx, jy)) = at else { continue };
                let Some(j) = plate.index(jx, jy, iz) else {
                    continue;
                };
                if let Some(&(_, w)) = sharers.iter().find(|&&(s, _)| s == j) {
                    self.add_to_film(plate, j, heat * w / total, true);
                    *slot = Some(((jx, jy, iz), j, face));
                }
            }
        }
        self.sharers = sharers;
        if total <= 0.0 {
            // The last sliver of a column: nothing is left to hold it or to take the heat,
            // the jet blows it out with the slag — its enthalpy and the reaction's heat.
            self.slag_heat += (e_cell + released) * cell_mass;
            self.open(plate, i);
            return;
        }
        if stays > 0.0 && slag > 0.0 {
            // Outside the stream's reach, and not in its path, the slag is not blown out: it
            // runs into the kerf.
            let left = self.run_down(plate, (ix, iy, iz), slag / db, db * stays, SLAG_SWELL);
            self.slag_heat += (left * stays * db + slag * (1.0 - stays)) * cell_mass;
        } else {
            self.slag_heat += slag * cell_mass;
        }
        if through {
            self.open(plate, i);
        }
        for (at, j, face) in films.into_iter().flatten() {
            self.shed_film(plate, jet, at, j, face);
        }
    }

    /// Adds `de` J/kg of heat to cell `j`'s face film (`reaction_film`). The film's heat relaxes
    /// into the cell over `τ = δ²/α`: what it held since it was last set by `exp(−Δt/τ)`, and
    /// heat released evenly `over_the_step` (the reaction's) by `(τ/dt)·(1 − exp(−dt/τ))`, so
    /// that a steady flux holds `flux·τ` in the film whatever the step (the grid sets the
    /// step); heat that arrives at once (runoff's) whole.
    fn add_to_film(&mut self, plate: &Plate, j: usize, de: f64, over_the_step: bool) {
        let tau = self.film_tau(plate, j);
        let (now, dt) = (self.time, self.dt);
        let kept = if over_the_step && dt > 0.0 {
            tau / dt * -(-dt / tau).exp_m1()
        } else {
            1.0
        };
        if let (Some(f), Some(since)) = (self.film.get_mut(j), self.film_time.get_mut(j)) {
            *f = (*f * (-(now - *since) / tau).exp() + de * kept).max(0.0);
            *since = now;
        }
    }

    /// How long cell `j`'s face film takes to relax into the cell, s: `δ²/α` at the cell's
    /// temperature.
    fn film_tau(&self, plate: &Plate, j: usize) -> f64 {
        let delta = self.params.reaction_film;
        let t = plate.temperature_at(j);
        let tables = plate.tables();
        let c = 0.5 * (tables.enthalpy(t + 1.0) - tables.enthalpy(t - 1.0));
        let alpha = tables.conductivity(t) / (crate::steel::DENSITY * c.max(f64::MIN_POSITIVE));
        (delta * delta / alpha.max(f64::MIN_POSITIVE)).max(f64::MIN_POSITIVE)
    }

    /// The specific enthalpy at wall cell `j`'s face, `e_face` read from the cells' means,
    /// with what its face film holds now (`reaction_film`): the film, `δ/h` of the cell, is
    /// `F·(h/δ − 1)` above the mean that already counts its heat `F`.
    fn with_film(&self, plate: &Plate, j: usize, e_face: f64) -> f64 {
        let (Some(&f), Some(&since)) = (self.film.get(j), self.film_time.get(j)) else {
            return e_face;
        };
        if f <= 0.0 {
            return e_face;
        }
        let held = f * (-(self.time - since) / self.film_tau(plate, j)).exp();
        let layer = self.film_layer(j);
        if layer <= 0.0 {
            return e_face;
        }
        e_face + held * (1.0 / layer - 1.0)
    }

    /// The share of cell `j` its face film is: `δ/h`, at most what is left of the cell.
    fn film_layer(&self, j: usize) -> f64 {
        let gone = self.burnt.get(j).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        (self.params.reaction_film / self.cell).min(1.0 - gone)
    }

    /// Empties cell `j`'s face film (its face has left).
    fn clear_film(&mut self, j: usize) {
        if let Some(f) = self.film.get_mut(j) {
            *f = 0.0;
        }
    }

    /// Sheds cell `j`'s face film (`reaction_film`) if it has reached the melting point: the
    /// film, `δ/h` of the cell, holds the film's heat above the rest of the cell's enthalpy;
    /// it leaves through `face` as a molten layer does (`shed`), and takes that heat with it.
    /// In the stream (all of the face cleared) molten steel keeps burning, so it stays.
    fn shed_film(
        &mut self,
        plate: &mut Plate,
        jet: &Jet,
        (ix, iy, iz): (usize, usize, usize),
        j: usize,
        face: usize,
    ) {
        let p = self.params;
        let Some(&film) = self.film.get(j) else {
            return;
        };
        if film <= 0.0 || plate.is_open(j) {
            return;
        }
        let left = 1.0 - self.burnt.get(j).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        let layer = self.film_layer(j);
        if layer <= 0.0 {
            return;
        }
        let e_cell = plate.enthalpy_at(j);
        let mut e_film = e_cell - film + film / layer;
        if plate.tables().temperature(e_film) < p.melt {
            return;
        }
        if p.melt_at_melting_point {
            // The overshoot stays in the rest of the cell.
            e_film = e_film.min(plate.tables().enthalpy(p.melt));
        }
        let cleared = self.cleared_at(plate, jet, ix, iy, face);
        if cleared >= 1.0 && !p.blow_out_melt {
            return;
        }
        self.clear_film(j);
        let (molten, e_melt) = if left - layer < MIN_LAYER {
            // The film and the sliver behind it leave together, with the cell's enthalpy.
            self.open(plate, j);
            self.runoff_cells += 1;
            (left, e_cell)
        } else {
            let e_rest = (left * e_cell - layer * e_film) / (left - layer);
            plate.add_energy(j, e_rest - e_cell);
            if let Some(b) = self.burnt.get_mut(j) {
                *b += layer;
            }
            (layer, e_film)
        };
        self.shed(plate, (ix, iy, iz), face, molten, e_melt, cleared);
    }

    /// Molten wall steel, `molten` of cell `(ix, iy, iz)` at specific enthalpy `e_melt`,
    /// leaving through `face` (ahead, behind, the two sides, above): the stream blows out the
    /// share `cleared` with the slag, the rest runs off (`run_down`).
    fn shed(
        &mut self,
        plate: &mut Plate,
        (ix, iy, iz): (usize, usize, usize),
        face: usize,
        molten: f64,
        e_melt: f64,
        cleared: f64,
    ) {
        let (h, dz) = (self.cell, plate.dz());
        let fraction = molten * (1.0 - cleared);
        self.slag_heat += molten * cleared * e_melt * crate::steel::DENSITY * h * h * dz;
        self.blown_out_volume += molten * cleared * h * h * dz;
        if fraction <= 0.0 {
            return;
        }
        let volume = fraction * h * h * dz;
        self.runoff_volume += volume;
        let by_face = &mut self.runoff_faces;
        match face {
            0 => by_face.start += volume,
            1 => by_face.front += volume,
            2 | 3 => by_face.walls += volume,
            _ => by_face.floor += volume,
        }
        // Read before the descent, whose seal may close the gap the cell left.
        let whole = plate.index(ix, iy, iz).is_some_and(|i| plate.is_open(i));
        let deposited = self.deposited;
        self.run_down(plate, (ix, iy, iz), e_melt, fraction, 1.0);
        if face == 1 {
            let froze = self.deposited - deposited;
            let layer = (iz as f64 * dz, (iz + 1) as f64 * dz);
            self.front_by_depth.add(layer, volume, froze, whole);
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
        // What held a film at its face has left.
        self.clear_film(i);
    }

    /// Melt runoff (module docs): wall steel beside the kerf at the melting point, outside the
    /// stream's reach, runs down the kerf wall; each layer it passes chills it towards that
    /// layer's wall; where it falls below the freezing point it stays, and once a layer has
    /// collected as much frozen melt as its open gap holds, the kerf is sealed there. With
    /// `physical_runoff` a wall whose *face* melts sheds its molten layer (a volume) before the
    /// whole cell is molten (`molten_layer`).
    fn melt_and_run_off(&mut self, plate: &mut Plate, jet: &Jet) {
        let p = self.params;
        let (nx, ny, nz) = plate.dims();
        // The top edge melts under the flame ("too slow: top edge melts", notes); lower walls
        // only melt beside the front, where the stream takes the melt.
        let layers = if p.physical_runoff { nz } else { nz.min(1) };
        // A face extrapolated from two cells, `1.5·T1 − 0.5·T2` with `T2 ≥ 0 °C`, melts only if
        // the first cell is at least at two thirds of the melting point.
        let candidate = if p.physical_runoff {
            p.melt * 2.0 / 3.0
        } else {
            p.melt
        };
        for iz in 0..layers {
            for iy in 0..ny {
                // Most of the plate is below the melting point: skip the blocks of a row whose
                // bound says so (read as the scan reaches them, since the melt shed heats the
                // walls it passes; cells melted earlier in the scan are open and skipped below).
                let blocks = nx.div_ceil(HOT_BLOCK);
                for block in 0..blocks {
                    if plate.hottest_in_block(iy, iz, block) < candidate {
                        continue;
                    }
                    for ix in block * HOT_BLOCK..((block + 1) * HOT_BLOCK).min(nx) {
                        let Some(i) = plate.index(ix, iy, iz) else {
                            continue;
                        };
                        if plate.is_open(i) || plate.temperature_at(i) < candidate {
                            continue;
                        }
                        // Neighbours beside and above, each with the cell opposite it (for the
                        // face's temperature).
                        let x1 = (ix + 1 < nx).then(|| plate.index(ix + 1, iy, iz)).flatten();
                        let x0 = ix.checked_sub(1).and_then(|x| plate.index(x, iy, iz));
                        let y1 = (iy + 1 < ny).then(|| plate.index(ix, iy + 1, iz)).flatten();
                        let y0 = iy.checked_sub(1).and_then(|y| plate.index(ix, y, iz));
                        let above = iz.checked_sub(1).and_then(|z| plate.index(ix, iy, z));
                        let below = plate.index(ix, iy, iz + 1);
                        let faces = [(x1, x0), (x0, x1), (y1, y0), (y0, y1), (above, below)];
                        let Some((face, &(_, opposite))) = faces
                            .iter()
                            .enumerate()
                            .find(|(_, (open, ..))| open.is_some_and(|j| plate.is_open(j)))
                        else {
                            continue;
                        };
                        let cleared = self.cleared_at(plate, jet, ix, iy, face);
                        if cleared >= 1.0 && !p.blow_out_melt {
                            // In the stream molten steel keeps burning.
                            continue;
                        }
                        let Some((molten, e_melt)) =
                            self.molten_layer(plate, i, opposite.filter(|&j| !plate.is_open(j)))
                        else {
                            continue;
                        };
                        // The stream blows its share out with the slag; the rest runs off.
                        // `face` indexes `faces`: ahead, behind, the two sides, above.
                        self.shed(plate, (ix, iy, iz), face, molten, e_melt, cleared);
                    }
                }
            }
        }
    }

    /// A parcel of melt (or slag) leaving cell `(ix, iy, iz)`: `fraction` of a cell's mass at
    /// specific enthalpy `e` (J/kg). It creeps `creep_back` along the kerf, behind the torch,
    /// and runs down the kerf wall there — from the layer below its own, or with
    /// `descent_from_mid_layer` from the middle of its own, or with `descent_as_curtain` from
    /// every depth of its own — giving each layer's wall `1 − exp(−dz/chill_length)` of its
    /// enthalpy excess (the share of the span it passes in its own); where it falls below the
    /// freezing point it freezes, `swell` times the volume of the steel it came from
    /// ([`deposit`](Self::deposit)). Returns the specific enthalpy it still holds when it
    /// freezes or drains off the bottom (the mean of the curtain's parts).
    fn run_down(
        &mut self,
        plate: &mut Plate,
        (ix, iy, iz): (usize, usize, usize),
        e: f64,
        fraction: f64,
        swell: f64,
    ) -> f64 {
        let p = self.params;
        let chill = (-plate.dz() / p.chill_length).exp();
        let toward_middle = iy.cmp(&plate.center_row());
        let Some(sx) = ix.checked_sub((p.creep_back / plate.params().cell).round() as usize) else {
            return e;
        };
        let dz = plate.dz();
        if p.descent_as_curtain {
            // Equal parts of the layer's height, each from its own middle; they run down
            // together, so each meets the walls as warm as they were before the curtain (the
            // heat it gives them is added once all have passed). Its cost is `k` descents.
            let k = (dz / DEPTH_BIN).ceil().max(1.0) as usize;
            let part = fraction / k as f64;
            let mut held = 0.0;
            let mut heat = std::mem::take(&mut self.curtain_heat);
            heat.clear();
            for s in 0..k {
                let start = (iz as f64 + (s as f64 + 0.5) / k as f64) * dz;
                let span = (iz + 1) as f64 * dz - start;
                let own = ((-span / p.chill_length).exp(), start, span);
                let descent = Descent {
                    station: sx,
                    side: toward_middle,
                    layer: iz,
                    first: iz,
                    own,
                };
                held += self.descend(plate, descent, e, part, swell, Some(&mut heat));
            }
            for &(w, de) in &heat {
                self.give_wall(plate, w, de);
            }
            self.curtain_heat = heat;
            return held / k as f64;
        }
        // From the middle of its own layer the parcel passes half of it.
        let (first, half_chill) = if p.descent_from_mid_layer {
            (iz, (-0.5 * plate.dz() / p.chill_length).exp())
        } else {
            (iz + 1, chill)
        };
        let descent = Descent {
            station: sx,
            side: toward_middle,
            layer: iz,
            first,
            own: (half_chill, (iz as f64 + 0.5) * dz, 0.5 * dz),
        };
        self.descend(plate, descent, e, fraction, swell, None)
    }

    /// Heat `de` (J/kg) that runoff gives wall cell `w`: into its mean and, with
    /// `reaction_film`, its face film.
    fn give_wall(&mut self, plate: &mut Plate, w: usize, de: f64) {
        plate.add_energy(w, de);
        if !self.film.is_empty() {
            // The heat the melt gives the wall stays at its face at first, as the reaction's;
            // it arrives at once, as the parcel passes.
            self.add_to_film(plate, w, de, false);
        }
    }

    /// [`run_down`](Self::run_down)'s descent of one parcel down the wall at a station, from
    /// layer `first`; in its own layer it passes `own` (chill, top, span). The heat it gives
    /// the walls goes to them at once, or into `deferred` to be given later.
    fn descend(
        &mut self,
        plate: &mut Plate,
        descent: Descent,
        mut e: f64,
        fraction: f64,
        swell: f64,
        mut deferred: Option<&mut Vec<(usize, f64)>>,
    ) -> f64 {
        let p = self.params;
        let nz = plate.dims().2;
        let chill = (-plate.dz() / p.chill_length).exp();
        let e_freeze = plate.tables().enthalpy(p.freeze);
        let dz = plate.dz();
        let Descent {
            station: sx,
            side: toward_middle,
            layer: iz,
            first,
            own,
        } = descent;
        for jz in first..nz {
            let Some((w, e_wall)) = self.kerf_wall(plate, sx, jz, toward_middle) else {
                continue; // nothing to touch in this layer: it falls freely
            };
            let (chill, top, span) = if jz == iz {
                own
            } else {
                (chill, jz as f64 * dz, dz)
            };
            let e_in = e;
            let lost = (e - e_wall) * (1.0 - chill);
            e -= lost;
            match deferred.as_deref_mut() {
                Some(heat) => heat.push((w, lost * fraction)),
                None => self.give_wall(plate, w, lost * fraction),
            }
            if e < e_freeze {
                // Where in the layer its enthalpy, falling exponentially towards the wall's,
                // crosses the freezing point.
                let crossed = if e_in > e_freeze && e_freeze > e_wall {
                    p.chill_length * ((e_in - e_wall) / (e_freeze - e_wall)).ln()
                } else {
                    0.0
                };
                let depth = top + crossed.clamp(0.0, span);
                self.deposit(plate, sx, (jz, depth), e, fraction * swell);
                break;
            }
        }
        e
    }

    /// What of wall cell `i` runs off now, as a fraction of the cell, and the melt's specific
    /// enthalpy. The whole (rest of the) cell when its mean is molten — it opens. With
    /// `physical_runoff`, else, the molten layer at its exposed face: the face temperature
    /// extrapolated from the cell and the one behind it (`opposite`), the temperature linear
    /// across the cell, so the layer `(T_face − T_melt)/(T1 − T2)` of the cell deep has melted;
    /// less what already left (`burnt`, which counts steel burnt or run off), in steps of at
    /// least `MIN_LAYER`. The layer takes its mean enthalpy with it and the cell keeps the
    /// rest: its mass stays in the thermal model, as a part-burnt cell's does, at the
    /// temperature the rest of its steel has.
    fn molten_layer(
        &mut self,
        plate: &mut Plate,
        i: usize,
        opposite: Option<usize>,
    ) -> Option<(f64, f64)> {
        let p = self.params;
        let t1 = plate.temperature_at(i);
        let gone = self.burnt.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        if t1 >= p.melt {
            let mut e = plate.enthalpy_at(i);
            self.open(plate, i);
            self.runoff_cells += 1;
            // The calibrated model runs off whole cells, whatever burnt of them.
            let fraction = if p.physical_runoff { 1.0 - gone } else { 1.0 };
            if let Some(j) = opposite.filter(|_| p.melt_at_melting_point) {
                let e_melt = plate.tables().enthalpy(p.melt);
                if e > e_melt {
                    // The step's overshoot past melting stays in the wall behind it.
                    plate.add_energy(j, (e - e_melt) * fraction);
                    e = e_melt;
                }
            }
            return Some((fraction, e));
        }
        if !p.physical_runoff {
            return None;
        }
        let t2 = opposite.map_or(t1, |j| plate.temperature_at(j));
        let face = t1 + 0.5 * (t1 - t2);
        // Each face's molten depth (a fraction of the cell) and temperature.
        let side =
            (face > p.melt && t1 > t2).then(|| (((face - p.melt) / (t1 - t2)).min(1.0), face));
        let top = p
            .top_face_melts
            .then(|| plate.face_temperature(i))
            .filter(|&ts| ts > p.melt && ts > t1)
            .map(|ts| ((0.5 * (ts - p.melt) / (ts - t1)).min(1.0), ts));
        let (deeper, face) = [side, top]
            .into_iter()
            .flatten()
            .max_by(|a, b| a.0.total_cmp(&b.0))?;
        let depth = match (side, top) {
            (Some((a, _)), Some((b, _))) if p.top_face_union => a + b - a * b,
            _ => deeper,
        };
        let layer = depth - gone;
        if layer < MIN_LAYER {
            return None;
        }
        let mut e = plate.tables().enthalpy(0.5 * (face + p.melt));
        if p.melt_at_melting_point {
            // The step's overshoot stays in the rest of the cell.
            e = e.min(plate.tables().enthalpy(p.melt));
        }
        let left = 1.0 - gone;
        let e_cell = plate.enthalpy_at(i);
        if left - layer < MIN_LAYER {
            // A guard: the linear face profiles put the melting point less than half a cell
            // in (`t1 < melt`), so `left − layer = 1 − depth > ½`, or with `top_face_union`
            // `1 − (a + b − a·b) > ¼`. Were it reached, the layer
            // and the sliver behind it would leave together with the cell's enthalpy — the
            // sliver at the rest's `e_rest`, not the cell's mean.
            self.open(plate, i);
            self.runoff_cells += 1;
            return Some((left, e_cell));
        }
        let e_rest = (left * e_cell - layer * e) / (left - layer);
        plate.add_energy(i, e_rest - e_cell);
        if let Some(b) = self.burnt.get_mut(i) {
            *b += layer;
        }
        // The face that held a film has left with the layer.
        self.clear_film(i);
        Some((layer, e))
    }

    /// The wall runoff at station `ix` touches in layer `iz` — the first solid cell from the
    /// kerf's middle row outwards on the runoff's side — and the enthalpy the melt exchanges
    /// heat with: the cell's own, or with `physical_runoff` that of the wall's face,
    /// extrapolated linearly from the first two wall cells (the first cell's centre lies
    /// `h/2` inside the wall, and the wall is hottest at its face; the face value converges
    /// with the cell size where the cell's does not).
    fn kerf_wall(
        &self,
        plate: &Plate,
        ix: usize,
        iz: usize,
        side: std::cmp::Ordering,
    ) -> Option<(usize, f64)> {
        let c = plate.center_row();
        let ny = plate.dims().1;
        let solid = |y: usize| {
            plate
                .index(ix, y, iz)
                .filter(|&j| !plate.is_open(j))
                .map(|j| (y, j))
        };
        let (y, w) = match side {
            std::cmp::Ordering::Less => (0..=c).rev().find_map(solid),
            _ => (c..ny).find_map(solid),
        }?;
        if !self.params.physical_runoff {
            return Some((w, self.with_film(plate, w, plate.enthalpy_at(w))));
        }
        let beyond = |y: usize| match side {
            std::cmp::Ordering::Less => y.checked_sub(1),
            _ => (y + 1 < ny).then_some(y + 1),
        };
        let t1 = plate.temperature_at(w);
        let second = beyond(y).and_then(solid);
        let t2 = second.map_or(t1, |(_, j)| plate.temperature_at(j));
        let third = second
            .and_then(|(y2, _)| beyond(y2))
            .and_then(solid)
            .map(|(_, j)| plate.temperature_at(j));
        let face = match third {
            // The quadratic through the three cells' centres (h/2, 3h/2, 5h/2 inside), at 0.
            Some(t3) if self.params.quadratic_face => (15.0 * t1 - 10.0 * t2 + 3.0 * t3) / 8.0,
            _ => t1 + 0.5 * (t1 - t2),
        };
        Some((w, self.with_film(plate, w, plate.tables().enthalpy(face))))
    }

    /// Frozen runoff collects in layer `iz` (and with `deposit_at_freezing_depth` at `depth`,
    /// m from the top) around station `ix`, spread along the kerf over
    /// `freeze_spread` either side (triangular weights; ¼, ½, ¼ over three stations on the
    /// default grid); where the frozen melt of a depth window at least `bridge_skin` (or
    /// `bridge_depth`) deep (`⌈depth/dz⌉` layers, one on the default grid) amounts to a skin
    /// `bridge_skin` thick across the window's mean open gap around the middle row, the gap
    /// there is **sealed**. Volumes and depths are physical, so the rule means the same on
    /// every grid.
    fn deposit(
        &mut self,
        plate: &mut Plate,
        ix: usize,
        (iz, depth): (usize, f64),
        e: f64,
        fraction: f64,
    ) {
        let (nx, _, nz) = plate.dims();
        let (h, dz) = (plate.params().cell, plate.dz());
        let t = plate.tables().temperature(e);
        // Triangular weights falling to zero at `freeze_spread`: 1, ½ (× ½) on the default grid.
        let (reach, weight) = self.spread(h);
        let total: f64 = weight(0) + 2.0 * (1..=reach).map(weight).sum::<f64>();
        let window = self.bridge_window(plate);
        let stations = (ix.saturating_sub(reach)..=ix + reach).filter(|&x| x < nx);
        for jx in stations {
            let share = weight(jx.abs_diff(ix)) / total;
            let Some(volume) = self.frozen.get_mut(iz * nx + jx) else {
                continue;
            };
            *volume += share * fraction * h * h * dz;
            self.deposited += share * fraction * h * h * dz;
            if self.depth_bins > 0 {
                let k = ((depth / self.depth_bin) as usize).min(self.depth_bins - 1);
                if let Some(v) = self.frozen_at_depth.get_mut(jx * self.depth_bins + k) {
                    *v += share * fraction * h * h * dz;
                }
            }
            if self.params.seal_at_inspection {
                continue;
            }
            // The windows of `window` layers that hold layer `iz`, from the top.
            for top in (iz + 1).saturating_sub(window)..=iz.min(nz - window) {
                let layers = top..top + window;
                let Some((gaps, skin)) = self.bridge(plate, jx, layers.clone()) else {
                    continue;
                };
                // The skin comes out of the window's frozen melt, top layer first.
                let mut owed = skin;
                for lz in layers {
                    if let Some(v) = self.frozen.get_mut(lz * nx + jx) {
                        let take = v.min(owed);
                        *v -= take;
                        owed -= take;
                    }
                }
                for j in gaps.into_iter().flatten() {
                    plate.set_open(j, false, Some(t));
                    if let Some(s) = self.state.get_mut(j) {
                        *s = SEALED;
                    }
                }
                break;
            }
        }
    }

    /// How far frozen melt spreads along the kerf on cells `h` wide: the stations either side
    /// it reaches, and the triangular weight of a station `k` away (1 at its origin, falling to
    /// zero at `freeze_spread`).
    fn spread(&self, h: f64) -> (usize, impl Fn(usize) -> f64 + Copy) {
        let span = (self.params.freeze_spread / h).round().max(1.0);
        (span as usize - 1, move |k: usize| 1.0 - k as f64 / span)
    }

    /// The layers a bridge pools its frozen melt over: `⌈depth/dz⌉`, the depth `bridge_depth`
    /// or else `bridge_skin`.
    fn bridge_window(&self, plate: &Plate) -> usize {
        let nz = plate.dims().2;
        ((self.bridge_depth() / plate.dz() - 1e-9).ceil().max(1.0) as usize).min(nz)
    }

    /// How deep the bridge's window is, m: `bridge_depth`, or `bridge_skin` without one.
    fn bridge_depth(&self) -> f64 {
        self.params.window_depth()
    }

    /// Whether the frozen melt of station `jx` over `layers` bridges the kerf there: the open
    /// gap around the middle row in each layer, and the skin `bridge_skin` thick across its
    /// mean, if the frozen melt held there amounts to it.
    fn bridge(
        &self,
        plate: &Plate,
        jx: usize,
        layers: std::ops::Range<usize>,
    ) -> Option<(Vec<Vec<usize>>, f64)> {
        let nx = plate.dims().0;
        let h = plate.params().cell;
        let window = layers.len();
        let gaps = Self::gaps(plate, jx, layers.clone());
        let cells: usize = gaps.iter().map(Vec::len).sum();
        let skin = cells as f64 / window.max(1) as f64 * h * h * self.params.bridge_skin;
        let held: f64 = layers.filter_map(|lz| self.frozen.get(lz * nx + jx)).sum();
        (cells > 0 && held >= skin).then_some((gaps, skin))
    }

    /// The open cells of station `jx`'s gap around the middle row, per layer of `layers`.
    fn gaps(plate: &Plate, jx: usize, layers: std::ops::Range<usize>) -> Vec<Vec<usize>> {
        let ny = plate.dims().1;
        let c = plate.center_row();
        let open_at = |y: usize, lz: usize| plate.index(jx, y, lz).filter(|&j| plate.is_open(j));
        layers
            .map(|lz| {
                (c..ny)
                    .map_while(|y| open_at(y, lz))
                    .chain((0..c).rev().map_while(|y| open_at(y, lz)))
                    .collect()
            })
            .collect()
    }

    /// What of the gap's two wall cells in layer `lz` at station `jx` has burnt or run off, in
    /// cells (`sub_cell_gap`): the first solid cell on each side of the middle row's gap.
    fn burnt_walls(&self, plate: &Plate, jx: usize, lz: usize) -> f64 {
        let ny = plate.dims().1;
        let c = plate.center_row();
        let solid = |y: usize| plate.index(jx, y, lz).filter(|&j| !plate.is_open(j));
        let burnt = |j: usize| self.burnt.get(j).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        let up = (c..ny).find_map(solid);
        let down = (0..c).rev().find_map(solid);
        up.map_or(0.0, burnt) + down.map_or(0.0, burnt)
    }

    /// The gap the bridge spans at station `x` in layer `lz`, read at `depth` (m), in cells:
    /// the `open` whole cells, with `sub_cell_gap` what burnt of its walls, or with
    /// `edge_from_burn_depth` edges where the burn depth reaches `depth`.
    fn gap_cells(&self, plate: &Plate, x: usize, lz: usize, open: usize, depth: f64) -> f64 {
        if self.params.edge_from_burn_depth {
            self.gap_to_burn_depth(plate, x, lz, depth)
        } else if self.params.sub_cell_gap {
            open as f64 + self.burnt_walls(plate, x, lz)
        } else {
            open as f64
        }
    }

    /// The gap around the middle row of station `jx` in layer `lz`, in cells, with each side's
    /// edge where the columns' burn depth reaches `depth` (m, from the top;
    /// `edge_from_burn_depth`): interpolated log-linearly between the centres of the last
    /// open cell and the first solid one, and no further than either. With no open cell in
    /// the middle row, or a side open to the plate's edge, the whole cells.
    fn gap_to_burn_depth(&self, plate: &Plate, jx: usize, lz: usize, depth: f64) -> f64 {
        let (nx, ny, _) = plate.dims();
        let c = plate.center_row();
        let open = |y: usize| plate.index(jx, y, lz).is_some_and(|j| plate.is_open(j));
        let up = (c..ny).take_while(|&y| open(y)).count();
        let down = (0..c).rev().take_while(|&y| open(y)).count();
        if up == 0 {
            return down as f64;
        }
        let burnt = |y: usize| self.burn_depth.get(y * nx + jx).copied().unwrap_or(0.0);
        // Where between the last open row and the first solid one the depth is reached, as
        // a share of the cell; ½, the face between them, without a solid row.
        let edge = |last: usize, solid: Option<usize>| -> f64 {
            let Some(solid) = solid.filter(|&y| y < ny) else {
                return 0.5;
            };
            let (a, b) = (burnt(last), burnt(solid));
            if a <= depth {
                0.0
            } else if b >= depth {
                1.0
            } else {
                // A column the oxygen never reached is the limit of one it barely did.
                let b = b.max(f64::MIN_POSITIVE);
                ((a / depth).ln() / (a / b).ln()).clamp(0.0, 1.0)
            }
        };
        // From the middle row's centre: `up − 1` cells and the share of one to the upper
        // edge, `down` and a share to the lower.
        let upper = (up - 1) as f64 + edge(c + up - 1, Some(c + up));
        let lower = down as f64 + edge(c - down, (c - down).checked_sub(1));
        upper + lower
    }

    /// With `seal_at_inspection`, whether the frozen melt collected at station `ix` over the
    /// whole cut bridges its final kerf in some window of layers. The gap it must bridge is
    /// the kerf's mean over the same `freeze_spread` the melt spread over (triangular
    /// weights): a plug as long as the frozen melt, not the width of one station's cells,
    /// which alternates by a cell where the kerf's width is not a whole number of them.
    ///
    /// With `melt_drop` the melt is drops: the plug holds a Poisson number of them, drawn once
    /// per `freeze_spread` of the plate's length from the seed ([`drops_bridge`]).
    fn sealed_at_inspection(&self, plate: &Plate, ix: usize) -> bool {
        let bridges = self.inspection_bridges(plate, ix);
        let (drop, plug) = (self.params.melt_drop, self.params.freeze_spread);
        // `held` and `skin` are a station's, one cell long: over the plug, in drops.
        let drops = plug / (plate.params().cell * drop);
        // No drops, or drops too small to count (its limit): an even deposit.
        if drop <= 0.0 || !drops.is_finite() {
            return bridges.into_iter().any(|(held, skin)| held >= skin);
        }
        // One draw per plug, at its place on the plate: the same plugs on every grid.
        let (x, _) = plate.cell_center(ix, plate.center_row());
        let place = (x / plug).floor() as i64 as u64;
        let u = crate::camera::uniform(self.drop_seed ^ DROP_STREAM, place, 0);
        bridges
            .into_iter()
            .any(|(held, skin)| drops_bridge(u, held * drops, skin * drops))
    }

    /// The frozen melt held at station `ix` and the skin that bridges its final kerf, m³, for
    /// each window whose gap is open there ([`sealed_at_inspection`]): of whole layers, or
    /// with `deposit_at_freezing_depth` at every depth bin.
    ///
    /// [`sealed_at_inspection`]: Self::sealed_at_inspection
    fn inspection_bridges(&self, plate: &Plate, ix: usize) -> Vec<(f64, f64)> {
        if self.depth_bins > 0 {
            self.depth_bridges(plate, ix)
        } else {
            self.layer_bridges(plate, ix).collect()
        }
    }

    /// [`inspection_bridges`](Self::inspection_bridges) with the frozen melt held at the
    /// depth it froze (`deposit_at_freezing_depth`): windows exactly `bridge_depth` deep,
    /// a bin apart, each bin's gap read at its middle's depth in the layer holding it.
    fn depth_bridges(&self, plate: &Plate, ix: usize) -> Vec<(f64, f64)> {
        let (nx, _, nz) = plate.dims();
        let (h, dz) = (plate.params().cell, plate.dz());
        let (bin, bins) = (self.depth_bin, self.depth_bins);
        let window = ((self.bridge_depth() / bin).round() as usize).max(1);
        // The bins wholly inside the plate.
        let inside = ((nz as f64 * dz / bin + 1e-9).floor() as usize).min(bins);
        if inside < window {
            return Vec::new();
        }
        let layer = |b: usize| ((((b as f64 + 0.5) * bin) / dz) as usize).min(nz - 1);
        let (reach, weight) = self.spread(h);
        let stations = || (ix.saturating_sub(reach)..=ix + reach).filter(|&x| x < nx);
        let weights: f64 = stations().map(|x| weight(x.abs_diff(ix))).sum();
        let gap_at = |x: usize, b: usize| -> f64 {
            let lz = layer(b);
            let open = Self::gaps(plate, x, lz..lz + 1).concat().len();
            self.gap_cells(plate, x, lz, open, (b as f64 + 0.5) * bin)
        };
        let open_here: Vec<bool> = (0..nz)
            .map(|lz| !Self::gaps(plate, ix, lz..lz + 1).concat().is_empty())
            .collect();
        // Running sums over the bins of the mean gap (cells) and of the melt held (m³).
        let (mut gap_sum, mut held_sum) = (vec![0.0], vec![0.0]);
        for b in 0..inside {
            let gap = stations()
                .map(|x| weight(x.abs_diff(ix)) * gap_at(x, b))
                .sum::<f64>()
                / weights;
            let held = self.frozen_at_depth.get(ix * bins + b).copied();
            gap_sum.push(gap_sum.last().copied().unwrap_or(0.0) + gap);
            held_sum.push(held_sum.last().copied().unwrap_or(0.0) + held.unwrap_or(0.0));
        }
        let sum = |v: &[f64], top: usize| {
            v.get(top + window).copied().unwrap_or(0.0) - v.get(top).copied().unwrap_or(0.0)
        };
        (0..=inside - window)
            .filter(|&top| {
                (top..top + window).any(|b| open_here.get(layer(b)).copied().unwrap_or(false))
            })
            .map(|top| {
                let cells = sum(&gap_sum, top) / window as f64;
                let skin = cells * h * h * self.params.bridge_skin;
                (sum(&held_sum, top), skin)
            })
            .collect()
    }

    /// [`inspection_bridges`](Self::inspection_bridges) over windows of whole layers.
    fn layer_bridges<'a>(
        &'a self,
        plate: &'a Plate,
        ix: usize,
    ) -> impl Iterator<Item = (f64, f64)> + 'a {
        let (nx, _, nz) = plate.dims();
        let h = plate.params().cell;
        let window = self.bridge_window(plate);
        let (reach, weight) = self.spread(h);
        let stations = move || (ix.saturating_sub(reach)..=ix + reach).filter(move |&x| x < nx);
        let weights: f64 = stations().map(|x| weight(x.abs_diff(ix))).sum();
        // With `exact_bridge_depth` the window's top layer counts by the share of it inside
        // the depth, so that the window ends at a layer's bottom and is exactly that deep.
        let top_share = if self.params.exact_bridge_depth {
            (self.bridge_depth() / plate.dz() - (window - 1) as f64).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let share = move |top: usize, lz: usize| if lz == top { top_share } else { 1.0 };
        let layers_deep = (window - 1) as f64 + top_share;
        (0..=nz - window).filter_map(move |top| {
            let layers = top..top + window;
            let gaps = |x: usize| Self::gaps(plate, x, layers.clone());
            let count = |x: usize| -> f64 {
                (top..)
                    .zip(gaps(x))
                    .map(|(lz, gap)| {
                        let s = share(top, lz);
                        // The middle of the layer's part in the window, from the top.
                        let depth = ((lz + 1) as f64 - 0.5 * s) * plate.dz();
                        s * self.gap_cells(plate, x, lz, gap.len(), depth)
                    })
                    .sum()
            };
            if gaps(ix).iter().all(Vec::is_empty) {
                return None;
            }
            let cells = stations()
                .map(|x| weight(x.abs_diff(ix)) * count(x))
                .sum::<f64>()
                / weights;
            let skin = cells / layers_deep * h * h * self.params.bridge_skin;
            let held: f64 = layers
                .filter_map(|lz| self.frozen.get(lz * nx + ix).map(|v| share(top, lz) * v))
                .sum();
            Some((held, skin))
        })
    }

    /// How near each station between `x_start` and `x_end` (m) along the centre row is to
    /// being sealed at inspection: of its windows of layers, the one whose frozen melt comes
    /// nearest the skin that bridges its final kerf (a margin ≥ 1 seals, with
    /// `seal_at_inspection` and without `melt_drop`; with it a margin is the mean number of
    /// drops over the skin's, and the drops needed are a whole number; none held where no gap
    /// is open). A probe of where a re-seal's
    /// threshold is crossed along the path (SIM_STATUS.md, session 13); it is computed
    /// whether or not `seal_at_inspection` is set.
    pub fn bridges(&self, plate: &Plate, x_start: f64, x_end: f64) -> Vec<Bridge> {
        let row = plate.center_row();
        (0..plate.dims().0)
            .filter(|&ix| {
                let (x, _) = plate.cell_center(ix, row);
                x >= x_start && x <= x_end
            })
            .map(|ix| {
                self.inspection_bridges(plate, ix)
                    .into_iter()
                    .map(|(held, skin)| Bridge { held, skin })
                    .fold(Bridge::default(), |best, b| {
                        if b.margin() > best.margin() {
                            b
                        } else {
                            best
                        }
                    })
            })
            .collect()
    }

    /// Whether any steel left on the plate is still at the melting point (runoff may follow).
    pub fn any_molten(&self, plate: &Plate) -> bool {
        (0..plate.temperatures().len())
            .any(|i| !plate.is_open(i) && plate.temperature_at(i) >= self.params.melt)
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
                    let late =
                        self.params.seal_at_inspection && self.sealed_at_inspection(plate, ix);
                    let cut = through(ix, row) && !late;
                    let width = if cut {
                        let up = (row + 1..ny).take_while(|&iy| through(ix, iy)).count();
                        let down = (0..row).rev().take_while(|&iy| through(ix, iy)).count();
                        (1 + up + down) as f64 * h
                    } else {
                        0.0
                    };
                    let open = (0..nz)
                        .map_while(|iz| plate.index(ix, row, iz).filter(|&i| plate.is_open(i)))
                        .count();
                    Station {
                        x,
                        through: cut,
                        width,
                        sealed: late || sealed(ix, row),
                        depth: open as f64 * plate.dz(),
                    }
                })
            })
            .collect();
        CutOutcome { stations }
    }
}

/// The stream of the plugs' drop counts (the camera's and the burn rate's are others).
const DROP_STREAM: u64 = 0xD40B_5EA1_0F0E_1717;

/// Most drops a skin is counted in; a skin of more is read as an even deposit (the limit of
/// many small drops), so that the count stays a short loop.
const MAX_DROPS: f64 = 10_000.0;

/// Whether a plug whose deposit is `mean` drops on average makes a skin of `needed` drops,
/// for the uniform draw `u` ∈ [0, 1): the Poisson count at quantile `u` is at least `needed`,
/// i.e. the probability of fewer than `⌈needed⌉` drops is below `u` (`melt_drop`).
fn drops_bridge(u: f64, mean: f64, needed: f64) -> bool {
    if needed.is_nan() || mean.is_nan() {
        return false;
    }
    if needed <= 0.0 {
        return true;
    }
    if mean <= 0.0 {
        return false;
    }
    if needed > MAX_DROPS {
        return mean >= needed;
    }
    // A skin a rounding error over a whole number of drops needs that number.
    let k = (needed - 1e-9).ceil().max(1.0) as u32;
    // The Poisson terms in logs, so that a large mean does not underflow `e^−mean`.
    let (mut log_term, mut below) = (-mean, 0.0);
    for n in 0..k {
        below += log_term.exp();
        if below >= u {
            return false;
        }
        log_term += mean.ln() - f64::from(n + 1).ln();
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::thermal::PlateParams;

    fn plate() -> Result<Plate, SimError> {
        Plate::new(PlateParams {
            length: 0.01,
            width: 0.006,
            layers: 2,
            ..PlateParams::default()
        })
    }

    /// A 10 × 6 mm plate, `thickness` thick in `layers` layers, with a 3-cell kerf open along
    /// the middle row through every layer and each cell at `t(layer, rows from the middle)` °C.
    fn kerf_plate(
        layers: usize,
        thickness: f64,
        t: impl Fn(usize, usize) -> f64,
    ) -> Result<Plate, SimError> {
        let params = PlateParams {
            length: 0.01,
            width: 0.006,
            layers,
            thickness,
            ..PlateParams::default()
        };
        kerf_plate_with(params, t)
    }

    /// [`kerf_plate`] on a plate of `params`.
    fn kerf_plate_with(
        params: PlateParams,
        t: impl Fn(usize, usize) -> f64,
    ) -> Result<Plate, SimError> {
        let mut plate = Plate::new(params)?;
        let (nx, ny, nz) = plate.dims();
        let c = plate.center_row();
        for iz in 0..nz {
            for iy in 0..ny {
                for ix in 0..nx {
                    if let Some(i) = plate.index(ix, iy, iz) {
                        let d = iy.abs_diff(c);
                        plate.set_open(i, d <= 1, Some(t(iz, d)));
                    }
                }
            }
        }
        Ok(plate)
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
        for _ in 0..200 {
            kerf.step(&mut plate, 1e-3, &jet)?;
        }
        let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
        let out = kerf.outcome(&plate, 0.0045, 0.0055);
        assert_eq!(out.success_ratio(), 1.0, "{out:?}");
        assert!(kerf.reaction_heat() > 0.0);
        assert!(plate.temperature(ix + 2, iy, 0).unwrap_or(0.0) > 1000.0);
        Ok(())
    }

    /// 0.2 s of the oxygen jet standing at x = 5 mm over `plate`: the kerf, what the plate
    /// gained (J) and what the kerf's accounts say it should (reaction heat − slag heat).
    fn burn_under_the_jet(
        params: KerfParams,
        plate: &mut Plate,
    ) -> Result<(Kerf, f64, f64), SimError> {
        let mut kerf = Kerf::new(params, plate)?;
        let jet = Jet {
            x: 0.005,
            y: 0.0,
            oxygen: true,
        };
        let before = plate.total_enthalpy();
        for _ in 0..200 {
            kerf.step(plate, 1e-3, &jet)?;
        }
        let gained = plate.total_enthalpy() - before;
        let balance = kerf.reaction_heat() - kerf.slag_heat();
        Ok((kerf, gained, balance))
    }

    /// The reaction heat's sharers: the next cell each way by default; with a reach, each
    /// way's weight spread over the cells within it by the share of the reach each spans, up
    /// to the first open cell. By hand, 0.25 mm cells and a 0.375 mm reach: 2/3 to the next
    /// cell, 1/3 to the one after; 0.5 mm layers and a 1.25 mm depth: 0.4, 0.4 and 0.2 of the
    /// downward weight.
    #[test]
    fn the_reaction_heat_reaches_a_physical_distance() -> Result<(), SimError> {
        let fine = PlateParams {
            length: 0.01,
            width: 0.006,
            cell: 0.25e-3,
            thickness: 4e-3,
            layers: 8,
            ..PlateParams::default()
        };
        let mut grid = Plate::new(fine)?;
        let c = grid.center_row();
        let at =
            |plate: &Plate, ix: usize, iy: usize, iz: usize| plate.index(ix, iy, iz).unwrap_or(0);
        let beyond_open = at(&grid, 8, c, 2);
        grid.set_open(beyond_open, true, None);
        let weights = |params: &KerfParams| {
            let mut sharers = Vec::new();
            reaction_sharers(&grid, (10, c, 2), params, &mut sharers);
            sharers
        };
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let next = weights(&KerfParams::default());
        let expected = [
            (at(&grid, 10, c, 3), 3.0),
            (at(&grid, 11, c, 2), 1.0),
            (at(&grid, 9, c, 2), 1.0),
            (at(&grid, 10, c + 1, 2), 1.0),
            (at(&grid, 10, c - 1, 2), 1.0),
        ];
        assert_eq!(next, expected);
        let reach = KerfParams {
            reaction_reach: 0.375e-3,
            reaction_depth: 1.25e-3,
            ..KerfParams::default()
        };
        let spread = weights(&reach);
        let expected = [
            (at(&grid, 10, c, 3), 1.2),
            (at(&grid, 10, c, 4), 1.2),
            (at(&grid, 10, c, 5), 0.6),
            (at(&grid, 11, c, 2), 2.0 / 3.0),
            (at(&grid, 12, c, 2), 1.0 / 3.0),
            // The open cell at x = 8 stops the reach: the heat does not cross the gap.
            (at(&grid, 9, c, 2), 2.0 / 3.0),
            (at(&grid, 10, c + 1, 2), 2.0 / 3.0),
            (at(&grid, 10, c + 2, 2), 1.0 / 3.0),
            (at(&grid, 10, c - 1, 2), 2.0 / 3.0),
            (at(&grid, 10, c - 2, 2), 1.0 / 3.0),
        ];
        assert_eq!(spread.len(), expected.len(), "{spread:?}");
        for (&(j, w), &(k, v)) in spread.iter().zip(&expected) {
            assert!(j == k && near(w, v), "{spread:?}");
        }
        // A reach shorter than a cell still reaches the next one, with the whole weight.
        let short = KerfParams {
            reaction_reach: 0.1e-3,
            reaction_depth: 0.1e-3,
            ..KerfParams::default()
        };
        assert_eq!(weights(&short), next);
        // Spread or not, the plate gains the reaction heat less what the slag carries out.
        let mut hot = Plate::new(fine)?;
        let n = hot.dims();
        for i in 0..n.0 * n.1 * n.2 {
            hot.set_open(i, false, Some(1000.0));
        }
        let burn = KerfParams {
            melt: 5000.0, // nothing runs off: the balance is the burn's alone
            ..reach
        };
        let (kerf, gained, balance) = burn_under_the_jet(burn, &mut hot)?;
        assert!(kerf.reaction_heat() > 0.0);
        assert!(
            (gained - balance).abs() < 1e-9 * kerf.reaction_heat(),
            "gained {gained} J, balance {balance} J"
        );
        Ok(())
    }

    /// The last sliver of a column, with no steel beside or below it to take its reaction
    /// heat, leaves with that heat and its own enthalpy: the plate's balance (gain = reaction
    /// heat − slag heat) holds there too.
    #[test]
    fn a_last_sliver_blows_out_with_its_reaction_heat() -> Result<(), SimError> {
        let mut plate = plate()?;
        let (nx, ny, nz) = plate.dims();
        for i in 0..nx * ny * nz {
            plate.set_open(i, true, None);
        }
        let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
        let last = plate.index(ix, iy, nz - 1).unwrap_or(0);
        plate.set_open(last, false, Some(1000.0));
        let (kerf, gained, balance) = burn_under_the_jet(KerfParams::default(), &mut plate)?;
        assert!(plate.is_open(last), "the sliver burnt");
        assert!(kerf.reaction_heat() > 0.0);
        assert!(
            (gained - balance).abs() < 1e-9 * kerf.reaction_heat(),
            "gained {gained} J, balance {balance} J"
        );
        Ok(())
    }

    /// What the plate gains is the reaction heat less what the burnt steel carried out, in
    /// both models; with a slag temperature that is the slag's enthalpy per kilogram burnt,
    /// whatever the burnt cells held (here 1000 °C steel, slag at 1700 °C).
    #[test]
    fn the_slag_carries_its_own_enthalpy_and_nothing_else() -> Result<(), SimError> {
        for slag_temperature in [0.0, 1700.0] {
            let mut plate = plate()?;
            let n = plate.dims();
            for i in 0..n.0 * n.1 * n.2 {
                plate.set_open(i, false, Some(1000.0));
            }
            let params = KerfParams {
                slag_temperature,
                melt: 5000.0, // nothing runs off: the balance is the burn's alone
                ..KerfParams::default()
            };
            let before = plate.total_enthalpy();
            let (kerf, gained, balance) = burn_under_the_jet(params, &mut plate)?;
            assert!(kerf.burnt_mass() > 0.0);
            assert!(
                (gained - balance).abs() < 1e-9 * before,
                "{slag_temperature}: gained {gained} J, balance {balance} J"
            );
            let per_kg = kerf.slag_heat() / kerf.burnt_mass();
            let cell = plate.tables().enthalpy(1000.0);
            if slag_temperature > 0.0 {
                let slag = plate.tables().enthalpy(slag_temperature);
                assert!(
                    (per_kg / slag - 1.0).abs() < 0.05,
                    "{per_kg} J/kg, slag {slag}"
                );
            } else {
                // A removed cell takes what the front above it gave it, too (no conduction
                // here to carry it away first).
                assert!(per_kg > 1.5 * cell, "{per_kg} J/kg, 1000 °C steel {cell}");
            }
        }
        Ok(())
    }

    /// With `front_at_slag_temperature` a burning cell that holds more than the slag's
    /// enthalpy gives the excess to the slag the step it burns, and nothing else changes in
    /// the plate's balance; without it the cell keeps it (and would pass it on when it burns
    /// through).
    #[test]
    fn a_burning_cell_holds_no_more_than_the_slags_enthalpy() -> Result<(), SimError> {
        for cap in [false, true] {
            // One column left under the jet, so no burning neighbour heats its top cell.
            let mut plate = plate()?;
            let n = plate.dims();
            for i in 0..n.0 * n.1 * n.2 {
                plate.set_open(i, true, None);
            }
            let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
            let top = plate.index(ix, iy, 0).unwrap_or(0);
            let below = plate.index(ix, iy, 1).unwrap_or(0);
            plate.set_open(top, false, Some(2500.0));
            plate.set_open(below, false, Some(1000.0));
            let params = KerfParams {
                slag_temperature: 1700.0,
                front_at_slag_temperature: cap,
                melt: 5000.0, // nothing runs off
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let jet = Jet {
                x: 0.005,
                y: 0.0,
                oxygen: true,
            };
            let before = plate.total_enthalpy();
            kerf.step(&mut plate, 1e-4, &jet)?;
            assert!(
                !plate.is_open(top),
                "one short step does not burn the cell through"
            );
            let (slag, hot) = (
                plate.tables().enthalpy(1700.0),
                plate.tables().enthalpy(2500.0),
            );
            let h = plate.params().cell;
            let cell_mass = crate::steel::DENSITY * h * h * plate.dz();
            if cap {
                assert!((plate.enthalpy_at(top) - slag).abs() < 1e-9 * slag);
                let excess = (hot - slag) * cell_mass;
                assert!((kerf.front_excess_heat() - excess).abs() < 1e-9 * excess);
            } else {
                assert!((plate.enthalpy_at(top) - hot).abs() < 1e-9 * hot);
                assert_eq!(kerf.front_excess_heat(), 0.0);
            }
            let gained = plate.total_enthalpy() - before;
            let balance = kerf.reaction_heat() - kerf.slag_heat();
            assert!(
                (gained - balance).abs() < 1e-9 * before,
                "{cap}: {gained} J, {balance} J"
            );
        }
        // The cap needs a slag temperature to cap at.
        let bare = KerfParams {
            front_at_slag_temperature: true,
            ..KerfParams::default()
        };
        assert!(matches!(
            bare.validate(),
            Err(SimError::InvalidParameter {
                field: "front_at_slag_temperature",
                ..
            })
        ));
        Ok(())
    }

    /// A burning column passes the enthalpy its cells held on as they burn through: the
    /// probe reads it, and with the cap it is at most the slag's.
    #[test]
    fn the_burnt_through_enthalpy_is_at_most_the_slags_with_the_cap() -> Result<(), SimError> {
        let mut held = Vec::new();
        for cap in [false, true] {
            let mut plate = plate()?;
            let n = plate.dims();
            for i in 0..n.0 * n.1 * n.2 {
                plate.set_open(i, false, Some(1000.0));
            }
            let params = KerfParams {
                slag_temperature: 1700.0,
                front_at_slag_temperature: cap,
                melt: 5000.0,
                ..KerfParams::default()
            };
            let (kerf, gained, balance) = burn_under_the_jet(params, &mut plate)?;
            assert!((gained - balance).abs() < 1e-9 * kerf.reaction_heat().max(1.0));
            held.push(kerf.burnt_through_enthalpy());
        }
        let slag = plate()?.tables().enthalpy(1700.0);
        let [free, capped] = held[..] else {
            return Err(SimError::InvalidParameter {
                field: "test",
                value: 0.0,
                reason: "two runs",
            });
        };
        // Without conduction the reaction heat piles into the cells below: far above the slag.
        assert!(free > 1.5 * slag, "{free} J/kg against the slag's {slag}");
        assert!(
            capped > 0.0 && capped <= slag * (1.0 + 1e-12),
            "{capped} J/kg"
        );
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
        kerf.step(&mut plate, 0.1, &jet)?;
        assert_eq!(kerf.burnt_mass(), 0.0);
        Ok(())
    }

    /// A kerf through a 4-layer plate with molten walls on top: over cold lower walls the
    /// runoff freezes and, volume for volume, seals the kerf; over hot walls it drains through.
    fn runoff_over(params: KerfParams, wall: f64) -> Result<(Kerf, Plate), SimError> {
        let mut plate = kerf_plate(
            4,
            0.0127,
            |iz, d| {
                if iz == 0 && d <= 5 {
                    1510.0
                } else {
                    wall
                }
            },
        )?;
        let kerf = melt_runs_off(params, &mut plate)?;
        Ok((kerf, plate))
    }

    /// One kerf step with the torch off the plate: only the molten walls' runoff acts.
    fn melt_runs_off(params: KerfParams, plate: &mut Plate) -> Result<Kerf, SimError> {
        let mut kerf = Kerf::new(params, plate)?;
        let jet = Jet {
            x: -1.0,
            y: 0.0,
            oxygen: false,
        };
        kerf.step(plate, 1e-3, &jet)?;
        Ok(kerf)
    }

    #[test]
    fn runoff_seals_over_cold_walls_and_drains_over_hot_ones() -> Result<(), SimError> {
        let (kerf, plate) = runoff_over(KerfParams::default(), 600.0)?;
        assert!(kerf.runoff_cells() > 0);
        // Melt creeps back `creep_back` before it runs down: on the 10 mm plate it lands on
        // x < 10 mm − creep_back.
        let reach = 0.01 - KerfParams::default().creep_back;
        let out = kerf.outcome(&plate, 0.0, reach - 0.5e-3);
        assert_eq!(out.success_ratio(), 0.0, "{out:?}");
        assert!(out.sealed_ratio() > 0.9);
        let (kerf, plate) = runoff_over(KerfParams::default(), 1450.0)?;
        assert!(kerf.runoff_cells() > 0);
        let out = kerf.outcome(&plate, 0.0, 0.01);
        assert_eq!(out.success_ratio(), 1.0, "{out:?}");
        Ok(())
    }

    /// A parcel runs down the wall from the layer below its own, or with
    /// `descent_from_mid_layer` from the middle of its own: over a hot wall it drains with
    /// the wall's enthalpy plus its excess times `exp(−depth passed / chill_length)`, and
    /// only in the second case does its own layer's wall take heat.
    #[test]
    fn a_parcel_runs_down_from_the_middle_of_its_own_layer() -> Result<(), SimError> {
        let wall = 1450.0; // above the freezing point: nothing freezes, it drains
        for mid in [false, true] {
            let mut plate = kerf_plate(4, 0.0127, |_, _| wall)?;
            let params = KerfParams {
                descent_from_mid_layer: mid,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let (nx, c, dz) = (plate.dims().0, plate.center_row(), plate.dz());
            let (e0, ew) = (
                plate.tables().enthalpy(1700.0),
                plate.tables().enthalpy(wall),
            );
            let ix = nx - 1;
            let sx = ix - (params.creep_back / plate.params().cell).round() as usize;
            let own = plate
                .index(sx, c + 2, 1)
                .ok_or(SimError::InvalidParameter {
                    field: "cell",
                    value: 0.0,
                    reason: "outside the test plate",
                })?;
            let before = plate.enthalpy_at(own);
            let left = kerf.run_down(&mut plate, (ix, c, 1), e0, 1.0, 1.0);
            let passed = if mid { 2.5 * dz } else { 2.0 * dz };
            let expected = ew + (e0 - ew) * (-passed / params.chill_length).exp();
            assert!(
                (left - expected).abs() < 1e-9 * e0,
                "{left} against {expected}"
            );
            assert_eq!(kerf.frozen_volume(), 0.0);
            assert_eq!(plate.enthalpy_at(own) > before, mid);
        }
        Ok(())
    }

    /// With `descent_as_curtain` a parcel runs down from every depth of its own layer: over a
    /// hot wall it drains with the mean, over its `k` equal parts, of `e_w + (e₀ − e_w)·
    /// exp(−passed/L)`, each part passing the rest of its own layer below its middle and the
    /// two layers below; over a cold wall all of it freezes, spread over the depth bins as the
    /// parts are.
    #[test]
    fn a_curtain_runs_down_from_every_depth_of_its_own_layer() -> Result<(), SimError> {
        let params = KerfParams {
            descent_as_curtain: true,
            deposit_at_freezing_depth: true,
            ..KerfParams::default()
        };
        let wall = 1450.0; // above the freezing point: nothing freezes, it drains
        let mut plate = kerf_plate(4, 0.0127, |_, _| wall)?;
        let mut kerf = Kerf::new(params, &plate)?;
        let (nx, c, dz, h) = (
            plate.dims().0,
            plate.center_row(),
            plate.dz(),
            plate.params().cell,
        );
        let (e0, ew) = (
            plate.tables().enthalpy(1700.0),
            plate.tables().enthalpy(wall),
        );
        let left = kerf.run_down(&mut plate, (nx - 1, c, 1), e0, 1.0, 1.0);
        let k = (dz / DEPTH_BIN).ceil() as usize;
        let expected = (0..k)
            .map(|s| {
                let passed = (1.0 - (s as f64 + 0.5) / k as f64) * dz + 2.0 * dz;
                ew + (e0 - ew) * (-passed / params.chill_length).exp()
            })
            .sum::<f64>()
            / k as f64;
        assert!(
            (left - expected).abs() < 1e-9 * e0,
            "{left} against {expected}"
        );
        assert_eq!(kerf.frozen_volume(), 0.0);
        // Over cold walls every part freezes, nearly each in its own depth bin.
        let mut plate = kerf_plate(4, 0.0127, |_, _| 300.0)?;
        let mut kerf = Kerf::new(params, &plate)?;
        let e = plate.tables().enthalpy(1500.0);
        kerf.run_down(&mut plate, (nx - 1, c, 1), e, 0.5, 1.0);
        let volume = 0.5 * h * h * dz;
        assert!((kerf.frozen_volume() - volume).abs() < 1e-9 * volume);
        // At the parcel's own station (freeze_spread shares it with its neighbours).
        let sx = nx - 1 - (params.creep_back / h).round() as usize;
        let bins = kerf
            .frozen_at_depth
            .get(sx * kerf.depth_bins..(sx + 1) * kerf.depth_bins)
            .unwrap_or_default()
            .iter()
            .filter(|&&v| v > 0.0)
            .count();
        // Parts `dz/k` apart, a little under a bin, share one now and then.
        assert!(bins >= k - k / 10, "{bins} depth bins hold melt, {k} parts");
        Ok(())
    }

    /// With `seal_at_inspection` the same runoff over cold walls closes no cell during the
    /// cut — its frozen melt all stays collected — and the inspected plate is sealed where
    /// the default seals it.
    #[test]
    fn a_seal_read_at_inspection_closes_no_cell_during_the_cut() -> Result<(), SimError> {
        let (during, during_plate) = runoff_over(KerfParams::default(), 600.0)?;
        let params = KerfParams {
            seal_at_inspection: true,
            ..KerfParams::default()
        };
        let (late, plate) = runoff_over(params, 600.0)?;
        let cells = plate.temperatures().len();
        assert!((0..cells).any(|i| during.is_sealed(i)));
        assert!((0..cells).all(|i| !late.is_sealed(i)));
        let open = |plate: &Plate| (0..cells).filter(|&i| plate.is_open(i)).count();
        assert!(open(&plate) > open(&during_plate), "no gap was closed");
        assert!(late.frozen_volume() > during.frozen_volume());
        let reach = 0.01 - KerfParams::default().creep_back - 0.5e-3;
        let (a, b) = (
            during.outcome(&during_plate, 0.0, reach),
            late.outcome(&plate, 0.0, reach),
        );
        assert_eq!(b.success_ratio(), 0.0, "{b:?}");
        assert_eq!(a.sealed_ratio(), b.sealed_ratio());
        Ok(())
    }

    /// Layer `iz` and the depth of its middle, m, on layers `dz` deep: where a parcel that
    /// freezes in the layer is put.
    fn layer_middle(dz: f64) -> impl Fn(usize) -> (usize, f64) {
        move |iz| (iz, (iz as f64 + 0.5) * dz)
    }

    /// The bridge margins of stations `lo..=hi` along the middle row.
    fn margins(kerf: &Kerf, plate: &Plate, lo: usize, hi: usize) -> Vec<f64> {
        let row = plate.center_row();
        let (x_lo, x_hi) = (plate.cell_center(lo, row).0, plate.cell_center(hi, row).0);
        kerf.bridges(plate, x_lo, x_hi)
            .iter()
            .map(Bridge::margin)
            .collect()
    }

    /// A kerf whose width alternates by a cell from station to station, holding frozen melt
    /// between what the narrow and the wide stations need: one station's cells would seal
    /// every other station; read at inspection the plug bridges the mean gap, so every one.
    #[test]
    fn a_seal_read_at_inspection_bridges_the_kerfs_mean_gap() -> Result<(), SimError> {
        let mut plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        for ix in (0..nx).step_by(2) {
            for iz in 0..4 {
                if let Some(i) = plate.index(ix, c + 2, iz) {
                    plate.set_open(i, true, None);
                }
            }
        }
        let params = KerfParams {
            seal_at_inspection: true,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        let h = plate.params().cell;
        // 3.6 cells' skin where the gap is 3 and 4 cells wide, 3.5 on the mean.
        let held = 3.6 * h * h * params.bridge_skin;
        for v in kerf.frozen.iter_mut().skip(2 * nx).take(nx) {
            *v = held;
        }
        let (lo, hi) = (2, nx - 3);
        let by_station: Vec<bool> = (lo..=hi)
            .map(|ix| kerf.bridge(&plate, ix, 2..3).is_some())
            .collect();
        assert!(by_station.iter().step_by(2).all(|&s| !s), "{by_station:?}");
        assert!(by_station.iter().skip(1).step_by(2).all(|&s| s));
        assert!((lo..=hi).all(|ix| kerf.sealed_at_inspection(&plate, ix)));
        // The margin is the melt held against the mean gap's skin: 3.6 / 3.5.
        let margins = |kerf: &Kerf| margins(kerf, &plate, lo, hi);
        assert_eq!(margins(&kerf).len(), hi - lo + 1);
        assert!(margins(&kerf).iter().all(|m| (m - 3.6 / 3.5).abs() < 1e-9));
        // A third less melt bridges none of it.
        for v in kerf.frozen.iter_mut() {
            *v *= 2.0 / 3.0;
        }
        assert!((lo..=hi).all(|ix| !kerf.sealed_at_inspection(&plate, ix)));
        assert!(margins(&kerf).iter().all(|m| (m - 2.4 / 3.5).abs() < 1e-9));
        Ok(())
    }

    /// With `melt_drop` a plug of frozen melt is a Poisson number of drops. By hand: a skin
    /// of 2 drops (or 1.5: it takes two) from a mean of 2 fails with probability `3·e⁻²`;
    /// along a kerf of even deposit at the skin it needs, plugs seal as often as the Poisson
    /// law says (10 drops from a mean of 10: 0.542), each plug whole, more of them the more
    /// melt; without drops the same deposit seals every station or none.
    #[test]
    fn melt_in_drops_seals_a_kerf_in_patches_a_plug_long() -> Result<(), SimError> {
        let fewer_than_two = 3.0 * (-2.0f64).exp();
        assert!(drops_bridge(fewer_than_two + 1e-9, 2.0, 2.0));
        assert!(!drops_bridge(fewer_than_two - 1e-9, 2.0, 2.0));
        assert!(!drops_bridge(fewer_than_two - 1e-9, 2.0, 1.5));
        assert!(drops_bridge(0.0, 0.0, 0.0) && !drops_bridge(0.99, 0.0, 1.0));
        // Beyond `MAX_DROPS` the deposit is even; no count for a NaN.
        assert!(drops_bridge(0.0, 2e4, 1.5e4) && !drops_bridge(0.999, 1.4e4, 1.5e4));
        assert!(!drops_bridge(0.5, f64::NAN, 1.0) && !drops_bridge(0.5, 1.0, f64::NAN));

        let plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, h, row) = (plate.dims().0, plate.params().cell, plate.center_row());
        let params = KerfParams {
            seal_at_inspection: true,
            ..KerfParams::default()
        };
        // The 3-cell gap's skin, one station long; a drop a tenth of it over a plug.
        let skin = 3.0 * h * h * params.bridge_skin;
        let drop = skin / h * params.freeze_spread / 10.0;
        let stations = 2..nx - 2;
        let sealed = |margin: f64, drop: f64, seed: u64| -> Result<Vec<bool>, SimError> {
            let params = KerfParams {
                melt_drop: drop,
                ..params
            };
            let mut kerf = Kerf::new(params, &plate)?.with_drop_seed(seed);
            for v in kerf.frozen.iter_mut().skip(2 * nx).take(nx) {
                *v = margin * skin;
            }
            Ok(stations
                .clone()
                .map(|ix| kerf.sealed_at_inspection(&plate, ix))
                .collect())
        };
        assert!(sealed(1.0001, 0.0, 1)?.iter().all(|&s| s));
        assert!(sealed(0.9999, 0.0, 1)?.iter().all(|&s| !s));
        let plug = |ix: usize| (plate.cell_center(ix, row).0 / params.freeze_spread).floor();
        let share = |margin: f64| -> Result<f64, SimError> {
            let (mut yes, mut all) = (0usize, 0usize);
            for seed in 1..=40 {
                let s = sealed(margin, drop, seed)?;
                // A plug seals whole.
                for (a, b) in stations.clone().zip(stations.clone().skip(1)) {
                    if plug(a) == plug(b) {
                        assert_eq!(s.get(a - 2), s.get(b - 2), "seed {seed}, {a}, {b}");
                    }
                }
                yes += s.iter().filter(|&&s| s).count();
                all += s.len();
            }
            Ok(yes as f64 / all as f64)
        };
        let shares = [0.5, 0.8, 1.0, 1.25, 2.0]
            .iter()
            .map(|&m| share(m))
            .collect::<Result<Vec<_>, _>>()?;
        assert!(shares.windows(2).all(|w| w[0] <= w[1]), "{shares:?}");
        let (low, even, high) = (shares[0], shares[2], shares[4]);
        assert!((0.42..=0.67).contains(&even), "{shares:?}");
        assert!(low < 0.1 && high > 0.95, "{shares:?}");
        // Another seed, other patches.
        assert_ne!(sealed(1.0, drop, 1)?, sealed(1.0, drop, 2)?);
        // Half the cell, a plug as many drops: the same plugs seal at the same places.
        let fine = kerf_plate_with(
            PlateParams {
                length: 0.01,
                width: 0.006,
                layers: 4,
                thickness: 0.0127,
                cell: 0.5 * h,
                ..PlateParams::default()
            },
            |_, _| 600.0,
        )?;
        let (nf, hf) = (fine.dims().0, fine.params().cell);
        let skin_f = 3.0 * hf * hf * params.bridge_skin;
        let mut kerf_f = Kerf::new(
            KerfParams {
                melt_drop: skin_f / hf * params.freeze_spread / 10.0,
                ..params
            },
            &fine,
        )?
        .with_drop_seed(3);
        for v in kerf_f.frozen.iter_mut().skip(2 * nf).take(nf) {
            *v = skin_f;
        }
        let coarse = sealed(1.0, drop, 3)?;
        let mut compared = 0;
        for ixf in 4..nf - 4 {
            let place = (fine.cell_center(ixf, fine.center_row()).0 / params.freeze_spread).floor();
            if let Some(k) = stations.clone().position(|ix| plug(ix) == place) {
                let here = kerf_f.sealed_at_inspection(&fine, ixf);
                assert_eq!(
                    Some(&here),
                    coarse.get(k),
                    "station {ixf} of the finer grid"
                );
                compared += 1;
            }
        }
        assert!(compared > nf / 2, "{compared} of {nf}");
        let unread = KerfParams {
            melt_drop: drop,
            ..KerfParams::default()
        };
        assert!(matches!(
            unread.validate(),
            Err(SimError::InvalidParameter {
                field: "melt_drop",
                ..
            })
        ));
        Ok(())
    }

    /// With `exact_bridge_depth` the window is as deep as asked, not a whole number of
    /// layers: melt spread evenly over the layers of a kerf 3 cells wide, 4 mm deep windows
    /// on 3.175 mm layers hold `4 / 3.175` layers' worth of it against the same skin, where
    /// the two whole layers hold twice a layer's.
    #[test]
    fn an_exact_bridge_depth_holds_the_melt_of_that_depth() -> Result<(), SimError> {
        let plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, dz, h) = (plate.dims().0, plate.dz(), plate.params().cell);
        for exact in [false, true] {
            let params = KerfParams {
                seal_at_inspection: true,
                bridge_depth: 4e-3,
                exact_bridge_depth: exact,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            // Per layer and station, 0.75 of the skin that bridges 3 cells.
            let skin = 3.0 * h * h * params.bridge_skin;
            for v in kerf.frozen.iter_mut() {
                *v = 0.75 * skin;
            }
            let expected = if exact { 0.75 * 4e-3 / dz } else { 1.5 };
            let margins = margins(&kerf, &plate, 2, nx - 3);
            assert!(!margins.is_empty());
            assert!(
                margins.iter().all(|m| (m - expected).abs() < 1e-9),
                "{margins:?} against {expected}"
            );
            let sealed = (2..nx - 2).all(|ix| kerf.sealed_at_inspection(&plate, ix));
            assert_eq!(sealed, !exact, "0.94 of the skin does not seal");
        }
        Ok(())
    }

    /// With `sub_cell_gap` the gap counts what burnt of its wall cells: walls half burnt on
    /// both sides of a 3-cell kerf make a 4-cell gap, and the same melt bridges ¾ of it.
    #[test]
    fn a_sub_cell_gap_counts_its_part_burnt_walls() -> Result<(), SimError> {
        let plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, _, nz) = plate.dims();
        let (h, row) = (plate.params().cell, plate.center_row());
        for sub_cell_gap in [false, true] {
            let params = KerfParams {
                seal_at_inspection: true,
                sub_cell_gap,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let skin = 3.0 * h * h * params.bridge_skin;
            for v in kerf.frozen.iter_mut() {
                *v = skin;
            }
            for (ix, iz) in (0..nx).flat_map(|ix| (0..nz).map(move |iz| (ix, iz))) {
                for iy in [row - 2, row + 2] {
                    if let Some(j) = plate.index(ix, iy, iz) {
                        if let Some(b) = kerf.burnt.get_mut(j) {
                            *b = 0.5;
                        }
                    }
                }
            }
            let expected = if sub_cell_gap { 0.75 } else { 1.0 };
            let margins = margins(&kerf, &plate, 2, nx - 3);
            assert!(
                margins.iter().all(|m| (m - expected).abs() < 1e-9),
                "{margins:?} against {expected}"
            );
        }
        Ok(())
    }

    /// With `edge_from_burn_depth` each side's edge lies where the burn depth, log-linear
    /// between the last open column's centre and the first solid one's, reaches the layer's
    /// middle. On a 3-cell kerf whose open columns burnt 2·d and whose walls d/4: in the
    /// bottom layer (middle at ⅞ d) each edge lies ln(2/0.875)/ln 8 = 0.398 of a cell out of
    /// the last open centre, a gap of 2.795 cells; in the top layer (⅛ d, less than the walls
    /// burnt) at the walls' centres, 4 cells; a depth falling by the same factor either side
    /// of the face puts the edge at the face, the whole cells' 3. The bridge's margin is
    /// read against that gap.
    #[test]
    fn the_gaps_edge_lies_where_the_burn_depth_reaches_the_layer() -> Result<(), SimError> {
        let plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, ny, _) = plate.dims();
        let (h, c, d) = (plate.params().cell, plate.center_row(), 0.0127);
        let params = KerfParams {
            seal_at_inspection: true,
            edge_from_burn_depth: true,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        let profile = |kerf: &mut Kerf, open: f64, wall: f64| {
            for (ix, iy) in (0..nx).flat_map(|ix| (0..ny).map(move |iy| (ix, iy))) {
                let depth = match iy.abs_diff(c) {
                    0 | 1 => open,
                    2 => wall,
                    _ => 0.0,
                };
                if let Some(v) = kerf.burn_depth.get_mut(iy * nx + ix) {
                    *v = depth;
                }
            }
        };
        profile(&mut kerf, 2.0 * d, 0.25 * d);
        let t = (2.0_f64 / 0.875).ln() / 8.0_f64.ln();
        let bottom = kerf.gap_to_burn_depth(&plate, 5, 3, 0.875 * d);
        assert!((bottom - (2.0 + 2.0 * t)).abs() < 1e-12, "{bottom}");
        assert!((bottom - 2.795).abs() < 1e-3, "{bottom}");
        let top = kerf.gap_to_burn_depth(&plate, 5, 0, 0.125 * d);
        assert!((top - 4.0).abs() < 1e-12, "{top}");
        // Frozen melt for a 3-cell skin in every layer: the bottom layer's narrower gap is
        // the window nearest to bridging.
        let skin = 3.0 * h * h * params.bridge_skin;
        for v in kerf.frozen.iter_mut() {
            *v = skin;
        }
        let margins = margins(&kerf, &plate, 2, nx - 3);
        assert!(
            margins.iter().all(|m| (m - 3.0 / bottom).abs() < 1e-9),
            "{margins:?} against {}",
            3.0 / bottom
        );
        profile(&mut kerf, 2.0 * 0.5 * d, 0.5 * 0.5 * d);
        let face = kerf.gap_to_burn_depth(&plate, 5, 1, 0.5 * d);
        assert!((face - 3.0).abs() < 1e-12, "{face}");
        // A wall the oxygen never reached: the edge at the last open centre.
        profile(&mut kerf, 0.2 * d, 0.0);
        let bare = kerf.gap_to_burn_depth(&plate, 5, 1, 0.1 * d);
        assert!(bare > 2.0 && bare < 2.0 + 1e-2, "{bare}");
        Ok(())
    }

    /// With `deposit_at_freezing_depth` a parcel of melt is held at the depth where its
    /// enthalpy, falling towards the walls', crosses the freezing point: from the top of the
    /// layer below its own, `L·ln((e − e_w)/(e_f − e_w))` down, inside the layer it froze in,
    /// and the whole of it (spread along the kerf as by layer).
    #[test]
    fn frozen_melt_is_held_at_the_depth_it_froze() -> Result<(), SimError> {
        let wall = 600.0;
        let mut plate = kerf_plate(8, 0.0127, |_, _| wall)?;
        let (nx, c, dz, h) = (
            plate.dims().0,
            plate.center_row(),
            plate.dz(),
            plate.params().cell,
        );
        let params = KerfParams {
            seal_at_inspection: true,
            deposit_at_freezing_depth: true,
            chill_length: 4e-3,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        let tables = plate.tables();
        let (e, e_w, e_f) = (
            tables.enthalpy(1550.0),
            tables.enthalpy(wall),
            tables.enthalpy(params.freeze),
        );
        let fraction = 0.01;
        kerf.run_down(&mut plate, (12, c + 1, 0), e, fraction, 1.0);
        let depth = dz + params.chill_length * ((e - e_w) / (e_f - e_w)).ln();
        let bin = (depth / kerf.depth_bin) as usize;
        let held: f64 = (0..nx)
            .map(|x| kerf.frozen_at_depth[x * kerf.depth_bins + bin])
            .sum();
        let volume = fraction * h * h * dz;
        assert!(
            (held - volume).abs() < 1e-9 * volume,
            "{held} against {volume}"
        );
        let all: f64 = kerf.frozen_at_depth.iter().sum();
        assert!((all - volume).abs() < 1e-9 * volume, "{all}");
        // The layer it froze in holds it too.
        let layer = (depth / dz) as usize;
        let by_layer = kerf.frozen_by_layer();
        assert!(
            (by_layer[layer] - volume).abs() < 1e-9 * volume,
            "{by_layer:?} at {depth}"
        );
        assert!(depth > dz && depth < 0.0127);
        Ok(())
    }

    /// With `deposit_at_freezing_depth` the bridge's window slides a depth bin at a time:
    /// melt for a skin across a 3-cell gap, held in a band `bridge_depth` deep that straddles
    /// two layers, bridges it exactly, where windows of whole layers hold only part of it.
    #[test]
    fn a_bridge_window_at_any_depth_holds_a_deposit_across_layers() -> Result<(), SimError> {
        let plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, h, dz) = (plate.dims().0, plate.params().cell, plate.dz());
        let params = KerfParams {
            seal_at_inspection: true,
            deposit_at_freezing_depth: true,
            bridge_depth: dz,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        let skin = 3.0 * h * h * params.bridge_skin;
        // A band one layer deep from the middle of layer 1 to the middle of layer 2.
        let (lo, hi) = (1.5 * dz, 2.5 * dz);
        let bins: Vec<usize> = (0..kerf.depth_bins)
            .filter(|&b| {
                let z = (b as f64 + 0.5) * kerf.depth_bin;
                z > lo && z < hi
            })
            .collect();
        assert_eq!(bins.len() as f64, (dz / kerf.depth_bin).round());
        for x in 0..nx {
            for &b in &bins {
                kerf.frozen_at_depth[x * kerf.depth_bins + b] = skin / bins.len() as f64;
            }
        }
        let sliding = margins(&kerf, &plate, 2, nx - 3);
        assert!(
            sliding.iter().all(|m| (m - 1.0).abs() < 1e-9),
            "{sliding:?}"
        );
        // Read by whole layers (the same melt in layers 1 and 2, half each) it is half.
        let mut by_layer = Kerf::new(
            KerfParams {
                deposit_at_freezing_depth: false,
                exact_bridge_depth: true,
                ..params
            },
            &plate,
        )?;
        for x in 0..nx {
            for lz in [1, 2] {
                by_layer.frozen[lz * nx + x] = 0.5 * skin;
            }
        }
        let halves = margins(&by_layer, &plate, 2, nx - 3);
        assert!(halves.iter().all(|m| (m - 0.5).abs() < 1e-9), "{halves:?}");
        Ok(())
    }

    /// The burn depth a column counts goes on after it is cut through, at the rate a solid
    /// column burns: under the jet's axis and beside the kerf alike `u_ox·φ·dt` a step.
    #[test]
    fn a_column_cut_through_goes_on_counting_its_burn_depth() -> Result<(), SimError> {
        let mut plate = kerf_plate(4, 0.0127, |_, _| 1200.0)?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        let params = KerfParams {
            edge_from_burn_depth: true,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        let ix = 10;
        let (x, y) = plate.cell_center(ix, c);
        let jet = Jet { x, y, oxygen: true };
        let dt = 1e-4;
        kerf.step(&mut plate, dt, &jet)?;
        for rows in [0, 2] {
            let iy = c + rows;
            let (px, py) = plate.cell_center(ix, iy);
            let expected = params.burn_speed * dt * kerf.exposure(&jet, px, py);
            let got = kerf.burn_depth.get(iy * nx + ix).copied().unwrap_or(0.0);
            assert!(expected > 0.0);
            assert!(
                (got - expected).abs() <= 1e-12 * expected,
                "row +{rows}: {got} against {expected}"
            );
        }
        Ok(())
    }

    /// A station's depth is how far down its centre column is open: the thickness through a
    /// kerf, two layers where only the top two are open, none on uncut steel.
    #[test]
    fn a_station_reports_how_deep_its_kerf_is_open() -> Result<(), SimError> {
        let mut plate = kerf_plate(4, 0.0127, |_, _| 600.0)?;
        let (nx, row, dz) = (plate.dims().0, plate.center_row(), plate.dz());
        for iz in 2..4 {
            if let Some(i) = plate.index(3, row, iz) {
                plate.set_open(i, false, Some(600.0));
            }
        }
        for iz in 0..4 {
            if let Some(i) = plate.index(5, row, iz) {
                plate.set_open(i, false, Some(600.0));
            }
        }
        let kerf = Kerf::new(KerfParams::default(), &plate)?;
        let out = kerf.outcome(&plate, 0.0, 1.0);
        assert_eq!(out.stations.len(), nx);
        for (ix, st) in out.stations.iter().enumerate() {
            let depth = match ix {
                3 => 2.0 * dz,
                5 => 0.0,
                _ => 4.0 * dz,
            };
            assert!((st.depth - depth).abs() < 1e-12, "{ix}: {}", st.depth);
            assert_eq!(st.through, depth > 3.0 * dz);
        }
        Ok(())
    }

    /// A 4-layer plate at 1000 °C whose centre column is open in its top two layers: under
    /// the jet the shallow columns burn in layer 0 and the centre one in layer 2.
    fn stepped_front(kerf: KerfParams) -> Result<(Kerf, Plate, usize, usize), SimError> {
        let mut plate = Plate::new(PlateParams {
            length: 0.01,
            width: 0.006,
            layers: 4,
            ..PlateParams::default()
        })?;
        let (nx, ny, nz) = plate.dims();
        let (ix, iy) = plate.column_at(0.005, 0.0).unwrap_or((0, 0));
        for i in 0..nx * ny * nz {
            plate.set_open(i, false, Some(1000.0));
        }
        for iz in 0..2 {
            if let Some(i) = plate.index(ix, iy, iz) {
                plate.set_open(i, true, None);
            }
        }
        let mut kerf = Kerf::new(kerf, &plate)?;
        let jet = Jet {
            x: 0.005,
            y: 0.0,
            oxygen: true,
        };
        kerf.step(&mut plate, 1e-4, &jet)?;
        Ok((kerf, plate, ix, iy))
    }

    #[test]
    fn an_oxygen_supply_caps_the_burn_and_feeds_the_top_first() -> Result<(), SimError> {
        let (free, ..) = stepped_front(KerfParams::default())?;
        assert!(free.burnt_mass() > 0.0);
        // Oxygen for a tenth of what the free front burns in the step (1e-4 s).
        let p = KerfParams::default();
        let iron_per_m3h =
            p.oxygen_use * OXYGEN_DENSITY / 3600.0 * 1e-4 / (OXYGEN_PER_IRON * p.oxidised_fraction);
        let flow = 0.1 * free.burnt_mass() / iron_per_m3h;
        let (kerf, plate, ix, iy) = stepped_front(KerfParams {
            oxygen_flow: flow,
            ..p
        })?;
        let supplied = flow * iron_per_m3h;
        assert!((kerf.burnt_mass() - supplied).abs() <= 1e-9 * supplied);
        // The top layer took it all: the deep centre cell got none.
        let deep = plate.index(ix, iy, 2).unwrap_or(0);
        assert_eq!(kerf.burnt.get(deep).copied(), Some(0.0));
        let beside = plate.index(ix + 1, iy, 0).unwrap_or(0);
        assert!(kerf.burnt.get(beside).is_some_and(|&b| b > 0.0));
        // Enough oxygen: the same burn as without a supply limit.
        let (ample, ..) = stepped_front(KerfParams {
            oxygen_flow: 1e3 * flow,
            ..p
        })?;
        assert!((ample.burnt_mass() - free.burnt_mass()).abs() <= 1e-9 * free.burnt_mass());
        Ok(())
    }

    #[test]
    fn lower_walls_run_off_only_when_every_layer_may() -> Result<(), SimError> {
        // A kerf through a 4-layer plate whose second layer is molten beside it, the top
        // solid and cool: only `physical_runoff` lets that melt leave the wall.
        let run = |all: bool| -> Result<u64, SimError> {
            let mut plate = kerf_plate(
                4,
                0.0127,
                |iz, d| {
                    if iz == 1 && d <= 3 {
                        1510.0
                    } else {
                        800.0
                    }
                },
            )?;
            let params = KerfParams {
                physical_runoff: all,
                ..KerfParams::default()
            };
            Ok(melt_runs_off(params, &mut plate)?.runoff_cells())
        };
        assert_eq!(run(false)?, 0);
        assert!(run(true)? > 0);
        Ok(())
    }

    #[test]
    fn frozen_melt_seals_over_a_skin_deep_window_not_one_layer() -> Result<(), SimError> {
        // 16 layers of 0.79 mm under a 1 mm skin: melt freezing alternately into layers 5 and
        // 6 seals once the two together hold a skin across the 3-cell gap (8 parcels of
        // ½·h²·dz at the landing station), not when each layer alone would (16).
        let mut plate = kerf_plate(16, 0.0127, |_, _| 800.0)?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        let mid = layer_middle(plate.dz());
        let mut kerf = Kerf::new(KerfParams::default(), &plate)?;
        let e = plate.tables().enthalpy(1300.0);
        let ix = nx / 2;
        let sealed = |kerf: &Kerf, plate: &Plate| {
            (5..=6).any(|iz| plate.index(ix, c, iz).is_some_and(|i| kerf.is_sealed(i)))
        };
        for k in 0..7 {
            kerf.deposit(&mut plate, ix, mid(5 + k % 2), e, 1.0);
            assert!(!sealed(&kerf, &plate), "sealed after {} parcels", k + 1);
        }
        kerf.deposit(&mut plate, ix, mid(6), e, 1.0);
        assert!(sealed(&kerf, &plate));
        // Both layers of the window are closed, across the whole gap.
        for iz in 5..=6 {
            for iy in c - 1..=c + 1 {
                assert!(plate.index(ix, iy, iz).is_some_and(|i| !plate.is_open(i)));
            }
        }
        Ok(())
    }

    #[test]
    fn frozen_melt_spreads_along_the_kerf_over_the_freeze_spread() -> Result<(), SimError> {
        // One parcel on 0.5 mm stations: weights falling to zero at the spread, so 1 mm gives
        // ¼, ½, ¼, and 3 mm reaches five stations either side (1 − k/6, over 6): the same
        // volume, in its own layer.
        let spread = |freeze_spread: f64| -> Result<(Vec<f64>, Vec<f64>), SimError> {
            let mut plate = kerf_plate(4, 0.0127, |_, _| 800.0)?;
            let params = KerfParams {
                freeze_spread,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let (nx, ix) = (plate.dims().0, plate.dims().0 / 2);
            let e = plate.tables().enthalpy(1300.0);
            let at = layer_middle(plate.dz())(2);
            kerf.deposit(&mut plate, ix, at, e, 1.0);
            let stations = kerf.frozen.get(2 * nx + ix - 4..=2 * nx + ix + 4);
            Ok((
                stations.map(<[f64]>::to_vec).unwrap_or_default(),
                kerf.frozen_by_layer(),
            ))
        };
        let parcel = 0.5e-3 * 0.5e-3 * 0.0127 / 4.0;
        let (narrow, by_layer) = spread(1e-3)?;
        let (wide, wide_by_layer) = spread(3e-3)?;
        let expect = |w: &[f64]| w.iter().map(|x| x * parcel).collect::<Vec<f64>>();
        let near = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15)
        };
        assert!(near(
            &narrow,
            &expect(&[0., 0., 0., 0.25, 0.5, 0.25, 0., 0., 0.])
        ));
        let w = [2., 3., 4., 5., 6., 5., 4., 3., 2.].map(|k| k / 36.0);
        assert!(near(&wide, &expect(&w)), "{wide:?}");
        for layers in [by_layer, wide_by_layer] {
            assert_eq!(layers.len(), 4);
            assert!(near(&layers, &[0.0, 0.0, parcel, 0.0]), "{layers:?}");
        }
        let bad = KerfParams {
            freeze_spread: 0.0,
            ..KerfParams::default()
        };
        assert!(bad.validate().is_err());
        Ok(())
    }

    /// `bridge_depth` pools frozen melt over a depth of its own: a 0.5 mm skin on 1.59 mm
    /// layers pools one layer by default, so melt frozen 0.6 of a skin into each of two layers
    /// seals nothing; pooled over two layers' depth it seals the gap in both.
    #[test]
    fn frozen_melt_pools_over_the_bridge_depth() -> Result<(), SimError> {
        let sealed = |bridge_depth: f64| -> Result<bool, SimError> {
            let mut plate = kerf_plate(8, 0.0127, |_, _| 800.0)?;
            let (h, dz) = (plate.params().cell, plate.dz());
            let params = KerfParams {
                bridge_skin: 0.5e-3,
                bridge_depth,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let (ix, c) = (plate.dims().0 / 2, plate.center_row());
            // The gap is three cells wide; the station gets half of each parcel (¼, ½, ¼).
            let skin = 3.0 * h * h * params.bridge_skin;
            let fraction = 0.6 * skin / (0.5 * h * h * dz);
            let e = plate.tables().enthalpy(1300.0);
            let mid = layer_middle(dz);
            kerf.deposit(&mut plate, ix, mid(2), e, fraction);
            kerf.deposit(&mut plate, ix, mid(3), e, fraction);
            let gap = [2, 3].map(|iz| plate.index(ix, c, iz).is_some_and(|i| kerf.is_sealed(i)));
            Ok(gap == [true, true])
        };
        assert!(!sealed(0.0)?, "one layer deep: 0.6 of a skin in each");
        assert!(sealed(2.0 * 0.0127 / 8.0)?, "two layers deep: 1.2 skins");
        let bad = KerfParams {
            bridge_depth: -1e-3,
            ..KerfParams::default()
        };
        assert!(bad.validate().is_err());
        Ok(())
    }

    #[test]
    fn the_drag_band_is_as_wide_on_every_grid() -> Result<(), SimError> {
        // 5 mm behind the jet the Gaussian spread is gone (e^-22); what is left is the drag,
        // e^-5 over a band 2·r_j = 1.5 mm wide. Summed across the columns it is 1.5 mm wide at
        // 0.5 mm cells (three whole columns) and at 0.25 mm (five whole, two halves), not the
        // 1.75 mm of seven columns whose centres lie inside it.
        let jet = Jet {
            x: 0.01,
            y: 0.0,
            oxygen: true,
        };
        for cell in [0.5e-3, 0.25e-3] {
            let plate = Plate::new(PlateParams {
                length: 0.02,
                width: 0.006,
                cell,
                ..PlateParams::default()
            })?;
            let kerf = Kerf::new(KerfParams::default(), &plate)?;
            let x = 0.005;
            let drag = (-5.0f64).exp();
            let width: f64 = (0..plate.dims().1)
                .map(|iy| kerf.exposure(&jet, x, plate.cell_center(0, iy).1) / drag * cell)
                .sum();
            assert!((width - 1.5e-3).abs() < 1e-9, "{cell} m cells: {width} m");
        }
        Ok(())
    }

    #[test]
    fn a_wall_whose_face_melts_sheds_its_molten_layer() -> Result<(), SimError> {
        // Top-layer wall cells at 1450 °C with 1250 °C behind them: the face is at 1550 °C,
        // so the quarter of each cell nearest the kerf is past the 1500 °C melting point.
        let wall = |iz: usize, d: usize| match (iz, d) {
            (0, 2) => 1450.0,
            (0, 3) => 1250.0,
            _ => 800.0,
        };
        let mut plate = kerf_plate(4, 0.0127, wall)?;
        let calibrated = melt_runs_off(KerfParams::default(), &mut plate)?;
        assert_eq!(calibrated.runoff_volume(), 0.0, "no cell's mean is molten");
        let mut plate = kerf_plate(4, 0.0127, wall)?;
        let params = KerfParams {
            physical_runoff: true,
            ..KerfParams::default()
        };
        let e = |t: f64| plate.tables().enthalpy(t);
        let (e_wall, e_layer) = (e(1450.0), e(1525.0));
        let mut kerf = melt_runs_off(params, &mut plate)?;
        let (nx, h, dz) = (plate.dims().0, plate.params().cell, plate.dz());
        let layer = 0.25 * h * h * dz;
        let expected = 2.0 * nx as f64 * layer;
        assert!(
            (kerf.runoff_volume() - expected).abs() < 1e-9 * expected,
            "{} m³, expected {expected}",
            kerf.runoff_volume()
        );
        assert_eq!(kerf.runoff_cells(), 0, "the walls stay");
        let faces = kerf.runoff_faces();
        assert!(
            (faces.walls - expected).abs() < 1e-9 * expected,
            "{faces:?}"
        );
        assert_eq!((faces.front, faces.start, faces.floor), (0.0, 0.0, 0.0));
        let i = plate.index(nx / 2, plate.center_row() + 2, 0).unwrap_or(0);
        assert!(!plate.is_open(i));
        assert!((kerf.burnt.get(i).copied().unwrap_or(0.0) - 0.25).abs() < 1e-12);
        // The layer took its heat: the rest of the cell holds what is left, and is cooler.
        let kept = 0.75 * plate.enthalpy_at(i) + 0.25 * e_layer;
        assert!((kept - e_wall).abs() < 1e-9 * e_wall);
        assert!(plate.temperature_at(i) < 1450.0);
        // What left does not leave again: the cooler face has no new molten layer.
        let jet = Jet {
            x: -1.0,
            y: 0.0,
            oxygen: false,
        };
        kerf.step(&mut plate, 1e-3, &jet)?;
        assert!((kerf.runoff_volume() - expected).abs() < 1e-9 * expected);
        Ok(())
    }

    /// With `reaction_film`, the reaction heat a face neighbour takes is held in a film `δ`
    /// thick at its face: by hand, 0.5 mm cells and a 0.1 mm film (a fifth of the cell). Heat
    /// that leaves the film below the melting point stays; heat that brings it past melting
    /// sheds the film (`δ·h·dz`, not the cell) with that heat, and the rest of the cell keeps
    /// the rest of its enthalpy. The film's heat relaxes into the cell over `δ²/α`.
    #[test]
    fn a_wall_film_holds_the_reaction_heat_and_sheds_at_the_melting_point() -> Result<(), SimError>
    {
        let mut plate = kerf_plate(4, 0.0127, |_, _| 1000.0)?;
        let params = KerfParams {
            reaction_film: 0.1e-3,
            physical_runoff: true,
            ..KerfParams::default()
        };
        let mut kerf = Kerf::new(params, &plate)?;
        assert!(Kerf::new(KerfParams::default(), &plate)?.film.is_empty());
        let (nx, h, dz) = (plate.dims().0, plate.params().cell, plate.dz());
        let (ix, iy) = (nx / 2, plate.center_row() + 2);
        let j = plate.index(ix, iy, 1).unwrap_or(0);
        let e = |plate: &Plate, t: f64| plate.tables().enthalpy(t);
        let e_cell = plate.enthalpy_at(j);
        let jet = Jet {
            x: -1.0,
            y: 0.0,
            oxygen: false,
        };
        // Some of the heat the film needs to reach 1600 °C: at 1300 °C it stays.
        // The film is a fifth of the cell: its heat F raises it by 5·F over the cell's own.
        let needed = (e(&plate, 1600.0) - e_cell) / 5.0;
        let half = (e(&plate, 1300.0) - e_cell) / 5.0;
        plate.add_energy(j, half);
        kerf.add_to_film(&plate, j, half, true);
        kerf.shed_film(&mut plate, &jet, (ix, iy, 1), j, 3);
        assert_eq!(kerf.runoff_volume(), 0.0);
        assert!((kerf.film.get(j).copied().unwrap_or(0.0) - half).abs() < 1e-9 * half);
        // The rest, in the same instant: the film is at 1600 °C and leaves.
        plate.add_energy(j, needed - half);
        kerf.add_to_film(&plate, j, needed - half, true);
        let before = plate.enthalpy_at(j);
        kerf.shed_film(&mut plate, &jet, (ix, iy, 1), j, 3);
        let layer = 0.2 * h * h * dz;
        assert!((kerf.runoff_volume() - layer).abs() < 1e-9 * layer);
        assert!((kerf.runoff_faces().walls - layer).abs() < 1e-9 * layer);
        assert!((kerf.burnt.get(j).copied().unwrap_or(0.0) - 0.2).abs() < 1e-12);
        assert_eq!(kerf.film.get(j).copied(), Some(0.0));
        assert!(!plate.is_open(j));
        let kept = 0.8 * plate.enthalpy_at(j) + 0.2 * e(&plate, 1600.0);
        assert!(
            (kept - before).abs() < 1e-9 * before,
            "{kept} against {before}"
        );
        assert!(
            (plate.enthalpy_at(j) - e_cell).abs() < 1e-6 * e_cell,
            "the film took its heat"
        );
        // After `δ²/α` the film holds 1/e of its heat.
        let k = plate.index(ix + 1, iy, 1).unwrap_or(0);
        let t = plate.temperature_at(k);
        let c = 0.5 * (e(&plate, t + 1.0) - e(&plate, t - 1.0));
        let tau = 0.1e-3 * 0.1e-3 * crate::steel::DENSITY * c / plate.tables().conductivity(t);
        kerf.add_to_film(&plate, k, half, true);
        kerf.time += tau;
        kerf.add_to_film(&plate, k, 0.0, true);
        let held = kerf.film.get(k).copied().unwrap_or(0.0);
        assert!(
            (held - half / std::f64::consts::E).abs() < 1e-9 * half,
            "{held}"
        );
        // A steady flux `q` over steps of any length holds `q·τ·(1 − exp(−t/τ))`: after 3τ
        // in 7 steps or in 40 (the cell's temperature, and so τ, unchanged).
        let q = 1e6; // J/kg per s
        for steps in [7, 40] {
            let mut kerf = Kerf::new(params, &plate)?;
            let dt = 3.0 * tau / steps as f64;
            for _ in 0..steps {
                kerf.time += dt;
                kerf.dt = dt;
                kerf.add_to_film(&plate, k, q * dt, true);
            }
            let held = kerf.film.get(k).copied().unwrap_or(0.0);
            let expected = q * tau * (1.0 - (-3.0f64).exp());
            assert!((held - expected).abs() < 1e-9 * expected, "{steps}: {held}");
        }
        Ok(())
    }

    /// With `reaction_film`, the heat runoff gives a wall stays in the wall's face film for a
    /// while: a second parcel right behind the first meets a hotter face than the cells' means
    /// give, loses less on its way down, and so holds more when it freezes or drains.
    #[test]
    fn the_heat_melt_gives_a_wall_stays_at_its_face_for_a_while() -> Result<(), SimError> {
        let parcels = |reaction_film: f64| -> Result<(f64, f64, f64), SimError> {
            let mut plate = kerf_plate(4, 0.0127, |_, _| 800.0)?;
            let params = KerfParams {
                physical_runoff: true,
                reaction_film,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            kerf.dt = 1e-4;
            let e = plate.tables().enthalpy(1550.0);
            let at = (15, plate.center_row() + 2, 0);
            let first = kerf.run_down(&mut plate, at, e, 0.2, 1.0);
            let second = kerf.run_down(&mut plate, at, e, 0.2, 1.0);
            let held = kerf.film.iter().sum::<f64>();
            Ok((first, second, held))
        };
        let (first, second, none) = parcels(0.0)?;
        assert_eq!(none, 0.0);
        let (film_first, film_second, held) = parcels(0.1e-3)?;
        assert!(held > 0.0, "the walls' films hold the melt's heat");
        assert_eq!(
            film_first, first,
            "the first parcel meets walls with empty films"
        );
        assert!(film_second > second, "{film_second} against {second} J/kg");
        assert!(second >= first, "the first parcel warmed the walls");
        Ok(())
    }

    /// A burn with a film puts heat in the films of the cells beside the burnt ones only, and
    /// holding it there changes no energy: hot steel under the standing jet, 0.1 mm films,
    /// nothing melting (the plate gains the reaction heat less the slag's, as without films).
    #[test]
    fn a_burn_fills_the_face_neighbours_films() -> Result<(), SimError> {
        let mut plate = plate()?;
        let (nx, ny, nz) = plate.dims();
        for i in 0..nx * ny * nz {
            plate.set_open(i, false, Some(1000.0));
        }
        let params = KerfParams {
            reaction_film: 0.1e-3,
            physical_runoff: true,
            melt: 5000.0, // nothing runs off: the balance is the burn's alone
            ..KerfParams::default()
        };
        let (kerf, gained, balance) = burn_under_the_jet(params, &mut plate)?;
        assert!((gained - balance).abs() <= 1e-9 * kerf.reaction_heat());
        assert!(kerf.film.iter().all(|&f| f >= 0.0 && f.is_finite()));
        let burnt = |i: usize| plate.is_open(i) || kerf.burnt.get(i).is_some_and(|&b| b > 0.0);
        let mut holding = 0;
        for iz in 0..nz {
            for iy in 0..ny {
                for ix in 0..nx {
                    let Some(i) = plate.index(ix, iy, iz) else {
                        continue;
                    };
                    if kerf.film.get(i).is_some_and(|&f| f > 0.0) {
                        holding += 1;
                        let beside = [
                            plate.index(ix + 1, iy, iz),
                            ix.checked_sub(1).and_then(|x| plate.index(x, iy, iz)),
                            plate.index(ix, iy + 1, iz),
                            iy.checked_sub(1).and_then(|y| plate.index(ix, y, iz)),
                        ];
                        assert!(
                            beside.into_iter().flatten().any(burnt),
                            "({ix}, {iy}, {iz})"
                        );
                    }
                }
            }
        }
        assert!(holding > 0, "the films hold heat");
        Ok(())
    }

    /// With `melt_at_melting_point` wall steel leaves at the melting point's enthalpy and the
    /// step's overshoot stays in the wall: a cell at 1550 °C runs off at 1500 °C and the cell
    /// behind it gains the difference; a molten layer whose face is at 1550 °C leaves at
    /// 1500 °C, not 1525 °C, and the rest of its cell keeps the rest.
    #[test]
    fn melt_leaves_at_the_melting_point_and_its_overshoot_stays() -> Result<(), SimError> {
        let wall = |iz: usize, d: usize| match (iz, d) {
            (0, 2) => 1550.0,
            (1, 2) => 1450.0,
            (1, 3) => 1250.0,
            _ => 800.0,
        };
        let params = KerfParams {
            physical_runoff: true,
            melt_at_melting_point: true,
            ..KerfParams::default()
        };
        let mut plate = kerf_plate(4, 0.0127, wall)?;
        let mut kerf = Kerf::new(params, &plate)?;
        let e = |plate: &Plate, t: f64| plate.tables().enthalpy(t);
        let (nx, c) = (plate.dims().0, plate.center_row());
        let at = |plate: &Plate, iy: usize, iz: usize| plate.index(nx / 2, iy, iz).unwrap_or(0);
        let (cell, behind) = (at(&plate, c + 2, 0), at(&plate, c + 3, 0));
        let before = plate.enthalpy_at(behind);
        let (fraction, e_melt) = kerf
            .molten_layer(&mut plate, cell, Some(behind))
            .unwrap_or_default();
        assert_eq!(fraction, 1.0);
        assert!((e_melt - e(&plate, 1500.0)).abs() < 1e-6 * e_melt);
        let gained = plate.enthalpy_at(behind) - before;
        let overshoot = e(&plate, 1550.0) - e(&plate, 1500.0);
        assert!(
            (gained - overshoot).abs() < 1e-6 * overshoot,
            "{gained} against {overshoot}"
        );
        // A face layer: a quarter of the cell past 1500 °C leaves at 1500 °C.
        let (cell, behind) = (at(&plate, c + 2, 1), at(&plate, c + 3, 1));
        let e_wall = plate.enthalpy_at(cell);
        let (layer, e_layer) = kerf
            .molten_layer(&mut plate, cell, Some(behind))
            .unwrap_or_default();
        assert!((layer - 0.25).abs() < 1e-12);
        assert!((e_layer - e(&plate, 1500.0)).abs() < 1e-6 * e_layer);
        let kept = 0.75 * plate.enthalpy_at(cell) + 0.25 * e_layer;
        assert!((kept - e_wall).abs() < 1e-9 * e_wall);
        Ok(())
    }

    /// A 4-layer ½ in plate with the half-cell surface and a kerf ([`kerf_plate_with`], each
    /// cell at `t(layer, rows from the middle)` °C) under a 20 kW flame centred on the wall
    /// cell beside the kerf: a 1 µs step sets the top cells' flux and moves nothing else. With
    /// that wall cell's top-layer index and the one behind it.
    fn flamed_kerf_edge(
        t: impl Fn(usize, usize) -> f64,
    ) -> Result<(Plate, usize, Option<usize>), SimError> {
        let params = PlateParams {
            length: 0.01,
            width: 0.006,
            layers: 4,
            thickness: 0.0127,
            surface: crate::thermal::SurfaceModel::HalfCell,
            ..PlateParams::default()
        };
        let mut plate = kerf_plate_with(params, t)?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        let (x, y) = plate.cell_center(nx / 2, c + 2);
        let flame = crate::thermal::Flame {
            x,
            y,
            power: 20_000.0,
            sigma: 0.003,
        };
        plate.step(1e-6, Some(&flame))?;
        let wall = plate.index(nx / 2, c + 2, 0).unwrap_or(0);
        let behind = plate.index(nx / 2, c + 3, 0);
        Ok((plate, wall, behind))
    }

    /// With `top_face_union` a wall cell at the kerf's top edge whose side and top faces have
    /// both melted sheds `a + b − a·b` of itself, the two layers with their corner once;
    /// without it the deeper layer. By hand: the side face extrapolated from the cell and the
    /// one behind, the top face the half-cell surface's.
    #[test]
    fn a_corner_whose_two_faces_melted_sheds_their_union() -> Result<(), SimError> {
        let (plate, wall, behind) = flamed_kerf_edge(|_, d| match d {
            0 | 1 => 800.0,
            2 => 1450.0,
            3 => 1250.0,
            _ => 1000.0,
        })?;
        let t1 = plate.temperature_at(wall);
        let t2 = behind.map_or(t1, |j| plate.temperature_at(j));
        let ts = plate.face_temperature(wall);
        let a = (t1 + 0.5 * (t1 - t2) - 1500.0) / (t1 - t2);
        let b = 0.5 * (ts - 1500.0) / (ts - t1);
        assert!(a > 0.1 && a < 0.5 && b > 0.1 && b < 0.5, "layers {a} / {b}");
        let deeper = KerfParams {
            physical_runoff: true,
            top_face_melts: true,
            ..KerfParams::default()
        };
        let union = KerfParams {
            top_face_union: true,
            ..deeper
        };
        let shed = |params: KerfParams| -> Result<f64, SimError> {
            let mut p = plate.clone();
            let mut kerf = Kerf::new(params, &p)?;
            Ok(kerf
                .molten_layer(&mut p, wall, behind)
                .unwrap_or_default()
                .0)
        };
        assert!((shed(deeper)? - a.max(b)).abs() < 1e-12);
        assert!((shed(union)? - (a + b - a * b)).abs() < 1e-12);
        // The union leaves with its mean enthalpy (the deeper face's), the rest keeps the rest.
        let mut p = plate.clone();
        let (layer, e_layer) = Kerf::new(union, &p)?
            .molten_layer(&mut p, wall, behind)
            .unwrap_or_default();
        let (before, after) = (plate.enthalpy_at(wall), p.enthalpy_at(wall));
        let kept = (1.0 - layer) * after + layer * e_layer;
        assert!((kept - before).abs() < 1e-9 * before, "energy kept");
        let unread = KerfParams {
            top_face_melts: false,
            ..union
        };
        assert!(matches!(
            Kerf::new(unread, &plate),
            Err(SimError::InvalidParameter {
                field: "top_face_union",
                ..
            })
        ));
        Ok(())
    }

    /// With `top_face_melts` a wall cell at the kerf's edge whose flame-heated top face is
    /// past the melting point sheds that face's layer, `½·(T_s − T_melt)/(T_s − T1)` of the
    /// cell, with the layer's mean enthalpy, the rest keeping the rest; without it, or under a
    /// cell that covers it, it sheds nothing (its side face is no hotter than its mean).
    #[test]
    fn a_flame_heated_top_face_sheds_its_molten_layer() -> Result<(), SimError> {
        let (mut plate, wall, behind) =
            flamed_kerf_edge(|_, d| if d >= 2 { 1450.0 } else { 800.0 })?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        let (t1, ts) = (plate.temperature_at(wall), plate.face_temperature(wall));
        assert!(
            t1 < 1500.0 && ts > 1600.0,
            "the top face is molten: {t1} / {ts} °C"
        );
        let params = KerfParams {
            physical_runoff: true,
            ..KerfParams::default()
        };
        let mut side_only = Kerf::new(params, &plate)?;
        let mut p2 = plate.clone();
        assert_eq!(side_only.molten_layer(&mut p2, wall, behind), None);
        let mut kerf = Kerf::new(
            KerfParams {
                top_face_melts: true,
                ..params
            },
            &plate,
        )?;
        let e_wall = plate.enthalpy_at(wall);
        let (layer, e_layer) = kerf
            .molten_layer(&mut plate, wall, behind)
            .unwrap_or_default();
        let expected = 0.5 * (ts - 1500.0) / (ts - t1);
        assert!(
            (layer - expected).abs() < 1e-12,
            "{layer} against {expected}"
        );
        let e_mean = plate.tables().enthalpy(0.5 * (ts + 1500.0));
        assert!((e_layer - e_mean).abs() < 1e-9 * e_mean);
        let kept = (1.0 - layer) * plate.enthalpy_at(wall) + layer * e_layer;
        assert!((kept - e_wall).abs() < 1e-9 * e_wall, "energy kept");
        // The cell below is covered: its face is its mean.
        let below = plate.index(nx / 2, c + 2, 1).unwrap_or(0);
        let beyond = plate.index(nx / 2, c + 3, 1);
        assert_eq!(kerf.molten_layer(&mut plate, below, beyond), None);
        // It reads the half-cell face and sheds a molten layer: without either, a typed error.
        let tfm = KerfParams {
            top_face_melts: true,
            ..KerfParams::default()
        };
        assert!(Kerf::new(tfm, &plate).is_err(), "needs physical_runoff");
        let centre = kerf_plate(4, 0.0127, |_, _| 800.0)?;
        let err = Kerf::new(
            KerfParams {
                physical_runoff: true,
                ..tfm
            },
            &centre,
        );
        assert!(err.is_err(), "needs the half-cell surface");
        Ok(())
    }

    /// A 4-layer ½ in plate at 800 °C whose kerf ends mid-plate: open through every layer
    /// up to station `end` (returned), solid from there on.
    fn kerf_ending_mid_plate() -> Result<(Plate, usize), SimError> {
        let mut plate = kerf_plate(4, 0.0127, |_, _| 800.0)?;
        let (nx, c) = (plate.dims().0, plate.center_row());
        let end = nx / 2;
        for ix in end..nx {
            for iy in c - 1..=c + 1 {
                for iz in 0..4 {
                    if let Some(i) = plate.index(ix, iy, iz) {
                        plate.set_open(i, false, Some(800.0));
                    }
                }
            }
        }
        Ok((plate, end))
    }

    #[test]
    fn melt_at_the_cuts_front_is_counted_apart_from_the_walls() -> Result<(), SimError> {
        // A kerf ending mid-plate: the molten top cell just ahead of its end has the kerf
        // behind it, so its melt leaves through the cut's front; a molten wall cell beside
        // the kerf leaves through the walls.
        let (mut plate, end) = kerf_ending_mid_plate()?;
        let c = plate.center_row();
        let (front, wall) = (plate.index(end, c, 0), plate.index(end - 4, c + 2, 0));
        for i in [front, wall].into_iter().flatten() {
            plate.set_open(i, false, Some(1510.0));
        }
        let kerf = melt_runs_off(KerfParams::default(), &mut plate)?;
        let (h, dz) = (plate.params().cell, plate.dz());
        let faces = kerf.runoff_faces();
        let cell = h * h * dz;
        assert!((faces.front - cell).abs() < 1e-12 * cell, "{faces:?}");
        assert!((faces.walls - cell).abs() < 1e-12 * cell, "{faces:?}");
        assert_eq!((faces.start, faces.floor), (0.0, 0.0));
        assert!((faces.total() - kerf.runoff_volume()).abs() < 1e-12 * cell);
        Ok(())
    }

    /// The front's runoff is spread over the 1 mm bins of the depths it left from: a whole
    /// top cell of a 4-layer ½ in plate (3.175 mm) puts a 3.175th of it into each of the first
    /// three bins and the rest into the fourth; what froze follows it.
    #[test]
    fn the_fronts_runoff_is_binned_by_the_depth_it_left_from() -> Result<(), SimError> {
        let (mut plate, end) = kerf_ending_mid_plate()?;
        let c = plate.center_row();
        if let Some(i) = plate.index(end, c, 0) {
            plate.set_open(i, false, Some(1510.0));
        }
        let params = KerfParams {
            seal_at_inspection: true,
            ..KerfParams::default()
        };
        let kerf = melt_runs_off(params, &mut plate)?;
        let (h, dz) = (plate.params().cell, plate.dz());
        let cell = h * h * dz;
        let fr = kerf.front_runoff_by_depth();
        assert_eq!(fr.ran_off.len(), 13, "12.7 mm in 1 mm bins");
        let share = [1.0, 1.0, 1.0, 0.175].map(|mm| mm / 3.175);
        for (k, &v) in fr.ran_off.iter().enumerate() {
            let expected = share.get(k).copied().unwrap_or(0.0) * cell;
            assert!(
                (v - expected).abs() < 1e-9 * cell,
                "bin {k}: {v} against {expected}"
            );
            assert_eq!(fr.whole_cells.get(k), Some(&v), "a whole cell");
        }
        let froze: f64 = fr.froze.iter().sum();
        assert!(froze > 0.0, "the walls at 800 °C freeze some of it");
        assert!((froze - kerf.frozen_volume()).abs() < 1e-9 * cell);
        for ((f, v), k) in fr.froze.iter().zip(&fr.ran_off).zip(0..) {
            assert!((f - v * froze / cell).abs() < 1e-9 * cell, "bin {k}");
        }
        // A molten layer from 0.6 to 1.8 mm: a third in the first bin, two in the second.
        let mut fr = FrontRunoff::new(0.0127);
        fr.add((0.6e-3, 1.8e-3), 1.2, 0.6, false);
        let near = |a: &[f64], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(near(&fr.ran_off, [0.4, 0.8, 0.0]), "{:?}", fr.ran_off);
        assert!(near(&fr.froze, [0.2, 0.4, 0.0]), "{:?}", fr.froze);
        assert!(fr.whole_cells.iter().all(|&w| w == 0.0));
        Ok(())
    }

    /// A kerf ending mid-plate with its molten front cell (calibrated model) at
    /// `(end, middle row, 0)`; the plate, the cell and its centre.
    fn molten_front() -> Result<(Plate, usize, (f64, f64)), SimError> {
        let (mut plate, end) = kerf_ending_mid_plate()?;
        let c = plate.center_row();
        let front = plate.index(end, c, 0).unwrap_or(0);
        plate.set_open(front, false, Some(1510.0));
        let centre = plate.cell_center(end, c);
        Ok((plate, front, centre))
    }

    /// With `clear_by_share` the stream's reach cuts a melting cell at its own edge: with the
    /// reach's edge just past the cell's centre, the centre rule keeps the whole cell in the
    /// stream, the share rule runs off the part outside (the disc's share of the cell,
    /// integrated here far finer than the rule samples it) and blows the rest out with the
    /// slag's heat.
    #[test]
    fn the_stream_clears_a_melting_cell_by_its_share_inside_the_reach() -> Result<(), SimError> {
        let p = KerfParams::default();
        // φ = clear_level at this distance from the axis.
        let edge = p.jet_radius * (2.0 * (1.0 / p.clear_level).ln()).sqrt();
        // The kerf, the cell's specific enthalpy, its size and its volume.
        let run = |clear_by_share: bool| -> Result<(Kerf, f64, f64, f64), SimError> {
            let (mut plate, front, (x, y)) = molten_front()?;
            let e = plate.enthalpy_at(front);
            let params = KerfParams {
                clear_by_share,
                ..p
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let jet = Jet {
                x: x - edge + 0.01e-3,
                y,
                oxygen: true,
            };
            kerf.melt_and_run_off(&mut plate, &jet);
            let h = plate.params().cell;
            Ok((kerf, e, h, h * h * plate.dz()))
        };
        let (centre, ..) = run(false)?;
        assert_eq!(
            centre.runoff_volume(),
            0.0,
            "the centre is inside the reach"
        );
        let (share, e, h, cell) = run(true)?;
        // The disc's share of the cell's top face, on a 400 × 400 grid.
        let n = 400;
        let inside = (0..n * n)
            .filter(|k| {
                let (a, b) = ((k / n) as f64 + 0.5, (k % n) as f64 + 0.5);
                let (dx, dy) = (
                    edge - 0.01e-3 + (a / n as f64 - 0.5) * h,
                    (b / n as f64 - 0.5) * h,
                );
                dx * dx + dy * dy <= edge * edge
            })
            .count() as f64
            / (n * n) as f64;
        assert!(inside > 0.4 && inside < 0.55, "{inside}");
        let ran = share.runoff_volume() / cell;
        assert!(
            (ran - (1.0 - inside)).abs() < 0.03,
            "ran off {ran}, outside {}",
            1.0 - inside
        );
        let blown = share.slag_heat() / (e * crate::steel::DENSITY * cell);
        assert!(
            (blown + ran - 1.0).abs() < 1e-9,
            "blown out {blown} + ran off {ran}"
        );
        Ok(())
    }

    /// With `reach_at_face` the stream's reach over the front's melting cell is read at the
    /// face it exposes to the kerf, half a cell closer to the jet than its centre: with the
    /// reach's edge between the two, the centre rule runs the cell off and the face rule keeps
    /// it in the stream; with `clear_by_share` too, the share of the face inside the reach
    /// (here the chord of the reach's circle across it, 0.6 of the face) stays and the rest
    /// runs off.
    #[test]
    fn the_stream_clears_a_fronts_melt_at_the_face_it_exposes() -> Result<(), SimError> {
        let p = KerfParams::default();
        let edge = p.jet_radius * (2.0 * (1.0 / p.clear_level).ln()).sqrt();
        let run = |reach_at_face: bool, clear_by_share: bool, delta: f64| {
            let (mut plate, _, (x, y)) = molten_front()?;
            let h = plate.params().cell;
            let mut kerf = Kerf::new(
                KerfParams {
                    reach_at_face,
                    clear_by_share,
                    ..p
                },
                &plate,
            )?;
            // The jet behind the front: the exposed face `edge − delta` from its axis.
            let jet = Jet {
                x: x - 0.5 * h - edge + delta,
                y,
                oxygen: true,
            };
            kerf.melt_and_run_off(&mut plate, &jet);
            Ok::<_, SimError>((kerf.runoff_volume() / (h * h * plate.dz()), h))
        };
        let (centre, h) = run(false, false, 0.01e-3)?;
        assert!(
            centre > 0.99,
            "the centre is outside the reach: all runs off ({centre})"
        );
        let (face, _) = run(true, false, 0.01e-3)?;
        assert_eq!(
            face, 0.0,
            "the face is inside the reach: it stays in the stream"
        );
        // A chord of 0.6 of the face's width inside the reach: 0.4 of the cell runs off.
        let delta = edge - (edge * edge - (0.3 * h).powi(2)).sqrt();
        let (share, _) = run(true, true, delta)?;
        assert!(
            (share - 0.4).abs() <= 0.05,
            "ran off {share} of the cell, 0.4 outside"
        );
        Ok(())
    }

    /// Molten steel wholly inside the stream's reach stays in place by default; with
    /// `blow_out_melt` the stream takes it with the slag: the cell opens, nothing runs off,
    /// and the blown-out volume and the slag's heat are the cell's.
    #[test]
    fn the_stream_blows_out_molten_steel_inside_its_reach() -> Result<(), SimError> {
        for blow_out_melt in [false, true] {
            let (mut plate, front, (x, y)) = molten_front()?;
            let e = plate.enthalpy_at(front);
            let cell = plate.params().cell.powi(2) * plate.dz();
            let params = KerfParams {
                blow_out_melt,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let jet = Jet { x, y, oxygen: true };
            kerf.melt_and_run_off(&mut plate, &jet);
            assert_eq!(kerf.runoff_volume(), 0.0);
            assert_eq!(plate.is_open(front), blow_out_melt);
            let blown = if blow_out_melt { cell } else { 0.0 };
            assert!((kerf.blown_out_volume() - blown).abs() <= 1e-12 * cell);
            let heat = blown * e * crate::steel::DENSITY;
            assert!((kerf.slag_heat() - heat).abs() <= 1e-9 * heat.max(1.0));
        }
        Ok(())
    }

    /// Slag of steel burnt outside the stream's reach (`slag_runoff`): the share that stays
    /// runs into the kerf behind the torch and freezes on its cold walls, `SLAG_SWELL` times
    /// the steel's volume, and the plate still gains the reaction heat less what leaves; the
    /// rest leaves with its heat and nothing of it freezes.
    #[test]
    fn slag_burnt_outside_the_streams_reach_runs_into_the_kerf() -> Result<(), SimError> {
        let db = 0.25;
        for stays in [0.0, 0.5, 1.0] {
            let (mut plate, end) = kerf_ending_mid_plate()?;
            let (ix, iy) = (end + 1, plate.center_row());
            let i = plate.index(ix, iy, 0).ok_or(SimError::InvalidParameter {
                field: "cell",
                value: 0.0,
                reason: "outside the test plate",
            })?;
            plate.set_open(i, false, Some(1200.0));
            let params = KerfParams {
                slag_temperature: 1700.0,
                slag_runoff: true,
                ..KerfParams::default()
            };
            let mut kerf = Kerf::new(params, &plate)?;
            let h = plate.params().cell;
            let cell_mass = crate::steel::DENSITY * h * h * plate.dz();
            let energy = |plate: &Plate| -> f64 {
                (0..plate.temperatures().len())
                    .map(|j| plate.enthalpy_at(j))
                    .sum::<f64>()
                    * cell_mass
            };
            let before = energy(&plate);
            let heat_per_burnt =
                params.heat_share * params.oxidised_fraction * params.heat_of_oxidation;
            let b = Burning {
                ix,
                iy,
                iz: 0,
                i,
                db,
                outside: true,
                stays,
            };
            let jet = Jet {
                x: -1.0,
                y: 0.0,
                oxygen: false,
            };
            kerf.burn_cell(&mut plate, &jet, b, heat_per_burnt, cell_mass);
            let gained = energy(&plate) - before;
            let expected = kerf.reaction_heat() - kerf.slag_heat();
            assert!(
                (gained - expected).abs() <= 1e-9 * kerf.reaction_heat(),
                "gained {gained} J, reaction less slag {expected} J"
            );
            let slag = plate.tables().enthalpy(1700.0) * db * cell_mass;
            let frozen = kerf.frozen_volume();
            let volume = stays * db * h * h * plate.dz() * SLAG_SWELL;
            assert!(
                (frozen - volume).abs() <= 1e-12 * volume,
                "{frozen} of {volume}"
            );
            if stays > 0.0 {
                assert!(kerf.slag_heat() < slag, "the walls took some of its heat");
                assert!(kerf.slag_heat() > (1.0 - stays) * slag);
            } else {
                assert!((kerf.slag_heat() - slag).abs() <= 1e-9 * slag);
            }
        }
        let needs_temperature = KerfParams {
            slag_runoff: true,
            ..KerfParams::default()
        };
        assert!(needs_temperature.validate().is_err());
        Ok(())
    }

    /// Which share of a burning column's slag stays (`slag_left`): none without `slag_runoff`
    /// or inside the reach; by the centre, all of it outside the reach unless the column lies
    /// ahead of the jet's axis with `slag_ahead_blown_out`; with `clear_by_share`, the share of
    /// the top face outside the reach and behind the axis.
    #[test]
    fn the_slag_left_in_the_kerf_is_what_lies_outside_the_streams_path() -> Result<(), SimError> {
        let plate = plate()?;
        let h = plate.params().cell;
        let jet = Jet {
            x: 0.005,
            y: 0.0,
            oxygen: true,
        };
        let kerf = |slag_runoff, slag_ahead_blown_out, clear_by_share| {
            Kerf::new(
                KerfParams {
                    slag_temperature: 1700.0,
                    slag_runoff,
                    slag_ahead_blown_out,
                    clear_by_share,
                    ..KerfParams::default()
                },
                &plate,
            )
        };
        // Far outside the reach, 3 mm beside the axis; ahead of it and behind it.
        let (ahead, behind) = ((jet.x + 2e-3, 3e-3), (jet.x - 2e-3, 3e-3));
        let off = kerf(false, false, false)?;
        assert_eq!(off.slag_left(&jet, ahead.0, ahead.1, true), 0.0);
        let centre = kerf(true, false, false)?;
        assert_eq!(centre.slag_left(&jet, ahead.0, ahead.1, true), 1.0);
        assert_eq!(
            centre.slag_left(&jet, jet.x, 0.0, false),
            0.0,
            "in the reach"
        );
        let blown = kerf(true, true, false)?;
        assert_eq!(blown.slag_left(&jet, ahead.0, ahead.1, true), 0.0);
        assert_eq!(blown.slag_left(&jet, behind.0, behind.1, true), 1.0);
        let share = kerf(true, true, true)?;
        assert_eq!(share.slag_left(&jet, behind.0, behind.1, true), 1.0);
        assert_eq!(share.slag_left(&jet, ahead.0, ahead.1, true), 0.0);
        assert_eq!(
            share.slag_left(&jet, jet.x - h, 0.0, false),
            0.0,
            "in the reach"
        );
        // A column centred on the axis, beside the reach, is half behind it.
        let half = share.slag_left(&jet, jet.x, 3e-3, true);
        assert!((half - 0.5).abs() < 1e-12, "{half}");
        // A column just ahead of the axis straddling the Gaussian reach's edge (radius
        // r_j·√(2 ln 5)) keeps the share of it outside, whatever its centre says.
        let p = KerfParams::default();
        let edge = p.jet_radius * (2.0 * (1.0 / p.clear_level).ln()).sqrt();
        let (x, y) = (jet.x + 0.5 * h, edge);
        let straddling = kerf(true, false, true)?.slag_left(&jet, x, y, true);
        assert!(straddling > 0.3 && straddling < 0.7, "{straddling}");
        Ok(())
    }

    /// The purity law (`oxygen_purity`): pure jet gas burns at `u_ox`, a point of purity lost
    /// costs 15 % of it, and gas at most ≈93 % pure does not burn; off, the rate is `φ`.
    #[test]
    fn the_oxidation_rate_follows_the_oxygens_purity() -> Result<(), SimError> {
        let plate = plate()?;
        let calibrated = Kerf::new(KerfParams::default(), &plate)?;
        assert_eq!(calibrated.oxidation_factor(0.3), 0.3);
        let p0 = 0.995;
        let pure = Kerf::new(
            KerfParams {
                oxygen_purity: p0,
                ..KerfParams::default()
            },
            &plate,
        )?;
        assert!((pure.oxidation_factor(1.0) - 1.0).abs() < 1e-12);
        // The share of jet gas that leaves the oxygen one point less pure.
        let phi = 1.0 - 0.01 / (p0 - 0.21);
        assert!((pure.oxidation_factor(phi) - 0.85).abs() < 1e-9);
        assert_eq!(pure.oxidation_factor(0.9), 0.0, "≈92 % pure");
        assert_eq!(pure.oxidation_factor(0.0), 0.0);
        let bad = KerfParams {
            oxygen_purity: 1.5,
            ..KerfParams::default()
        };
        assert!(Kerf::new(bad, &plate).is_err());
        Ok(())
    }

    /// Steel burnt in the jet's Gaussian tail, beyond the stream's clearing reach, is counted
    /// apart; with no clearing threshold every burning column is inside the reach.
    #[test]
    fn steel_burnt_outside_the_streams_reach_is_counted() -> Result<(), SimError> {
        let hot = || -> Result<Plate, SimError> {
            let mut plate = plate()?;
            let n = plate.dims();
            for i in 0..n.0 * n.1 * n.2 {
                plate.set_open(i, false, Some(1000.0));
            }
            Ok(plate)
        };
        let (kerf, ..) = burn_under_the_jet(KerfParams::default(), &mut hot()?)?;
        let (outside, all) = (kerf.burnt_outside_reach(), kerf.burnt_mass());
        assert!(outside > 0.0 && outside < all, "{outside} of {all}");
        let everywhere = KerfParams {
            clear_level: 0.0,
            ..KerfParams::default()
        };
        let (kerf, ..) = burn_under_the_jet(everywhere, &mut hot()?)?;
        assert!(kerf.burnt_mass() > 0.0);
        assert_eq!(kerf.burnt_outside_reach(), 0.0);
        Ok(())
    }

    /// With `quadratic_face` the wall's face temperature is the quadratic through its first
    /// three cells: exact for a quadratic profile, which the line through two reads colder.
    #[test]
    fn a_quadratic_face_reads_a_curved_walls_face_exactly() -> Result<(), SimError> {
        // 1400 °C at the face, u cells into the wall: 1400 − 200u + 40u².
        let profile = |d: usize| {
            let u = d as f64 - 1.5;
            1400.0 - 200.0 * u + 40.0 * u * u
        };
        let plate = kerf_plate(4, 0.0127, |_, d| profile(d))?;
        let e = |t: f64| plate.tables().enthalpy(t);
        for (quadratic_face, face) in [(false, 1370.0), (true, 1400.0)] {
            let kerf = Kerf::new(
                KerfParams {
                    physical_runoff: true,
                    quadratic_face,
                    ..KerfParams::default()
                },
                &plate,
            )?;
            let (_, ew) = kerf
                .kerf_wall(&plate, 3, 1, std::cmp::Ordering::Greater)
                .unwrap_or((0, 0.0));
            assert!((ew - e(face)).abs() < 1e-6 * ew, "{ew} against {}", e(face));
        }
        Ok(())
    }

    #[test]
    fn physical_runoff_meets_the_walls_face_temperature() -> Result<(), SimError> {
        let plate = kerf_plate(4, 0.0127, |_, d| if d == 2 { 1200.0 } else { 1000.0 })?;
        let c = plate.center_row();
        let wall = plate.index(3, c + 2, 1);
        let e = |t: f64| plate.tables().enthalpy(t);
        let calibrated = Kerf::new(KerfParams::default(), &plate)?;
        let (w, ew) = calibrated
            .kerf_wall(&plate, 3, 1, std::cmp::Ordering::Greater)
            .unwrap_or((0, 0.0));
        assert_eq!((Some(w), ew), (wall, e(1200.0)));
        let physical = Kerf::new(
            KerfParams {
                physical_runoff: true,
                ..KerfParams::default()
            },
            &plate,
        )?;
        let (w, ew) = physical
            .kerf_wall(&plate, 3, 1, std::cmp::Ordering::Greater)
            .unwrap_or((0, 0.0));
        // 1200 °C at the first cell's centre, 1000 at the next: 1300 °C at the face.
        assert_eq!(Some(w), wall);
        assert!((ew - e(1300.0)).abs() < 1e-6 * ew);
        Ok(())
    }
}
