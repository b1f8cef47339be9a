//! `stance-sim`: thin command-line shell around [`stance_sim`].

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use clap::{Parser, Subcommand};
use stance_sim::algorithms::{Data, aba, crba, rnea};
use stance_sim::model::{JointKind, Model};
use stance_sim::urdf::Root;
use stance_table::{Provenance, read_table, write_named};

#[derive(Parser)]
#[command(name = "stance-sim", version, about = "Forward-dynamics engine: multibody dynamics (RNEA, ABA, CRBA)")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// For each row of q, v, tau, a: forward dynamics (aba_a*), inverse
    /// dynamics (rnea_tau*) and the mass matrix (mass_i_j), in Pinocchio's
    /// joint order and conventions, gravity −9.81 m/s² along z.
    Dynamics {
        /// The model: .urdf or .toml.
        #[arg(long)]
        model: PathBuf,
        /// A URDF's root link on a free (6-DoF) joint, as Pinocchio's
        /// `root_joint=JointModelFreeFlyer()`.
        #[arg(long)]
        free_root: bool,
        /// Table with columns q0…, v0…, tau0…, a0….
        #[arg(long)]
        states: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
}

fn units(model: &Model) -> (Vec<&'static str>, Vec<[&'static str; 3]>) {
    let mut q = Vec::new();
    let mut v = Vec::new();
    for j in &model.joints {
        match j.kind {
            JointKind::Revolute { .. } => {
                q.push("rad");
                v.push(["rad/s", "N m", "rad/s2"]);
            }
            JointKind::Prismatic { .. } => {
                q.push("m");
                v.push(["m/s", "N", "m/s2"]);
            }
            JointKind::Free => {
                q.extend(["m", "m", "m", "1", "1", "1", "1"]);
                v.extend([["m/s", "N", "m/s2"]; 3]);
                v.extend([["rad/s", "N m", "rad/s2"]; 3]);
            }
        }
    }
    (q, v)
}

fn main() -> Result<()> {
    let Cmd::Dynamics { model: model_path, free_root, states, out } = Cli::parse().command;
    let model = stance_sim::toml_model::load(&model_path, if free_root { Root::Free } else { Root::Fixed })?;
    let table = read_table(&states)?;
    let name = states.display().to_string();
    let col = |prefix: &str, k: usize| -> Result<&Float64Array> {
        let c = format!("{prefix}{k}");
        table.f64(&c).with_context(|| format!("{name}: the model has nq = {}, nv = {}: expected columns q0…q{}, v0…, tau0…, a0…v{}", model.nq, model.nv, model.nq - 1, model.nv - 1))
    };
    let (mut qc, mut vc, mut tc, mut ac) = (vec![], vec![], vec![], vec![]);
    for k in 0..model.nq {
        qc.push(col("q", k)?);
    }
    for k in 0..model.nv {
        vc.push(col("v", k)?);
        tc.push(col("tau", k)?);
        ac.push(col("a", k)?);
    }
    if table.batch.column_by_name(&format!("q{}", model.nq)).is_some() {
        bail!("{name}: has a column q{} but the model has nq = {}: is it the right model (or --free-root)?", model.nq, model.nq);
    }
    let rows = table.num_rows();
    let mut data = Data::new(&model);
    let nv = model.nv;
    let mut aba_out = vec![Vec::with_capacity(rows); nv];
    let mut rnea_out = vec![Vec::with_capacity(rows); nv];
    let mut mass_out = vec![Vec::with_capacity(rows); nv * nv];
    let get = |cols: &[&Float64Array], r: usize, what: &str| -> Result<Vec<f64>> {
        cols.iter()
            .enumerate()
            .map(|(k, c)| if c.is_null(r) || !c.value(r).is_finite() { bail!("{name}: row {r}: {what}{k} is missing or not finite") } else { Ok(c.value(r)) })
            .collect()
    };
    for r in 0..rows {
        let (q, v, tau, a) = (get(&qc, r, "q")?, get(&vc, r, "v")?, get(&tc, r, "tau")?, get(&ac, r, "a")?);
        for j in &model.joints {
            if j.kind == JointKind::Free {
                let n: f64 = q[j.idx_q + 3..j.idx_q + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
                if (n - 1.0).abs() > 1e-6 {
                    bail!("{name}: row {r}: the quaternion of joint `{}` (q{}–q{}) has norm {n}, expected 1", j.name, j.idx_q + 3, j.idx_q + 6);
                }
            }
        }
        aba(&model, &mut data, &q, &v, &tau, None);
        for k in 0..nv {
            aba_out[k].push(data.ddq[k]);
        }
        rnea(&model, &mut data, &q, &v, &a, None);
        for k in 0..nv {
            rnea_out[k].push(data.tau[k]);
        }
        crba(&model, &mut data, &q);
        for i in 0..nv {
            for j in 0..nv {
                mass_out[i * nv + j].push(data.mass[(i, j)]);
            }
        }
    }
    let (_, vu) = units(&model);
    let meta = |unit: &str, role: &str| -> HashMap<String, String> { [("unit".to_string(), unit.to_string()), ("role".to_string(), role.to_string())].into_iter().collect() };
    let mut fields: Vec<Field> = table.batch.schema().fields().iter().map(|f| f.as_ref().clone()).collect();
    let mut columns: Vec<ArrayRef> = table.batch.columns().to_vec();
    for k in 0..nv {
        fields.push(Field::new(format!("aba_a{k}"), DataType::Float64, false).with_metadata(meta(vu[k][2], "value")));
        columns.push(Arc::new(Float64Array::from(std::mem::take(&mut aba_out[k]))));
    }
    for k in 0..nv {
        fields.push(Field::new(format!("rnea_tau{k}"), DataType::Float64, false).with_metadata(meta(vu[k][1], "value")));
        columns.push(Arc::new(Float64Array::from(std::mem::take(&mut rnea_out[k]))));
    }
    for i in 0..nv {
        for j in 0..nv {
            fields.push(Field::new(format!("mass_{i}_{j}"), DataType::Float64, false).with_metadata(meta("SI (kg, kg m, kg m2 by joint kinds)", "value")));
            columns.push(Arc::new(Float64Array::from(std::mem::take(&mut mass_out[i * nv + j]))));
        }
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)?;
    let params = serde_json::json!({"model": model_path.display().to_string(), "free_root": free_root, "nq": model.nq, "nv": model.nv, "joints": model.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(), "gravity": [model.gravity.x, model.gravity.y, model.gravity.z]});
    let prov = Provenance::new("stance-sim dynamics", env!("CARGO_PKG_VERSION"), params).with_input(&states)?.with_input(&model_path)?;
    write_named(&out, "sim_dynamics", &batch, &prov)?;
    Ok(())
}
