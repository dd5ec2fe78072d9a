//! A camera for a perspective view of a scene in space: it orbits a target at an azimuth
//! (about +z, from +x) and an elevation (above the x–y plane), looks at the target with +z
//! up, and projects a point to the image plane at unit distance (x right, y up). What it
//! sees: which faces turn toward it, how bright they are under a light beside it, and
//! whether a point is hidden behind an obstacle (a ray from the eye, sphere-traced through
//! the obstacles' signed distance). [`choose_azimuth`] picks the azimuth that hides the
//! least of a path.
//!
//! What it is not: no drawing (the figure and the 3-D viewer draw what it projects); the
//! viewer's script has its own camera of the same definition, which the page starts at
//! this one's azimuth and elevation.

use forcenav_control::math::{vec3, Vec3};
use forcenav_sim::world::shapes::Shape3;

/// The camera's distance from the target over the scene's half diagonal.
pub const DISTANCE_FACTOR: f64 = 3.2;

/// The azimuths [`choose_azimuth`] tries (degrees), in order of preference on a tie.
pub const AZIMUTHS: [f64; 12] = [
    -120.0, -60.0, -150.0, -30.0, -90.0, 150.0, 120.0, 60.0, 30.0, 90.0, 0.0, 180.0,
];

/// A camera orbiting `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point looked at (m).
    pub target: Vec3,
    /// Azimuth of the eye about +z from +x (rad).
    pub azimuth: f64,
    /// Elevation of the eye above the x–y plane (rad, below ±π/2).
    pub elevation: f64,
    /// Distance of the eye from the target (m).
    pub distance: f64,
}

impl Camera {
    /// The camera at `azimuth` and `elevation` (rad) that frames the box `lo`–`hi`: looking
    /// at its centre from [`DISTANCE_FACTOR`] half diagonals away.
    pub fn framing(lo: Vec3, hi: Vec3, azimuth: f64, elevation: f64) -> Camera {
        Camera {
            target: (lo + hi) / 2.0,
            azimuth,
            elevation,
            distance: DISTANCE_FACTOR * ((hi - lo).norm() / 2.0).max(1e-6),
        }
    }

    /// Where the eye is (m).
    pub fn eye(&self) -> Vec3 {
        let (se, ce) = self.elevation.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        self.target + self.distance * vec3(ce * ca, ce * sa, se)
    }

    /// The image axes in the world: right, up, and forward (from the eye to the target).
    pub fn basis(&self) -> [Vec3; 3] {
        let f = (self.target - self.eye()).normalize();
        let r = f.cross(&Vec3::z());
        let r = if r.norm() > 1e-12 {
            r.normalize()
        } else {
            Vec3::x()
        };
        [r, r.cross(&f), f]
    }

    /// The image of `p`: (x right, y up) on the plane at unit distance, `None` for a point
    /// at or behind the eye.
    pub fn project(&self, p: Vec3) -> Option<(f64, f64)> {
        let [r, u, f] = self.basis();
        let d = p - self.eye();
        let depth = d.dot(&f);
        (depth > 1e-9).then(|| (d.dot(&r) / depth, d.dot(&u) / depth))
    }

    /// Distance of `p` in front of the eye along the view direction (m).
    pub fn depth(&self, p: Vec3) -> f64 {
        (p - self.eye()).dot(&self.basis()[2])
    }

    /// Whether a face at `at` with outward normal `normal` turns toward the eye.
    pub fn faces(&self, at: Vec3, normal: Vec3) -> bool {
        normal.dot(&(self.eye() - at)) > 0.0
    }

    /// Brightness of a face with outward unit normal `normal` in [0, 1]: Lambert under a
    /// light above and left of the eye.
    pub fn shade(&self, normal: Vec3) -> f64 {
        let [r, u, f] = self.basis();
        let light = (-f + 0.6 * u - 0.4 * r).normalize();
        normal.dot(&light).max(0.0)
    }

