//! Shared by the probes that drive a rig by hand (`sim_probe2`, `frame_dump`).

use nalgebra::Point3;
use oxycut::path::CutPath;
use oxycut_sim::rig::{SimRig, SimRigParams};
use oxycut_sim::thermal::PlateParams;

/// The default rig on a 90 mm plate of `thickness_in` inches, the torch on the plate from the
/// first frame, and the 60 mm straight path along it.
pub fn probe_rig(thickness_in: f64) -> Result<(SimRig, CutPath), Box<dyn std::error::Error>> {
    let rig = SimRig::new(SimRigParams {
        plate: PlateParams {
            thickness: thickness_in * 0.0254,
            length: 0.09,
            ..PlateParams::default()
        },
        approach_frames: 0,
        ..SimRigParams::default()
    })?;
    let path = CutPath::straight(Point3::origin(), Point3::new(0.06, 0.0, 0.0))?;
    Ok((rig, path))
}
