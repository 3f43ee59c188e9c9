//! The three one-minute real-time runs of the suite, side by side: the soak (nothing lost,
//! nothing crashed, no memory growth), the chaos soak (every injected fault detected and
//! recovered from, nothing lost) and a hostile pilot for a minute (every bad command counted
//! exactly). Each takes about a fifth of one core, so `scripts/test.sh` runs this binary on its
//! own with three test threads (`--test-threads 3`): the three minutes take one. They are in
//! the module `side_by_side`, which the script's main `cargo test` skips.

mod side_by_side {
    use std::time::Duration;

    use rollout_tests::{
        Guarded, assert_accounts_complete, assert_ok, fault_count, json, launch_cmd, lines,
        out_dir, run_id,
    };

    #[test]
    #[ignore = "slow: a one-minute soak; scripts/test.sh runs it, --fast leaves it out"]
    fn a_one_minute_soak_loses_nothing_crashes_nothing_and_does_not_grow() {
        let out = out_dir(&run_id("soak"));
        let o = rollout_tests::script_cmd("soak.sh")
            .args(["--minutes", "1", "--window-s", "10", "--out"])
            .arg(&out)
            .output_within(Duration::from_secs(300));
        assert_ok(&o);
        let v = json(&out.join("soak_report.json"));
        assert_eq!(v["failures"].as_array().unwrap().len(), 0, "{v}");
        assert_eq!(v["lost_samples"], 0);
        assert!(v["windows"].as_u64().unwrap() >= 5, "{v}");
        assert!(out.join("soak.svg").exists() && out.join("soak.png").exists());
    }

    #[test]
    #[ignore = "slow: a one-minute chaos soak; scripts/test.sh runs it, --fast leaves it out"]
    fn a_one_minute_chaos_soak_detects_and_survives_every_fault_and_loses_nothing() {
        let out = out_dir(&run_id("chaos"));
        let o = rollout_tests::script_cmd("soak.sh")
            .args(["--chaos", "--minutes", "1", "--seed", "7", "--out"])
            .arg(&out)
            .env("RUST_LOG", "error")
            .output_within(Duration::from_secs(300));
        assert_ok(&o);
        let v = json(&out.join("chaos_report.json"));
        assert_eq!(v["failures"].as_array().unwrap().len(), 0, "{v}");
        // The injector's own log, beside the report's reading of it.
        let log = lines(&out.join("chaos_log.jsonl"));
        assert!(log.iter().all(|l| l["injected"] == true), "{log:?}");
        let injected = |kind: &str| log.iter().filter(|l| l["kind"] == kind).count() as u64;
        for k in v["kinds"].as_array().unwrap() {
            let kind = k["kind"].as_str().unwrap();
            assert!(k["injected"].as_u64().unwrap() >= 2, "{k}");
            assert_eq!(k["injected"].as_u64(), Some(injected(kind)), "{k}");
            assert_eq!(k["detected"], k["injected"], "{k}");
            assert_eq!(k["recovered"], k["injected"], "{k}");
        }
        // Three parties count the kills: the injector, the launcher's restarts, the plant's
        // handovers.
        let t = json(&out.join("timing.json"));
        let kills = injected("pilot_kill");
        assert_eq!(lines(&out.join("restarts.jsonl")).len() as u64, kills);
        assert_eq!(fault_count(&t["plant"], "pilot_handover"), kills);
        assert_eq!(t["plant"]["ticks"], 60_000);
        assert_eq!(v["rows"], serde_json::json!([600, 0]));
        assert_accounts_complete(&t["plant"]);
        assert!(out.join("chaos.svg").exists() && out.join("chaos.png").exists());
    }

    /// How many of the commands `0..n` the hostile pilot made with `seq % 10` in `residues`.
    fn hostile_count(n: u64, residues: &[u64]) -> u64 {
        (0..n).filter(|s| residues.contains(&(s % 10))).count() as u64
    }

    #[test]
    #[ignore = "slow: a minute in real time; scripts/test.sh runs it, --fast leaves it out"]
    fn a_hostile_pilot_for_a_minute_in_real_time_is_counted_exactly_in_a_small_report() {
        let id = run_id("hr");
        let out = out_dir(&id);
        let o = launch_cmd(
            "sgs_1_34_doublet",
            &id,
            &out,
            &["--duration-s", "60", "--pilot", "pilot-hostile"],
        )
        .output_within(Duration::from_secs(300));
        assert_ok(&o);
        let t = json(&out.join("timing.json"));
        let p = &t["plant"];
        assert_eq!(p["ticks"], 60_000);
        // Nothing lost, duplicated or reordered: the plant received commands 0..n exactly.
        let c = &p["commands"];
        let n = c["received"].as_u64().unwrap();
        assert!(n > 30_000, "the pilot answered most ticks: {c}");
        assert_eq!(
            (c["lost"].as_u64(), c["duplicates"].as_u64()),
            (Some(0), Some(0)),
            "{c}"
        );
        assert_eq!(c["highest"].as_u64(), Some(n - 1), "{c}");
        let (rejected, clamped) = (hostile_count(n, &[1, 3, 7, 9]), hostile_count(n, &[5]));
        assert_eq!(p["rejected_commands"].as_u64(), Some(rejected), "{p}");
        assert_eq!(p["clamped_commands"].as_u64(), Some(clamped), "{p}");
        assert_eq!(fault_count(p, "command_rejected"), rejected);
        assert_eq!(fault_count(p, "command_clamped"), clamped);
        for r in p["faults"].as_array().unwrap() {
            assert!(r["details"].as_array().unwrap().len() <= 5, "{r}");
        }
        let size = std::fs::metadata(out.join("timing.json")).unwrap().len();
        assert!(size < 20_000, "timing.json is {size} bytes");
        let s = json(&out.join("summary.json"));
        assert!(s["final_speed_fps"].as_f64().unwrap().is_finite());
    }
}
