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
//!
//! A landmark is one marker, or a list of markers standing for their
//! midpoint (`sacrum = ["RPSI", "LPSI"]`).
//!
//! **Chain-tracked segments (Plug-in Gait).** Where a segment carries fewer
//! than three markers of its own, its cluster may include the joint centre
//! it shares with its proximal segment, written `@hip_centre` (thigh),
//! `@knee_centre` (shank) or `@ankle_centre` (foot); in every frame that
//! point comes from the proximal segment's pose. Such sets usually lack the
//! medial epicondyle and malleolus: a `chord` then places the joint centre
//! by Plug-in Gait's chord function (Davis et al. 1991; Vicon Plug-in Gait
//! reference guide) — in the plane of the proximal joint centre, the `wand`
//! marker and the lateral landmark, at `width/2 + marker_diameter_m/2`
//! from the lateral landmark, with the proximal joint centre seen from it at
//! a right angle — and the medial landmark is the lateral one mirrored
//! through that centre. `width` names a subject measurement (e.g.
//! `knee_width`, metres) given at calibration. A foot without
//! `first_metatarsal`/`fifth_metatarsal` gets them at the toe marker ±
//! the static trial's ankle-centre-to-lateral-malleolus vector (its
//! medio-lateral axis follows the malleoli). `mediolateral = "shank"` on
//! the foot takes that axis from the shank in every frame instead (Plug-in
//! Gait's foot; see [`Mediolateral`]).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

/// One anatomical landmark: a marker, or the midpoint of several.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Landmark {
    Marker(String),
    Midpoint(Vec<String>),
}

impl Landmark {
    /// The marker labels with the side filled in.
    pub fn labels(&self, side: char) -> Vec<String> {
        match self {
            Landmark::Marker(m) => vec![label(m, side)],
            Landmark::Midpoint(ms) => ms.iter().map(|m| label(m, side)).collect(),
        }
    }
}

