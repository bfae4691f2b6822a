//! Plates × speeds under one parameter set, two runs at a time: a development aid for issue
//! 14's refits (SIM_STATUS.md). Arguments are `key=value`:
//!
//! ```text
//! cargo run --release -p oxycut-sim --example cut_matrix -- d=0.375,0.5 v=0.002,0.032,c \
//!     quick=1 layers=0 surface=half oxygen_flow=2.5 physical_runoff=1 heat_share=0.77
//! ```
//!
//! `v`: speeds in m/s, `c` for vision control (the paper's law), `S` for the settled law. Grid:
//! `cell` (mm), `layers`, `layer_mm`, `surface` (`centre`/`half`), the plate's `width_mm`;
//! kerf constants by their field names; `flame_power`, `blue_cutoff`, `slot_reach` (mm),
//! `seed`, `burn_spread`, `kerf_step` (ms), `quick`; the preheat monitor's `hold` (s) and
//! `readiness`; `profile=1` prints each cut along the path (`#` through, `s` sealed, `.`
//! neither), how deep the kerf is open along it, the bridge margin (frozen melt held / the
//! skin that bridges the final kerf, ≥ 1 seals at inspection, and the mean gap that skin
//! spans — the kerf's width in its bottom window, where the `kerf` column is the mean width of
//! the stations cut through), where its runoff froze, layer
//! by layer from the top, which faces it left, what the cells held when they burnt through
//! and what `front_at_slag_temperature` washed out.
use oxycut::session::{Conditioning, OpenLoop};
use oxycut_sim::experiment::{run_cut, run_cut_open_loop, ExperimentParams, Mode};
use oxycut_sim::thermal::SurfaceModel;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One run of the matrix.
#[derive(Clone, Copy)]
enum Run {
    /// A constant speed, m/s.
    Speed(f64),
    /// Vision control under this mode's law.
    Law(Mode),
}
use std::time::Instant;

