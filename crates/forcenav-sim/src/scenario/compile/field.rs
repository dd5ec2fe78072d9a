//! The `field` stage of the compiler: the robot's navigation function φ of (4)/(5) — its
//! kind, the known obstacles of β, the workspace boundary term, κ (searched when
//! `field.kappa = "auto"`) and the free-motion speed limit's reshape.
//!
//! What it is not: the field's mathematics ([`forcenav_control::field`]); the true world is
//! the `world` stage's.

use forcenav_control::field::analysis::{tune_kappa, KappaTuning};
use forcenav_control::field::{Boundary, Field, FieldKind, KnownObstacle, KnownShape, Reshape};
use forcenav_control::math::Vec2;

use crate::scenario::diagnostics::{finite_pair, non_negative, positive, v, ScenarioError};
use crate::scenario::spec::{FieldChoice, KappaSpec, KnownSpec, RobotKind, Spec};

/// κ of the field built before the search of `field.kappa = "auto"` (the search starts from
/// max(1, κ)); the quadratic field, which has no obstacle term, keeps it.
const KAPPA_BEFORE_SEARCH: f64 = 1.0;

/// The κ search's critical-point scans: the clearance (m) beyond which a node is in the
/// free space…
const KAPPA_SCAN_EPS: f64 = 1e-3;
/// …the nodes per side of their n × n grid…
const KAPPA_SCAN_NODES: usize = 120;
/// …and the relative width of κ's bracket at which the bisection stops.
const KAPPA_SEARCH_TOL: f64 = 1e-2;

/// The reshape's ρ: the speed bound holds exactly for the quadratic field.
const RESHAPE_RHO: f64 = 1.0;

/// The validated terms of `[field]`, before the field is built.
#[derive(Clone, Debug)]
pub(super) struct FieldTerms {
    /// φ's form.
    pub kind: FieldKind,
    /// Whether `field.kappa = "auto"`.
    pub kappa_auto: bool,
    /// `field.known` as β's terms: the points and disks.
    pub known: Vec<KnownObstacle>,
    /// `field.known` as shapes (every kind), for the potential-field baseline.
    pub known_map: Vec<KnownShape>,
}

/// The values of `[field]` of the resolved spec `s`, and its known obstacles.
pub(super) fn compile_field_terms(s: &Spec) -> Result<FieldTerms, ScenarioError> {
    let f = &s.field;
    let kind = match f.kind {
        FieldChoice::Quadratic => FieldKind::Quadratic,
        FieldChoice::KoditschekRimon => FieldKind::KoditschekRimon,
        FieldChoice::PaperEq4 => FieldKind::PaperEq4,
    };
    positive("field.scale", f.scale)?;
    let kappa_auto = match &f.kappa {
        KappaSpec::Value(k) => {
            positive("field.kappa", *k)?;
            false
        }
        KappaSpec::Word(w) if w == "auto" => true,
        KappaSpec::Word(w) => {
            return Err(ScenarioError::invalid(
                "field.kappa",
                format!("expected a positive number or \"auto\", found \"{w}\""),
            ))
        }
    };
    positive("field.boundary_d", f.boundary_d)?;
    non_negative("field.v_max", f.v_max)?;
    if f.learn_touched {
        positive("field.learn_spacing", f.learn_spacing)?;
        positive("field.learn_d", f.learn_d)?;
        if kind == FieldKind::Quadratic || s.robot.kind == RobotKind::Arm {
            return Err(ScenarioError::invalid(
                "field.learn_touched",
                "learning touched points needs a mobile robot and a field with obstacle terms (koditschek_rimon or paper_eq4)",
            ));
        }
    }
    let known_map = (f.known.iter().enumerate())
        .map(|(i, k)| k.to_shape(&format!("field.known[{i}]")))
        .collect::<Result<Vec<KnownShape>, _>>()?;
    let known = known_obstacles(&f.known, kind)?;
    Ok(FieldTerms {
        kind,
        kappa_auto,
        known,
        known_map,
    })
}

