//! kiln-dem: granular dynamics (DEM) of a binary mixture in a rotating cylinder.
//!
//! **Not implemented yet** (tracked in issue 3, speed in issue 4). This crate
//! only reserves its place in the workspace; it exports no simulation and
//! nothing in kiln claims it works. The planned layout is in
//! `shared/design/ARCHITECTURE.md`: scene, species, state (structure of
//! arrays), neighbor, contact (Eq. fn, Eq. fric1, rolling), walls (Eq. fric2),
//! integrate, fill, measure, checkpoint.
#![warn(missing_docs)]

/// Errors of kiln-dem.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// The DEM is not implemented yet (issue 3).
    #[error("kiln-dem is not implemented yet (issue 3)")]
    NotImplemented,
}
