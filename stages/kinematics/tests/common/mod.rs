//! Helpers shared by the real-data kinematics tests.

use stance_kinematics::Vector3;
use stance_kinematics::model::Trajectories;

/// A recording's markers straight from the C3D (metres), invalid samples
/// (negative residual) as gaps.
pub fn trajectories(c: &stance_c3d::C3d) -> Trajectories {
    let to_m = stance_c3d::length_to_m(&c.points.units).unwrap();
    let mut t = Trajectories { frames: c.points.frames, rate_hz: c.points.rate_hz, ..Default::default() };
    for (k, l) in c.points.labels.iter().enumerate() {
        let track = (0..c.points.frames)
            .map(|f| {
                let i = c.points.index(f, k);
                let p = c.points.xyz[i];
                (c.points.residual[i] >= 0.0).then(|| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) * to_m)
            })
            .collect();
        t.markers.insert(l.clone(), track);
    }
    t
}

/// Pearson correlation of two equally long series.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}
