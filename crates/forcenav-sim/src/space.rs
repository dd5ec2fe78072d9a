//! The dimension of a run: what the run loop reads of a [`Model`] in the plane (D = 2) and in
//! space (D = 3), behind one trait, [`TaskSpace`], so that the loop is written once over the
//! dimension.
//!
//! In the plane a model's world, field, sensor and point controller are its own fields
//! ([`Model::world`], [`Model::field`], …); in space they are its [`SpaceModel`]
//! ([`Model::space`]). The helpers [`cast`], [`cast_info`] and [`cast_episode`] carry a
//! planar controller's output into loop code written for D when D = 2 (the arm and the
//! baselines are planar): they copy components, so that in the plane the values are the same
//! bits.
//!
//! What it is not: the scenario compiler ([`crate::scenario`]) or the run loop itself
//! ([`crate::run`](mod@crate::run)).

use std::fmt::Debug;

use forcenav_control::controller::MobileController;
use forcenav_control::field::{Field, NavigationField, Quadratic};
use forcenav_control::learning::FieldLearning;
use forcenav_control::math::{Dim, Vec3, VecN};
use forcenav_control::supervisor::{Episode, StepInfo};

use crate::scenario::Model;
use crate::world::contact::{World, World3};
use crate::world::sensor::SensorParams;
use crate::world::shapes::{PointQuery, Shape, Shape3};

/// The spatial part of a 3-D scenario's model: its start and goal, world, field, sensor and
/// compiled point controller. `None` in a planar model.
#[derive(Clone, Debug)]
pub struct SpaceModel {
    /// Start position (m).
    pub start: Vec3,
    /// Goal x_D (m).
    pub goal: Vec3,
    /// The true world: [`Shape3`] obstacles.
    pub world: World3,
    /// The navigation field (quadratic: the known map of a 3-D scenario is empty).
    pub field: Quadratic<3>,
    /// The 3-axis force sensor's corruption.
    pub sensor: SensorParams<3>,
    /// The hybrid controller of the 3-D point mass, as compiled (every run clones it).
    pub controller: MobileController<Quadratic<3>, 3>,
}

/// What the run loop reads of a model in dimension D: implemented for [`Dim`]`<2>` (the
/// plane) and [`Dim`]`<3>` (space).
pub trait TaskSpace<const D: usize> {
    /// The world's obstacle shape.
    type Shape: PointQuery<D> + Clone + Debug + Send + Sync;
    /// The point robot's navigation field.
    type Field: NavigationField<D> + Clone + Debug + Send + Sync;
    /// The true world.
    fn world(m: &Model) -> &World<Self::Shape, D>;
    /// Start position.
    fn start(m: &Model) -> VecN<D>;
    /// Goal position.
    fn goal(m: &Model) -> VecN<D>;
    /// The force sensor's corruption.
    fn sensor(m: &Model) -> SensorParams<D>;
    /// The navigation field.
    fn field(m: &Model) -> &Self::Field;
    /// The compiled hybrid point controller, if the model has one in this dimension.
    fn point(m: &Model) -> Option<&MobileController<Self::Field, D>>;
    /// The field-learning experiment's observation of one sample (`field.learn_touched`):
    /// planar only (the compiler refuses it in space), a no-op there.
    fn learn(
        learning: &mut FieldLearning,
        info: &StepInfo<D>,
        x: VecN<D>,
        f_on: f64,
        field: Option<&mut Self::Field>,
    );
}

/// The navigation field of dimension D.
pub type FieldOf<const D: usize> = <Dim<D> as TaskSpace<D>>::Field;
/// The obstacle shape of dimension D.
pub type ShapeOf<const D: usize> = <Dim<D> as TaskSpace<D>>::Shape;

impl TaskSpace<2> for Dim<2> {
    type Shape = Shape;
    type Field = Field;
    fn world(m: &Model) -> &World {
        &m.world
    }
    fn start(m: &Model) -> VecN<2> {
        m.start
    }
    fn goal(m: &Model) -> VecN<2> {
        m.goal
    }
    fn sensor(m: &Model) -> SensorParams<2> {
        m.sensor
    }
    fn field(m: &Model) -> &Field {
        &m.field
    }
    fn point(m: &Model) -> Option<&MobileController<Field>> {
        match &m.controller {
            crate::scenario::CompiledController::Point(c) => Some(c),
            _ => None,
        }
    }
    fn learn(
        learning: &mut FieldLearning,
        info: &StepInfo,
        x: VecN<2>,
        f_on: f64,
        field: Option<&mut Field>,
    ) {
        learning.observe(info, x, f_on, field);
    }
}

impl TaskSpace<3> for Dim<3> {
    type Shape = Shape3;
    type Field = Quadratic<3>;
    fn world(m: &Model) -> &World3 {
        &space(m).world
    }
    fn start(m: &Model) -> VecN<3> {
        space(m).start
    }
    fn goal(m: &Model) -> VecN<3> {
        space(m).goal
    }
    fn sensor(m: &Model) -> SensorParams<3> {
        space(m).sensor
    }
    fn field(m: &Model) -> &Quadratic<3> {
        &space(m).field
    }
    fn point(m: &Model) -> Option<&MobileController<Quadratic<3>, 3>> {
        Some(&space(m).controller)
    }
    fn learn(
        _: &mut FieldLearning,
        _: &StepInfo<3>,
        _: VecN<3>,
        _: f64,
        _: Option<&mut Quadratic<3>>,
    ) {
    }
}

fn space(m: &Model) -> &SpaceModel {
    m.space
        .as_deref()
        .expect("a run in space reads a model compiled from a 3-D scenario")
}

/// A vector of dimension A as one of dimension B, component by component (B ≤ A; used with
/// A = B = 2, where it is the identity bit for bit).
#[inline(always)]
pub fn cast<const A: usize, const B: usize>(v: &VecN<A>) -> VecN<B> {
    VecN::<B>::from_fn(|i, _| v[i])
}

/// A planar [`StepInfo`] as one of dimension D (D = 2: the same values).
#[inline(always)]
pub fn cast_info<const D: usize>(i: &StepInfo) -> StepInfo<D> {
    StepInfo {
        mode: i.mode,
        transition: i.transition,
        phi: i.phi,
        grad: cast(&i.grad),
        force: i.force,
        eta: cast(&i.eta),
        tau: cast(&i.tau),
        integral: i.integral,
        guards: i.guards,
        u_s: cast(&i.u_s),
        curvature_accel: i.curvature_accel,
        armed: i.armed,
    }
}

/// A planar [`Episode`] as one of dimension D (D = 2: the same values).
#[inline(always)]
pub fn cast_episode<const D: usize>(e: &Episode) -> Episode<D> {
    Episode {
        t_hit: e.t_hit,
        x_hit: cast(&e.x_hit),
        speed_hit: e.speed_hit,
        phi_hit: e.phi_hit,
        slide_sign: e.slide_sign,
        slide_normal: e.slide_normal,
        tie_break: e.tie_break,
        v_d: e.v_d,
        speed_ref: e.speed_ref,
        lost_time: e.lost_time,
    }
}