fn main() {
    let mut p = ExperimentParams::default();
    let mut profile = false;
    let (mut plates, mut speeds) = (vec![0.25, 0.375, 0.5], vec![Run::Law(Mode::Controlled)]);
    let list = |v: &str| -> Vec<f64> { v.split(',').filter_map(|x| x.parse().ok()).collect() };
    for arg in std::env::args().skip(1) {
        let Some((k, v)) = arg.split_once('=') else {
            panic!("not key=value: {arg}")
        };
        let x: f64 = v.parse().unwrap_or(f64::NAN);
        let k2 = &mut p.rig.kerf;
        match k {
            "d" => plates = list(v),
            // First on the line: the grid-consistent configuration on `x` mm cells.
            "grid_consistent" => p = ExperimentParams::grid_consistent(x * 1e-3),
            "profile" => profile = x > 0.0,
            "v" => {
                speeds = v
                    .split(',')
                    .map(|s| match s {
                        "c" => Run::Law(Mode::Controlled),
                        "S" => Run::Law(Mode::Settled),
                        _ => match s.parse() {
                            Ok(v) if v > 0.0 => Run::Speed(v),
                            _ => panic!("not a speed (m/s), `c` or `S`: {s}"),
                        },
                    })
                    .collect()
            }
            "quick" => p.path_length = if x > 0.0 { 0.04 } else { 0.06 },
            "path_mm" => p.path_length = x * 1e-3,
            "cell" => p.rig.plate.cell = x * 1e-3,
            "width_mm" => p.width = x * 1e-3,
            "layers" => p.rig.plate.layers = x as usize,
            "layer_mm" => p.rig.plate.layer_thickness = x * 1e-3,
            "surface" => {
                p.rig.plate.surface = if v.starts_with('h') {
                    SurfaceModel::HalfCell
                } else {
                    SurfaceModel::CellCentre
                }
            }
            "seed" => p.rig.seed = x as u64,
            "burn_spread" => p.rig.burn_spread = x,
            "kerf_step" => p.rig.kerf_step = x * 1e-3,
            "flame_power" => p.rig.flame_power = x,
            "blue_cutoff" => p.rig.camera.blue_cutoff_temperature = x,
            "slot_reach" => p.rig.camera.slot_reach = x * 1e-3,
            "heat_share" => k2.heat_share = x,
            "downward_weight" => k2.downward_weight = x,
            "drag_length" => k2.drag_length = x * 1e-3,
            "clear_level" => k2.clear_level = x,
            "chill_length" => k2.chill_length = x * 1e-3,
            "creep_back" => k2.creep_back = x * 1e-3,
            "bridge_skin" => k2.bridge_skin = x * 1e-3,
            "bridge_depth" => k2.bridge_depth = x * 1e-3,
            "freeze_spread" => k2.freeze_spread = x * 1e-3,
            "swept_half_width" => k2.swept_half_width = x * 1e-3,
            "burn_speed" => k2.burn_speed = x,
            "oxygen_flow" => k2.oxygen_flow = x,
            "oxygen_use" => k2.oxygen_use = x,
            "physical_runoff" => k2.physical_runoff = x > 0.0,
            "slag_temperature" => k2.slag_temperature = x,
            "clear_by_share" => k2.clear_by_share = x > 0.0,
            "oxygen_purity" => k2.oxygen_purity = x,
            "jet_radius" => k2.jet_radius = x * 1e-3,
            "blow_out_melt" => k2.blow_out_melt = x > 0.0,
            "slag_runoff" => k2.slag_runoff = x > 0.0,
            "slag_ahead_blown_out" => k2.slag_ahead_blown_out = x > 0.0,
            "seal_at_inspection" => k2.seal_at_inspection = x > 0.0,
            "descent_from_mid_layer" => k2.descent_from_mid_layer = x > 0.0,
            "descent_as_curtain" => k2.descent_as_curtain = x > 0.0,
            "melt_at_melting_point" => k2.melt_at_melting_point = x > 0.0,
            "top_face_melts" => k2.top_face_melts = x > 0.0,
            "top_face_union" => k2.top_face_union = x > 0.0,
            "exact_bridge_depth" => k2.exact_bridge_depth = x > 0.0,
            "sub_cell_gap" => k2.sub_cell_gap = x > 0.0,
            "edge_from_burn_depth" => k2.edge_from_burn_depth = x > 0.0,
            "deposit_at_freezing_depth" => k2.deposit_at_freezing_depth = x > 0.0,
            "quadratic_face" => k2.quadratic_face = x > 0.0,
            "front_at_slag_temperature" => k2.front_at_slag_temperature = x > 0.0,
            "reach_at_face" => k2.reach_at_face = x > 0.0,
            "reaction_reach" => k2.reaction_reach = x * 1e-3,
            "reaction_depth" => k2.reaction_depth = x * 1e-3,
            "reaction_film" => k2.reaction_film = x * 1e-3,
            "melt_drop" => k2.melt_drop = x * 1e-9,
            "hold" | "readiness" => {
                if let Conditioning::Automatic(pre) = &mut p.session.conditioning {
                    if k == "hold" {
                        pre.hold = x;
                    } else {
                        pre.readiness = x;
                    }
                }
            }
            _ => panic!("unknown key {k}"),
        }
    }
    let jobs: Vec<(f64, Run)> = plates
        .iter()
        .flat_map(|&d| speeds.iter().map(move |&v| (d, v)))
        .collect();
    let next = AtomicUsize::new(0);
    let start = Instant::now();
    let mut rows: Vec<(usize, String)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let idx = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&(d, v)) = jobs.get(idx) else {
                            break;
                        };
                        let r = match v {
                            Run::Speed(v) => run_cut_open_loop(d, OpenLoop::step(v), &p),
                            Run::Law(mode) => run_cut(d, mode, &p),
                        };
                        let line = match r {
                            Ok(r) => {
                                // The pool over the second half of the cut.
                                let cut: Vec<_> = r
                                    .samples
                                    .iter()
                                    .filter(|s| s.velocity > 0.0 && s.convexity.is_some())
                                    .collect();
                                let half = cut.get(cut.len() / 2..).unwrap_or_default();
                                let mean = |f: &dyn Fn(&oxycut::telemetry::Sample) -> Option<f64>| {
                                    let v: Vec<f64> = half.iter().filter_map(|s| f(s)).collect();
                                    v.iter().sum::<f64>() / v.len().max(1) as f64
                                };
                                let s = &r.summary;
                                // The cut along the path: `#` through, `s` sealed, `.` not.
                                let stations: String = r
                                    .outcome
                                    .stations
                                    .iter()
                                    .map(|st| match (st.through, st.sealed) {
                                        (true, _) => '#',
                                        (false, true) => 's',
                                        (false, false) => '.',
                                    })
                                    .collect();
                                let stations = if profile {
                                    let frozen: Vec<String> =
                                        r.frozen_by_layer.iter().map(|v| format!("{:.0}", v * 1e9)).collect();
                                    let f = r.runoff_faces;
                                    // The bridge margin per tenth of the path, with the melt
                                    // held and the skin needed per mm of it: where a re-seal's
                                    // threshold is crossed.
                                    let b = &r.bridges;
                                    let tenth = b.len().div_ceil(10).max(1);
                                    let per_mm = 1e6 / p.rig.plate.cell;
                                    // The gap the skin spans, mm: skin = gap · cell · bridge_skin.
                                    let gap_mm = 1e3 / (p.rig.plate.cell * p.rig.kerf.bridge_skin);
                                    let margins: Vec<String> = b
                                        .chunks(tenth)
                                        .map(|c| {
                                            let n = c.len() as f64;
                                            let mean = |f: &dyn Fn(&oxycut_sim::kerf::Bridge) -> f64| c.iter().map(f).sum::<f64>() / n;
                                            format!(
                                                "{:.2} ({:.1}/{:.1}, {:.2})",
                                                mean(&|b| b.margin()),
                                                mean(&|b| b.held) * per_mm,
                                                mean(&|b| b.skin) * per_mm,
                                                mean(&|b| b.skin) * gap_mm
                                            )
                                        })
                                        .collect();
                                    // The margin over each mm of the path's first 16 mm: where a
                                    // re-sealing cut's start, open, ends.
                                    let cell = p.rig.plate.cell;
                                    let start: Vec<String> = (0..16)
                                        .map(|mm| {
                                            let c: Vec<f64> = b
                                                .iter()
                                                .enumerate()
                                                .filter(|&(k, _)| ((k as f64 + 0.5) * cell * 1e3).floor() as usize == mm)
                                                .map(|(_, b)| b.margin())
                                                .collect();
                                            format!("{:.2}", c.iter().sum::<f64>() / c.len().max(1) as f64)
                                        })
                                        .collect();
                                    // The front's runoff per mm of the depth it left from.
                                    let fr = &r.front_runoff;
                                    let by_depth: Vec<String> = fr
                                        .ran_off
                                        .iter()
                                        .zip(&fr.froze)
                                        .zip(&fr.whole_cells)
                                        .map(|((v, f), w)| format!("{:.0}/{:.0}/{:.0}", v * 1e9, f * 1e9, w * 1e9))
                                        .collect();
                                    // How deep the kerf is open, per tenth of the path, mm.
                                    let st = &r.outcome.stations;
                                    let depths: Vec<String> = st
                                        .chunks(st.len().div_ceil(10).max(1))
                                        .map(|c| format!("{:.1}", c.iter().map(|s| s.depth).sum::<f64>() / c.len() as f64 * 1e3))
                                        .collect();
                                    format!(
                                        "\n    {stations}\n    open depth by tenth of the path [mm]: {}\n    bridge margin by tenth of the path (held / skin, mm² per mm, the gap it spans, mm): {}\n    bridge margin by mm of the path's first 16 mm: {}\n    frozen by layer [mm³]: {}\n    the front's runoff by mm of the depth it left from (ran off / froze / of it whole cells, mm³): {}\n    runoff from the front {:.0}, walls {:.0}, floors {:.0}, start {:.0} mm³; burnt outside the stream's reach {:.2} g\n    burnt through holding {:.2} MJ/kg; washed out above the slag's enthalpy {:.1} kJ",
                                        depths.join(" "),
                                        margins.join(" "),
                                        start.join(" "),
                                        frozen.join(" "),
                                        by_depth.join(" "),
                                        f.front * 1e9,
                                        f.walls * 1e9,
                                        f.floor * 1e9,
                                        f.start * 1e9,
                                        r.burnt_outside_reach * 1e3,
                                        r.burnt_through_enthalpy * 1e-6,
                                        r.front_excess_heat * 1e-3
                                    )
                                } else {
                                    String::new()
                                };
                                format!(
                                    "{d:6.4} {:>6} success {:.3} sealed {:.3} kerf {:.2} mm  v {:.3} cm/s ready {:.2}   c {:.3} i {:.3} s {:.3}  runoff {:.1} frozen {:.1} mm³ burnt {:.2} g{stations}",
                                    match v {
                                        Run::Law(Mode::Settled) => "settl".into(),
                                        Run::Law(_) => "ctl".into(),
                                        Run::Speed(v) => format!("{:.3}", v * 100.0),
                                    },
                                    s.success_ratio, s.sealed_ratio, s.kerf_width * 1e3,
                                    s.mean_speed * 100.0, s.preheat_detected.unwrap_or(f64::NAN),
                                    mean(&|s| s.convexity), mean(&|s| s.intensity), mean(&|s| s.state),
                                    r.runoff_volume * 1e9, r.frozen_volume * 1e9, r.burnt_mass * 1e3
                                )
                            }
                            Err(e) => format!("{d}: {e}"),
                        };
                        eprintln!("{line}");
                        out.push((idx, line));
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_default())
            .collect()
    });
    rows.sort_by_key(|r| r.0);
    println!("--- {:.1} s", start.elapsed().as_secs_f64());
    for (_, r) in rows {
        println!("{r}");
    }
}
