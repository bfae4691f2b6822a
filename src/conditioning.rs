//! Automatic conditioning (paper §4, task 2): decide from vision alone when the preheated surface
//! is ready for the cutting oxygen. The paper leaves this to the experimenter and names it future
//! work; [`PreheatMonitor`] declares readiness when the pool's combustion state has stayed at or
//! above a readiness level for a hold time, and gives up after a timeout.

use crate::validate::{non_negative, positive, unit_interval, InvalidParameter};
use crate::vision::PoolFeatures;

/// When the surface counts as preheated.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PreheatParams {
    /// Combustion state `s` the pool must reach, in [0, 1] (default 0.5, below the paper's
    /// `s* = 0.6`: with the oxygen still off the pool is cooler than while cutting).
    pub readiness: f64,
    /// How long `s` must stay at or above `readiness` with a pool present, s (default 1).
    pub hold: f64,
    /// Conditioning time after which the session aborts, s (default 60).
    pub timeout: f64,
}

impl Default for PreheatParams {
    fn default() -> Self {
        Self {
            readiness: 0.5,
            hold: 1.0,
            timeout: 60.0,
        }
    }
}

/// Why preheat parameters are invalid.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PreheatError {
    /// A parameter is out of range.
    #[error("invalid preheat parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The field of [`PreheatParams`].
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
}

impl From<InvalidParameter> for PreheatError {
    fn from(e: InvalidParameter) -> Self {
        PreheatError::InvalidParameter {
            field: e.field,
            value: e.value,
            reason: e.reason,
        }
    }
}

impl PreheatParams {
    /// Checks the ranges documented on each field.
    ///
    /// # Errors
    /// [`PreheatError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), PreheatError> {
        unit_interval("readiness", self.readiness)?;
        non_negative("hold", self.hold)?;
        positive("timeout", self.timeout)?;
        Ok(())
    }
}

/// What the monitor concluded from the latest frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PreheatStatus {
    /// Still heating.
    Heating,
    /// Ready: engage the cutting oxygen.
    Ready,
    /// The timeout passed without readiness.
    TimedOut,
}

/// Watches the pool during conditioning (paper §4, task 2) and says when it is ready.
#[derive(Debug, Clone)]
pub struct PreheatMonitor {
    params: PreheatParams,
    started: Option<f64>,
    above_since: Option<f64>,
}

impl PreheatMonitor {
    /// A monitor with the given criteria.
    ///
    /// # Errors
    /// [`PreheatError::InvalidParameter`] for parameters out of range.
    pub fn new(params: PreheatParams) -> Result<Self, PreheatError> {
        params.validate()?;
        Ok(Self {
            params,
            started: None,
            above_since: None,
        })
    }

    /// Forgets everything seen; the next frame starts the timeout anew.
    pub fn reset(&mut self) {
        self.started = None;
        self.above_since = None;
    }

    /// Feeds one conditioning frame's features at time `t` (s).
    pub fn update(&mut self, t: f64, features: &PoolFeatures) -> PreheatStatus {
        let started = *self.started.get_or_insert(t);
        if features.pool_found() && features.state >= self.params.readiness {
            let since = *self.above_since.get_or_insert(t);
            if t - since >= self.params.hold {
                return PreheatStatus::Ready;
            }
        } else {
            self.above_since = None;
        }
        if t - started > self.params.timeout {
            PreheatStatus::TimedOut
        } else {
            PreheatStatus::Heating
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::PoolShape;

    fn features(state: f64, pool: bool) -> PoolFeatures {
        PoolFeatures {
            shape: pool.then_some(PoolShape {
                contour_area: 10.0,
                hull_area: 10.0,
                convexity: 1.0,
                distance: 0.0,
            }),
            state,
            ..PoolFeatures::default()
        }
    }

    #[test]
    fn ready_after_holding_the_level() -> Result<(), PreheatError> {
        let mut m = PreheatMonitor::new(PreheatParams {
            readiness: 0.5,
            hold: 1.0,
            timeout: 10.0,
        })?;
        assert_eq!(m.update(0.0, &features(0.2, true)), PreheatStatus::Heating);
        assert_eq!(m.update(1.0, &features(0.6, true)), PreheatStatus::Heating);
        assert_eq!(m.update(1.5, &features(0.7, true)), PreheatStatus::Heating);
        assert_eq!(m.update(2.0, &features(0.6, true)), PreheatStatus::Ready);
        Ok(())
    }

    #[test]
    fn a_dip_or_a_lost_pool_restarts_the_hold() -> Result<(), PreheatError> {
        let mut m = PreheatMonitor::new(PreheatParams {
            readiness: 0.5,
            hold: 1.0,
            timeout: 10.0,
        })?;
        m.update(0.0, &features(0.6, true));
        m.update(0.9, &features(0.6, false));
        assert_eq!(m.update(1.2, &features(0.6, true)), PreheatStatus::Heating);
        assert_eq!(m.update(2.2, &features(0.6, true)), PreheatStatus::Ready);
        Ok(())
    }

    #[test]
    fn times_out() -> Result<(), PreheatError> {
        let mut m = PreheatMonitor::new(PreheatParams {
            readiness: 0.5,
            hold: 1.0,
            timeout: 3.0,
        })?;
        assert_eq!(m.update(10.0, &features(0.1, true)), PreheatStatus::Heating);
        assert_eq!(m.update(13.0, &features(0.1, true)), PreheatStatus::Heating);
        assert_eq!(
            m.update(13.1, &features(0.1, true)),
            PreheatStatus::TimedOut
        );
        Ok(())
    }

    #[test]
    fn rejects_bad_parameters() {
        for p in [
            PreheatParams {
                readiness: f64::NAN,
                ..PreheatParams::default()
            },
            PreheatParams {
                hold: -1.0,
                ..PreheatParams::default()
            },
            PreheatParams {
                timeout: 0.0,
                ..PreheatParams::default()
            },
        ] {
            assert!(PreheatMonitor::new(p).is_err());
        }
    }
}
