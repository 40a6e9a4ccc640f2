//! J2 dynamics: acceleration and its gradient, the DOP853 integrator, propagation with and
//! without the state-transition matrix, and trajectory sampling. Frame: body-centred inertial,
//! z along the spin axis; units km, km/s, s.
