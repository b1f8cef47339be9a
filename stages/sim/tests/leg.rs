//! The study leg and a subject's leg in simulation: a subject's leg takes
//! the body's weight at millisecond steps, compliant tendons step stably at
//! 2 ms, and friction does not chatter at 0.5 ms steps.

#[test]
fn a_subjects_leg_lands_stably_at_millisecond_steps() {
    // McLean et al. 2008's male cohort mean (184.7 cm, 81.9 kg): 200 ms of stance from
    // heel strike at 1 m/s down, linearly implicit 1 ms steps. The leg takes
    // the body's weight (GRF near or above it), nothing diverges.
    use stance_body::muscles::Stimulation;
    use stance_sim::leg::Posture;
    use stance_sim::subject::{Anthropometrics, subject_leg, subject_stance};
    let a = Anthropometrics {
        sex: stance_kinematics::inertia::Sex::Male,
        mass_kg: 81.9,
        height_m: 1.847,
        thigh_m: None,
        shank_m: None,
        foot_m: None,
    };
    let mut sim = subject_stance(subject_leg(&a).unwrap(), &Posture::default(), Stimulation::constant(0.3));
    let mut y = sim.initial_state.clone();
    let mut sys = sim.start();
    let (mut peak, h) = (0.0f64, 1e-3);
    for k in 0..200 {
        sys.step_linearly_implicit(k as f64 * h, &mut y, h);
        peak = peak.max(sys.data.grf.z);
    }
    eprintln!("peak vertical GRF {:.0} N ({:.2} body weights), pelvis at {:.3} m", peak, peak / (81.9 * 9.81), y[2]);
    assert!(y.iter().all(|v| v.is_finite()));
    assert!(peak > 0.8 * 81.9 * 9.81 && peak < 10.0 * 81.9 * 9.81);
    assert!(y[2] > 0.5);
}

#[test]
fn compliant_tendons_step_stably_at_two_milliseconds() {
    // Stiff tendons made explicit fibre steps diverge past ~1 ms; the
    // Rosenbrock–Euler treatment of the fibre states keeps 2 ms steps
    // bounded and close to 0.5 ms steps of the same model.
    use stance_body::muscles::Stimulation;
    use stance_sim::leg::{Posture, seed_wobbles, stance_simulation};
    let wob = seed_wobbles(&stance_sim::leg::rigid_model());
    let run = |h: f64| {
        let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
        let mut y = sim.initial_state.clone();
        let mut sys = sim.start();
        let mut peak_force = 0.0f64;
        for k in 0..(0.1 / h).round() as usize {
            sys.step_linearly_implicit(k as f64 * h, &mut y, h);
            peak_force = sys.actuation.as_ref().unwrap().outputs().iter().fold(peak_force, |m, f| m.max(*f));
        }
        (y, peak_force)
    };
    let ((fine, f_fine), (coarse, f_coarse)) = (run(5e-4), run(2e-3));
    let worst = (0..13).map(|k| (fine[k] - coarse[k]).abs()).fold(0.0f64, f64::max);
    eprintln!("100 ms: 2 ms vs 0.5 ms steps differ by {worst:.1e} (m or rad); peak muscle force {f_coarse:.0} N vs {f_fine:.0} N");
    assert!(coarse.iter().all(|v| v.is_finite()));
    assert!(worst < 0.05, "{worst}");
    assert!((f_coarse - f_fine).abs() < 0.25 * f_fine, "{f_coarse} vs {f_fine}");
}

#[test]
fn friction_does_not_chatter_at_half_millisecond_steps() {
    // A controlled drop landing at 0.5 ms and at 0.1 ms steps: the ground
    // reaction agrees. (With a 1 cm/s friction regularisation the 0.5 ms
    // steps chattered with period two and held the lateral force at μ·F_n,
    // 2.5 body weights, where 0.1 ms steps gave 0.1.)
    use stance_sim::scenario::{ControlSpec, Kind, Params, PostureSpec, SubjectSpec, prepare};
    let params = |step: f64| Params {
        scenario: Kind::DropLanding,
        subject: Some(SubjectSpec {
            sex: "M".into(),
            mass_kg: 81.9,
            height_m: 1.84,
            thigh_m: None,
            shank_m: None,
            foot_m: None,
            wobbling_masses: None,
        }),
        trial: None,
        drop_height_m: Some(0.4),
        speed_m_s: None,
        posture: PostureSpec {
            hip_flexion_deg: Some(5.0),
            hip_adduction_deg: Some(4.0),
            knee_flexion_deg: Some(15.0),
            ankle_dorsiflexion_deg: Some(-33.0),
            ..Default::default()
        },
        velocity: Default::default(),
        pelvis: Default::default(),
        stimulation: Default::default(),
        default_stimulation: Some(0.2),
        duration_s: Some(0.08),
        step_s: Some(step),
        integrator: None,
        tolerance: None,
        joint_limits: None,
        variability: None,
        physics: None,
        control: Some(ControlSpec {
            hip_flexion_deg: Some(33.0),
            hip_adduction_deg: Some(4.0),
            knee_flexion_deg: Some(70.0),
            ankle_dorsiflexion_deg: Some(22.0),
            stiffness_nm_per_rad: Some(900.0),
            damping_nms_per_rad: Some(36.0),
            ankle_relative_stiffness: Some(0.5),
            ..Default::default()
        }),
    };
    let peaks = |step: f64| {
        let mut p = prepare(&params(step)).unwrap();
        let (mut z, mut lateral) = (0.0f64, 0.0f64);
        p.simulate(|o| {
            z = z.max(o.system.data.grf.z);
            lateral = lateral.max(o.system.data.grf.y.abs());
        })
        .unwrap();
        (z, lateral)
    };
    let ((z1, y1), (z5, y5)) = (peaks(1e-4), peaks(5e-4));
    let bw = 81.9 * 9.81;
    eprintln!("peak GRF: vertical {:.2} / {:.2} BW, lateral {:.3} / {:.3} BW (0.1 / 0.5 ms steps)", z1 / bw, z5 / bw, y1 / bw, y5 / bw);
    assert!((z5 - z1).abs() < 0.05 * z1, "vertical {z5} vs {z1}");
    assert!((y5 - y1).abs() < 0.1 * bw && y5 < 0.5 * bw, "lateral {y5} vs {y1}");
}