/// Plug-in Gait's chord function for a joint centre (see the module doc).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Chord {
    /// The wand (or other lateral) marker that, with the proximal joint
    /// centre and the lateral landmark, spans the plane of the centre.
    pub wand: String,
    /// The subject measurement giving the joint's width (metres).
    pub width: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentMarkers {
    pub tracking: Vec<String>,
    #[serde(default)]
    pub landmarks: BTreeMap<String, Landmark>,
    /// The distal joint centre by the chord function instead of the
    /// midpoint of the medial and lateral landmarks (thigh and shank).
    #[serde(default)]
    pub chord: Option<Chord>,
    /// Foot only: where its medio-lateral (Z) axis comes from in each frame.
    /// `markers` (default): the foot's own landmarks, rigid with the foot.
    /// `shank`: the shank's Z axis made perpendicular to the heel–toe line,
    /// as Plug-in Gait's foot does — for sets whose foot markers (ankle
    /// centre, heel, toe) are nearly collinear, which leaves rotation about
    /// the heel–toe line undetermined.
    #[serde(default)]
    pub mediolateral: Option<Mediolateral>,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Mediolateral {
    Markers,
    Shank,
}

fn default_marker_diameter() -> f64 {
    0.014
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSet {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Marker diameter (m), for the chord function's offsets.
    #[serde(default = "default_marker_diameter")]
    pub marker_diameter_m: f64,
    pub pelvis: SegmentMarkers,
    pub thigh: SegmentMarkers,
    pub shank: SegmentMarkers,
    pub foot: SegmentMarkers,
}

/// Landmarks every set must name, per segment: (segment, always, unless the
/// segment has a chord, or derived when absent).
pub const REQUIRED_LANDMARKS: [(&str, &[&str], &[&str]); 4] = [
    ("pelvis", &["right_asis", "left_asis", "sacrum"], &[]),
    ("thigh", &["lateral_epicondyle"], &["medial_epicondyle"]),
    ("shank", &["lateral_malleolus"], &["medial_malleolus"]),
    ("foot", &["heel", "toe"], &[]),
];

/// Every landmark each segment's frames use; any other name is ignored.
pub const KNOWN_LANDMARKS: [(&str, &[&str]); 4] = [
    ("pelvis", &["right_asis", "left_asis", "sacrum"]),
    ("thigh", &["lateral_epicondyle", "medial_epicondyle"]),
    ("shank", &["lateral_malleolus", "medial_malleolus"]),
    ("foot", &["heel", "toe", "first_metatarsal", "fifth_metatarsal"]),
];

/// The proximal joint centre each segment may include in its cluster.
pub const CHAIN_POINT: [(&str, &str); 3] = [("thigh", "@hip_centre"), ("shank", "@knee_centre"), ("foot", "@ankle_centre")];

#[derive(Debug, thiserror::Error)]
pub enum MarkerSetError {
    #[error("{path}: {message}")]
    File { path: String, message: String },
}

impl MarkerSet {
    pub fn load(path: &Path) -> Result<MarkerSet, MarkerSetError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| MarkerSetError::File { path: path.display().to_string(), message: e.to_string() })?;
        MarkerSet::parse(&text, &path.display().to_string())
    }

    /// A marker set from its TOML text; errors name `source`.
    pub fn parse(text: &str, source: &str) -> Result<MarkerSet, MarkerSetError> {
        let err = |message: String| MarkerSetError::File { path: source.to_string(), message };
        let set: MarkerSet = toml::from_str(text).map_err(|e| err(format!("invalid marker set: {e}")))?;
        for (segment, always, unless_chord) in REQUIRED_LANDMARKS {
            let s = set.segment(segment);
            let needed = always.iter().chain(if s.chord.is_none() { unless_chord.iter() } else { [].iter() });
            for n in needed {
                if !s.landmarks.contains_key(*n) {
                    return Err(err(format!("segment `{segment}` must name landmark `{n}`")));
                }
            }
            if s.tracking.len() < 3 {
                return Err(err(format!("segment `{segment}` needs at least 3 tracking markers")));
            }
            for m in s.tracking.iter().filter(|m| m.starts_with('@')) {
                if !CHAIN_POINT.contains(&(segment, m.as_str())) {
                    let allowed = CHAIN_POINT.iter().find(|(s, _)| *s == segment).map_or("none".to_string(), |(_, p)| format!("`{p}`"));
                    return Err(err(format!(
                        "segment `{segment}`: tracking point `{m}` is not its proximal joint centre (allowed: {allowed})"
                    )));
                }
            }
            if let Some(c) = &s.chord
                && segment != "thigh"
                && segment != "shank"
            {
                return Err(err(format!(
                    "segment `{segment}`: a chord (wand `{}`) places only the knee (thigh) or ankle (shank) centre",
                    c.wand
                )));
            }
        }
        for segment in ["pelvis", "thigh", "shank"] {
            if set.segment(segment).mediolateral.is_some() {
                return Err(err(format!("segment `{segment}`: `mediolateral` applies to the foot only")));
            }
        }
        if !(set.marker_diameter_m > 0.0 && set.marker_diameter_m < 0.05) {
            return Err(err(format!("marker_diameter_m = {} m: expected a marker diameter in metres (0–0.05)", set.marker_diameter_m)));
        }
        Ok(set)
    }

    /// What the set names but stance does not use, one line each: a
    /// landmark name no frame uses (a typo, say), a lone metatarsal head (the
    /// foot needs both, or places them itself), a medial landmark the chord
    /// function replaces.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (segment, known) in KNOWN_LANDMARKS {
            let s = self.segment(segment);
            for name in s.landmarks.keys().filter(|n| !known.contains(&n.as_str())) {
                out.push(format!("segment `{segment}`: landmark `{name}` is not one stance uses ({}): ignored", known.join(", ")));
            }
        }
        let foot = &self.foot.landmarks;
        for (lone, other) in [("first_metatarsal", "fifth_metatarsal"), ("fifth_metatarsal", "first_metatarsal")] {
            if foot.contains_key(lone) && !foot.contains_key(other) {
                out.push(format!("segment `foot`: a lone `{lone}` is ignored: the metatarsal heads need both `first_metatarsal` and `fifth_metatarsal` (without them they are placed at the toe ± the ankle centre's offset to the lateral malleolus)"));
            }
        }
        for (segment, medial) in [("thigh", "medial_epicondyle"), ("shank", "medial_malleolus")] {
            let s = self.segment(segment);
            if s.chord.is_some() && s.landmarks.contains_key(medial) {
                out.push(format!("segment `{segment}`: `{medial}` is replaced by the chord function's mirror of the lateral landmark"));
            }
        }
        out
    }

    pub fn segment(&self, name: &str) -> &SegmentMarkers {
        match name {
            "pelvis" => &self.pelvis,
            "thigh" => &self.thigh,
            "shank" => &self.shank,
            _ => &self.foot,
        }
    }

    /// Every marker label of one leg (thigh, shank and foot; tracking and
    /// landmarks), the side filled in.
    pub fn leg_labels(&self, side: char) -> Vec<String> {
        let mut out = Vec::new();
        for seg in [&self.thigh, &self.shank, &self.foot] {
            out.extend(seg.tracking.iter().filter(|m| !m.starts_with('@')).map(|m| label(m, side)));
            out.extend(seg.landmarks.values().flat_map(|l| l.labels(side)));
        }
        out
    }

    /// The subject measurements the set needs (chord widths).
    pub fn measurements(&self) -> Vec<String> {
        [&self.thigh, &self.shank].iter().filter_map(|s| s.chord.as_ref().map(|c| c.width.clone())).collect()
    }
}

