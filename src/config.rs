//! A rig's whole setup in one file (feature `serde`): the vision parameters and thresholds
//! (paper §5), calibration (§4), conditioning (§4 task 2), the speed controller (§6 C, values
//! from §7), the supervisor's limits and the cutting path (§4).
//!
//! [`RigConfig`] is plain serde: any format works. In TOML (what `oxycut config` prints and
//! `--config` reads) it looks like this; every table and key may be left out, an absent one takes
//! its default ([`RigConfig::default`], the library defaults), and an unknown key is an error.
//!
//! ```toml
//! [vision]
//! sigma_x = 30.0
//! lambda = 0.5
//! [vision.thresholds]
//! red = 200
//! green = 200
//! blue = 200
//!
//! [calibration]
//! frames = 30
//!
//! [conditioning]
//! mode = "frames"     # "automatic" | "frames" | "external"
//! frames = 45
//!
//! [control]
//! gain = 2.0
//! [control.reference]
//! convexity = 0.95
//! intensity = 0.25
//! lambda = 0.5
//!
//! [path]
//! points = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.0]]
//! ```
//!
//! Deserialising checks only the types; [`RigConfig::validate`] checks the values with the
//! library's own rules and names the offending field by its path in the file
//! (`vision.sigma_x`, `control.reference.lambda`, …).

use nalgebra::Point3;

use crate::{
    conditioning::PreheatParams,
    control::{ControlError, ControlParams},
    path::{CutPath, PathError},
    session::{Conditioning, CuttingSession, SessionError, SessionParams, SupervisorParams},
    validate::positive,
    vision::{CalibrationError, CalibrationParams, Calibrator, VisionError, VisionParams},
};

/// A rig's configuration: everything a [`CuttingSession`] needs plus its path.
/// `Default` is the library defaults: [`SessionParams::default`] (the paper's values, automatic
/// conditioning) and a straight 1 m path along x.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigConfig {
    /// Vision feedback: thresholds, σ, weights, saturation, λ, max distance (§5).
    pub vision: VisionParams,
    /// Calibration frames and tolerance (§4).
    pub calibration: CalibrationParams,
    /// How conditioning ends (§4 task 2), as a flat table.
    pub conditioning: ConditioningConfig,
    /// The speed controller (§6 C; values from §7).
    pub control: ControlParams,
    /// The supervisor's safety limits.
    pub supervisor: SupervisorParams,
    /// The cutting path (§4).
    pub path: PathConfig,
}

/// Which way conditioning ends (paper §4 task 2); see [`Conditioning`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ConditioningMode {
    /// The preheat monitor decides ([`Conditioning::Automatic`], with `readiness`, `hold` and
    /// `timeout`). The default.
    #[default]
    Automatic,
    /// After a fixed number of frames ([`Conditioning::Frames`], with `frames`).
    Frames,
    /// When the operator triggers control ([`Conditioning::External`], with `timeout`).
    External,
}

/// Conditioning as one flat table (paper §4 task 2): the mode and every mode's parameters; the
/// parameters of the other modes are ignored. `Default` is [`Conditioning::Automatic`] with
/// [`PreheatParams::default`], 30 frames for the frame mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConditioningConfig {
    /// How conditioning ends.
    pub mode: ConditioningMode,
    /// `frames` mode: conditioning frames before control starts (default 30).
    pub frames: usize,
    /// `automatic` mode: state the pool must reach, in [0, 1] ([`PreheatParams::readiness`]).
    pub readiness: f64,
    /// `automatic` mode: how long the state must hold, s, ≥ 0 ([`PreheatParams::hold`]).
    pub hold: f64,
    /// `automatic` and `external` modes: longest conditioning before the session aborts, s, > 0
    /// ([`PreheatParams::timeout`], [`Conditioning::External`]).
    pub timeout: f64,
}

impl Default for ConditioningConfig {
    fn default() -> Self {
        Self::from(Conditioning::Automatic(PreheatParams::default()))
    }
}

impl From<Conditioning> for ConditioningConfig {
    /// The table for `conditioning`; the other modes' parameters keep their defaults.
    fn from(conditioning: Conditioning) -> Self {
        let p = PreheatParams::default();
        let base = Self {
            mode: ConditioningMode::Automatic,
            frames: 30,
            readiness: p.readiness,
            hold: p.hold,
            timeout: p.timeout,
        };
        match conditioning {
            Conditioning::Automatic(p) => Self {
                readiness: p.readiness,
                hold: p.hold,
                timeout: p.timeout,
                ..base
            },
            Conditioning::Frames(frames) => Self {
                mode: ConditioningMode::Frames,
                frames,
                ..base
            },
            Conditioning::External { timeout } => Self {
                mode: ConditioningMode::External,
                timeout,
                ..base
            },
        }
    }
}

