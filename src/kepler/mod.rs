//! Keplerian (two-body) tools: Izzo's multi-revolution Lambert solver, classical elements,
//! spherical coordinates and universal-variable propagation.
