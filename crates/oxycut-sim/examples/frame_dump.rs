//! Development probe: frames of a constant-speed cut saved as binary PPM (every half second of
//! 40 mm of cutting), and the widest open width of the kerf's top layer along the plate. The
//! set-up is `sim_probe2`'s (the default rig, the oxygen on 1 s after the surface reaches
//! ignition), not the experiment's readiness monitor: close to its cut, not the same one.
//!
//! ```text
//! cargo run --release -p oxycut-sim --example frame_dump -- THICKNESS_IN SPEED_M_S OUT_DIR
//! ```
use oxycut::hardware::{Camera, Torch};
#[path = "common/rig.rs"]
mod rig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let d: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let v: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    if !(v > 0.0 && v.is_finite()) {
        return Err(format!("the speed must be positive, m/s: {v}").into());
    }
    let out = args
        .get(3)
        .cloned()
        .unwrap_or_else(|| "target/frames".into());
    std::fs::create_dir_all(&out)?;
    let (mut rig, path) = rig::probe_rig(d)?;
    let fps = rig.params().fps;
    let mut torch = rig.torch();
    let mut k = 0u32;
    while rig.ignition_time().is_none() {
        rig.next_frame()?;
        k += 1;
    }
    for _ in 0..fps.round() as u32 {
        rig.next_frame()?;
    }
    torch.set_oxygen(true)?;
    torch.apply(&path.command(0.0, v))?;
    let every = (fps / 2.0).round().max(1.0) as u32;
    for n in 0..(fps * 0.04 / v) as u32 {
        let Some(frame) = rig.next_frame()? else {
            break;
        };
        if n % every == 0 {
            let img = frame.image.to_rgb_image();
            let mut ppm = format!("P6 {} {} 255\n", img.width(), img.height()).into_bytes();
            ppm.extend_from_slice(img.as_raw());
            std::fs::write(format!("{out}/f{n:04}.ppm"), ppm)?;
        }
    }
    // The kerf's open width in the top layer, widest over the path.
    let p = rig.plate();
    let (nx, ny, _) = p.dims();
    let top = (0..nx)
        .map(|ix| {
            (0..ny)
                .filter(|&iy| p.index(ix, iy, 0).is_some_and(|i| p.is_open(i)))
                .count()
        })
        .max()
        .unwrap_or(0);
    println!(
        "ignition after {k} frames; at {:.1} mm; widest top opening {top} cells",
        rig.position() * 1e3
    );
    Ok(())
}
