//! kiln-dem: granular dynamics (DEM) of a binary mixture in a rotating
//! cylinder, as in Section "Numerical Model" of Ristow & Dury's "Axial
//! Particle Diffusion in Rotating Cylinders".
//!
//! Spheres interact through Eq. (fn) (a linear spring-dashpot whose damping
//! gives every pair of species the stated restitution), Eq. (fric1) (a
//! velocity-proportional tangential force, Coulomb-capped) between
//! particles, Eq. (fric2) (a tangential spring integrated over the
//! contact's history, Coulomb-capped) at the walls, and a rolling
//! resistance; the mantle and both end caps rotate with the drum; gravity
//! points along -y. Translations and rotations advance by velocity Verlet.
//!
//! Stages (rapier-style, one module each): [`scene`] (TOML, validated),
//! [`species`] (pair tables), [`state`] (structure of arrays), [`neighbor`]
//! (cell list, spatial sort, Verlet list), [`contact`] (the laws of one
//! contact), [`walls`], [`forces`] (all contacts, in fixed blocks, so the
//! result does not depend on the thread count), [`integrate`], [`fill`]
//! (insertion), [`measure`] (profiles, angles, q, tracks, energy, VTK,
//! sections), [`checkpoint`], [`sim`] (the documented `step()`), [`run`](mod@run)
//! (a whole run with checkpoints and run.json).
#![warn(missing_docs)]
// 3-vectors read best with explicit component indices.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod checkpoint;
pub mod contact;
pub mod error;
pub mod fill;
pub mod forces;
pub mod integrate;
pub mod lock;
pub mod measure;
pub mod neighbor;
pub mod record;
pub mod rng;
pub mod run;
pub mod scene;
pub mod sim;
mod simd;
pub mod species;
pub mod state;
pub mod walls;

pub use error::{DemError, Result};
pub use lock::OutputLock;
pub use record::{RunDir, RunRecord};
pub use run::{run, Progress, RunOptions, RunSummary};
pub use scene::Scene;
pub use sim::{SimOptions, Simulation};
