//! The command-line arguments every stage that calibrates a subject shares
//! (`stance-kinematics`, `stance-id`, `stance-acl`): the static trial, the
//! marker set and the subject measurements, loaded in one place.

use std::path::PathBuf;

use stance_table::read_table;

use crate::markerset::MarkerSet;
use crate::model::{Measurements, Trajectories, parse_measurements};

#[derive(clap::Args, Debug, Clone)]
pub struct Calibration {
    /// The static trial's markers table.
    #[arg(long = "static")]
    pub static_markers: PathBuf,
    /// Marker set (TOML), e.g. data/markersets/lasem.toml.
    #[arg(long)]
    pub marker_set: PathBuf,
    /// A subject measurement the marker set needs, NAME=METRES (repeatable):
    /// e.g. `knee_width=0.105`, `right_ankle_width=0.055` (Plug-in Gait).
    #[arg(long = "measurement", value_name = "NAME=METRES")]
    pub measurements: Vec<String>,
}

/// What [`Calibration::load`] reads.
pub struct Loaded {
    pub set: MarkerSet,
    pub measurements: Measurements,
    pub static_trajectories: Trajectories,
    /// The static table's path, for messages.
    pub static_name: String,
}

impl Calibration {
    pub fn load(&self) -> anyhow::Result<Loaded> {
        let set = MarkerSet::load(&self.marker_set)?;
        let measurements = parse_measurements(&self.measurements).map_err(anyhow::Error::msg)?;
        let static_trajectories = Trajectories::from_table(&read_table(&self.static_markers)?)?;
        Ok(Loaded { set, measurements, static_trajectories, static_name: self.static_markers.display().to_string() })
    }

}
