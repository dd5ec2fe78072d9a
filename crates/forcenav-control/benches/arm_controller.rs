//! Run time of one `ArmRobot::command` (forcenav_control::arm_control): the paper's 3R arm
//! with its 33 control points and 1000 touched points, i.e. ẋ_d (12), the touched-point
//! insert, β and ∂β/∂θ (5)/(14) over control points × touched points, the damped
//! pseudoinverse and (13), (15), and the computed torque (16).
//!
//! Two layouts of the 1000 points: `grid` — a 40 × 25 patch at 1 cm under and around the arm
//! (the worst case: every control point over the patch feels about 80 points) — and `curve` —
//! 1000 points at 5 mm along circles near the links (a contact trace: ~20 points per control
//! point near it).
//!
//! `fig12_grid10k` (issue 12's row): fig12-arm-disk-pi's arm configuration (K_vj = 100/s,
//! K_o = 5, log form, touched points felt within 2 cm, thinned to 5 mm) with
//! `touch_capacity = 10000` and 10⁴ points stored on a 100 × 100 grid of 1 cm spacing over
//! [−0.5, 0.5) × [0, 1) m, the arm at fig12's start.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use forcenav_control::arm::{paper_3r, paper_3r_start};
use forcenav_control::arm_control::{ArmControlConfig, ArmRobot, JointState, NullSpaceGradient};
use forcenav_control::math::{vec2, Vec2};
use forcenav_control::robot::Robot;
use forcenav_control::supervisor::{GuardTerms, Mode, StepInfo};

fn info(mode: Mode) -> StepInfo {
    StepInfo {
        mode,
        transition: None,
        phi: 0.05,
        grad: vec2(0.4, -0.6),
        force: 0.1,
        eta: vec2(0.0, 1.0),
        tau: vec2(-1.0, 0.0),
        integral: 0.01,
        guards: GuardTerms {
            g_force: 0.1,
            g_phi: -0.01,
            g_dir: 0.1,
            g_speed: 0.0,
        },
        u_s: vec2(-0.2, 0.3),
        curvature_accel: 0.0,
        armed: true,
    }
}

fn robot(layout: &str) -> ArmRobot {
    let mut r = ArmRobot::new(paper_3r(), paper_3r(), ArmControlConfig::example());
    let model = paper_3r();
    let q = paper_3r_start();
    let m = r.touched_mut();
    match layout {
        "grid" => {
            for k in 0..1000 {
                let p = vec2(0.05 + 0.01 * (k % 40) as f64, 0.02 + 0.01 * (k / 40) as f64);
                assert!(m.insert(p));
            }
        }
        _ => {
            // Circles of radius 0.04 centred 4.5 cm off the links, on both sides.
            let mut k = 0;
            'outer: for ring in 0.. {
                let link = ring % 3;
                let len = model.links()[link].length;
                let along = model.point_on_link(&q, link, 0.5 * len);
                let e =
                    (model.point_on_link(&q, link, len) - model.point_on_link(&q, link, 0.0)) / len;
                let side = if (ring / 3) % 2 == 0 { 1.0 } else { -1.0 };
                let offset = 0.045 + 0.011 * (ring / 6) as f64;
                let c = along + side * offset * Vec2::new(-e.y, e.x);
                let r = 0.04 + 0.003 * (ring % 5) as f64;
                let steps = (2.0 * std::f64::consts::PI * r / 0.005) as usize;
                for j in 0..steps {
                    let a =
                        j as f64 * 2.0 * std::f64::consts::PI / steps as f64 + 0.1 * ring as f64;
                    if m.insert(c + r * vec2(a.cos(), a.sin())) {
                        k += 1;
                        if k == 1000 {
                            break 'outer;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(m.len(), 1000);
    r
}

/// fig12-arm-disk-pi's `[robot.arm]` (scenarios/paper/fig12-arm-disk-pi.toml and the
/// spec's defaults) with `touch_capacity = 10000`, and 10⁴ points on a 1 cm grid.
fn fig12_grid10k() -> ArmRobot {
    let cfg = ArmControlConfig {
        k_vj: 100.0,
        k_o: 5.0,
        control_point_spacing: 0.025,
        touch_spacing: 0.005,
        touch_capacity: 10_000,
        touch_d: 0.02,
        pinv_lambda: 0.05,
        pinv_eps: 0.05,
        xd_error_limit: 0.02,
        null_space: NullSpaceGradient::Log,
        ..ArmControlConfig::example()
    };
    let mut r = ArmRobot::new(paper_3r(), paper_3r(), cfg);
    let m = r.touched_mut();
    for i in 0..100 {
        for j in 0..100 {
            assert!(m.insert(vec2(-0.5 + 0.01 * i as f64, 0.01 * j as f64)));
        }
    }
    assert_eq!(m.len(), 10_000);
    assert_eq!(m.capacity(), 10_000);
    r
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("arm_controller");
    g.sample_size(50)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let q = paper_3r_start();
    let state = JointState::new(&q, &[0.05, -0.1, 0.2]);
    for layout in ["grid", "curve"] {
        for (mode, f) in [
            (Mode::Free, Vec2::zeros()),
            (Mode::Contact, vec2(0.06, 0.08)),
        ] {
            let mut r = robot(layout);
            let inf = info(mode);
            r.command(0.0, &state, &inf, f);
            eprintln!(
                "{layout}/{}: β = {:.3e}, ‖h‖ = {:.3e}, touched = {}",
                mode.as_str(),
                r.last().beta,
                r.last().h_norm,
                r.last().touched
            );
            g.bench_function(
                BenchmarkId::new(format!("command_{}", mode.as_str()), layout),
                |b| {
                    b.iter(|| {
                        r.command(0.0, black_box(&state), black_box(&inf), black_box(f))
                            .tau[0]
                    })
                },
            );
        }
    }
    {
        // Free mode only: in contact mode the step stores the tip, which (the memory being
        // full) doubles the spacing and re-thins it below 10⁴ points. The null-space term is
        // the same code in both modes.
        let mut r = fig12_grid10k();
        let inf = info(Mode::Free);
        r.command(0.0, &state, &inf, Vec2::zeros());
        assert_eq!(r.last().touched, 10_000);
        eprintln!(
            "fig12_grid10k/free: β = {:.3e}, ‖h‖ = {:.3e}, touched = {}",
            r.last().beta,
            r.last().h_norm,
            r.last().touched
        );
        g.bench_function(BenchmarkId::new("command_free", "fig12_grid10k"), |b| {
            b.iter(|| {
                r.command(
                    0.0,
                    black_box(&state),
                    black_box(&inf),
                    black_box(Vec2::zeros()),
                )
                .tau[0]
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
