//! The data of the paper's figures that `rollout figures` draws: the root loci of Figs. 7, 8
//! and 9 with their points as CSV, and the doublet transient of Fig. 10.

use std::fmt::Write as _;
use std::path::Path;

use plant::aircraft::Aircraft;
use plant::linear::{self, LoadSplit, SweepVar};

use crate::conditions::sweep_range;
use crate::error::Result;
use crate::figure::{LocusSeries, Panel, RootLocus, TimeHistory};

/// The paper's figures as data, each with the file stem it is drawn to.
pub struct PaperFigures {
    /// Figs. 7, 8 and 9: (file stem, root locus).
    pub loci: Vec<(&'static str, RootLocus)>,
    /// Their points: `figures.csv`.
    pub csv: String,
    /// Fig. 10: (file stem, the doublet's heading).
    pub doublet: (&'static str, TimeHistory),
}

/// The paper's Figs. 7, 8 and 9 (root loci) and 10 (the doublet transient) from the configs in
/// `configs` (its `aircraft/` and `scenarios/`).
pub fn paper_figures(configs: &Path) -> Result<PaperFigures> {
    let air = configs.join("aircraft");
    let locus = |ac: &Aircraft,
                 var: SweepVar,
                 values: &[f64],
                 speed: f64,
                 load: LoadSplit|
     -> Result<Vec<(f64, [linear::Root; 2])>> {
        values
            .iter()
            .zip(linear::sweep(ac, var, values, speed, load))
            .map(|(x, m)| Ok((*x, m?.roots)))
            .collect()
    };
    let mut csv = String::from("figure,series,param,root1_re,root1_im,root2_re,root2_im\n");
    let mut add_csv = |fig: &str, s: &LocusSeries| {
        for (x, r) in &s.points {
            let _ = writeln!(
                csv,
                "{fig},{},{x},{},{},{},{}",
                s.name, r[0].re, r[0].im, r[1].re, r[1].im
            );
        }
    };

    // Fig. 7: SGS 1-34 at 40 fps, main-gear XN swept.
    let sgs = Aircraft::load(&air.join("sgs_1_34.toml"))?;
    let xs = sweep_range(-1.5, 1.5, 0.05)?.values();
    let s7 = LocusSeries {
        name: "40 ft/s, XN -1.5 to +1.5 ft".into(),
        param: ("XN", " ft"),
        points: locus(&sgs, SweepVar::Xn, &xs, 40.0, LoadSplit::MainOnly)?,
        label_at: vec![-1.5, -1.0, -0.5, 0.0, 0.5, 0.7, 1.0, 1.5],
    };
    add_csv("fig7", &s7);
    let xc = linear::divergence_xn(&sgs, 40.0, LoadSplit::MainOnly, 0.0, 1.5);
    let mut loci = vec![(
        "fig7_sgs_1_34_xn",
        RootLocus {
            title: format!(
                "Fig. 7  SGS 1-34 at 40 ft/s: effect of main gear location (divergent for XN > {:.2} ft)",
                xc.unwrap_or(f64::NAN)
            ),
            series: vec![s7],
        },
    )];

    // Fig. 8: Cessna 182 at 20, 40, 60 fps, XN swept.
    let c182 = Aircraft::load(&air.join("cessna_182.toml"))?;
    let xs = sweep_range(-2.5, 1.0, 0.05)?.values();
    let mut series = Vec::new();
    for u in [20.0, 40.0, 60.0] {
        let s = LocusSeries {
            name: format!("{u} ft/s"),
            param: ("XN", ""),
            points: locus(&c182, SweepVar::Xn, &xs, u, LoadSplit::MainOnly)?,
            label_at: vec![-2.5, -1.3, 0.0, 0.5, 1.0],
        };
        add_csv("fig8", &s);
        series.push(s);
    }
    loci.push((
        "fig8_cessna_182_xn",
        RootLocus {
            title: "Fig. 8  Cessna 182: main gear XN swept (ft; actual XN = -1.3), nose unloaded"
                .into(),
            series,
        },
    ));

    // Fig. 9: Boeing 747-100 vs airspeed, balanced and main-only loads, and the variant that
    // reproduces the paper's figure: balanced loads, the nose tire adding no cornering terms.
    let b747 = Aircraft::load(&air.join("boeing_747_100.toml"))?;
    let us = sweep_range(20.0, 250.0, 10.0)?.values();
    let mut series = Vec::new();
    for load in [
        LoadSplit::Balanced,
        LoadSplit::MainOnly,
        LoadSplit::BalancedNoAuxCornering,
    ] {
        let s = LocusSeries {
            name: format!("{load} loads"),
            param: ("U", ""),
            points: locus(&b747, SweepVar::Speed, &us, 0.0, load)?,
            label_at: vec![20.0, 50.0, 100.0, 150.0, 200.0, 250.0],
        };
        add_csv("fig9", &s);
        series.push(s);
    }
    loci.push((
        "fig9_boeing_747_speed",
        RootLocus {
            title: "Fig. 9  Boeing 747-100: airspeed swept (U in ft/s)".into(),
            series,
        },
    ));

    // Fig. 10: the sailplane doublet, heading for four main-gear positions.
    let doublet = configs.join("scenarios").join("sgs_1_34_doublet.toml");
    let mut lines = Vec::new();
    for xn in [-0.49, 0.49, 1.0, 1.5] {
        let (sc, pilot) =
            runtime::inproc::load(&doublet, &[format!("aircraft.gear[0].xn_ft={xn}")])?;
        let r = runtime::inproc::run(&sc, &pilot)?;
        let pts = r
            .states
            .iter()
            .map(|s| (s.time_s, s.heading_rad.to_degrees().clamp(-90.0, 90.0)));
        lines.push((format!("XN = {xn:+.2} ft"), pts.collect()));
    }
    let doublet = TimeHistory {
        title: "Fig. 10  SGS 1-34 doublet, rudder locked (heading clipped at 90 deg)".into(),
        panels: vec![Panel {
            y_label: "Heading, deg".into(),
            lines,
        }],
    };
    Ok(PaperFigures {
        loci,
        csv,
        doublet: ("fig10_sgs_1_34_doublet", doublet),
    })
}
