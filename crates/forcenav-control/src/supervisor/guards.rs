//! The guards of the automaton as witness values: G_nc (33a) and G_c (33b).
//!
//! What it is for: every term of the two guards is a named value with a crossing direction
//! (like Drake's `WitnessFunction`), tagged with the guard it belongs to. The table
//! [`GuardTerms::witnesses`] is the one definition of the guards: whether G_nc or G_c holds
//! ([`GuardTerms::holds`]) is "every witness of that guard holds", and the supervisor decides
//! its switches from it. The values are logged at every sample, so that every switch can be
//! explained from the log. [`Transition`] and [`ExitCause`] name what was decided.
//!
//! What it is not: it does not compute the terms (the supervisor does, from φ, ∇φ, the force
//! and the speed test of [`crate::supervisor::SpeedTest`]), nor apply the re-arm policy or the
//! debouncing of detection (also the supervisor's).

/// The two guards of the automaton (paper Sec. 5.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Guard {
    /// G_nc (33a, corrected): free → contact (the hit), ‖f‖ > f_on.
    Hit,
    /// G_c (33b): contact → free, φ(x) < φ(x_h), −∇φᵀη < 0 and the speed test.
    Exit,
}

/// Crossing direction of a witness: which sign of the value makes its condition hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// The condition holds when the value is > 0 (it fires on a negative-to-positive crossing).
    Positive,
    /// The condition holds when the value is < 0.
    Negative,
}

/// One named guard term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witness {
    /// Name as logged (`g_force`, `g_phi`, `g_dir`, `g_speed`).
    pub name: &'static str,
    /// The guard it is a term of.
    pub guard: Guard,
    /// Current value.
    pub value: f64,
    /// Which sign satisfies it.
    pub direction: Crossing,
}

impl Witness {
    /// True when the condition holds: value > 0 or < 0 as its [`Crossing`] says (never for
    /// NaN, so a term that is not evaluated — NaN — never holds).
    #[inline]
    pub fn holds(&self) -> bool {
        match self.direction {
            Crossing::Positive => self.value > 0.0,
            Crossing::Negative => self.value < 0.0,
        }
    }
}

/// The terms of the guards at one sample, all as values whose sign decides.
///
/// G_nc (33a, corrected): `g_force = ‖f‖ − f_on > 0`. G_c (33b): `g_phi = φ(x) − φ(x_h) < 0`,
/// `g_dir = −∇φ(x)ᵀη < 0`, `g_speed < 0` (the configured speed test, as a margin). In free
/// mode the contact terms are NaN.
///
/// ```
/// use forcenav_control::supervisor::{Guard, GuardTerms};
/// let g = GuardTerms { g_force: 0.2, g_phi: -0.01, g_dir: -0.3, g_speed: f64::NAN };
/// assert!(g.holds(Guard::Hit) && g.hit_holds()); // ‖f‖ > f_on
/// assert!(!g.exit_holds()); // the speed term is not evaluated
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardTerms {
    /// ‖f‖ − f_on (N).
    pub g_force: f64,
    /// φ(x) − φ(x_h).
    pub g_phi: f64,
    /// −∇φ(x)ᵀη.
    pub g_dir: f64,
    /// Speed-test margin (m/s for simplified and strict, φ units for lyapunov).
    pub g_speed: f64,
}

impl GuardTerms {
    /// The four terms as named witnesses, each with its guard: the definition of (33a) and
    /// (33b).
    #[inline]
    pub fn witnesses(&self) -> [Witness; 4] {
        [
            Witness {
                name: "g_force",
                guard: Guard::Hit,
                value: self.g_force,
                direction: Crossing::Positive,
            },
            Witness {
                name: "g_phi",
                guard: Guard::Exit,
                value: self.g_phi,
                direction: Crossing::Negative,
            },
            Witness {
                name: "g_dir",
                guard: Guard::Exit,
                value: self.g_dir,
                direction: Crossing::Negative,
            },
            Witness {
                name: "g_speed",
                guard: Guard::Exit,
                value: self.g_speed,
                direction: Crossing::Negative,
            },
        ]
    }