impl ConditioningConfig {
    /// The session's [`Conditioning`] for this table's mode.
    pub fn conditioning(&self) -> Conditioning {
        match self.mode {
            ConditioningMode::Automatic => Conditioning::Automatic(self.preheat()),
            ConditioningMode::Frames => Conditioning::Frames(self.frames),
            ConditioningMode::External => Conditioning::External {
                timeout: self.timeout,
            },
        }
    }

    /// The preheat monitor's criteria (`readiness`, `hold`, `timeout`).
    pub fn preheat(&self) -> PreheatParams {
        PreheatParams {
            readiness: self.readiness,
            hold: self.hold,
            timeout: self.timeout,
        }
    }
}

/// The cutting path (paper §4): the torch tip's positions in order, m — two points for a
/// straight cut, more for a polyline. `Default`: straight, 1 m along x from the origin.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathConfig {
    /// Points `[x, y, z]`, m: at least 2, finite, no two consecutive ones equal.
    pub points: Vec<[f64; 3]>,
}

impl Default for PathConfig {
    fn default() -> Self {
        Self {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        }
    }
}

impl PathConfig {
    /// The path.
    ///
    /// # Errors
    /// [`PathError`] as [`CutPath::new`].
    pub fn path(&self) -> Result<CutPath, PathError> {
        CutPath::new(
            self.points
                .iter()
                .map(|&[x, y, z]| Point3::new(x, y, z))
                .collect(),
        )
    }
}

/// A configuration value the library rejects, named by its path in the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A number out of its documented range.
    #[error("invalid `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The key, e.g. `vision.sigma_x` or `control.reference.lambda`.
        field: String,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: String,
    },
    /// Any other invalid value (a count, the path).
    #[error("invalid `{field}`: {reason}")]
    Invalid {
        /// The key, e.g. `calibration.frames` or `path.points`.
        field: String,
        /// Why.
        reason: String,
    },
}

fn numeric(section: &str, field: &str, value: f64, reason: &str) -> ConfigError {
    ConfigError::InvalidParameter {
        field: format!("{section}.{field}"),
        value,
        reason: reason.to_string(),
    }
}

fn other(field: &str, reason: impl ToString) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        reason: reason.to_string(),
    }
}

fn vision_error(section: &str, e: VisionError) -> ConfigError {
    match e {
        VisionError::InvalidParameter {
            field,
            value,
            reason,
        } => numeric(section, field, value, reason),
    }
}

impl RigConfig {
    /// The configuration of a session with `params` cutting along `path`.
    pub fn new(params: SessionParams, path: &CutPath) -> Self {
        Self {
            vision: params.vision,
            calibration: params.calibration,
            conditioning: params.conditioning.into(),
            control: params.control,
            supervisor: params.supervisor,
            path: PathConfig {
                points: path.points().iter().map(|p| [p.x, p.y, p.z]).collect(),
            },
        }
    }

    /// The session's parameters (the path aside).
    pub fn session_params(&self) -> SessionParams {
        SessionParams {
            vision: self.vision,
            calibration: self.calibration,
            control: self.control,
            conditioning: self.conditioning.conditioning(),
            supervisor: self.supervisor,
        }
    }

    /// The cutting path (§4).
    ///
    /// # Errors
    /// [`PathError`] as [`CutPath::new`].
    pub fn path(&self) -> Result<CutPath, PathError> {
        self.path.path()
    }

