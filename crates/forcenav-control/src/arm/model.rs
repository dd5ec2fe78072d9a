//! The arm's parameters: links, gravity, validation and the model error of Table 3.
//!
//! What it is for: [`ArmModel`] is the immutable description of a planar revolute chain
//! (its [`LinkParams`] base to tip and an in-plane gravity vector), checked when built
//! ([`ArmError`]), and [`ArmModel::scaled`], the wrong model of Table 3.
//!
//! What it is not: no algorithm lives here — forward kinematics is
//! [`crate::arm::kinematics`], dynamics [`crate::arm::dynamics`] — and it holds no workspace
//! ([`crate::arm::ArmData`]).

use std::fmt;

use crate::math::Vec2;

/// The largest number of links an [`ArmModel`] may have.
pub const MAX_LINKS: usize = 20;

/// The parameters of one link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkParams {
    /// Length (m): the distance from this link's joint to the next joint (or the tip).
    pub length: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Distance of the centre of mass from the link's joint, along the link (m).
    pub com: f64,
    /// Moment of inertia about the centre of mass, about z (kg m²).
    pub inertia: f64,
}

impl LinkParams {
    /// A uniform thin rod: centre of mass at mid-link, inertia m l²/12.
    ///
    /// ```
    /// let r = forcenav_control::arm::LinkParams::uniform_rod(0.3, 2.0);
    /// assert_eq!(r.com, 0.15);
    /// assert!((r.inertia - 0.015).abs() < 1e-15);
    /// ```
    pub fn uniform_rod(length: f64, mass: f64) -> Self {
        LinkParams {
            length,
            mass,
            com: 0.5 * length,
            inertia: mass * length * length / 12.0,
        }
    }

    /// Moment of inertia about the link's own joint, I + m c² (kg m²).
    pub fn inertia_about_joint(&self) -> f64 {
        self.inertia + self.mass * self.com * self.com
    }
}

/// Why an [`ArmModel`] could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmError {
    /// The number of links is not in 1..=[`MAX_LINKS`].
    LinkCount(usize),
    /// A link parameter is out of range.
    Link {
        /// The link's index (0-based).
        link: usize,
        /// Which parameter (`"length"`, `"mass"`, `"com"`, `"inertia"`).
        param: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// The gravity vector is not finite.
    Gravity(Vec2),
    /// A scale factor of [`ArmModel::scaled`] is not positive and finite.
    Scale {
        /// `"length_factor"` or `"mass_factor"`.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for ArmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArmError::LinkCount(n) => {
                write!(f, "an arm has 1 to {MAX_LINKS} links, not {n}")
            }
            ArmError::Link {
                link,
                param,
                value,
                requirement,
            } => write!(
                f,
                "link {link} (0-based): {param} = {value}, but it must be {requirement}"
            ),
            ArmError::Gravity(g) => {
                write!(f, "gravity ({}, {}) is not finite", g.x, g.y)
            }
            ArmError::Scale { what, value } => {
                write!(f, "{what} = {value}, but it must be positive and finite")
            }
        }
    }
}

impl std::error::Error for ArmError {}

/// The parameters of a planar revolute chain (immutable; the workspaces are in [`ArmData`](crate::arm::ArmData)).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmModel {
    links: Vec<LinkParams>,
    gravity: Vec2,
}

impl ArmModel {
    /// Builds a model from its links (base to tip) and the in-plane gravity vector (m/s²,
    /// e.g. (0, −9.81); zero for a horizontal arm).
    ///
    /// Checks 1 ≤ n ≤ [`MAX_LINKS`], lengths and masses positive and finite, the centre of
    /// mass finite, the inertia finite and ≥ 0, and I + m c² > 0 (each link has inertia about
    /// its joint, which makes M positive definite).
    pub fn new(links: Vec<LinkParams>, gravity: Vec2) -> Result<Self, ArmError> {
        if links.is_empty() || links.len() > MAX_LINKS {
            return Err(ArmError::LinkCount(links.len()));
        }
        for (i, l) in links.iter().enumerate() {
            let bad = |param, value, requirement| ArmError::Link {
                link: i,
                param,
                value,
                requirement,
            };
            if !(l.length.is_finite() && l.length > 0.0) {
                return Err(bad("length", l.length, "positive and finite"));
            }
            if !(l.mass.is_finite() && l.mass > 0.0) {
                return Err(bad("mass", l.mass, "positive and finite"));
            }
            if !l.com.is_finite() {
                return Err(bad("com", l.com, "finite"));
            }
            if !(l.inertia.is_finite() && l.inertia >= 0.0) {
                return Err(bad("inertia", l.inertia, "finite and non-negative"));
            }
            if l.inertia_about_joint() <= 0.0 {
                return Err(bad(
                    "inertia",
                    l.inertia,
                    "positive when the centre of mass is at the joint",
                ));
            }
        }
        if !(gravity.x.is_finite() && gravity.y.is_finite()) {
            return Err(ArmError::Gravity(gravity));
        }
        Ok(ArmModel { links, gravity })
    }

    /// The number of links n (= joints = degrees of freedom).
    #[inline]
    pub fn n_links(&self) -> usize {
        self.links.len()
    }

    /// The links, base to tip.
    #[inline]
    pub fn links(&self) -> &[LinkParams] {
        &self.links
    }

