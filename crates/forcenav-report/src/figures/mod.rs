//! The figures: a path plot with equal axes, time-series panels with contact shading, x–y
//! series for sweeps, the arm's snapshots and joint series, and the potential field — each
//! written as an SVG and a PNG of [`FIGURE_SIZE`].
//!
//! The modules, leaves first (a module uses only those above it):
//!
//! | module | what it is for |
//! |---|---|
//! | `style` | fonts, margins, colours, short number format |
//! | `axis` | axis units, padded ranges, ticks, the plotters coordinate |
//! | `legend` | legend symbols, corner-legend size, a legend column with a colour key, a legend strip over a chart |
//! | `layers` | chart layers drawn from their data alone: contact shading, polygons, point labels, polyline thinning |
//! | `scales` | a categorical x axis (names under the ticks, wrapped to fit), the zero row of a log y axis |
//! | `panel` | the framework: `Panel`, `Line`, `Markers`, `Fig`, `draw_panel`, `render_fig` |
//! | `world` | obstacles from their true geometry, start and goal markers |
//! | `run` | the figures of a run, of several runs, of a sweep (the time series written over the dimension) |
//! | `perspective` | the perspective panel of a run in space: shaded faces far to near, the path, a floor grid |
//! | `space` | the path of a run in space: top, front and side projections and the perspective, one legend |
//! | `compare` | runs against a reference run: small multiples, deviation from its path |
//! | `arm` | arm snapshots and joint series |
//! | `field` | the potential-field figure |
//! | `heatmap` | heat maps of a two-key sweep grid (spurious-contact share, termination) |
//! | `bench_nav` | the benchmark's success rates and peak forces per controller |
//!
//! What it is not: it reads no files (see [`crate::load_run`]) and runs nothing.

mod arm;
mod axis;
mod bench_nav;
mod compare;
mod field;
mod heatmap;
mod layers;
mod legend;
mod panel;
mod perspective;
mod run;
mod scales;
mod space;
mod style;
mod world;

pub use arm::{fig_arm_snapshots, fig_joint_series};
pub use bench_nav::fig_bench_nav;
pub use compare::{fig_path_deviation, fig_small_multiples_xy};
pub use field::{fig_field, fig_model_field, FieldGridView};
pub use heatmap::{fig_sweep_heatmaps, gain_boundary, load_sweep_summary};
pub use run::{
    fig_coordinates, fig_force, fig_overlay_xy, fig_path, fig_phi, fig_speed, fig_xy_series,
    fig_xy_series_scaled,
};
pub use space::{fig_space_path, PERSPECTIVE_ELEVATION, SPACE_FIGURE_SIZE};

/// Size of every figure (pixels; the SVG has the same user units).
pub const FIGURE_SIZE: (u32, u32) = (800, 600);

/// Most points drawn per series (rows are decimated; mode-switch rows are always kept).
pub const MAX_POINTS: usize = 5000;
