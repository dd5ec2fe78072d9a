//! Issue: the plant, the sampled-data loop and the contact model against exact and linear
//! references.
use crate::common;

use forcenav_control::math::{vec2, Vec2};
use forcenav_sim::record::Row;
use forcenav_sim::world::contact::World;
use forcenav_sim::world::point_plant::integrate_plant;
use forcenav_sim::world::shapes::Shape;
use forcenav_sim::{run, Spec};

fn flat_wall() -> World {
    // Half-plane y < 0 (surface y = 0) as a large box.
    World::new(
        vec![Shape::RoundedBox {
            center: vec2(0.0, -0.5),
            half_extents: vec2(5.0, 0.5),
            angle: 0.0,
            radius: 0.0,
        }],
        1e4,
        0.0,
        0.0,
        10.0,
    )
}

#[test]
fn free_motion_matches_the_exact_sampled_data_solution() {
    let spec = Spec::from_toml(
        r#"
name = "free"
start = [0.6, 0.25]
goal = [0.37, 0.6]
[world]
[field]
v_max = 0.0
[sim]
horizon = 20.0
stop_at_convergence = false
"#,
    )
    .unwrap();
    // v_max = 0: the quadratic φ itself, not the speed-limited φ̃ of the default preset
    // (field.v_max), whose linear part this reference does not model.
    let m = spec.compile().unwrap();
    let mut rows: Vec<Row> = Vec::new();
    run(&m, &mut rows);
    // u = −K_D ẋ − ∇φ held over each period; the double integrator solved exactly.
    let (kd, c, t) = (m.supervisor.k_d_free, m.field.scale, m.period);
    let (mut x, mut v) = (m.start, Vec2::zeros());
    let mut worst = 0.0f64;
    for r in &rows {
        worst = worst.max((r.x - x).norm());
        let a = -kd * v - 2.0 * c * (x - m.goal);
        x += v * t + 0.5 * a * t * t;
        v += a * t;
    }
    assert_eq!(rows.len(), 20_001);
    assert!(worst <= 1e-10, "max deviation {worst} m");
}

#[test]
fn rk4_error_drops_sixteenfold_when_the_substep_halves() {
    // Robot pressed into a flat compliant wall by a constant push, no controller:
    // ÿ = −(K/m) y + u/m about y* = u/K, an exact cosine while it stays in contact.
    let w = flat_wall();
    let (m, k) = (1.0, w.stiffness);
    let u = vec2(0.0, -10.0);
    let y_star = u.y / k;
    let amp = 0.5 * y_star.abs();
    let omega = (k / m).sqrt();
    let total = 0.1;
    let err = |n: u32| {
        let (mut x, mut v) = (vec2(0.0, y_star + amp), Vec2::zeros());
        let steps = 100;
        for _ in 0..steps {
            let (xn, vn, _, _) = integrate_plant(&w, m, u, x, v, total / steps as f64, n);
            x = xn;
            v = vn;
        }
        (x.y - (y_star + amp * (omega * total).cos())).abs()
    };
    let (e1, e2) = (err(10), err(20));
    let ratio = e1 / e2;
    assert!(
        (14.0..18.5).contains(&ratio),
        "errors {e1:e} → {e2:e}, ratio {ratio}"
    );
}