    /// Checks every value with the library's own rules — [`VisionParams::validate`],
    /// [`Calibrator::new`], [`PreheatParams::validate`] (automatic conditioning), the external
    /// timeout, [`ControlParams::validate`], [`SupervisorParams::validate`], [`CutPath::new`]
    /// and finally [`CuttingSession::new`] — in the file's order.
    ///
    /// ```
    /// use oxycut::config::{ConfigError, RigConfig};
    /// assert_eq!(RigConfig::default().validate(), Ok(()));
    /// let mut bad = RigConfig::default();
    /// bad.vision.sigma_x = -1.0;
    /// let e = bad.validate().unwrap_err();
    /// assert!(matches!(&e, ConfigError::InvalidParameter { field, .. } if field == "vision.sigma_x"));
    /// assert_eq!(e.to_string(), "invalid `vision.sigma_x` = -1: must be > 0");
    /// ```
    ///
    /// # Errors
    /// The first invalid value, named by its key in the file.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.vision
            .validate()
            .map_err(|e| vision_error("vision", e))?;
        // The vision parameters are valid, so any parameter error is the calibration's own.
        Calibrator::new(&self.vision, self.calibration).map_err(|e| match e {
            CalibrationError::InvalidParameter(e) => vision_error("calibration", e),
            CalibrationError::NoFramesRequested => {
                other("calibration.frames", "calibration needs at least 1 frame")
            }
            e => other("calibration", e),
        })?;
        let preheat_error = |e: crate::conditioning::PreheatError| match e {
            crate::conditioning::PreheatError::InvalidParameter {
                field,
                value,
                reason,
            } => numeric("conditioning", field, value, reason),
        };
        match self.conditioning.mode {
            ConditioningMode::Automatic => {
                self.conditioning
                    .preheat()
                    .validate()
                    .map_err(preheat_error)?;
            }
            ConditioningMode::External => {
                positive("timeout", self.conditioning.timeout)
                    .map_err(|e| numeric("conditioning", e.field, e.value, e.reason))?;
            }
            ConditioningMode::Frames => {}
        }
        self.control.validate().map_err(|e| match e {
            ControlError::InvalidParameter {
                field,
                value,
                reason,
            } => numeric("control", field, value, reason),
            e => other("control", e),
        })?;
        self.supervisor.validate().map_err(|e| match e {
            SessionError::Supervisor {
                field,
                value,
                reason,
            } => numeric("supervisor", field, value, reason),
            e => other("supervisor", e),
        })?;
        let path = self.path().map_err(|e| other("path.points", e))?;
        // Whatever else the session checks (rules added after this function was written).
        CuttingSession::new(self.session_params(), path).map_err(|e| other("session", e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<RigConfig, toml::de::Error> {
        toml::from_str(text)
    }

    #[test]
    fn default_is_the_library_defaults() -> Result<(), PathError> {
        let c = RigConfig::default();
        assert_eq!(c.session_params(), SessionParams::default());
        assert_eq!(
            c.path()?,
            CutPath::straight(Point3::origin(), Point3::new(1.0, 0.0, 0.0))?
        );
        assert_eq!(c.validate(), Ok(()));
        Ok(())
    }

    #[test]
    fn empty_file_is_the_default() -> Result<(), toml::de::Error> {
        assert_eq!(parse("")?, RigConfig::default());
        Ok(())
    }

    #[test]
    fn default_round_trips_through_toml() -> Result<(), Box<dyn std::error::Error>> {
        let c = RigConfig::default();
        let text = toml::to_string(&c)?;
        assert_eq!(parse(&text)?, c);
        // With a filter and a polyline, too.
        let mut c = RigConfig::default();
        c.control.filter = Some(0.3);
        c.path.points = vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.05, 0.01]];
        c.conditioning = Conditioning::Frames(12).into();
        let text = toml::to_string(&c)?;
        assert_eq!(parse(&text)?, c);
        Ok(())
    }

    #[test]
    fn partial_file_keeps_the_other_defaults() -> Result<(), Box<dyn std::error::Error>> {
        let c = parse(
            "[vision]\nsigma_x = 25.0\n[conditioning]\nmode = \"frames\"\nframes = 45\n\
             [path]\npoints = [[0, 0, 0], [0.05, 0, 0], [0.05, 0.02, 0]]\n",
        )?;
        let p = c.session_params();
        assert_eq!(p.vision.sigma_x, 25.0);
        assert_eq!(p.vision.sigma_y, VisionParams::default().sigma_y);
        assert_eq!(p.conditioning, Conditioning::Frames(45));
        assert_eq!(p.control, ControlParams::default());
        assert_eq!(p.supervisor, SupervisorParams::default());
        assert!((c.path()?.length() - 0.07).abs() < 1e-12);
        // Partial inner tables too: one cutoff, one weight, one reference.
        let c = parse(
            "[vision.thresholds]\nblue = 210\n[vision.weights]\nblue = 0.2\n\
             [control.reference]\nconvexity = 0.9\n",
        )?;
        let p = c.session_params();
        assert_eq!(
            (p.vision.thresholds.red, p.vision.thresholds.blue),
            (200, 210)
        );
        assert_eq!((p.vision.weights.green, p.vision.weights.blue), (0.04, 0.2));
        assert_eq!(
            (p.control.reference.convexity, p.control.reference.intensity),
            (0.9, 0.25)
        );
        Ok(())
    }

    #[test]
    fn conditioning_modes_map_to_the_session() -> Result<(), toml::de::Error> {
        let c = parse("[conditioning]\nmode = \"external\"\ntimeout = 12.5\n")?;
        assert_eq!(
            c.session_params().conditioning,
            Conditioning::External { timeout: 12.5 }
        );
        let c = parse("[conditioning]\nreadiness = 0.4\nhold = 2.0\n")?;
        assert_eq!(
            c.session_params().conditioning,
            Conditioning::Automatic(PreheatParams {
                readiness: 0.4,
                hold: 2.0,
                timeout: 60.0
            })
        );
        for conditioning in [
            Conditioning::Frames(7),
            Conditioning::External { timeout: 3.0 },
            Conditioning::Automatic(PreheatParams::default()),
        ] {
            assert_eq!(
                ConditioningConfig::from(conditioning).conditioning(),
                conditioning
            );
        }
        assert!(parse("[conditioning]\nmode = \"manual\"\n").is_err());
        Ok(())
    }

