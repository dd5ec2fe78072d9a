//! The `sensor` stage of the compiler: the force sensor's noise model and the contact
//! threshold f_on of the guard G_nc (33a).
//!
//! What it is not: the sensor itself ([`crate::world::sensor`]).

use forcenav_control::math::Vec2;

use crate::scenario::diagnostics::{non_negative, ScenarioError};
use crate::scenario::obstacles::{coords, v2};
use crate::scenario::spec::SensorSpec;
use crate::world::sensor::SensorParams;

/// Relative tolerance (of max(1, |f_on|)) within which a `sensor.f_on` and a
/// `sensor.dead_zone_k` given together agree (f_on = k·σ).
const THRESHOLD_AGREEMENT_TOL: f64 = 1e-15;

/// f_on when the scenario gives neither `sensor.f_on` nor `sensor.dead_zone_k` (N).
const DEFAULT_F_ON: f64 = 0.0;

/// The compiled `[sensor]` table.
#[derive(Clone, Copy, Debug)]
pub(super) struct SensorPart {
    /// The sensor's noise model.
    pub params: SensorParams,
    /// The contact threshold f_on (N), which the supervisor's configuration holds.
    pub f_on: f64,
}

/// `sensor.f_on` and `sensor.dead_zone_k` of the spec as given: not both, unless they agree.
pub(super) fn check_threshold_given_once(se: &SensorSpec) -> Result<(), ScenarioError> {
    if let (Some(f_on), Some(k)) = (se.f_on, se.dead_zone_k) {
        if (f_on - k * se.noise_sigma).abs() > THRESHOLD_AGREEMENT_TOL * f_on.abs().max(1.0) {
            return Err(ScenarioError::invalid(
                "sensor.dead_zone_k",
                "set either sensor.f_on or sensor.dead_zone_k (f_on = k·σ), not both",
            ));
        }
    }
    Ok(())
}

/// The `[sensor]` table of the resolved spec.
pub(super) fn compile_sensor(se: &SensorSpec, dim: usize) -> Result<SensorPart, ScenarioError> {
    non_negative("sensor.noise_sigma", se.noise_sigma)?;
    if let Some(k) = se.dead_zone_k {
        non_negative("sensor.dead_zone_k", k)?;
    }
    let f_on = se.f_on.unwrap_or(DEFAULT_F_ON);
    // In space the bias is the 3-D sensor's (`compile::space`); the planar part keeps zero.
    let bias = if dim == 2 {
        coords("sensor.bias", &se.bias, 2)?;
        v2(&se.bias)
    } else {
        Vec2::zeros()
    };
    non_negative("sensor.drift_sigma", se.drift_sigma)?;
    non_negative("sensor.lowpass_hz", se.lowpass_hz)?;
    non_negative("sensor.saturation", se.saturation)?;
    non_negative("sensor.quantization", se.quantization)?;
    Ok(SensorPart {
        params: SensorParams {
            noise_sigma: se.noise_sigma,
            bias,
            drift_sigma: se.drift_sigma,
            lowpass_hz: se.lowpass_hz,
            saturation: se.saturation,
            quantization: se.quantization,
        },
        f_on,
    })
}
