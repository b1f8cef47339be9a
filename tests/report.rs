//! `stance-report` as the default pipeline's last stage: the page and its
//! figures from a small synthetic cohort, its numbers against the
//! statistics tables, and the page rendered in headless Chromium.

use stance_e2e::demo_project;
use stance_table::io::read_table;

#[test]
fn the_report_has_every_figure_and_the_statistics_tables_numbers() {
    let p = demo_project("report", 3, 1);
    let r = p.stance(&["run"]);
    assert_eq!(r.counts().2, 0, "{r:?}");
    let html = p.read("out/reports/index.html");
    for section in ["Cohort", "Landing metrics", "Correlations with AICA and AROM", "Group comparison", "Figures", "Provenance"] {
        assert!(html.contains(&format!("<h2>{section}")), "no section {section}");
    }
    assert!(html.contains("SYNTHETIC data"), "the synthetic data are not flagged");
    assert!(
        !html.contains("http://") || html.matches("http://").count() == html.matches("http://www.w3.org/2000/svg").count(),
        "the page loads nothing from the network"
    );
    // 8 outcomes × AICA and AROM, Fig. 9 twice, 9 curves (angles, moments
    // and powers), GRF and marker QC per landing, 4 EMG figures.
    let expected: Vec<String> = stance_report::PAPER
        .iter()
        .flat_map(|v| ["aica_deg", "arom_deg"].map(|p| format!("scatter_{}_vs_{p}", v.0)))
        .chain(["risk_vs_aica_deg".to_string(), "risk_vs_arom_deg".to_string()])
        .chain(stance_report::CURVES.iter().map(|c| format!("curve_{}", c.0)))
        .chain(["S01", "S02", "S03"].map(|s| format!("qc_{s}_T01")))
        .chain(["S01", "S02", "S03"].map(|s| format!("qcm_{s}_T01")))
        .chain(["biceps_femoris", "gastrocnemius", "tibialis_anterior", "vastus_lateralis"].map(|m| format!("emg_{m}")))
        .collect();
    assert_eq!(expected.len(), 37);
    for id in &expected {
        assert!(html.contains(&format!("<figure id=\"{id}\"><svg")), "figure {id} missing from the page");
        let svg = std::fs::read_to_string(p.path(&format!("out/reports/figures/{id}.svg"))).unwrap_or_else(|e| panic!("{id}.svg: {e}"));
        assert!(svg.starts_with("<svg") && svg.len() > 2000, "{id}.svg is empty");
    }
    // The correlation table's r and the scatter captions are the table's.
    let t = read_table(&p.path("out/stats/correlations.parquet")).unwrap();
    let (var, pred, rr) = (t.str("variable").unwrap(), t.str("predictor").unwrap(), t.f64("r").unwrap());
    let mut checked = 0;
    for i in 0..t.num_rows() {
        if stance_report::PAPER.iter().any(|v| v.0 == var.value(i)) {
            let r = rr.value(i);
            assert!(html.contains(&format!("{r:+.3} (")), "{} vs {}: r {r:+.3} not in the table", var.value(i), pred.value(i));
            assert!(html.contains(&format!("r = {r:.3}, P = ")), "{} vs {}: r {r:.3} not in a caption", var.value(i), pred.value(i));
            checked += 1;
        }
    }
    assert_eq!(checked, 16);
    // The landing-metrics summary is the statistics tables' numbers: the
    // mean ± SD (n) over all trials from the normality table, per group
    // from the group comparison.
    let norm = read_table(&p.path("out/stats/normality.parquet")).unwrap();
    let cmp = read_table(&p.path("out/stats/compare_group.parquet")).unwrap();
    let cell = |t: &stance_table::Table, i: usize| {
        format!("<td>{:.3} ± {:.3} ({})</td>", t.f64("mean").unwrap().value(i), t.f64("sd").unwrap().value(i), t.i64("n").unwrap().value(i))
    };
    for (t, name) in [(&norm, "normality"), (&cmp, "comparison")] {
        use arrow_array::Array;
        let i =
            (0..t.num_rows()).find(|&i| t.str("variable").unwrap().value(i) == "pvgrf_n_kg" && t.f64("sd").unwrap().is_valid(i)).unwrap();
        assert!(html.contains(&cell(t, i)), "the {name} table's pvgrf_n_kg {} is not in the summary", cell(t, i));
    }
    // Quality control: no figure for the static and MVC trials (no plate),
    // and each landing's Foot Strike named in its caption.
    assert!(!html.contains("qc_S01_static") && !html.contains("qc_S01_MVC"));
    assert_eq!(html.matches("Foot Strike at ").count(), 3);
    // Marker QC for the landings only, with the pipeline's three markers;
    // the synthetic recordings have no gaps to fill.
    assert!(!html.contains("qcm_S01_static") && !html.contains("qcm_S01_MVC"));
    assert_eq!(
        html.matches("vertical coordinate of RHEEL, RLEPI, RASI, raw (grey) and filtered (coloured); gap-filled stretches shaded: none.")
            .count(),
        3
    );
    // Provenance: the parameters the stages ran with (the kinetics filter's
    // 20 Hz cutoff, stance-acl's scaling) and every input's hash.
    assert!(
        html.contains("<h3>Parameters</h3>")
            && html.contains("cutoff_hz&quot;:[20.0]")
            && html.contains("max_isometric_at_reference_strain"),
        "parameters missing"
    );
    assert!(html.matches("<td><code>").count() > 20, "input hashes missing");
    // The EMG figures average every trial.
    assert_eq!(html.matches("mean ± SD over 3 trials.").count(), 4);
    // Fig. 9's crossing is the risk table's balanced value.
    for (file, pred) in [("risk_aica", "aica_deg"), ("risk_arom", "arom_deg")] {
        let t = read_table(&p.path(&format!("out/stats/{file}.parquet"))).unwrap();
        use arrow_array::Array;
        let b = t.f64("balanced_value").unwrap();
        if b.is_valid(0) {
            assert!(
                html.contains(&format!("cross at {:.3} {pred}", b.value(0))),
                "{pred}: balanced value {} not in the caption",
                b.value(0)
            );
        } else {
            assert!(html.contains(&format!("against {pred}: the fitted risks do not cross")));
        }
    }
    assert!(!html.contains("<h2>Not imported"), "every manifest row was imported");
    // A report given only some of the imported trials lists the others as
    // not imported, with their files.
    let trials: Vec<std::path::PathBuf> =
        ["S01_T01", "S02_static"].iter().map(|t| p.path(&format!("out/import/{t}/trial.parquet"))).collect();
    let partial = stance_report::build(&stance_report::Inputs {
        manifest: Some(p.path("data/cohort.csv")),
        trials,
        group: "group".into(),
        ..Default::default()
    })
    .unwrap();
    let section = &partial.html[partial.html.find("<h2>Not imported").expect("a Not imported section")..];
    for file in ["trials/S01_static.c3d", "trials/S01_MVC.c3d", "trials/S02_T01.c3d", "trials/S03_T01.c3d"] {
        // The page escapes '/' as &#x2f;.
        assert!(section.contains(&file.replace('/', "&#x2f;")), "{file} not listed as not imported");
    }
    assert!(!section[..section.find("</table>").unwrap()].contains("trials&#x2f;S01_T01.c3d"));
    chromium_renders(&p.path("out/reports/index.html"), expected.len());
}

