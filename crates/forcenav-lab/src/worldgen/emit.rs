//! A generated world as a scenario file: a comment header saying what it is (family, seed,
//! reachability, narrowest passage, how it was checked) above the resolved scenario
//! ([`Spec::to_toml`](forcenav_sim::Spec::to_toml)), which `forcenav run` and `forcenav validate`
//! read like any other.
//!
//! Comments carry the provenance because the scenario format has no key for it (and a key
//! the parser does not know would be refused); the description repeats the essentials.
//!
//! What it is not: the file writing (the command line's).

use super::{GeneratedWorld, AMBIGUITY_CLEARANCES, CLEARANCE, GENERATOR_VERSION, REACH_CLEARANCE};

/// A width in millimetres to 0.1 mm, with `≥` when it is the cap.
pub(crate) fn passage_text(w: f64, cap: f64) -> String {
    if w >= cap {
        format!("≥ {:.1} mm", cap * 1e3)
    } else {
        format!("{:.1} mm", w * 1e3)
    }
}

/// The scenario file of `world`: the comment header, each line of `provenance` as a further
/// comment line (e.g. the command that made it), then the TOML.
pub fn to_toml(world: &GeneratedWorld, provenance: &[String]) -> String {
    to_toml_from(world, provenance, None)
}

/// [`to_toml`], leaving to the scenario's preset the keys a preset governs that `written` (the
/// base scenario's source as written, overrides included) leaves unset
/// ([`Spec::to_toml_leaving_presets`](forcenav_sim::Spec::to_toml_leaving_presets)).
pub fn to_toml_from(
    world: &GeneratedWorld,
    provenance: &[String],
    written: Option<&toml::Table>,
) -> String {
    let mut s = String::new();
    if world.family.is_arm() {
        s += &format!(
            "# Random arm world, worldgen arm v{}, world seed {}: family {}.\n",
            super::arm::ARM_GENERATOR_VERSION,
            world.seed,
            world.family
        );
    } else {
        s += &format!(
            "# Random world, worldgen v{GENERATOR_VERSION}, world seed {}: family {}.\n",
            world.seed, world.family
        );
    }
    for line in provenance {
        s += &format!("# {line}\n");
    }
    if world.family.is_arm() {
        s += &super::arm::header(world);
    } else if world.family.is_space() {
        s += &space_header(world);
    } else {
        s += &mobile_header(world);
    }
    s += &match written {
        Some(w) => world.spec.to_toml_leaving_presets(w),
        None => world.spec.to_toml(),
    };
    s
}

/// The 3-D world's reachability and clearance lines.
fn space_header(world: &GeneratedWorld) -> String {
    let mm = |x: f64| format!("{:.1}", x * 1e3);
    let mut s = format!(
        "# goal reachable: {} (6-connected flood fill on a {} mm voxel grid over the points at \
         signed distance >= {} mm from every obstacle, with the voxel centre's and the whole \
         voxel's test agreeing)\n",
        if world.reachable { "yes" } else { "no" },
        mm(super::space::reach::VOXEL),
        mm(super::space::REACH_CLEARANCE),
    );
    if let Some(g) = world.gap {
        s += &format!("# designed gap: {} mm\n", mm(g));
    }
    s += &format!(
        "# start and goal >= {} mm from every obstacle; drawn in {} attempt(s)\n\n",
        mm(super::space::CLEARANCE),
        world.attempts
    );
    s
}

/// The point-mass world's reachability, passage and clearance lines.
fn mobile_header(world: &GeneratedWorld) -> String {
    let mm = |x: f64| format!("{:.1}", x * 1e3);
    let mut s = String::new();
    s += &format!(
        "# goal reachable: {} (4-connected flood fill on a 0.5 mm grid over the points at \
         signed distance >= {} mm from every obstacle and the workspace circle; the same at {} \
         and {} mm, so the answer does not hinge on a passage 1-3 mm wide)\n",
        if world.reachable { "yes" } else { "no" },
        mm(REACH_CLEARANCE),
        mm(AMBIGUITY_CLEARANCES[0]),
        mm(AMBIGUITY_CLEARANCES[1]),
    );
    if let Some(w) = world.narrowest_passage {
        s += &format!(
            "# narrowest passage on the widest start-goal route: {}\n",
            passage_text(w, 2.0 * CLEARANCE)
        );
    }
    if let Some(g) = world.gap {
        s += &format!("# designed gap: {} mm\n", mm(g));
    }
    s += &format!(
        "# start and goal >= {} mm from every obstacle; drawn in {} attempt(s)\n\n",
        mm(CLEARANCE),
        world.attempts
    );
    s
}
