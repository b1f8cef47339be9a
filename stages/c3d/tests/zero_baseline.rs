//! FORCE_PLATFORM:ZERO baseline removal and the COP threshold, on a file
//! built for the purpose: a type-2 plate whose channels carry a constant
//! offset, unloaded during the ZERO frames, then loaded at a known point.

use stance_c3d::forceplate::WrenchOptions;
use stance_c3d::{Analogs, C3d, Header, ParamData, Parameter, Parameters, Points, Processor};

fn param(name: &str, dims: Vec<usize>, data: ParamData) -> Parameter {
    Parameter { name: name.into(), description: String::new(), locked: false, dims, data }
}

/// 20 frames × 2 samples; frames 1–5 unloaded, then 800 N at (0.1, −0.05) m
/// from the plate centre (plate axes = lab axes, z up, no transducer offset).
fn plate_file(offset: [f64; 6]) -> C3d {
    let (frames, spf) = (20usize, 2usize);
    let mut values = Vec::new();
    for s in 0..frames * spf {
        let loaded = s >= 5 * spf;
        let (fz, rx, ry) = if loaded { (800.0, 100.0, -50.0) } else { (0.0, 0.0, 0.0) };
        // M about the centre for F = (0, 0, fz) at (rx, ry, 0) mm: (ry·fz, −rx·fz, 0).
        let ch = [0.0, 0.0, fz, ry * fz, -rx * fz, 0.0];
        values.extend((0..6).map(|k| ch[k] + offset[k]));
    }
    let mut p = Parameters::default();
    p.set("FORCE_PLATFORM", param("USED", vec![], ParamData::Int(vec![1])));
    p.set("FORCE_PLATFORM", param("TYPE", vec![1], ParamData::Int(vec![2])));
    p.set("FORCE_PLATFORM", param("ZERO", vec![2], ParamData::Int(vec![1, 5])));
    p.set("FORCE_PLATFORM", param("CHANNEL", vec![6, 1], ParamData::Int(vec![1, 2, 3, 4, 5, 6])));
    // Corners for x̂ = X, ẑ = +Z: c1 (+x,+y), c2 (−x,+y), c3 (−x,−y), c4 (+x,−y).
    let c = [[1000.0f32, 800.0, 0.0], [0.0, 800.0, 0.0], [0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]];
    p.set("FORCE_PLATFORM", param("CORNERS", vec![3, 4, 1], ParamData::Float(c.iter().flatten().copied().collect())));
    p.set("FORCE_PLATFORM", param("ORIGIN", vec![3, 1], ParamData::Float(vec![0.0, 0.0, 0.0])));
    let c3d = C3d {
        processor: Processor::Intel,
        header: Header {
            parameter_block: 2,
            key: 0x50,
            points: 0,
            analog_values_per_frame: (6 * spf) as u16,
            first_frame: 1,
            last_frame: frames as u16,
            max_interpolation_gap: 0,
            scale: -1.0,
            data_start_block: 0,
            analog_samples_per_frame: spf as u16,
            frame_rate: 100.0,
            events: vec![],
        },
        parameters: p,
        float_storage: true,
        scale: 1.0,
        first_frame: 1,
        points: Points {
            labels: vec![],
            descriptions: vec![],
            units: "mm".into(),
            rate_hz: 100.0,
            frames,
            count: 0,
            xyz: vec![],
            residual: vec![],
            cameras: vec![],
        },
        analogs: Analogs {
            labels: ["Fx", "Fy", "Fz", "Mx", "My", "Mz"].map(String::from).to_vec(),
            descriptions: vec![String::new(); 6],
            units: ["N", "N", "N", "Nmm", "Nmm", "Nmm"].map(String::from).to_vec(),
            rate_hz: 200.0,
            samples_per_frame: spf,
            channels: 6,
            samples: frames * spf,
            values,
        },
        events: vec![],
        warnings: vec![],
    };
    // Through the writer and reader, as a real file would come.
    C3d::from_bytes(&c3d.to_bytes()).unwrap()
}

#[test]
fn zero_frames_remove_the_baseline_and_the_cop_is_null_when_unloaded() {
    let offset = [3.0, -2.0, 25.0, 400.0, -300.0, 50.0];
    let c = plate_file(offset);
    let plate = &c.force_platforms().unwrap()[0];
    assert_eq!(plate.zero, Some((1, 5)));
    let w = c.wrenches(plate, &WrenchOptions::default()).unwrap();
    // Unloaded: zero force after baseline removal, no COP.
    assert!(w[0].force_n.iter().all(|f| f.abs() < 1e-3), "{:?}", w[0].force_n);
    assert!(w[0].cop_m.is_none() && w[0].tz_nm.is_none());
    // Loaded: 800 N up at centre + (0.1, −0.05) m = (0.6, 0.35) m.
    let l = w[30];
    assert!((l.force_n[2] - 800.0).abs() < 1e-3);
    let cop = l.cop_m.unwrap();
    assert!((cop[0] - 0.6).abs() < 1e-6 && (cop[1] - 0.35).abs() < 1e-6 && cop[2].abs() < 1e-9, "{cop:?}");
    assert!(l.tz_nm.unwrap().abs() < 1e-6);
    // Moment about the lab origin = COP × F.
    let m = l.moment_nm;
    assert!((m[0] - 0.35 * 800.0).abs() < 1e-3 && (m[1] + 0.6 * 800.0).abs() < 1e-3, "{m:?}");
    // Without baseline removal the offset shows, and the threshold matters.
    let raw = c.wrenches(plate, &WrenchOptions { zero_baseline: false, cop_threshold_n: 10.0 }).unwrap();
    assert!((raw[0].force_n[2] - 25.0).abs() < 1e-3);
    assert!(raw[0].cop_m.is_some(), "25 N is above the 10 N threshold");
    let strict = c.wrenches(plate, &WrenchOptions { zero_baseline: false, cop_threshold_n: 30.0 }).unwrap();
    assert!(strict[0].cop_m.is_none());
}
