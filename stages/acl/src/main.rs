//! `stance-acl`: thin command-line shell around [`stance_acl`].

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use arrow_array::{Array, Float64Array};
use clap::{Parser, Subcommand, ValueEnum};
use stance_acl::geometry::{self, Translation};
use stance_acl::law::{self, Law, Scaling};
use stance_acl::loads::{KneeLoads, Thresholds, knee_loads};
use stance_acl::{Options, RestLength, bundle_states, femur_scale, knee_poses, landing_peaks, mean_lengths};
use stance_kinematics::jcs::Side;
use stance_kinematics::model::angles_of;
use stance_kinematics::poses::read_poses;
use stance_table::schema::{ACL, ACL_METRICS};
use stance_table::{Provenance, TableBuilder, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-acl",
    version,
    about = "ACL bundle strain and force (Xu et al. 2024's strain-rate-dependent law), knee loads and injury thresholds"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum ScalingArg {
    /// F = σ·A with the literal constants.
    Absolute,
    /// F = F_max·σ(ε, ε̇)/σ(ε_ref, ε̇_ref).
    MaxIsometricAtReferenceStrain,
}

#[derive(Clone, Copy, ValueEnum)]
enum BundleArg {
    Am,
    Pl,
}

#[derive(Clone, Copy, ValueEnum)]
enum TranslationArg {
    None,
    Measured,
}

#[derive(clap::Args, Clone)]
struct LawArgs {
    /// Fibre stiffness K (Pa).
    #[arg(long, default_value_t = 70e6)]
    k_pa: f64,
    /// Fibre viscosity η (Pa·s).
    #[arg(long, default_value_t = 20e6)]
    eta_pa_s: f64,
    /// Weibull shape α.
    #[arg(long, default_value_t = 4.5)]
    alpha: f64,
    /// Weibull scale β (strain).
    #[arg(long, default_value_t = 0.3)]
    beta: f64,
    /// How stress becomes force.
    #[arg(long, value_enum, default_value = "max-isometric-at-reference-strain")]
    scaling: ScalingArg,
    /// Reference strain at which a bundle carries its maximum isometric force.
    #[arg(long, default_value_t = 0.15)]
    reference_strain: f64,
    /// Reference strain rate (1/s) for the scaling.
    #[arg(long, default_value_t = 0.0)]
    reference_strain_rate: f64,
}

impl LawArgs {
    fn law(&self) -> Result<(Law, Scaling)> {
        let law = Law { k_pa: self.k_pa, eta_pa_s: self.eta_pa_s, alpha: self.alpha, beta: self.beta };
        for (name, v) in [("--k-pa", law.k_pa), ("--eta-pa-s", law.eta_pa_s), ("--alpha", law.alpha), ("--beta", law.beta)] {
            if !(v.is_finite() && v > 0.0) {
                bail!("{name} = {v}: expected a positive number");
            }
        }
        let scaling = match self.scaling {
            ScalingArg::Absolute => Scaling::Absolute,
            ScalingArg::MaxIsometricAtReferenceStrain => {
                if !(self.reference_strain > 0.0 && self.reference_strain < 1.0) {
                    bail!("--reference-strain = {}: expected a strain between 0 and 1 (15 % is 0.15)", self.reference_strain);
                }
                Scaling::MaxIsometricAtReferenceStrain {
                    reference_strain: self.reference_strain,
                    reference_strain_rate_per_s: self.reference_strain_rate,
                }
            }
        };
        Ok((law, scaling))
    }
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate the law alone; prints JSON {"stress_pa", "force_n", …}.
    Law {
        /// Strain ε (dimensionless; 10 % is 0.1).
        #[arg(long, allow_hyphen_values = true)]
        strain: f64,
        /// Strain rate ε̇ (1/s).
        #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
        strain_rate: f64,
        #[arg(long, value_enum, default_value = "am")]
        bundle: BundleArg,
        #[command(flatten)]
        law: LawArgs,
    },
    /// One landing: bundle strain, rate, stress and force per frame, knee
    /// loads (the `acl` table), and its peaks and injury flags (the
    /// `acl_metrics` row).
    Run(Box<RunArgs>),
}

#[derive(clap::Args)]
struct RunArgs {
    /// The trial's `segment_poses` table (stance-kinematics run).
    #[arg(long)]
    poses: PathBuf,
    /// The static trial's `segment_poses` table: the rest lengths and the
    /// femur's length.
    #[arg(long)]
    static_poses: PathBuf,
    /// `stance-id`'s joint_kinetics table of the trial.
    #[arg(long)]
    kinetics: PathBuf,
    /// `stance-id`'s landing_metrics table of the trial (side, initial
    /// contact, landing end, body mass).
    #[arg(long)]
    metrics: PathBuf,
    #[command(flatten)]
    law: LawArgs,
    /// Rest lengths: `static` (mean bundle length in the static trial),
    /// `study` (Xu et al. 2024's 30 and 23.36 mm; `seed` is the same), or
    /// `AM_MM,PL_MM`.
    #[arg(long, default_value = "static")]
    rest_length: String,
    /// Tibiofemoral translation: none (rotations about the knee centre), or
    /// measured (the shank's knee centre against the thigh's; skin-marker
    /// translations are mostly soft-tissue artefact).
    #[arg(long, value_enum, default_value = "none")]
    knee_translation: TranslationArg,
    /// ACL fibre table instead of the bundled Lenhart 2015 one.
    #[arg(long)]
    fibres: Option<PathBuf>,
    /// Quadriceps and hamstring forces per frame (a `knee_muscle_forces`
    /// table, from simulation): their anterior components join the drawer.
    /// Needs --tendon-angles.
    #[arg(long, requires = "tendon_angles")]
    muscle_forces: Option<PathBuf>,
    /// Patellar-tendon and hamstring angles to the tibial long axis against
    /// knee flexion (CSV: knee_flexion_deg,patellar_tendon_angle_deg,
    /// hamstring_angle_deg), e.g. the bundled
    /// data/knee/gait2392_tendon_angles.csv (Gait2392 and Lenhart 2015).
    #[arg(long, requires = "muscle_forces")]
    tendon_angles: Option<PathBuf>,
    /// Injury window from initial contact (ms).
    #[arg(long, default_value_t = 100.0)]
    window_ms: f64,
    /// Anterior drawer threshold (N).
    #[arg(long, default_value_t = 2000.0)]
    shear_threshold_n: f64,
    /// External valgus moment threshold (N m).
    #[arg(long, default_value_t = 125.0)]
    valgus_threshold_nm: f64,
    /// The per-frame `acl` table.
    #[arg(long)]
    out: PathBuf,
    /// The landing's `acl_metrics` row (peaks and injury flags).
    #[arg(long)]
    out_metrics: PathBuf,
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-acl", real_main())
}

fn real_main() -> Result<()> {
    match Cli::parse().command {
        Command::Law { strain, strain_rate, bundle, law } => {
            let (l, scaling) = law.law()?;
            let b = match bundle {
                BundleArg::Am => law::ANTEROMEDIAL,
                BundleArg::Pl => law::POSTEROLATERAL,
            };
            if !strain.is_finite() || !strain_rate.is_finite() {
                bail!("--strain and --strain-rate must be finite numbers");
            }
            let force = law::force(&l, &b, &scaling, strain, strain_rate);
            let out = serde_json::json!({
                "stress_pa": force / b.area_m2,
                "force_n": force,
                "law_stress_pa": l.stress(strain, strain_rate),
                "bundle": b.name,
                "scaling": scaling,
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
            Ok(())
        }
        Command::Run(args) => run(*args),
    }
}

fn rest_length(s: &str) -> Result<RestLength> {
    Ok(match s.trim() {
        "static" => RestLength::Static,
        "study" | "seed" => RestLength::Given { am_m: law::ANTEROMEDIAL.seed_rest_length_m, pl_m: law::POSTEROLATERAL.seed_rest_length_m },
        other => {
            let v: Vec<f64> = other
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| anyhow::anyhow!("--rest-length `{other}`: expected `static`, `study` or AM_MM,PL_MM"))?;
            if v.len() != 2 || v.iter().any(|x| !(5.0..80.0).contains(x)) {
                bail!("--rest-length `{other}`: expected two lengths in millimetres (5–80 mm), e.g. 30,23.36");
            }
            RestLength::Given { am_m: v[0] / 1e3, pl_m: v[1] / 1e3 }
        }
    })
}

fn run(args: RunArgs) -> Result<()> {
    let (law, scaling) = args.law.law()?;
    let opts = Options {
        law,
        scaling,
        translation: match args.knee_translation {
            TranslationArg::None => Translation::None,
            TranslationArg::Measured => Translation::Measured,
        },
        rest_length: rest_length(&args.rest_length)?,
        ..Options::default()
    };
    let thresholds =
        Thresholds { anterior_shear_n: args.shear_threshold_n, valgus_moment_nm: args.valgus_threshold_nm, window_s: args.window_ms / 1e3 };
    if !(thresholds.window_s > 0.0 && thresholds.window_s.is_finite()) {
        bail!("--window-ms = {}: expected a positive duration in milliseconds", args.window_ms);
    }
    let fibres = match &args.fibres {
        Some(p) => geometry::load_fibres(p)?,
        None => geometry::lenhart2015(),
    };

    // The landing this is about.
    let metrics = read_table(&args.metrics)?;
    let mname = args.metrics.display().to_string();
    if metrics.table_name.as_deref() != Some("landing_metrics") {
        bail!(
            "{mname}: a `{}` table, expected `landing_metrics` (stance-id --out-metrics)",
            metrics.table_name.as_deref().unwrap_or("foreign")
        );
    }
    if metrics.num_rows() != 1 {
        bail!("{mname}: expected one landing_metrics row, found {}", metrics.num_rows());
    }
    let mval = |c: &str| -> Result<f64> {
        let col = metrics.f64(c)?;
        if col.is_null(0) || !col.value(0).is_finite() {
            bail!("{mname}: `{c}` is empty; stance-acl needs it");
        }
        Ok(col.value(0))
    };
    let side = match metrics.str("side")?.value(0) {
        "R" => Side::Right,
        "L" => Side::Left,
        other => bail!("{mname}: side `{other}` is neither R nor L"),
    };
    let (ic, end, mass) = (mval("ic_time_s")?, mval("landing_end_time_s")?, mval("body_mass_kg")?);

    // Kinematics of the landing leg, static and dynamic.
    let poses_table = read_table(&args.poses)?;
    let poses = read_poses(&poses_table)?;
    let static_poses = read_poses(&read_table(&args.static_poses)?)?;
    let (trial_name, static_name) = (args.poses.display().to_string(), args.static_poses.display().to_string());
    if static_poses.subject != poses.subject {
        bail!("{static_name}: subject {}'s static trial, but {trial_name} is {}'s", static_poses.subject, poses.subject);
    }
    if !(poses.rate_hz > 0.0 && poses.rate_hz.is_finite()) {
        bail!("{trial_name}: cannot tell the frame rate from time_s");
    }
    let side_s = if side == Side::Right { "R" } else { "L" };
    let frames = poses.side(side).with_context(|| format!("{trial_name}: no {side_s} leg: the landing side must be tracked"))?.to_vec();
    let static_frames = static_poses.side(side).with_context(|| format!("{static_name}: no {side_s} leg in the static trial"))?.to_vec();
    let flexion = |frames: &[Option<stance_kinematics::model::LimbFrames>]| -> Vec<Option<f64>> {
        angles_of(side, frames).iter().map(|a| a.map(|a| a[1][0])).collect()
    };
    let scale =
        femur_scale(&static_frames).with_context(|| format!("{static_name}: the static trial has no frame with the whole leg tracked"))?;
    let rest_m = match opts.rest_length {
        RestLength::Given { am_m, pl_m } => [am_m, pl_m],
        RestLength::Static => {
            let poses = knee_poses(&static_frames, opts.translation);
            mean_lengths(&fibres, &poses, side, scale).with_context(|| format!("{static_name}: no static frame gives the knee's pose"))?
        }
    };
    let knee_flexion = flexion(&frames);
    let knee = knee_poses(&frames, opts.translation);
    let (n, rate_hz) = (poses.frames, poses.rate_hz);
    let states = bundle_states(&fibres, &knee, side, scale, rest_m, rate_hz, &opts);

    // Knee loads from the inverse dynamics, by frame.
    let kin = read_table(&args.kinetics)?;
    let kname = args.kinetics.display().to_string();
    let (kside, kframe) = (kin.str("side")?, kin.i64("frame")?);
    let cols: Vec<&Float64Array> = [
        "knee_force_x_n_kg",
        "knee_force_y_n_kg",
        "knee_force_z_n_kg",
        "knee_moment_x_nm_kg",
        "knee_moment_y_nm_kg",
        "knee_moment_z_nm_kg",
    ]
    .iter()
    .map(|c| kin.f64(c))
    .collect::<Result<_, _>>()?;
    let mut loads: Vec<Option<KneeLoads>> = vec![None; n];
    let mut matched = 0;
    for r in 0..kin.num_rows() {
        let f = kframe.value(r);
        if kside.value(r) != side_s || f < 0 || f as usize >= n || cols.iter().any(|c| c.is_null(r)) {
            continue;
        }
        let v: Vec<f64> = cols.iter().map(|c| c.value(r)).collect();
        loads[f as usize] = Some(knee_loads(side, [v[0], v[1], v[2]], [v[3], v[4], v[5]], mass));
        matched += 1;
    }
    if matched == 0 {
        bail!("{kname}: no knee loads of the {side_s} side for the frames of {trial_name}");
    }
    // Muscle contributions to the drawer, where given.
    let mut muscle_source = "none (no muscle-force table)".to_string();
    if let (Some(mf), Some(ta)) = (&args.muscle_forces, &args.tendon_angles) {
        let text = std::fs::read_to_string(ta).with_context(|| format!("reading {}", ta.display()))?;
        let angles = stance_acl::loads::TendonAngles::parse(&text, &ta.display().to_string()).map_err(anyhow::Error::msg)?;
        let forces = read_table(mf)?;
        let fname = mf.display().to_string();
        let (fs, ff, q, h) =
            (forces.str("side")?, forces.i64("frame")?, forces.f64("quadriceps_force_n")?, forces.f64("hamstrings_force_n")?);
        let mut added = 0;
        for r in 0..forces.num_rows() {
            let f = ff.value(r);
            if fs.value(r) != side_s || f < 0 || f as usize >= loads.len() || q.is_null(r) || h.is_null(r) {
                continue;
            }
            if q.value(r) < 0.0 || h.value(r) < 0.0 {
                bail!(
                    "{fname}: frame {f}: muscle forces must be tensile (≥ 0 N), found quadriceps {} N, hamstrings {} N",
                    q.value(r),
                    h.value(r)
                );
            }
            if let (Some(l), Some(flex)) = (loads[f as usize].as_mut(), knee_flexion[f as usize]) {
                l.anterior_shear_n += angles.muscle_shear_n(flex, q.value(r), h.value(r));
                added += 1;
            }
        }
        if added == 0 {
            bail!("{fname}: no {side_s}-side frame matches a frame with knee loads in {trial_name}");
        }
        let with_loads = loads.iter().filter(|l| l.is_some()).count();
        if added < with_loads {
            eprintln!(
                "warning: {fname}: muscle forces for {added} of the {with_loads} frames with knee loads; the others' anterior shear is intersegmental only"
            );
        }
        muscle_source = format!("{fname} with tendon angles {}", angles.source);
    }

    // Per-frame table.
    let time: Vec<f64> = (0..n).map(|f| f as f64 / rate_hz).collect();
    let (subject, trial) = (poses.subject.clone(), poses.trial.clone());
    let mut acl = TableBuilder::new(&ACL, n);
    acl.text("subject", &subject)?
        .text("trial", &trial)?
        .text("side", side_s)?
        .ints("frame", 0..n as i64)?
        .floats("time_s", time.iter().map(|t| Some(*t)))?;
    acl.floats("knee_flexion_deg", knee_flexion.iter().copied())?;
    for (b, bundle) in ["am", "pl"].iter().enumerate() {
        acl.floats(&format!("{bundle}_length_m"), states.iter().map(|s| s.map(|s| s[b].length_m)))?;
        acl.floats(&format!("{bundle}_strain"), states.iter().map(|s| s.map(|s| s[b].strain)))?;
        acl.floats(&format!("{bundle}_stretch"), states.iter().map(|s| s.map(|s| s[b].length_m / rest_m[b])))?;
        acl.floats(&format!("{bundle}_strain_rate_per_s"), states.iter().map(|s| s.map(|s| s[b].strain_rate_per_s)))?;
        acl.floats(&format!("{bundle}_stress_pa"), states.iter().map(|s| s.map(|s| s[b].stress_pa)))?;
        acl.floats(&format!("{bundle}_force_n"), states.iter().map(|s| s.map(|s| s[b].force_n)))?;
    }
    acl.floats("acl_force_n", states.iter().map(|s| s.map(|s| s[0].force_n + s[1].force_n)))?;
    acl.floats("anterior_shear_n", loads.iter().map(|l| l.map(|l| l.anterior_shear_n)))?;
    acl.floats("knee_extension_moment_nm", loads.iter().map(|l| l.map(|l| l.extension_moment_nm)))?;
    acl.floats("knee_valgus_moment_nm", loads.iter().map(|l| l.map(|l| l.valgus_moment_nm)))?;
    acl.floats("knee_external_rotation_moment_nm", loads.iter().map(|l| l.map(|l| l.external_rotation_moment_nm)))?;
    let batch = acl.finish()?;

    let peaks =
        landing_peaks(&time, &states, &loads, (ic, end), mass, &thresholds).with_context(|| format!("{trial_name} with {kname}"))?;
    let mut row = TableBuilder::new(&ACL_METRICS, 1);
    row.text("subject", &subject)?.text("trial", &trial)?.text("side", side_s)?;
    row.float("paf_n", peaks.paf_n)?.float("paf_n_kg", peaks.paf_n_kg)?.float("peak_acl_strain", peaks.peak_acl_strain)?;
    row.float("peak_am_strain", peaks.peak_am_strain)?.float("peak_pl_strain", peaks.peak_pl_strain)?;
    row.float("peak_anterior_shear_n", peaks.injury.peak_anterior_shear_n)?
        .float("peak_valgus_moment_nm", peaks.injury.peak_valgus_moment_nm)?;
    row.flags("acl_injury_anterior_shear", [Some(peaks.injury.anterior_shear_injury)])?
        .flags("acl_injury_valgus", [Some(peaks.injury.valgus_injury)])?;
    let metrics_batch = row.finish()?;

    let params = serde_json::json!({
        "law": opts.law,
        "scaling": opts.scaling,
        "scaling_name": opts.scaling.name(),
        "knee_translation": opts.translation,
        "rest_length": opts.rest_length,
        "rest_length_m": {"am": rest_m[0], "pl": rest_m[1]},
        "femur_scale": scale,
        "bundles": opts.bundles,
        "fibres": args.fibres.as_ref().map_or("Lenhart et al. 2015 (data/knee/acl_lenhart2015.csv)".to_string(), |p| p.display().to_string()),
        "thresholds": thresholds,
        "side": side_s,
        "body_mass_kg": mass,
        "muscle_contributions": muscle_source,
    });
    let synthetic = poses_table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let mut provenance = Provenance::new("stance-acl", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(&args.poses)?
        .with_input(&args.static_poses)?
        .with_input(&args.kinetics)?
        .with_input(&args.metrics)?;
    for p in [&args.fibres, &args.muscle_forces, &args.tendon_angles].into_iter().flatten() {
        provenance = provenance.with_input(p)?;
    }
    write_table(&args.out, &ACL, &batch, &provenance)?;
    write_table(&args.out_metrics, &ACL_METRICS, &metrics_batch, &provenance)?;
    Ok(())
}
