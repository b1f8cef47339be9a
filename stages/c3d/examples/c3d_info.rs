//! Print what stance-c3d reads from a C3D file: `cargo run -p stance-c3d --example c3d_info FILE [GROUP]`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let c = match stance_c3d::read_file(std::path::Path::new(&args[1])) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!("processor {:?} float {} scale {} first_frame {}", c.processor, c.float_storage, c.scale, c.first_frame);
    println!("header {:?}", c.header);
    println!("points {} frames {} rate {} units {}", c.points.count, c.points.frames, c.points.rate_hz, c.points.units);
    println!("analogs {} spf {} samples {} rate {}", c.analogs.channels, c.analogs.samples_per_frame, c.analogs.samples, c.analogs.rate_hz);
    for w in &c.warnings {
        println!("warning: {w}");
    }
    if let Ok(plates) = c.force_platforms() {
        for p in &plates {
            match c.wrenches(p, &Default::default()) {
                Ok(w) => {
                    let peak = w.iter().enumerate().max_by(|a, b| a.1.force_n[2].total_cmp(&b.1.force_n[2])).map(|(i, _)| i);
                    if let Some(i) = peak {
                        println!(
                            "plate {} type {} peak Fz {:.1} N at sample {i}: COP {:?} Tz {:?}; corners {:?}",
                            p.index, p.kind, w[i].force_n[2], w[i].cop_m, w[i].tz_nm, p.corners_m
                        );
                    }
                }
                Err(e) => println!("plate {}: {e}", p.index),
            }
        }
    }
    for g in &c.parameters.groups {
        if args.len() > 2 && !g.name.eq_ignore_ascii_case(&args[2]) {
            continue;
        }
        for p in &g.parameters {
            let v = p.strings().map(|s| format!("{s:?}")).unwrap_or_else(|| format!("{:?}", p.numbers().unwrap()));
            println!("{}:{} dims {:?} = {}", g.name, p.name, p.dims, &v[..v.len().min(200)]);
        }
    }
}
