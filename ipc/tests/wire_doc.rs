//! `docs/wire.md` shows the minimal Rust pilot as it is: its code block is the example file.

#[test]
fn the_ten_minute_rust_pilot_in_wire_md_is_the_example_that_is_built() {
    let doc = include_str!("../../docs/wire.md");
    let example = include_str!("../examples/minimal_pilot.rs");
    let start = doc
        .find("### Write a pilot in 10 minutes: Rust")
        .expect("the section exists");
    let block = &doc[start..];
    let open = block.find("```rust\n").expect("a rust code block") + "```rust\n".len();
    // The example's own doc fences are `//! ```` lines; the block ends at a bare fence.
    let close = open + block[open..].find("\n```\n").expect("the block ends") + 1;
    assert_eq!(
        &block[open..close],
        example,
        "docs/wire.md and ipc/examples/minimal_pilot.rs differ"
    );
}

/// The "positive means" column of `docs/wire.md`'s sign table for the row naming `field`.
fn positive_means<'a>(doc: &'a str, field: &str) -> &'a str {
    let table = &doc[doc
        .find("### Sign conventions")
        .expect("the section exists")..];
    let row = table
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with("###"))
        .find(|l| {
            l.starts_with('|')
                && l.split('|')
                    .nth(2)
                    .is_some_and(|c| c.contains(&format!("`{field}`")))
        })
        .unwrap_or_else(|| panic!("no row for {field} in the sign table"));
    row.split('|').nth(3).expect("three columns").trim()
}

/// +1 for "right", -1 for "left": the word after `after` in `text` (bold or not).
fn side(text: &str, after: &str) -> f64 {
    let rest = &text[text
        .find(after)
        .unwrap_or_else(|| panic!("{text:?} lacks {after:?}"))
        + after.len()..];
    match rest
        .trim_start_matches('*')
        .split(|c: char| !c.is_alphabetic())
        .next()
    {
        Some("right") => 1.0,
        Some("left") => -1.0,
        w => panic!("{text:?}: {w:?} after {after:?} is no side"),
    }
}

/// The sign table is what the plant does: the rudder's row says which way a positive rudder
/// yaws the nose, the heading, yaw-rate and lateral-offset rows which side is positive; a run
/// with the rudder held at +3 deg and at -3 deg (no wind) must turn, and drift, that way.
#[test]
fn the_sign_table_of_wire_md_is_what_the_plant_does_with_the_rudder() {
    let doc = include_str!("../../docs/wire.md");
    let nose = side(positive_means(doc, "rudder_rad"), "yaws the nose ");
    let heading = side(positive_means(doc, "heading_rad"), "nose ");
    let yaw_rate = side(positive_means(doc, "r_rps"), "nose moving ");
    let offset = side(positive_means(doc, "y_ft"), "");
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios/sgs_1_34_centerline.toml");
    for rudder_deg in [3.0, -3.0_f64] {
        let overrides: Vec<String> = [
            "pilot=../pilots/locked.toml".to_string(),
            format!("pilot.rudder.locked_deg={rudder_deg}"),
            "wind.doublet_fps=0".to_string(),
            "duration_s=3".to_string(),
        ]
        .into();
        let (sc, pilot) = runtime::inproc::load(&scenario, &overrides).unwrap();
        let csv = runtime::inproc::run(&sc, &pilot).unwrap().csv;
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
        let (r, h, y, w) = (
            col("rudder_deg"),
            col("heading_deg"),
            col("yaw_rate_dps"),
            col("y_ft"),
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                l.split(',')
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let last = rows.last().unwrap();
        // The way the nose goes, in the table's signs: +1 nose right.
        let way = rudder_deg.signum() * nose;
        assert!(
            (last[r] - rudder_deg).abs() < 1e-9,
            "the rudder held: {}",
            last[r]
        );
        assert!(rows.iter().all(|c| c[col("wind_y_fps")] == 0.0), "no wind");
        assert!(
            last[h] * heading * way > 1.0,
            "rudder {rudder_deg}: heading {} deg",
            last[h]
        );
        let mean_rate = rows.iter().map(|c| c[y]).sum::<f64>() / rows.len() as f64;
        assert!(
            mean_rate * yaw_rate * way > 0.0,
            "rudder {rudder_deg}: yaw rate {mean_rate} deg/s"
        );
        assert!(
            last[w] * offset * way > 0.0,
            "rudder {rudder_deg}: lateral offset {} ft",
            last[w]
        );
    }
}