    /// The in-plane gravity vector (m/s²).
    #[inline]
    pub fn gravity(&self) -> Vec2 {
        self.gravity
    }

    /// The same arm under another gravity vector.
    pub fn with_gravity(&self, gravity: Vec2) -> Result<Self, ArmError> {
        ArmModel::new(self.links.clone(), gravity)
    }

    /// The sum of the link lengths (m): the reach of the fully stretched arm.
    pub fn reach(&self) -> f64 {
        self.links.iter().map(|l| l.length).sum()
    }

    /// The model error of Table 3: every length × `length_factor`, every mass ×
    /// `mass_factor`, the centres of mass × `length_factor` and the inertias ×
    /// `mass_factor · length_factor²`.
    ///
    /// For uniform rods (the paper's) this is the rod recomputed from the scaled length and
    /// mass (c = l′/2, I = m′l′²/12) up to rounding; a non-uniform link keeps its shape.
    /// Gravity is unchanged.
    pub fn scaled(&self, length_factor: f64, mass_factor: f64) -> Result<Self, ArmError> {
        for (what, value) in [
            ("length_factor", length_factor),
            ("mass_factor", mass_factor),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ArmError::Scale { what, value });
            }
        }
        let links = self
            .links
            .iter()
            .map(|l| LinkParams {
                length: l.length * length_factor,
                mass: l.mass * mass_factor,
                com: l.com * length_factor,
                inertia: l.inertia * mass_factor * length_factor * length_factor,
            })
            .collect();
        ArmModel::new(links, self.gravity)
    }

    /// Panics unless `v` has one entry per joint (`what` names it in the message).
    #[inline]
    pub(super) fn check(&self, v: &[f64], what: &str) {
        assert_eq!(
            v.len(),
            self.links.len(),
            "{what} has {} entries for an arm of {} links",
            v.len(),
            self.links.len()
        );
    }

    /// Panics unless `link` is a link index of this arm.
    #[inline]
    pub(super) fn check_link(&self, link: usize) {
        assert!(
            link < self.links.len(),
            "link {link} out of range for an arm of {} links",
            self.links.len()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::paper_3r;

    #[test]
    fn scaled_model_recomputes_the_rods() {
        let model = paper_3r();
        for f in [1.1, 1.2, 1.5] {
            let s = model.scaled(f, f).unwrap();
            for (a, b) in s.links().iter().zip(model.links()) {
                let rod = LinkParams::uniform_rod(b.length * f, b.mass * f);
                assert!((a.length - rod.length).abs() < 1e-15);
                assert!((a.mass - rod.mass).abs() < 1e-15);
                assert!((a.com - rod.com).abs() < 1e-15);
                assert!((a.inertia - rod.inertia).abs() < 1e-15);
            }
        }
        assert!((model.scaled(1.1, 1.0).unwrap().links()[0].length - 0.44).abs() < 1e-15);
        assert!(matches!(
            model.scaled(0.0, 1.0),
            Err(ArmError::Scale {
                what: "length_factor",
                ..
            })
        ));
        assert!(matches!(
            model.scaled(1.0, f64::NAN),
            Err(ArmError::Scale {
                what: "mass_factor",
                ..
            })
        ));
    }

    #[test]
    fn invalid_models_are_rejected() {
        let rod = LinkParams::uniform_rod(0.3, 1.0);
        assert_eq!(
            ArmModel::new(vec![], Vec2::zeros()),
            Err(ArmError::LinkCount(0))
        );
        assert_eq!(
            ArmModel::new(vec![rod; 21], Vec2::zeros()),
            Err(ArmError::LinkCount(21))
        );
        assert!(ArmModel::new(vec![rod; 20], Vec2::zeros()).is_ok());
        let cases = [
            (LinkParams { length: 0.0, ..rod }, "length"),
            (
                LinkParams {
                    length: f64::INFINITY,
                    ..rod
                },
                "length",
            ),
            (LinkParams { mass: -1.0, ..rod }, "mass"),
            (
                LinkParams {
                    com: f64::NAN,
                    ..rod
                },
                "com",
            ),
            (
                LinkParams {
                    inertia: -0.1,
                    ..rod
                },
                "inertia",
            ),
            (
                LinkParams {
                    com: 0.0,
                    inertia: 0.0,
                    ..rod
                },
                "inertia",
            ),
        ];
        for (bad, what) in cases {
            let err = ArmModel::new(vec![rod, bad], Vec2::zeros()).unwrap_err();
            match &err {
                ArmError::Link { link: 1, param, .. } => assert_eq!(*param, what),
                e => panic!("{e:?}"),
            }
            assert!(err.to_string().contains("link 1"), "{err}");
        }
        assert!(matches!(
            ArmModel::new(vec![rod], Vec2::new(f64::NAN, 0.0)),
            Err(ArmError::Gravity(_))
        ));
        // A point mass at the joint of a link with inertia, or a rod with its com elsewhere, is fine.
        assert!(ArmModel::new(vec![LinkParams { com: 0.0, ..rod }], Vec2::zeros()).is_ok());
        assert!(ArmModel::new(
            vec![LinkParams {
                inertia: 0.0,
                ..rod
            }],
            Vec2::zeros()
        )
        .is_ok());
    }

    #[test]
    fn errors_display() {
        let e = ArmError::LinkCount(0);
        assert!(e.to_string().contains("1 to 20"));
        let _: &dyn std::error::Error = &e;
    }
}
