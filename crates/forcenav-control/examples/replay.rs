//! Drive the controller without the simulator, from a recorded sensor stream — what a robot
//! integrator copies into a real control loop.
//!
//! The CSV holds one row per control sample: `t,x,y,vx,vy,fx,fy` (s, m, m/s, N; f is the force
//! the robot exerts on the obstacle, world frame). For each row we call
//! [`Controller::step`] exactly as a robot's loop would, and print every mode switch with the
//! guard terms that explain it. Open loop: the commands are printed, not applied.
//!
//! ```text
//! cargo run -p forcenav-control --example replay [path/to/stream.csv]
//! ```
use forcenav_control::field::Field;
use forcenav_control::math::vec2;
use forcenav_control::robot::{PointMass, TaskState};
use forcenav_control::supervisor::{SupervisorConfig, Transition};
use forcenav_control::Controller;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/data/fig05-first-contact.csv"
        )
        .to_string()
    });
    let text = std::fs::read_to_string(&path)?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with('t') || line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{path}:{}: {e}", n + 1))?;
        if v.len() != 7 {
            return Err(format!("{path}:{}: expected 7 columns t,x,y,vx,vy,fx,fy", n + 1).into());
        }
        rows.push(v);
    }
    if rows.len() < 2 {
        return Err(format!("{path}: need at least two samples").into());
    }
    // The controller's defaults (fig05's gains), with its integrators at the stream's sampling
    // period; `validate` refuses a configuration the controller cannot run with (a stream
    // whose times do not increase, say) naming the parameter.
    let cfg = SupervisorConfig {
        period: rows[1][0] - rows[0][0],
        ..SupervisorConfig::default()
    };
    cfg.validate()
        .map_err(|e| format!("{path}: the sampling period gives {e}"))?;
    let field = Field::quadratic(vec2(0.37, 0.6), 1.0); // fig05's goal, no prior map
    let mut ctl = Controller::new(PointMass { mass: 1.0 }, field, cfg);

    for r in &rows {
        let state = TaskState {
            x: vec2(r[1], r[2]),
            v: vec2(r[3], r[4]),
        };
        let u = ctl.step(r[0], &state, vec2(r[5], r[6]));
        let info = ctl.info().expect("stepped");
        match info.transition {
            Some(Transition::Hit) => println!(
                "t = {:.3} s: contact (‖f‖ = {:.3} N > f_on), η = ({:.3}, {:.3}), τ = ({:.3}, {:.3}); u = ({:.4}, {:.4}) N",
                r[0], info.force, info.eta.x, info.eta.y, info.tau.x, info.tau.y, u.x, u.y
            ),
            Some(Transition::Exit(cause)) => println!(
                "t = {:.3} s: free ({}): φ − φ(x_h) = {:.3e}, −∇φᵀη = {:.3e}, speed margin = {:.3e}",
                r[0],
                cause.as_str(),
                info.guards.g_phi,
                info.guards.g_dir,
                info.guards.g_speed
            ),
            None => {}
        }
    }
    let last = ctl.info().expect("stepped");
    println!(
        "{} samples replayed; final mode {}, ‖f‖ = {:.4} N",
        rows.len(),
        last.mode.as_str(),
        last.force
    );
    Ok(())
}
