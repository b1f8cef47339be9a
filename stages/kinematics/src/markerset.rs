//! Marker sets as data: which labels track which segment, and which
//! anatomical landmarks each segment carries (`data/markersets/*.toml`).
//!
//! ```toml
//! [thigh]
//! tracking = ["{S}THLP", "{S}THLD", "{S}THAP", "{S}THAD"]
//! landmarks = { lateral_epicondyle = "{S}LEPI", medial_epicondyle = "{S}MEPI" }
//! ```
//! `{S}` stands for the side prefix (`R` or `L`). The pelvis is one segment;
//! thigh, shank and foot exist per side.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentMarkers {
    pub tracking: Vec<String>,
    #[serde(default)]
    pub landmarks: BTreeMap<String, String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSet {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub pelvis: SegmentMarkers,
    pub thigh: SegmentMarkers,
    pub shank: SegmentMarkers,
    pub foot: SegmentMarkers,
}

/// Landmarks every set must name, per segment.
pub const REQUIRED_LANDMARKS: [(&str, &[&str]); 4] = [
    ("pelvis", &["right_asis", "left_asis", "sacrum"]),
    ("thigh", &["lateral_epicondyle", "medial_epicondyle"]),
    ("shank", &["lateral_malleolus", "medial_malleolus"]),
    ("foot", &["heel", "toe", "first_metatarsal", "fifth_metatarsal"]),
];

#[derive(Debug, thiserror::Error)]
pub enum MarkerSetError {
    #[error("{path}: {message}")]
    File { path: String, message: String },
}

impl MarkerSet {
    pub fn load(path: &Path) -> Result<MarkerSet, MarkerSetError> {
        let err = |message: String| MarkerSetError::File {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let set: MarkerSet = toml::from_str(&text).map_err(|e| err(format!("invalid marker set: {e}")))?;
        for (segment, names) in REQUIRED_LANDMARKS {
            let s = set.segment(segment);
            for n in names {
                if !s.landmarks.contains_key(*n) {
                    return Err(err(format!("segment `{segment}` must name landmark `{n}`")));
                }
            }
            if s.tracking.len() < 3 {
                return Err(err(format!("segment `{segment}` needs at least 3 tracking markers")));
            }
        }
        Ok(set)
    }

    pub fn segment(&self, name: &str) -> &SegmentMarkers {
        match name {
            "pelvis" => &self.pelvis,
            "thigh" => &self.thigh,
            "shank" => &self.shank,
            _ => &self.foot,
        }
    }
}

/// A label with the side filled in.
pub fn label(template: &str, side: char) -> String {
    template.replace("{S}", &side.to_string())
}