/// A label with the side filled in.
pub fn label(template: &str, side: char) -> String {
    template.replace("{S}", &side.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("stance-markerset-{}-{name}.toml", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn shipped_sets_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let set = MarkerSet::load(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(!set.name.is_empty());
            n += 1;
        }
        assert!(n >= 2);
    }

    #[test]
    fn chain_points_and_chords_are_checked() {
        let base =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/plugin_gait_lower.toml")).unwrap();
        let bad_chain = write("chain", &base.replace(r#"tracking = ["@knee_centre""#, r#"tracking = ["@hip_centre""#));
        let e = MarkerSet::load(&bad_chain).unwrap_err().to_string();
        assert!(e.contains("shank") && e.contains("@knee_centre"), "{e}");
        let no_chord = write("nochord", &base.replace("chord = { wand = \"{S}THI\", width = \"knee_width\" }\n", ""));
        let e = MarkerSet::load(&no_chord).unwrap_err().to_string();
        assert!(e.contains("thigh") && e.contains("medial_epicondyle"), "{e}");
        let mm = write("mm", &base.replace("marker_diameter_m = 0.014", "marker_diameter_m = 14"));
        assert!(MarkerSet::load(&mm).unwrap_err().to_string().contains("metres"));
        let ok = write("ok", &base);
        let set = MarkerSet::load(&ok).unwrap();
        assert_eq!(set.measurements(), ["knee_width", "ankle_width"]);
        assert_eq!(set.pelvis.landmarks["sacrum"].labels('R'), ["RPSI", "LPSI"]);
        for p in [bad_chain, no_chord, mm, ok] {
            std::fs::remove_file(p).unwrap();
        }
    }

    #[test]
    fn unused_landmarks_are_warned_about() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets");
        for name in ["lasem.toml", "plugin_gait_lower.toml"] {
            assert_eq!(MarkerSet::load(&dir.join(name)).unwrap().warnings(), Vec::<String>::new(), "{name}");
        }
        let base = std::fs::read_to_string(dir.join("lasem.toml")).unwrap();
        let text = base
            .replace(r#"first_metatarsal = "{S}P1MT", "#, "")
            .replace(r#"medial_epicondyle = "{S}MEPI""#, r#"medial_epicondyle = "{S}MEPI", knee_medial = "{S}KNM""#);
        let w = MarkerSet::parse(&text, "edited.toml").unwrap().warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].contains("`thigh`") && w[0].contains("`knee_medial`") && w[0].contains("ignored"), "{w:?}");
        assert!(w[1].contains("lone `fifth_metatarsal`"), "{w:?}");
        let pig = std::fs::read_to_string(dir.join("plugin_gait_lower.toml")).unwrap().replace(
            r#"landmarks = { lateral_epicondyle = "{S}KNE" }"#,
            r#"landmarks = { lateral_epicondyle = "{S}KNE", medial_epicondyle = "{S}KNM" }"#,
        );
        let w = MarkerSet::parse(&pig, "pig.toml").unwrap().warnings();
        assert!(w.len() == 1 && w[0].contains("replaced by the chord"), "{w:?}");
    }
}
