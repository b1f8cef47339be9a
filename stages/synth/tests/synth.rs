//! Synthetic recordings (`stance-sim synth`): dynamically consistent,
//! faithfully written, deterministic.

use stance_body::algorithms::{Data, forward_kinematics};
use stance_body::spatial::V3;
use stance_sim::scenario::Kind;
use stance_synth::{SynthOptions, draw_subjects, simulate_trial, write_cohort};

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("stance-synth-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Total linear momentum, angular momentum about the centre of mass, and
/// the centre of mass.
fn momentum(model: &stance_body::model::Model, y: &[f64]) -> (V3, V3, V3) {
    let mut data = Data::new(model);
    let (nq, nv) = (model.nq, model.nv);
    forward_kinematics(model, &mut data, &y[..nq], &y[nq..nq + nv], &vec![0.0; nv]);
    let mass = model.total_mass();
    let com =
        model.inertias.iter().enumerate().fold(V3::zeros(), |a, (i, inr)| a + data.o_m_i[i].transform_point(&inr.com) * inr.mass) / mass;
    let (mut p, mut l) = (V3::zeros(), V3::zeros());
    for (i, inertia) in model.inertias.iter().enumerate() {
        let (o, v) = (&data.o_m_i[i], &data.v[i]);
        let vc = o.rot * (v.lin + v.ang.cross(&inertia.com));
        let xc = o.transform_point(&inertia.com) - com;
        p += vc * inertia.mass;
        l += xc.cross(&(vc * inertia.mass)) + o.rot * (inertia.rot_inertia * v.ang);
    }
    (p, l, com)
}

#[test]
fn the_ground_reaction_is_the_rate_of_change_of_momentum_plus_gravity() {
    // The recorded force is the impulse the steps integrated, so what is
    // left is the step's own O(h) discretisation (momentum is a function of
    // q and v, and q moves after v): in a drop landing 60–70 N, 1.4–2.4 % of
    // the peak force, in the first 10 ms of impact at 0.5 ms steps, decaying
    // to < 0.1 % within 60 ms (recording the sampled force instead left
    // 9.5 %); at a sidestep's heel strike, with the body at 5 m/s, ≈ 6 %,
    // halved by halving the step.
    let (f, m) = momentum_balance(Kind::DropLanding, None);
    assert!(f < 0.03 && m < 0.05, "drop landing: {f} {m}");
    let (f, m) = momentum_balance(Kind::Sidestep, None);
    assert!(f < 0.07 && m < 0.05, "sidestep: {f} {m}");
    let (f_half, m_half) = momentum_balance(Kind::Sidestep, Some(2.5e-4));
    assert!(f_half < 0.6 * f && m_half < 0.6 * m.max(1e-3), "sidestep at 0.25 ms steps: {f_half} {m_half} (0.5 ms: {f} {m}): not O(h)");
}

/// The worst momentum-balance residuals of a synthetic trial, relative to
/// the peak ground force and moment (at the scenario's step, or `step_s`).
fn momentum_balance(kind: Kind, step_s: Option<f64>) -> (f64, f64) {
    let opts = SynthOptions::new(kind, 1, 1, 7);
    let subject = &draw_subjects(kind, 1, 7)[0];
    let mut sim = simulate_trial(&opts, subject, 0).unwrap();
    if let Some(h) = step_s {
        sim.params.step_s = Some(h);
        let mut prepared = stance_sim::scenario::prepare(&sim.params).unwrap();
        sim.rec = stance_synth::record(&mut prepared, sim.rec.contact_s, opts.analog_per_frame()).unwrap();
    }
    let model = stance_sim::scenario::prepare(&sim.params).unwrap().sim.system.model;
    let mass = model.total_mass();
    let g = V3::new(0.0, 0.0, -9.81);
    let rec = &sim.rec;
    let (mut worst_f, mut worst_m, mut peak_f, mut peak_m) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let h = 1e-3;
    let contact = (rec.contact_s * 1e3).round() as usize;
    for k in contact + 1..rec.states.len() {
        // Sample k holds the mean ground reaction over (t_{k−1}, t_k].
        let (p0, l0, c0) = momentum(&model, &rec.states[k - 1]);
        let (p1, l1, c1) = momentum(&model, &rec.states[k]);
        let (dp, dl) = ((p1 - p0) / h, (l1 - l0) / h);
        let (f, m) = (rec.grf[k], rec.ground_moment[k]);
        // The ground's moment about the centre of mass (its mean position
        // over the millisecond); gravity has none.
        let x = (c0 + c1) / 2.0;
        let rf = dp - (f + g * mass);
        let rm = dl - (m - x.cross(&f));
        worst_f = worst_f.max(rf.norm());
        worst_m = worst_m.max(rm.norm());
        peak_f = peak_f.max(f.norm());
        peak_m = peak_m.max((m - x.cross(&f)).norm());
    }
    eprintln!(
        "{kind:?} momentum balance over {} ms ({:?} s steps): |dp/dt − (F + Mg)| ≤ {worst_f:.1} N (peak F {peak_f:.0} N), |dL_G/dt − M_G| ≤ {worst_m:.2} N m (peak {peak_m:.0} N m)",
        rec.states.len(),
        sim.params.step_s
    );
    (worst_f / peak_f, worst_m / peak_m)
}

#[test]
fn the_plate_in_the_c3d_returns_the_simulated_ground_reaction() {
    // Type 2 (calibrated channels) and type 4 (volts and a calibration
    // matrix) return the same ground reaction.
    for plate_type in [2, 4] {
        plate_round_trip(plate_type);
    }
}

fn plate_round_trip(plate_type: u8) {
    let dir = temp(&format!("plate{plate_type}"));
    let mut opts = SynthOptions::new(Kind::DropLanding, 1, 1, 11);
    opts.plate_noise_n = 0.0;
    opts.truth = false;
    opts.plate_type = plate_type;
    write_cohort(&dir, &opts).unwrap();
    let c = stance_c3d::read_file(&dir.join("trials/S01_T01.c3d")).unwrap();
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let plates = c.force_platforms().unwrap();
    assert_eq!(plates[0].kind, plate_type as i64);
    assert!(plates[0].warnings.is_empty(), "{:?}", plates[0].warnings);
    assert_eq!(plates[0].cal_matrix.is_some(), plate_type == 4);
    assert_eq!(c.analogs.units[2], if plate_type == 4 { "V" } else { "N" });
    let w = c.wrenches(&plates[0], &Default::default()).unwrap();
    let subject = &draw_subjects(Kind::DropLanding, 1, 11)[0];
    let sim = simulate_trial(&opts, subject, 0).unwrap();
    assert_eq!(w.len(), sim.rec.grf.len());
    let (mut worst_f, mut worst_cop, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for (k, wk) in w.iter().enumerate() {
        let f = sim.rec.grf[k];
        let m = sim.rec.ground_moment[k] + sim.offset.cross(&f);
        for a in 0..3 {
            worst_f = worst_f.max((wk.force_n[a] - f[a]).abs());
        }
        peak = peak.max(f.z);
        if f.z > 100.0 {
            // The lab COP from the simulated wrench: x = −M_y/F_z, y = M_x/F_z.
            let cop = wk.cop_m.unwrap();
            worst_cop = worst_cop.max((cop[0] + m.y / f.z).abs()).max((cop[1] - m.x / f.z).abs());
        }
    }
    eprintln!(
        "type-{plate_type} plate vs simulation: force ≤ {worst_f:.2e} N off (peak {peak:.0} N), COP ≤ {:.2e} mm off",
        worst_cop * 1e3
    );
    assert!(worst_f < 0.05, "{worst_f}");
    assert!(worst_cop < 1e-4, "{worst_cop}");
    // The Foot Strike event is at the simulated contact.
    assert!(c.events.iter().any(|e| e.label == "Foot Strike" && (e.time_s - sim.rec.contact_s).abs() < 1e-6));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn same_seed_same_files() {
    let (a, b) = (temp("det-a"), temp("det-b"));
    let mut opts = SynthOptions::new(Kind::DropLanding, 1, 1, 3);
    opts.truth = false;
    write_cohort(&a, &opts).unwrap();
    write_cohort(&b, &opts).unwrap();
    for f in ["cohort.csv", "trials/S01_static.c3d", "trials/S01_MVC.c3d", "trials/S01_T01.c3d"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
    let manifest = std::fs::read_to_string(a.join("cohort.csv")).unwrap();
    assert!(
        manifest.starts_with("# SYNTHETIC") && manifest.contains("S01,MVC,trials/S01_MVC.c3d") && manifest.contains(",dynamic,static,MVC"),
        "{manifest}"
    );
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

#[test]
fn cohorts_follow_the_seeds_descriptions() {
    let men = draw_subjects(Kind::DropLanding, 60, 1);
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let (h, m) = (mean(men.iter().map(|s| s.height_m).collect()), mean(men.iter().map(|s| s.mass_kg).collect()));
    let aica = mean(men.iter().map(|s| s.strategy.aica_deg).collect());
    eprintln!("60 drawn men: {h:.3} m, {m:.1} kg, AICA {aica:.1}°");
    assert!(men.iter().all(|s| s.sex == "M"));
    assert!((h - 1.84).abs() < 0.05 && (m - 81.93).abs() < 5.0 && (aica - 33.5).abs() < 2.5);
    let mixed = draw_subjects(Kind::Sidestep, 20, 1);
    assert_eq!(mixed.iter().filter(|s| s.sex == "F").count(), 10);
}

#[test]
fn the_soft_tissue_artefact_moves_only_thigh_and_shank_markers_with_knee_flexion() {
    use stance_synth::{SoftTissue, marker_layout, trajectories, trajectories_with_artefact};
    let opts = SynthOptions::new(Kind::DropLanding, 1, 1, 9);
    let subject = &draw_subjects(Kind::DropLanding, 1, 9)[0];
    let sim = simulate_trial(&opts, subject, 0).unwrap();
    let prepared = stance_sim::scenario::prepare(&sim.params).unwrap();
    let model = prepared.sim.system.model.clone();
    let markers = marker_layout(&model, &prepared.sim.system.contacts, subject.height_m, &prepared.sim.initial_state[..model.nq]);
    let sta = SoftTissue::new(&model, &markers, 0.02, &mut stance_sim::random::SplitMix64::new(1));
    let (clean, moved) = (
        trajectories(&model, &markers, &sim.rec.states, 5, sim.offset, 200.0),
        trajectories_with_artefact(&model, &markers, &sim.rec.states, 5, sim.offset, 200.0, &sta),
    );
    let j = stance_sim::leg::joints(&model);
    let knee_q = model.joints[j.knee].idx_q;
    for (k, m) in markers.iter().enumerate() {
        let (mut worst, mut bound) = (0.0f64, 0.0f64);
        for f in 0..clean.frames {
            let d = (moved.markers[m.label][f].unwrap() - clean.markers[m.label][f].unwrap()).norm();
            let flexion = (-sim.rec.states[5 * f][knee_q]).max(0.0) / std::f64::consts::FRAC_PI_2;
            worst = worst.max(d);
            bound = bound.max(0.02 * flexion * sta.directions[k].norm());
            assert!((d - 0.02 * flexion * sta.directions[k].norm()).abs() < 1e-9, "{}: {d}", m.label);
        }
        let on_leg = m.body == j.hip[2] || m.body == j.knee;
        assert_eq!(worst > 1e-3, on_leg, "{} moved {worst} m", m.label);
        assert!(worst <= 0.02 * 1.8 + 1e-9 && (worst - bound).abs() < 1e-9);
    }
}

#[test]
fn another_marker_rate_keeps_the_analog_rate_and_the_events() {
    let dir = temp("rate500");
    let mut opts = SynthOptions::new(Kind::DropLanding, 1, 1, 11);
    opts.truth = false;
    opts.marker_rate_hz = 500.0;
    write_cohort(&dir, &opts).unwrap();
    let c = stance_c3d::read_file(&dir.join("trials/S01_T01.c3d")).unwrap();
    assert_eq!((c.points.rate_hz, c.analogs.rate_hz, c.analogs.samples_per_frame), (500.0, 1000.0, 2));
    let subject = &draw_subjects(Kind::DropLanding, 1, 11)[0];
    let sim = simulate_trial(&opts, subject, 0).unwrap();
    // One marker frame every 2 ms of the 1 kHz recording; the plate and the
    // Foot Strike as at 200 Hz.
    assert_eq!(c.points.frames * 2, sim.rec.grf.len());
    assert!(c.events.iter().any(|e| e.label == "Foot Strike" && (e.time_s - sim.rec.contact_s).abs() < 1e-6));
    let plates = c.force_platforms().unwrap();
    let w = c.wrenches(&plates[0], &Default::default()).unwrap();
    let peak = w.iter().map(|x| x.force_n[2]).fold(0.0, f64::max);
    let sim_peak = sim.rec.grf.iter().map(|f| f.z).fold(0.0, f64::max);
    assert!((peak - sim_peak).abs() < 0.05 * sim_peak, "{peak} vs {sim_peak}");
    std::fs::remove_dir_all(&dir).unwrap();
}