    #[test]
    fn new_inverts_session_params_and_path() -> Result<(), PathError> {
        let params = SessionParams {
            conditioning: Conditioning::Frames(3),
            ..SessionParams::default()
        };
        let path = CutPath::straight(Point3::origin(), Point3::new(0.0, 0.2, 0.0))?;
        let c = RigConfig::new(params, &path);
        assert_eq!(c.session_params(), params);
        assert_eq!(c.path()?, path);
        Ok(())
    }

    /// Every key, in every nested table, is checked: a typo is an error, not a silent default.
    #[test]
    fn unknown_keys_are_rejected_everywhere() {
        for (table, key) in [
            ("", "colour"),
            ("vision", "sigma"),
            ("vision.thresholds", "alpha"),
            ("vision.weights", "black"),
            ("calibration", "frame"),
            ("conditioning", "hould"),
            ("control", "k"),
            ("control.reference", "state"),
            ("supervisor", "timeout"),
            ("path", "length"),
        ] {
            let text = if table.is_empty() {
                format!("{key} = 1\n")
            } else {
                format!("[{table}]\n{key} = 1\n")
            };
            let e = parse(&text).err();
            let message = e.as_ref().map(|e| e.message().to_string());
            assert!(
                message.as_deref().is_some_and(|m| m.contains(key)),
                "{text:?}: {message:?}"
            );
            // The span points at the key, on its line.
            let line = e
                .as_ref()
                .and_then(toml::de::Error::span)
                .map(|s| text.get(..s.start).unwrap_or("").matches('\n').count() + 1);
            let expected = if table.is_empty() { 1 } else { 2 };
            assert_eq!(line, Some(expected), "{text:?}");
        }
    }

    #[test]
    fn wrong_types_are_rejected() {
        for text in [
            "[vision]\nsigma_x = \"thirty\"\n",
            "[vision.thresholds]\nred = 300\ngreen = 200\nblue = 200\n",
            "[calibration]\nframes = -1\n",
            "[path]\npoints = [[0, 0], [1, 0]]\n",
            "vision = 3\n",
        ] {
            assert!(parse(text).is_err(), "{text:?}");
        }
    }

    fn invalid(text: &str) -> Result<ConfigError, String> {
        let c = parse(text).map_err(|e| e.to_string())?;
        c.validate()
            .err()
            .ok_or_else(|| format!("{text:?} validated"))
    }

    #[test]
    fn invalid_values_name_the_field() -> Result<(), String> {
        for (text, field) in [
            ("[vision]\nsigma_x = -1.0\n", "vision.sigma_x"),
            ("[vision]\nlambda = 1.5\n", "vision.lambda"),
            (
                "[vision.weights]\nred = 0.1\ngreen = 0.04\nblue = 0.16\n",
                "vision.weights.green",
            ),
            (
                "[calibration]\nmax_spread = -3.0\n",
                "calibration.max_spread",
            ),
            ("[calibration]\nframes = 0\n", "calibration.frames"),
            (
                "[conditioning]\nreadiness = 2.0\n",
                "conditioning.readiness",
            ),
            (
                "[conditioning]\nmode = \"external\"\ntimeout = 0.0\n",
                "conditioning.timeout",
            ),
            ("[control]\ngain = 0.0\n", "control.gain"),
            ("[control]\nfilter = 1.5\n", "control.filter"),
            (
                "[control.reference]\nconvexity = 0.95\nintensity = 0.25\nlambda = -0.5\n",
                "control.reference.lambda",
            ),
            ("[supervisor]\nmax_dt = 0.0\n", "supervisor.max_dt"),
            ("[path]\npoints = [[0, 0, 0]]\n", "path.points"),
            ("[path]\npoints = [[0, 0, 0], [0, 0, 0]]\n", "path.points"),
        ] {
            let e = invalid(text)?;
            let named = match &e {
                ConfigError::InvalidParameter { field, .. }
                | ConfigError::Invalid { field, .. } => field.clone(),
            };
            assert_eq!(named, field, "{text:?}: {e}");
            assert!(e.to_string().contains(field), "{e}");
        }
        // The other modes' parameters are not the session's, so they are not checked.
        let c = parse("[conditioning]\nmode = \"frames\"\nreadiness = 2.0\n")
            .map_err(|e| e.to_string())?;
        assert_eq!(c.validate(), Ok(()));
        Ok(())
    }
}
