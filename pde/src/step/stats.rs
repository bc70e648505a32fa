//! The counters of one integration.

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large, Newton failed, or a bound broken).
    pub rejected: usize,
    /// Newton iterations (one per stage for a linear problem; for RODASP,
    /// which iterates nothing, its stages, each one solve like an iteration).
    pub newton_iterations: usize,
    /// Tridiagonal factorisations.
    pub factorizations: usize,
    /// Steps redone with backward Euler because the second-order step left
    /// the bounds `0 <= C <= 1`.
    pub bound_fallbacks: usize,
    /// Smallest C over all accepted steps.
    pub c_min: f64,
    /// Largest C over all accepted steps.
    pub c_max: f64,
}
