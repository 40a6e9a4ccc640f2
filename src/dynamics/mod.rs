//! J2 dynamics: acceleration and its gradient, the DOP853 integrator, propagation with and
//! without the state-transition matrix, and trajectory sampling. Frame: body-centred inertial,
//! z along the spin axis; units km, km/s, s.
//!
//! - [`j2`](crate::dynamics::j2): point-mass plus J2 acceleration, its analytic gradient, the potential energy.
//! - [`dop853`](crate::dynamics::dop853): Hairer's Dormand–Prince 8(5,3) with step-size control and dense output,
//!   generic over a fixed-size state `[f64; N]`.
//! - [`propagate`](mod@crate::dynamics::propagate): [`propagate()`](crate::dynamics::propagate()),
//!   [`propagate_with_stm`](crate::dynamics::propagate_with_stm),
//!   [`propagate_with_velocity_partials`](crate::dynamics::propagate_with_velocity_partials).
//! - [`rkn1210`](crate::dynamics::rkn1210): RKN12(10), the integrator that verifies solutions.
//! - [`sundman`](crate::dynamics::sundman): [`propagate_sundman`](crate::dynamics::propagate_sundman),
//!   the same propagation in a regularised time.
//! - [`trajectory`](crate::dynamics::trajectory):
//!   [`sample_trajectory`](crate::dynamics::sample_trajectory) for plots.

pub mod dop853;
pub mod j2;
pub mod propagate;
pub mod rkn1210;
pub mod sundman;
pub mod trajectory;

pub use dop853::{
    DenseOutput, Dop853Options, Dop853Solution, Dop853Stats, IntegrationError, NoObserver,
    StepObserver, integrate,
};
pub use j2::J2Gravity;
pub use propagate::{
    Propagation, PropagationError, PropagationOptions, Scheme, State, propagate_physical,
    propagate_with_stm, propagate_with_velocity_partials,
};
pub use sundman::propagate_sundman;
pub use trajectory::{sample_trajectory, sample_trajectory_at};

/// Propagates `s0` under point-mass plus J2 gravity for `tof_s` seconds (negative: backward;
/// zero: returns `s0`) with the integrator `opts.scheme` names: DOP853 in physical time
/// ([`propagate_physical`]), in Sundman's regularised time ([`sundman::propagate_sundman`]),
/// or RKN12(10) ([`rkn1210::propagate_rkn_swept`]; arcs of non-positive length by DOP853).
#[inline]
pub fn propagate(
    body: &crate::body::Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<Propagation, PropagationError> {
    match opts.scheme {
        Scheme::Sundman => sundman::propagate_sundman(body, s0, tof_s, opts),
        Scheme::Rkn1210 if tof_s > 0.0 => {
            rkn1210::propagate_rkn_swept(body, s0, tof_s, opts).map(|(p, _)| p)
        }
        _ => propagate_physical(body, s0, tof_s, opts),
    }
}
