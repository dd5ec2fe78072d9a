//! The scenario file's key for each supervisor parameter.
//!
//! What it is for: [`SupervisorConfig::validate`] names a refused parameter as a [`Param`] of
//! the robot-side configuration; a scenario error names the key of the file that set it.
//! [`scenario_key`] is that mapping: most parameters are `[controller]` keys, G_nc's two are
//! `[sensor]` keys, and two have no key of their own (the period is 1/`sim.control_rate`, the
//! inertia bounds come from `robot.model_mass`).
//!
//! What it is not: it validates nothing and reads no file; the keys' types, defaults and
//! meanings are the spec's ([`super::spec`]).
//!
//! [`SupervisorConfig::validate`]: forcenav_control::supervisor::SupervisorConfig::validate

use forcenav_control::supervisor::{ConfigError, Param};

use super::diagnostics::ScenarioError;

/// The dotted scenario key that sets `param` (`controller.k_f`, `controller.model_stiffness`,
/// `sensor.f_on`, `sim.control_rate` for the period, `robot.model_mass` for the inertia
/// bounds).
///
/// ```
/// use forcenav_control::supervisor::Param;
/// use forcenav_sim::scenario::config_keys::scenario_key;
/// assert_eq!(scenario_key(Param::Stiffness), "controller.model_stiffness");
/// assert_eq!(scenario_key(Param::Period), "sim.control_rate");
/// ```
pub fn scenario_key(param: Param) -> &'static str {
    match param {
        Param::KDFree => "controller.k_d_free",
        Param::KDContact => "controller.k_d_contact",
        Param::KF => "controller.k_f",
        Param::FD => "controller.f_d",
        Param::KI => "controller.k_i",
        Param::VDRatio => "controller.v_d_ratio",
        Param::VMin => "controller.v_min",
        Param::Dwell => "controller.dwell_time",
        Param::ApproachSpeed => "controller.approach_speed",
        Param::LostTimeout => "controller.lost_timeout",
        Param::IntegralLimit => "controller.integral_limit",
        Param::WindupFloor => "controller.windup_floor",
        Param::TieTol => "controller.tie_tol",
        Param::DefaultSlideSign => "controller.default_slide_sign",
        Param::Stiffness => "controller.model_stiffness",
        Param::CurvatureWindow => "controller.curvature_window",
        Param::CurvatureMaxAccel => "controller.curvature_max_accel",
        Param::SlideMaxNormalAccel => "controller.slide_max_normal_accel",
        Param::SlideWindow => "controller.slide_window",
        Param::SlideMaxAccel => "controller.slide_accel",
        Param::SlideMinNominal => "controller.slide_nominal_min",
        Param::ReacquireGain => "controller.reacquire_gain",
        Param::ReacquireDepth => "controller.reacquire_depth",
        Param::CycleTol => "controller.cycle_tol",
        Param::CycleStallTime => "controller.cycle_stall_time",
        Param::CycleCornerMemory => "controller.cycle_corner_memory",
        Param::FOn => "sensor.f_on",
        Param::DetectSamples => "sensor.detect_samples",
        Param::Period => "sim.control_rate",
        Param::InertiaBounds => "robot.model_mass",
    }
}

/// A refusal of [`SupervisorConfig::validate`](forcenav_control::supervisor::SupervisorConfig::validate) as a scenario error: the parameter's key
/// ([`scenario_key`]) and the controller's message.
pub(crate) fn scenario_error(e: &ConfigError) -> ScenarioError {
    ScenarioError::invalid(scenario_key(e.param()), e.message())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{builtin, Spec};

    /// The value at a dotted key of a TOML table, if the key is there.
    fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
        let (head, rest) = key.split_once('.')?;
        let section = table.get(head)?.as_table()?;
        match rest.split_once('.') {
            None => section.get(rest),
            Some(_) => lookup(section, rest),
        }
    }

    #[test]
    fn every_parameter_maps_to_a_numeric_key_of_the_scenario_format() {
        // The resolved spec writes every key out, defaults included.
        let src = builtin("fig05-disk-pi").expect("a built-in scenario");
        let text = Spec::from_toml(src).expect("it compiles").to_toml();
        let table: toml::Table = text.parse().expect("the spec's TOML parses");
        let mut keys = Vec::new();
        for p in Param::ALL {
            let key = scenario_key(p);
            let value = lookup(&table, key).unwrap_or_else(|| panic!("{p:?}: no key `{key}`"));
            assert!(
                value.is_float() || value.is_integer(),
                "{p:?}: `{key}` = {value} is not a number"
            );
            keys.push(key);
        }
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), Param::ALL.len(), "one key per parameter");
    }

    #[test]
    fn a_refused_parameter_is_reported_at_its_key() {
        let src = builtin("fig05-disk-pi").expect("a built-in scenario");
        for (set, key) in [
            ("controller.k_f=0", "controller.k_f"),
            (
                "controller.model_stiffness=-1",
                "controller.model_stiffness",
            ),
            ("controller.cycle_tol=0", "controller.cycle_tol"),
            ("sensor.detect_samples=0", "sensor.detect_samples"),
        ] {
            let spec = crate::scenario::apply_overrides(src, &[set.to_string()]);
            let err = spec.and_then(|s| s.compile().map(|_| ()));
            match err {
                Err(crate::scenario::ScenarioError::Invalid { field, .. }) => {
                    assert_eq!(field, key, "{set}")
                }
                other => panic!("{set}: {other:?}"),
            }
        }
    }
}
