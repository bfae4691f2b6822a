//! Development probe: a stationary / moving torch, layer by layer.
use oxycut::hardware::Torch;
#[path = "common/probe.rs"]
mod probe;
#[path = "common/rig.rs"]
mod rig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let d: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let v: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let (mut rig, path) = rig::probe_rig(d)?;
    let mut torch = rig.torch();
    let mut t = 0.0;
    while rig.ignition_time().is_none() {
        rig.advance(0.1)?;
        t += 0.1;
    }
    println!("ignition at {t:.1}");
    rig.advance(1.0)?;
    torch.set_oxygen(true)?;
    torch.apply(&path.command(0.0, v))?;
    for k in 0..40 {
        rig.advance(0.1)?;
        let p = rig.plate();
        let (tx, _) = rig.torch_point();
        let (ix, iy) = p.column_at(tx, 0.0).unwrap_or((0, 0));
        let (nx, _, nz) = p.dims();
        let mut s = String::new();
        for off in [-8i64, -4, -2, 0, 1, 2] {
            let jx = (ix as i64 + off).clamp(0, nx as i64 - 1) as usize;
            s.push_str(&format!(" [{off:+}:"));
            for iz in 0..nz {
                let i = p.index(jx, iy, iz).unwrap_or(0);
                if p.is_open(i) {
                    s.push_str("   o ")
                } else {
                    s.push_str(&format!("{:4.0} ", p.temperature_at(i)))
                }
            }
            s.push(']');
        }
        if k % 2 == 1 {
            println!(
                "t+{:.1} x {:.1}mm{s} burnt {:.2} g",
                0.1 * (k + 1) as f64,
                rig.position() * 1e3,
                rig.kerf().burnt_mass() * 1e3
            );
        }
    }
    println!("{}", probe::station_line(&rig.outcome()));
    Ok(())
}
