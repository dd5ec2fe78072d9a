//! The built-in scenarios, embedded in the binary: the planar ones (`scenarios/paper/*.toml`,
//! [`BUILTIN`]) and those in space (`scenarios/space/*.toml`, [`BUILTIN_3D`]).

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

/// The built-in scenarios in space (start and goal with three components): (name, TOML
/// source), embedded in the binary. Kept apart from [`BUILTIN`], whose every entry is planar
/// (the planar report, figures and round-trip tests run each of those).
pub const BUILTIN_3D: &[(&str, &str)] = &[
    (
        "fig05-3d",
        include_str!("../../../../scenarios/space/fig05-3d.toml"),
    ),
    (
        "room-door-3d",
        include_str!("../../../../scenarios/space/room-door-3d.toml"),
    ),
    (
        "shelf-3d",
        include_str!("../../../../scenarios/space/shelf-3d.toml"),
    ),
    (
        "enclosed-3d",
        include_str!("../../../../scenarios/space/enclosed-3d.toml"),
    ),
];

/// The TOML source of a built-in scenario, planar or in space.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN
        .iter()
        .chain(BUILTIN_3D)
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
}
