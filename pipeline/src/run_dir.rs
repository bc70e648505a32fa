//! The run folder: its files by name and run.json, the contract between the
//! DEM (which writes them) and the stages after it (kiln-dem's `record`).

pub use kiln_dem::record::{file, PairRecord, PipelineRecord, RunDir, RunRecord, SpeciesRecord};