    /// Whether `p` is hidden from the eye by the obstacles `shapes`: the ray from the eye
    /// meets one (sphere tracing their signed distance) more than `margin` m before `p`
    /// (so that a point on a surface, or just inside it as in contact, is seen).
    pub fn hidden(&self, shapes: &[Shape3], p: Vec3, margin: f64) -> bool {
        let eye = self.eye();
        let len = (p - eye).norm();
        if len.is_nan() || len <= margin {
            return false;
        }
        let dir = (p - eye) / len;
        let end = len - margin;
        let eps = 1e-6 * len;
        let mut t = 0.0;
        for _ in 0..512 {
            let q = eye + t * dir;
            let d = shapes
                .iter()
                .map(|s| s.signed_distance(q))
                .fold(f64::INFINITY, f64::min);
            if d < eps {
                return t < end;
            }
            t += d;
            if t >= end {
                return false;
            }
        }
        false
    }
}

/// The azimuth (rad) of [`AZIMUTHS`] at `elevation` (rad) from which, framing `lo`–`hi`, the
/// obstacles hide the fewest of `path` (at most 400 of its points are tested) and none of
/// `marks` (start, goal, hits: each hidden one counts as a whole path); the first in
/// [`AZIMUTHS`]'s order on a tie.
pub fn choose_azimuth(
    shapes: &[Shape3],
    (lo, hi): (Vec3, Vec3),
    elevation: f64,
    path: &[Vec3],
    marks: &[Vec3],
) -> f64 {
    let step = path.len().div_ceil(400).max(1);
    let margin = 0.01 * (hi - lo).norm();
    let score = |az: f64| {
        let cam = Camera::framing(lo, hi, az, elevation);
        let n = path.iter().step_by(step).count().max(1) as f64;
        let hidden = path
            .iter()
            .step_by(step)
            .filter(|&&p| cam.hidden(shapes, p, margin))
            .count() as f64;
        let marks = marks
            .iter()
            .filter(|&&p| cam.hidden(shapes, p, margin))
            .count() as f64;
        hidden / n + marks
    };
    let mut best = (f64::INFINITY, AZIMUTHS[0]);
    for az in AZIMUTHS {
        let s = score(az.to_radians());
        if s < best.0 - 1e-12 {
            best = (s, az);
        }
    }
    best.1.to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_occlusion_and_faces() {
        let cam = Camera::framing(vec3(-1.0, -1.0, -1.0), vec3(1.0, 1.0, 1.0), 0.0, 0.0);
        // The eye on +x looking at the origin: +y is to the right, +z up (the side view).
        assert!((cam.eye() - vec3(DISTANCE_FACTOR * 3f64.sqrt(), 0.0, 0.0)).norm() < 1e-12);
        let (x, y) = cam.project(vec3(0.0, 1.0, 1.0)).unwrap();
        assert!(x > 0.0 && y > 0.0, "{x} {y}");
        assert!(cam.project(cam.eye() + Vec3::x()).is_none());
        let ball = [Shape3::Sphere {
            center: Vec3::zeros(),
            radius: 0.5,
        }];
        assert!(cam.hidden(&ball, vec3(-1.0, 0.0, 0.0), 1e-3));
        assert!(
            !cam.hidden(&ball, vec3(0.5, 0.0, 0.0), 1e-3),
            "on the near side"
        );
        assert!(!cam.hidden(&ball, vec3(-1.0, 0.0, 0.8), 1e-3), "above it");
        assert!(cam.faces(vec3(0.5, 0.0, 0.0), Vec3::x()));
        assert!(!cam.faces(vec3(-0.5, 0.0, 0.0), -Vec3::x()));
        assert!(cam.shade(Vec3::x()) > cam.shade(vec3(0.0, 0.0, -1.0)));
        // From −x the far point is seen and the near one hidden: the chosen azimuth is the
        // one that sees the path.
        let az = choose_azimuth(
            &ball,
            (vec3(-1.0, -1.0, -1.0), vec3(1.0, 1.0, 1.0)),
            0.0,
            &[vec3(-0.7, 0.0, 0.0)],
            &[],
        );
        let cam = Camera::framing(vec3(-1.0, -1.0, -1.0), vec3(1.0, 1.0, 1.0), az, 0.0);
        assert!(
            !cam.hidden(&ball, vec3(-0.7, 0.0, 0.0), 1e-3),
            "{}",
            az.to_degrees()
        );
    }
}