/// `field.known` as the terms of β (5): its points and disks. Capsules, rounded boxes and
/// groups have no term in β; they are accepted for the quadratic field only (for the
/// potential-field baseline, which reads them as shapes).
fn known_obstacles(
    known: &[KnownSpec],
    kind: FieldKind,
) -> Result<Vec<KnownObstacle>, ScenarioError> {
    let mut out = Vec::with_capacity(known.len());
    for (i, k) in known.iter().enumerate() {
        let p = format!("field.known[{i}]");
        out.push(match k {
            KnownSpec::Point { center, d } => {
                finite_pair(&format!("{p}.center"), center)?;
                positive(&format!("{p}.d"), *d)?;
                KnownObstacle::Point {
                    center: v(*center),
                    d: *d,
                }
            }
            KnownSpec::Disk { center, radius, d } => {
                finite_pair(&format!("{p}.center"), center)?;
                positive(&format!("{p}.radius"), *radius)?;
                positive(&format!("{p}.d"), *d)?;
                KnownObstacle::Disk {
                    center: v(*center),
                    radius: *radius,
                    d: *d,
                }
            }
            KnownSpec::Capsule { .. } | KnownSpec::RoundedBox { .. } | KnownSpec::Group { .. } => {
                if kind != FieldKind::Quadratic {
                    return Err(ScenarioError::invalid(
                        &format!("{p}.kind"),
                        "β of (5) has terms for known points and disks only: capsules, rounded boxes and groups in field.known are read by controller.kind = \"potential_field\" (use field.kind = \"quadratic\")",
                    ));
                }
                continue;
            }
        });
    }
    Ok(out)
}

/// The field of kind `kind` of the resolved spec `s` toward `goal` over the `known`
/// obstacles, with κ as given ([`KAPPA_BEFORE_SEARCH`] for `"auto"`) and no reshape yet.
pub(super) fn build_field(
    s: &Spec,
    goal: Vec2,
    kind: FieldKind,
    known: Vec<KnownObstacle>,
) -> Field {
    let f = &s.field;
    Field {
        goal,
        kind,
        scale: f.scale,
        kappa: match f.kappa {
            KappaSpec::Value(k) => k,
            KappaSpec::Word(_) => KAPPA_BEFORE_SEARCH,
        },
        obstacles: known,
        boundary: f.boundary.then_some(Boundary {
            radius: s.world.workspace.radius,
            d: f.boundary_d,
        }),
        reshape: None,
    }
}

/// The field's last two steps: κ searched when `kappa_auto` (for a field with obstacle
/// terms; the search is returned), then the free-motion speed limit: ‖∇φ̃‖ ≤ K_D,free·v_max,
/// exact for the quadratic field, ≤ ρ K_D,free·v_max for the others (field::reshape,
/// `forcenav check`).
pub(super) fn tune_field(
    field: &mut Field,
    s: &Spec,
    kappa_auto: bool,
) -> Result<Option<KappaTuning>, ScenarioError> {
    let mut kappa_tuning = None;
    if kappa_auto && field.kind != FieldKind::Quadratic {
        let t = tune_kappa(
            field,
            s.world.workspace.radius,
            KAPPA_SCAN_EPS,
            KAPPA_SCAN_NODES,
            KAPPA_SEARCH_TOL,
        )
        .map_err(|e| ScenarioError::invalid("field.kappa", format!("κ = \"auto\": {e}")))?;
        field.kappa = t.kappa;
        kappa_tuning = Some(t);
    }
    let f = &s.field;
    if f.v_max > 0.0 {
        let bound = s.controller.k_d_free * f.v_max;
        field.reshape = Some(Reshape::for_bound(bound, f.scale, RESHAPE_RHO));
    }
    Ok(kappa_tuning)
}
