//! `railwear calibrate … --param wear.scale=MIN..MAX`: synthetic truth.
//!
//! Records are made from a campaign run at a known `wear.scale` (the truth), with Gaussian
//! noise of the stated measurement uncertainty (`Metric::default_sigma_mm`), and written as a
//! wheel shop's CSV. The calibration, from the same spec at scale 1, must run one campaign and
//! recover the scale within its interval and the truth's re-profiling distance within its
//! interval; with noise-free records it must recover the scale within 1 % (the run at scale 1
//! is the truth's at distances × 2, `wear.scale`'s invariance; the fit resolves about 1 %).

mod synthetic;

use std::path::Path;
use std::process::Command;

use railwear::campaign::History;
use railwear::measure::{Metric, Side, predicted};
use synthetic::{Normal, truth_history};

const TRUE_SCALE: f64 = 2.0;

/// R = −600 m with balanced cant: the leading outer wheel's flange wears to a limit in tens of
/// coarse steps (0.5 mm per update, a 25 × 25 wear grid).
fn spec(scale: f64, distance_m: f64) -> String {
    format!(
        r#"{{"distance_m": {distance_m}, "rig": {{"kind": "track", "curve_radius_m": -600.0, "cant_mm": 120.0}},
        "speed_m_s": 22.0, "wear": {{"scale": {scale}, "max_depth_per_step_mm": 0.5}},
        "contact": {{"fastsim_grid": [25, 25]}},
        "simulation": {{"time_per_step_s": 0.3, "settle_s": 1.5, "sample_dt_s": 0.01, "max_steps": 200}}}}"#
    )
}

fn truth() -> History {
    truth_history(&serde_json::from_str(&spec(TRUE_SCALE, 1e8)).unwrap())
}

/// The shop's CSV: both wheels at six distances up to 90 % of the truth's re-profiling, Sd, qR
/// and the rolling radius, each with noise × its σ.
fn shop_csv(h: &History, noise: f64) -> String {
    let d_lim = h.limit.unwrap().distance_m;
    let mut rng = Normal(24);
    let mut csv = String::from("distance_km,side,sd_mm,qr_mm,rolling_radius_mm\n");
    for i in 1..=6 {
        let d = d_lim * 0.15 * i as f64;
        for side in [Side::Left, Side::Right] {
            let mut v =
                |m: Metric| predicted(h, side, m, d).unwrap() + noise * m.default_sigma_mm() * rng.next();
            let (sd, qr, rr) = (v(Metric::SdMm), v(Metric::QrMm), v(Metric::RollingRadiusMm));
            csv.push_str(&format!("{},{},{sd},{qr},{rr}\n", d / 1000.0, side.as_str()));
        }
    }
    csv
}

fn calibrate(dir: &Path, csv: &str) -> serde_json::Value {
    std::fs::write(dir.join("shop.csv"), csv).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_railwear"))
        .arg("calibrate")
        .arg(dir.join("base.json"))
        .arg("--measurements")
        .arg(dir.join("shop.csv"))
        .args(["--param", "wear.scale=0.05..20", "--format", "json", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "calibrate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_scale_calibration_recovers_the_truth_with_one_campaign() {
    let h = truth();
    let d_lim = h.limit.unwrap().distance_m;
    let dir = std::env::temp_dir().join(format!("railwear-calibrate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.json"), spec(1.0, 1000.0)).unwrap();

    // Noise of the stated size: the truth inside both intervals.
    let r = calibrate(&dir, &shop_csv(&h, 1.0));
    assert_eq!(r["runs"], 1, "one campaign: {r}");
    let p = &r["parameters"][0];
    let (value, lo, hi) = (
        p["value"].as_f64().unwrap(),
        p["interval"][0].as_f64().unwrap(),
        p["interval"][1].as_f64().unwrap(),
    );
    assert!(
        lo <= TRUE_SCALE && TRUE_SCALE <= hi,
        "scale {value} in [{lo}, {hi}]"
    );
    // The interval is no wider than the numerics' ±4 % and the noise make it.
    assert!(hi / lo < 1.3, "interval [{lo}, {hi}]");
    let rp = &r["reprofile"];
    let (rlo, rhi) = (
        rp["interval_m"][0].as_f64().unwrap(),
        rp["interval_m"][1].as_f64().unwrap(),
    );
    assert!(
        rlo <= d_lim && d_lim <= rhi,
        "re-profiling {d_lim} m in [{rlo}, {rhi}]"
    );
    assert_eq!(rp["limit"], serde_json::to_value(h.limit.unwrap().name).unwrap());
    // The residuals are of the size of the noise (σ 0.2 mm for Sd).
    let sd_rms = r["residuals"]["sd_mm"].as_f64().unwrap();
    assert!(sd_rms < 0.5, "Sd RMS {sd_rms} mm");

    // Noise-free records (the second calibration reuses the campaign): the scale within the
    // fit's ~1 % resolution (the sum of squares is not smooth below it, src/measure/fit.rs).
    let r = calibrate(&dir, &shop_csv(&h, 0.0));
    let value = r["parameters"][0]["value"].as_f64().unwrap();
    assert!(
        (value / TRUE_SCALE - 1.0).abs() < 0.01,
        "noise-free scale {value}"
    );
    let d = r["reprofile"]["distance_m"].as_f64().unwrap();
    assert!((d / d_lim - 1.0).abs() < 0.01, "re-profiling {d} vs {d_lim} m");
    let calibrated: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/calibrated-spec.json")).unwrap())
            .unwrap();
    assert_eq!(
        calibrated["wear"]["scale"].as_f64().unwrap(),
        value,
        "the fitted scale, in the spec"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A bad shop line is refused naming the line and the column, and nothing is written.
#[test]
fn a_bad_shop_line_names_its_line_and_column() {
    let dir = std::env::temp_dir().join(format!("railwear-calibrate-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.json"), spec(1.0, 1000.0)).unwrap();
    for (csv, said) in [
        (
            "distance_km,side,sd_mm\n10,left,31\n20,left,44\n",
            "line 3, sd_mm",
        ),
        ("distance_km,side,sd_mm\n-10,left,31\n", "line 2, distance_km"),
        ("distance_km,side,sd_mm\n10,middle,31\n", "line 2, side"),
    ] {
        std::fs::write(dir.join("shop.csv"), csv).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_railwear"))
            .arg("calibrate")
            .arg(dir.join("base.json"))
            .arg("--measurements")
            .arg(dir.join("shop.csv"))
            .args(["--param", "wear.scale=0.05..20", "--out"])
            .arg(dir.join("out"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{csv}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(said), "{csv}: {err}");
        assert!(!dir.join("out").exists(), "nothing written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