/// Render the page in headless Chromium (Debian's `chromium`; `.ci/run`
/// installs it): its DOM holds every figure, nothing fails to load, and a
/// screenshot is taken. Skipped, loudly, where Chromium is absent — except
/// under CI=true.
fn chromium_renders(page: &std::path::Path, figures: usize) {
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| std::process::Command::new(b).arg("--version").output().is_ok_and(|o| o.status.success()));
    let Some(browser) = browser else {
        assert!(std::env::var("CI").as_deref() != Ok("true"), "CI=true but no Chromium: install Debian's `chromium`");
        eprintln!("SKIPPED: no Chromium on this machine; the report was not rendered in a browser (apt-get install chromium)");
        return;
    };
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let base = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--enable-logging=stderr", "--v=0"];
    let dom = std::process::Command::new(browser).args(base).args(["--dump-dom", &url]).output().unwrap();
    assert!(dom.status.success(), "{}", String::from_utf8_lossy(&dom.stderr));
    let text = String::from_utf8_lossy(&dom.stdout);
    assert_eq!(text.matches("<figure id=").count(), figures, "figures in the rendered DOM");
    let stderr = String::from_utf8_lossy(&dom.stderr);
    for bad in ["Uncaught", "Failed to load resource", "ERR_FILE_NOT_FOUND"] {
        assert!(!stderr.contains(bad), "console: {bad}\n{stderr}");
    }
    let shot = page.with_file_name("screenshot.png");
    let out = std::process::Command::new(browser)
        .args(base)
        .args(["--window-size=1200,3000", &format!("--screenshot={}", shot.display()), &url])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let png = std::fs::read(&shot).unwrap();
    assert!(png.len() > 10_000 && png.starts_with(b"\x89PNG"), "screenshot {} bytes", png.len());
    eprintln!("rendered in {browser}: {figures} figures in the DOM, screenshot {} kB", png.len() / 1000);
}