    /// True when every witness of `guard` holds.
    #[inline]
    pub fn holds(&self, guard: Guard) -> bool {
        self.witnesses()
            .iter()
            .filter(|w| w.guard == guard)
            .all(Witness::holds)
    }

    /// True when G_nc (33a) holds: a force above f_on is sensed ([`Guard::Hit`]).
    #[inline]
    pub fn hit_holds(&self) -> bool {
        self.holds(Guard::Hit)
    }

    /// True when every term of G_c (33b) holds ([`Guard::Exit`]).
    #[inline]
    pub fn exit_holds(&self) -> bool {
        self.holds(Guard::Exit)
    }
}

/// Why a contact episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitCause {
    /// G_c (33b) held.
    Guard,
    /// Robust recovery gave up: no force for `lost_timeout`.
    ContactLost,
}

impl ExitCause {
    /// `"guard"` or `"contact_lost"`, as logged.
    pub fn as_str(self) -> &'static str {
        match self {
            ExitCause::Guard => "guard",
            ExitCause::ContactLost => "contact_lost",
        }
    }
}

/// A mode switch made at this sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transition {
    /// Free → contact (G_nc held).
    Hit,
    /// Contact → free.
    Exit(ExitCause),
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPECIAL: [f64; 11] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];

    #[test]
    fn the_table_decides_as_the_conditions_it_replaced() {
        for &a in &SPECIAL {
            for &b in &SPECIAL {
                for &c in &SPECIAL {
                    let g = GuardTerms {
                        g_force: a,
                        g_phi: a,
                        g_dir: b,
                        g_speed: c,
                    };
                    assert_eq!(g.exit_holds(), a < 0.0 && b < 0.0 && c < 0.0);
                    assert_eq!(g.hit_holds(), a > 0.0);
                }
            }
        }
    }

    #[test]
    fn g_force_is_the_sensing_test() {
        // The supervisor used ‖f‖ > f_on; it now uses g_force = ‖f‖ − f_on > 0. For IEEE
        // doubles (no flush-to-zero) the two agree everywhere, NaN and infinities included.
        let mut vals: Vec<f64> = SPECIAL.to_vec();
        vals.extend([0.1, 0.1 + 1e-17, 0.30000000000000004, 0.3, 1e-310, 2e-310]);
        for &f in &vals {
            for &f_on in &vals {
                let g = GuardTerms {
                    g_force: f - f_on,
                    g_phi: f64::NAN,
                    g_dir: f64::NAN,
                    g_speed: f64::NAN,
                };
                assert_eq!(g.hit_holds(), f > f_on, "{f} vs {f_on}");
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn g_force_is_the_sensing_test_for_any_bits(a in proptest::prelude::any::<u64>(),
                                                    b in proptest::prelude::any::<u64>()) {
            let (f, f_on) = (f64::from_bits(a), f64::from_bits(b));
            let g = GuardTerms { g_force: f - f_on, g_phi: 0.0, g_dir: 0.0, g_speed: 0.0 };
            proptest::prop_assert_eq!(g.hit_holds(), f > f_on);
        }
    }

    #[test]
    fn every_witness_belongs_to_one_guard() {
        let w = GuardTerms {
            g_force: 1.0,
            g_phi: -1.0,
            g_dir: -1.0,
            g_speed: -1.0,
        }
        .witnesses();
        let names: Vec<_> = w.iter().map(|w| (w.name, w.guard)).collect();
        assert_eq!(
            names,
            [
                ("g_force", Guard::Hit),
                ("g_phi", Guard::Exit),
                ("g_dir", Guard::Exit),
                ("g_speed", Guard::Exit)
            ]
        );
        assert!(w.iter().all(Witness::holds));
    }
}