/// Largest |x₁_sim − x₁_(17)| over a 3 s flat-wall slide at control rate `rate`, and x₁(0).
fn flat_wall_deviation(rate: f64) -> (f64, f64) {
    let spec = Spec::from_toml(&format!(
        r#"
name = "wall"
start = [-0.5, 0.2]
goal = [0.5, 0.2]
[world]
[[world.obstacles]]
kind = "rounded_box"
center = [0.0, -0.5]
half_extents = [5.0, 0.5]
radius = 0.0
[controller]
# The strict test cannot fire at v_d = ½ the hit speed: the slide goes on for the whole test.
speed_test = "strict"
[sim]
horizon = 3.0
control_rate = {rate}
"#
    ))
    .unwrap();
    let mut m = spec.compile().unwrap();
    let k = m.world.stiffness;
    let f_d = m.supervisor.f_d;
    let d0 = 1.2 * f_d / k;
    m.start = vec2(-0.5, -d0);
    let v0 = vec2(0.02, 0.0);
    let mut state = forcenav_sim::State::new(&m);
    state.v = v0;
    let mut rows: Vec<Row> = Vec::new();
    while forcenav_sim::step(&m, &mut state, &mut rows).is_none() {}
    assert!(rows
        .iter()
        .all(|r| r.mode == forcenav_control::Mode::Contact));

    let c = &m.supervisor;
    let v_d = c.v_d_ratio * v0.norm();
    let eta = vec2(0.0, -1.0);
    let tau = vec2(1.0, 0.0); // downhill toward the goal at +x
                              // y = (x₁, x₂ ∈ R², x₃) of (17)
    let f = |y: &[f64; 4]| -> [f64; 4] {
        let x2 = vec2(y[1], y[2]);
        let dx1 = -eta.dot(&x2);
        let dx2 = -c.k_d_contact * x2 + (c.k_f * k * y[0] + c.k_i * k * y[3]) * eta;
        [dx1, dx2.x, dx2.y, y[0]]
    };
    let x2_0 = v0 - v_d * tau;
    let mut y = [(f_d - k * d0) / k, x2_0.x, x2_0.y, 0.0];
    let h = 1e-5;
    let per = (m.period / h).round() as usize;
    let x1_0 = y[0].abs();
    let mut worst = 0.0f64;
    for r in &rows {
        let x1_sim = (f_d - r.f_true) / k;
        worst = worst.max((x1_sim - y[0]).abs());
        for _ in 0..per {
            let k1 = f(&y);
            let y2: [f64; 4] = std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]);
            let k2 = f(&y2);
            let y3: [f64; 4] = std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]);
            let k3 = f(&y3);
            let y4: [f64; 4] = std::array::from_fn(|i| y[i] + h * k3[i]);
            let k4 = f(&y4);
            y = std::array::from_fn(|i| {
                y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
    }
    (worst, x1_0)
}

#[test]
fn flat_wall_slide_matches_the_linear_model_17() {
    // Start pressed 20 % past the desired penetration, sliding; compare the normal error
    // x₁ = (f_d − f)/K with the linear closed loop (17) integrated finely. The only
    // difference is sampling: (3) cancels the spring force measured at t_k, held for a
    // period while the true force moves, an O(T) effect (≈ 7 % of x₁(0) at 1 kHz).
    let (e1k, x1_0) = flat_wall_deviation(1000.0);
    let (e10k, _) = flat_wall_deviation(10000.0);
    assert!(
        e10k <= 0.015 * x1_0,
        "10 kHz: max |Δx₁| = {e10k:e} m vs x₁(0) = {x1_0:e} m"
    );
    assert!(
        e1k <= 0.10 * x1_0,
        "1 kHz: max |Δx₁| = {e1k:e} m vs x₁(0) = {x1_0:e} m"
    );
    let order = e1k / e10k;
    assert!(
        order > 5.0,
        "deviation shrinks only {order}× for a 10× faster loop"
    );
}

#[test]
fn same_scenario_and_seed_give_identical_outputs() {
    let m = common::model(
        "fig05-disk-pi",
        &["sensor.noise_sigma=0.001", "sim.horizon=20"],
    );
    let base = std::env::temp_dir().join(format!("forcenav-det-{}", std::process::id()));
    let a = base.join("a");
    let b = base.join("b");
    forcenav_sim::output::run_to_dir(&m, &a, 1, true).unwrap();
    forcenav_sim::output::run_to_dir(&m, &b, 1, true).unwrap();
    for f in ["trajectory.csv", "events.csv"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
    let strip = |p: std::path::PathBuf| {
        let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    assert_eq!(strip(a.join("summary.json")), strip(b.join("summary.json")));
    std::fs::remove_dir_all(base).ok();
}
