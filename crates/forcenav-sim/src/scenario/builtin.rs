//! The built-in scenarios (`scenarios/paper/*.toml`), embedded in the binary.

macro_rules! builtin {
    ($($name:literal),* $(,)?) => {
        /// The built-in scenarios: (name, TOML source), embedded in the binary.
        pub const BUILTIN: &[(&str, &str)] = &[
            $(($name, include_str!(concat!("../../../../scenarios/paper/", $name, ".toml")))),*
        ];
    };
}

builtin!(
    "fig05-disk-pi",
    "fig12-arm-disk-pi",
    "fig17-arm-error-10",
    "fig17-arm-error-20",
    "fig17-arm-error-50",
    "fig08-noise-1mN",
    "fig08-noise-5mN",
    "fig08-noise-1mN-deadzone",
    "fig08-noise-5mN-deadzone",
    "fig09-maze",
    "fig11-normal-hit",
    "trap-pi",
    "known-disk-unknown-pi",
    "known-map-wrong",
    "stiffness-1e3",
    "stiffness-1e4",
    "stiffness-1e5",
    "stiffness-1e6",
);

/// The TOML source of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}
