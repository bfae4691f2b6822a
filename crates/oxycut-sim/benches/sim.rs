//! The simulator's hot paths (issue 14, item 7): one thermal step of the 0.5 in experiment
//! plate, one kerf step, one rendered 640 × 480 frame, and one frame interval (1/30 s) of the
//! plate and the kerf the old way (explicit sub-steps throughout) and the new way (the kerf's
//! window explicit, the rest super-stepped; session 5) — on a plate mid-cut (preheated and cut
//! for 1 s at 1 cm/s), so that the hot region, the kerf and the pool are in view. And one kerf
//! step of the grid-consistent set-up on 0.3 mm layers (session 21), whose runoff scans every
//! layer, mid-cut the same way.

use criterion::{criterion_group, criterion_main, Criterion};
use oxycut_sim::{
    camera::{CameraParams, Renderer},
    experiment::ExperimentParams,
    kerf::{Jet, Kerf, KerfParams},
    thermal::{Flame, Plate, PlateParams, SuperStep},
};

fn mid_cut() -> (Plate, Kerf, (f64, f64)) {
    let plate = PlateParams {
        thickness: 0.5 * 0.0254,
        length: 0.09,
        width: 0.03,
        ..PlateParams::default()
    };
    mid_cut_with(plate, KerfParams::default())
}

/// The grid-consistent set-up (`ExperimentParams::grid_consistent`, 0.375 mm cells) on 0.3 mm
/// layers, on a smaller plate than the experiment's.
fn mid_cut_thin_layers() -> (Plate, Kerf, (f64, f64)) {
    let p = ExperimentParams::grid_consistent(0.375e-3);
    let plate = PlateParams {
        thickness: 0.5 * 0.0254,
        length: 0.04,
        width: 0.02,
        layer_thickness: 0.3e-3,
        ..p.rig.plate
    };
    mid_cut_with(plate, p.rig.kerf)
}

fn mid_cut_with(plate: PlateParams, kerf: KerfParams) -> (Plate, Kerf, (f64, f64)) {
    let mut plate = Plate::new(plate).expect("valid plate");
    let mut kerf = Kerf::new(kerf, &plate).expect("valid kerf");
    let dt = 0.95 * plate.stable_dt();
    let mut x = 0.015;
    let mut t = 0.0;
    while t < 7.0 {
        let flame = Flame {
            x,
            y: 0.0,
            power: 1500.0,
            sigma: 4e-3,
        };
        plate.step(dt, Some(&flame)).expect("stable");
        if t > 6.0 {
            kerf.step(
                &mut plate,
                dt,
                &Jet {
                    x,
                    y: 0.0,
                    oxygen: true,
                },
            )
            .expect("valid");
            x += 0.01 * dt;
        }
        t += dt;
    }
    (plate, kerf, (x, 0.0))
}

fn bench(c: &mut Criterion) {
    let (plate, kerf, torch) = mid_cut();
    let dt = 0.95 * plate.stable_dt();
    let flame = Flame {
        x: torch.0,
        y: 0.0,
        power: 1500.0,
        sigma: 4e-3,
    };
    let jet = Jet {
        x: torch.0,
        y: 0.0,
        oxygen: true,
    };
    let mut p = plate.clone();
    c.bench_function("sim/thermal_step_0.5in", |b| {
        b.iter(|| p.step(dt, Some(&flame)).expect("stable"))
    });
    let (mut p, mut k) = (plate.clone(), kerf.clone());
    c.bench_function("sim/kerf_step_0.5in", |b| {
        b.iter(|| k.step(&mut p, dt, &jet).expect("valid"))
    });
    let (mut p, mut k, at) = mid_cut_thin_layers();
    let (thin_dt, thin_jet) = (
        0.95 * p.stable_dt(),
        Jet {
            x: at.0,
            y: 0.0,
            oxygen: true,
        },
    );
    c.bench_function("sim/kerf_step_0.5in_thin_layers", |b| {
        b.iter(|| k.step(&mut p, thin_dt, &thin_jet).expect("valid"))
    });
    // One frame interval at 1 cm/s, as `SimRig::advance` runs it (before: explicit steps of
    // the whole plate between the kerf's; after: `Plate::advance_windowed`).
    let frame = 1.0 / 30.0;
    let n = (frame / dt).ceil() as usize;
    let sub = frame / n as f64;
    let speed = 0.01;
    let flame_at = |x0: f64| {
        move |t: f64| {
            Some(Flame {
                x: x0 + speed * t,
                y: 0.0,
                power: 1500.0,
                sigma: 4e-3,
            })
        }
    };
    let (mut p, mut k) = (plate.clone(), kerf.clone());
    c.bench_function("sim/frame_explicit_0.5in", |b| {
        b.iter(|| {
            let at = flame_at(torch.0);
            for i in 0..n {
                let t = (i as f64 + 0.5) * sub;
                p.step(sub, at(t).as_ref()).expect("stable");
                let jet = Jet {
                    x: torch.0 + speed * t,
                    y: 0.0,
                    oxygen: true,
                };
                k.step(&mut p, sub, &jet).expect("valid");
            }
        })
    });
    let (mut p, mut k) = (plate.clone(), kerf.clone());
    let h = p.params().cell;
    let (mid, half) = (p.center_row(), (6.75e-3 / h).ceil() as usize);
    let window = (
        ((torch.0 - 0.011) / h).floor() as usize..((torch.0 + 0.0041) / h).ceil() as usize,
        mid - half..mid + half + 1,
    );
    c.bench_function("sim/frame_multirate_0.5in", |b| {
        b.iter(|| {
            let at = flame_at(torch.0);
            p.advance_windowed(
                SuperStep::Rkl1,
                frame,
                n,
                window.clone(),
                &at,
                &mut |p, i| {
                    let jet = Jet {
                        x: torch.0 + speed * (i as f64 + 0.5) * sub,
                        y: 0.0,
                        oxygen: true,
                    };
                    k.step(p, sub, &jet)
                },
            )
            .expect("stable")
        })
    });
    let mut p = plate.clone();
    c.bench_function("sim/frame_super_step_0.5in", |b| {
        b.iter(|| p.super_step(frame, Some(&flame)).expect("valid"))
    });
    let mut r = Renderer::new(CameraParams::default(), 1).expect("valid camera");
    let mut img = image::RgbImage::new(1, 1);
    let mut frame = 0;
    c.bench_function("sim/render_640x480", |b| {
        b.iter(|| {
            frame += 1;
            r.render_into(&plate, torch, frame, true, &mut img)
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
