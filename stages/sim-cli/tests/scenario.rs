//! `stance-sim run`: scenario parameters, outputs at 1 ms, determinism and
//! bad parameters named.

use std::process::Command;

fn sim(args: &[&str], dir: &std::path::Path) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_stance-sim")).args(args).current_dir(dir).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn drop_landing_runs_at_1_ms_and_is_deterministic() {
    let dir = std::env::temp_dir().join(format!("stance-sim-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("p.toml"),
        "scenario = \"drop-landing\"\nsubject = { sex = \"F\", mass_kg = 60.0, height_m = 1.68 }\ndrop_height_m = 0.3\nduration_s = 0.06\nposture = { knee_flexion_deg = 20.0 }\nstimulation = { vasti = [0.5, 0.6, 0.6, 0.5, 0.4] }\n",
    )
    .unwrap();
    let (ok, err) =
        sim(&["run", "--scenario", "drop-landing", "--params", "p.toml", "--out", "a.parquet", "--out-muscles", "m.parquet"], &dir);
    assert!(ok, "{err}");
    let (ok, _) = sim(&["run", "--scenario", "drop-landing", "--params", "p.toml", "--out", "b.parquet"], &dir);
    assert!(ok);
    assert_eq!(std::fs::read(dir.join("a.parquet")).unwrap(), std::fs::read(dir.join("b.parquet")).unwrap(), "same parameters, same bytes");
    let t = stance_table::read_table(&dir.join("a.parquet")).unwrap();
    assert_eq!(t.num_rows(), 61);
    let (time, fz, knee) = (t.f64("time_s").unwrap(), t.f64("grf_z_n").unwrap(), t.f64("knee_flexion_deg").unwrap());
    assert!((time.value(60) - 0.06).abs() < 1e-12);
    assert!((knee.value(0) - 20.0).abs() < 1e-9, "the posture at contact");
    let peak = (0..61).map(|k| fz.value(k)).fold(0.0f64, f64::max);
    assert!(peak > 60.0 * 9.81, "the landing loads the leg beyond body weight: {peak} N");
    assert!(t.provenance.as_ref().unwrap().synthetic);
    let m = stance_table::read_table(&dir.join("m.parquet")).unwrap();
    assert_eq!(m.num_rows(), 61 * 31);
    // The drawer's muscle contributions: the quadriceps' and hamstrings'
    // summed tendon forces (the muscles table) times the tendon angles'
    // sines, and the total the sum of the three.
    let angles = stance_acl::loads::TendonAngles::gait2392();
    let (muscle, force, mt) = (m.str("muscle").unwrap(), m.f64("force_n").unwrap(), m.f64("time_s").unwrap());
    let (inter, quad, ham, total) = (
        t.f64("anterior_drawer_n").unwrap(),
        t.f64("anterior_drawer_quadriceps_n").unwrap(),
        t.f64("anterior_drawer_hamstrings_n").unwrap(),
        t.f64("anterior_drawer_total_n").unwrap(),
    );
    for k in [10usize, 30, 60] {
        let sum = |names: &[&str]| {
            (0..m.num_rows())
                .filter(|&r| (mt.value(r) - time.value(k)).abs() < 1e-9 && names.contains(&muscle.value(r)))
                .map(|r| force.value(r))
                .sum::<f64>()
        };
        let (fq, fh) = (sum(&stance_sim::scenario::QUADRICEPS), sum(&stance_sim::scenario::HAMSTRINGS));
        assert!(fq > 100.0 && fh > 10.0, "{fq} {fh}");
        assert!(
            (quad.value(k) - angles.muscle_shear_n(knee.value(k), fq, 0.0)).abs() < 1e-6 && quad.value(k) > 0.0,
            "quadriceps at {k} ms: {}",
            quad.value(k)
        );
        assert!(
            (ham.value(k) - angles.muscle_shear_n(knee.value(k), 0.0, fh)).abs() < 1e-6 && ham.value(k) < 0.0,
            "hamstrings at {k} ms: {}",
            ham.value(k)
        );
        assert!((total.value(k) - (inter.value(k) + quad.value(k) + ham.value(k))).abs() < 1e-9);
    }
    // Bad parameters, named.
    std::fs::write(dir.join("bad.toml"), "scenario = \"drop-landing\"\nstimulation = { quads = [0.1, 0.1, 0.1, 0.1, 0.1] }\nsubject = { sex = \"M\", mass_kg = 80.0, height_m = 1.8 }\n").unwrap();
    let (ok, err) = sim(&["run", "--scenario", "drop-landing", "--params", "bad.toml", "--out", "c.parquet"], &dir);
    assert!(!ok && err.contains("quads") && err.contains("vasti"), "{err}");
    // Initial velocities from the parameters: the same leg with its knee
    // flexing at 300 °/s at contact, against it at rest (the pelvis moving
    // forward and up, off the ground, so only the leg's own dynamics act).
    let knee_after_1_ms = |rate: f64| {
        let name = format!("v{rate}");
        std::fs::write(
            dir.join(format!("{name}.toml")),
            format!("scenario = \"drop-landing\"\nsubject = {{ sex = \"F\", mass_kg = 60.0, height_m = 1.68 }}\nduration_s = 0.002\nposture = {{ knee_flexion_deg = 20.0 }}\nvelocity = {{ pelvis_m_s = [1.0, 0.0, 0.5], knee_flexion_deg_s = {rate:.1} }}\n"),
        )
        .unwrap();
        let (ok, err) =
            sim(&["run", "--scenario", "drop-landing", "--params", &format!("{name}.toml"), "--out", &format!("{name}.parquet")], &dir);
        assert!(ok, "{err}");
        let v = stance_table::read_table(&dir.join(format!("{name}.parquet"))).unwrap();
        let k = v.f64("knee_flexion_deg").unwrap();
        k.value(1) - k.value(0)
    };
    // 300 °/s for 1 ms: 0.3° more flexion (the muscles' pull differs little).
    let (moving, still) = (knee_after_1_ms(300.0), knee_after_1_ms(0.0));
    assert!((moving - still - 0.3).abs() < 0.01, "{moving} vs {still}");
    std::fs::write(dir.join("vbad.toml"), "scenario = \"drop-landing\"\nsubject = { sex = \"F\", mass_kg = 60.0, height_m = 1.68 }\nvelocity = { knee_flexion_deg_s = 1e5 }\n").unwrap();
    let (ok, err) = sim(&["run", "--scenario", "drop-landing", "--params", "vbad.toml", "--out", "c.parquet"], &dir);
    assert!(!ok && err.contains("velocity.knee_flexion_deg_s"), "{err}");
    std::fs::write(dir.join("then.toml"), "scenario = \"drop-landing\"\nsubject = { sex = \"M\", mass_kg = 80.0, height_m = 1.8 }\nduration_s = 0.01\ncontrol = { knee_flexion_deg = 60.0, time_to_target_s = 0.2, then = { knee_flexion_deg = 30.0 }, then_time_s = 0.1 }\n").unwrap();
    let (ok, err) = sim(&["run", "--scenario", "drop-landing", "--params", "then.toml", "--out", "c.parquet"], &dir);
    assert!(!ok && err.contains("then_time_s = 0.1") && err.contains("after time_to_target_s"), "{err}");
    let (ok, err) = sim(&["run", "--scenario", "sidestep", "--params", "p.toml", "--out", "c.parquet"], &dir);
    assert!(!ok && err.contains("DropLanding"), "{err}");
    let (ok, err) = sim(&["run", "--scenario", "drop-landing", "--out", "c.parquet"], &dir);
    assert!(!ok && err.contains("--subject"), "{err}");
    let (ok, err) = sim(&["run", "--scenario", "drop-landing", "--subject", "M,180,72", "--out", "c.parquet"], &dir);
    assert!(!ok && (err.contains("pounds") || err.contains("centimetres")), "{err}");
    assert!(!dir.join("c.parquet").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
