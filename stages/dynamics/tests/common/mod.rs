//! Helpers shared by the real-data `stance-id` tests.

use std::path::{Path, PathBuf};

use stance_filter::{Band, FilterSpec, ShortRuns, filter_table};
use stance_table::{Provenance, read_table, schema, write_named, write_table};

/// Import a recording and filter it as the default pipeline does (markers
/// 10 Hz, forces 20 Hz, 4th-order zero-lag): the markers and forces tables.
pub fn prepare(dir: &Path, subject: &str, name: &str, c3d: &Path) -> (PathBuf, PathBuf) {
    let opts = stance_import::ImportOptions { subject: subject.into(), trial: name.into(), wrench: Default::default() };
    let imp = stance_import::import(c3d, &opts).unwrap();
    let prov = Provenance::new("test", "0", serde_json::json!({}));
    let (m, f) = (dir.join(format!("{name}_markers_raw.parquet")), dir.join(format!("{name}_forces_raw.parquet")));
    write_table(&m, &schema::MARKERS, &imp.markers, &prov).unwrap();
    write_table(&f, &schema::FORCES, &imp.forces, &prov).unwrap();
    let spec = |hz: f64, columns: Option<Vec<String>>| FilterSpec {
        band: Band::Lowpass(hz),
        order: 2,
        correct_passes: false,
        columns,
        sample_rate_hz: None,
        max_gap: 10,
        auto_cutoff: false,
        residual_report: false,
        short_runs: ShortRuns::Drop,
    };
    let out = |raw: &Path, s: &FilterSpec, name: &str| {
        let t = read_table(raw).unwrap();
        let (batch, _, _) = filter_table(&t, s).unwrap();
        let p = raw.with_file_name(name);
        write_named(&p, t.table_name.as_deref().unwrap(), &batch, &prov).unwrap();
        p
    };
    let xyz = Some(vec!["x_m".into(), "y_m".into(), "z_m".into()]);
    (out(&m, &spec(10.0, xyz), &format!("{name}_markers.parquet")), out(&f, &spec(20.0, None), &format!("{name}_forces.parquet")))
}

/// Pearson correlation of two equally long series.
#[allow(dead_code)]
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    cov / (a.iter().map(|x| (x - ma).powi(2)).sum::<f64>() * b.iter().map(|y| (y - mb).powi(2)).sum::<f64>()).sqrt()
}
