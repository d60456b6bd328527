//! Campaign-level tests: wear placement (tread for centred tangent running, flange on the
//! outer wheel in a curve), 0 steps bit-identical, determinism, resume from a checkpoint,
//! spec validation naming fields, mass = ρ × volume, the paper's full-scale example.

use std::sync::atomic::AtomicBool;

mod invariants;

use railwear::campaign::{CampaignSpec, Checkpoint, Control, EndStatus, StepOutput, run};

fn spec(json: &str) -> CampaignSpec {
    serde_json::from_str(json).expect("spec parses")
}

/// A short, cheap campaign: 0.5 s per step, 25 × 25 wear grid, fixed steps.
fn short(extra: &str) -> CampaignSpec {
    let base = r#"{"distance_m": 3000.0, "contact": {"fastsim_grid": [25, 25]},
        "wear": {"fixed_step_m": 1000.0},
        "simulation": {"time_per_step_s": 0.5, "settle_s": 0.5, "sample_dt_s": 0.01}}"#;
    let mut v: serde_json::Value = serde_json::from_str(base).unwrap();
    let e: serde_json::Value = serde_json::from_str(extra).unwrap();
    for (k, val) in e.as_object().unwrap() {
        match (v.get_mut(k), val) {
            (Some(serde_json::Value::Object(m)), serde_json::Value::Object(n)) => {
                for (kk, vv) in n {
                    m.insert(kk.clone(), vv.clone());
                }
            }
            _ => {
                v[k] = val.clone();
            }
        }
    }
    serde_json::from_value(v).unwrap()
}

fn collect(spec: &CampaignSpec, resume: Option<&Checkpoint>) -> (Vec<StepOutput>, EndStatus) {
    let mut out = Vec::new();
    let cancel = AtomicBool::new(false);
    let end = run(
        spec,
        resume,
        &mut |s| {
            out.push(s);
            Control::Continue
        },
        &cancel,
    )
    .expect("campaign runs");
    if resume.is_none() && out.len() > 1 {
        invariants::check(&out);
    }
    (out, end.status)
}

/// y (mm) of the largest cumulative depth of profile `name` at the last step.
fn peak_y(steps: &[StepOutput], name: &str) -> (f64, f64) {
    let d = &steps.last().unwrap().wear_distribution;
    let c = d.profiles.iter().find(|c| c.profile == name).unwrap();
    let (i, m) = c
        .depth_mm
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    (c.y_mm[i], *m)
}

#[test]
fn centred_tangent_running_wears_the_tread_symmetrically() {
    let s = short("{}");
    let (steps, status) = collect(&s, None);
    assert_eq!(status, EndStatus::Distance);
    assert_eq!(steps.len(), 4); // step 0 + 3 fixed steps of 1000 m
    for side in ["left", "right"] {
        let (y, d) = peak_y(&steps, side);
        assert!(d > 0.0, "{side}: some wear");
        // Tread: the S1002 flange is at y < −20 mm; centred running touches near the taping line.
        assert!(y.abs() < 15.0, "{side}: tread wear expected, peak at y = {y} mm");
    }
    // Symmetry of a centred wheelset on tangent track: left and right wear alike.
    let m = &steps.last().unwrap().metrics.wheels;
    let rel = (m.left.max_depth_mm - m.right.max_depth_mm).abs() / m.left.max_depth_mm;
    assert!(
        rel < 1e-6,
        "left {} vs right {}",
        m.left.max_depth_mm,
        m.right.max_depth_mm
    );
}

#[test]
fn curve_wears_the_flange_of_the_outer_wheel() {
    // Positive radius = curve to the left: the right wheel is outer and its flange runs
    // against the outer (right) rail.
    // 600 m in three steps: 300 m at 20 m/s without cant (200 mm cant deficiency) wears the
    // flange flank fast; the worn flank must stay a valid profile over the steps.
    let s = short(
        r#"{"rig": {"kind": "track", "curve_radius_m": 300.0, "cant_mm": 0.0}, "speed_m_s": 20.0,
            "distance_m": 600.0, "wear": {"fixed_step_m": 200.0}}"#,
    );
    let (steps, _) = collect(&s, None);
    let left_curve = steps.last().unwrap().metrics.wheels;
    let (yr, dr) = peak_y(&steps, "right");
    let (yl, dl) = peak_y(&steps, "left");
    assert!(
        yr < -20.0,
        "outer (right) wheel: flange wear expected, peak at y = {yr} mm"
    );
    assert!(
        yl > -20.0,
        "inner (left) wheel: tread wear expected, peak at y = {yl} mm"
    );
    assert!(dr > dl, "flange wear {dr} mm exceeds inner tread wear {dl} mm");
    // Mirror: a curve to the right wears the left flange.
    let s = short(
        r#"{"rig": {"kind": "track", "curve_radius_m": -300.0, "cant_mm": 0.0}, "speed_m_s": 20.0,
            "distance_m": 600.0, "wear": {"fixed_step_m": 200.0}}"#,
    );
    let (steps, _) = collect(&s, None);
    let (yl, _) = peak_y(&steps, "left");
    let (yr, _) = peak_y(&steps, "right");
    // Mirror symmetry of the model: the left wheel in the right curve wears like the right
    // wheel in the left curve.
    let right_curve = steps.last().unwrap().metrics.wheels;
    let m = |a: f64, b: f64| (a - b).abs() / b.abs();
    // To rounding: the mirrored runs differ in the last bits of the contact search and the
    // strip sums, and the step chain (elastic load split, free-spin and Newton iterations,
    // FASTSIM, wear, new profile) carries that to 3e-5 relative on the tread here; the flange
    // root of this 300 m curve at 20 m/s without cant, where the tool closes the worn flank, to
    // 4e-4 (measured); a real asymmetry (a sign or a side mixed up) is of order one.
    let (flange, tread) = (
        m(right_curve.left.max_depth_mm, left_curve.right.max_depth_mm),
        m(right_curve.right.max_depth_mm, left_curve.left.max_depth_mm),
    );
    println!("mirror: flange {flange:e}, tread {tread:e}");
    assert!(flange < 2e-3 && tread < 1e-4, "{flange} {tread}");
    assert!(yl < -20.0, "outer (left) wheel: flange wear, peak at {yl} mm");
    assert!(yr > -20.0, "inner (right) wheel: tread wear, peak at {yr} mm");
}

#[test]
fn zero_steps_leave_the_profiles_bit_identical() {
    let mut s = short("{}");
    s.simulation.max_steps = 0;
    let (steps, status) = collect(&s, None);
    assert_eq!(status, EndStatus::StepLimit);
    assert_eq!(steps.len(), 1);
    let w = s
        .wheel
        .load(railwear::profile::ProfileKind::Wheel, "wheel")
        .unwrap();
    let r = s.rail.load(railwear::profile::ProfileKind::Rail, "rail").unwrap();
    let p = &steps[0].profiles;
    assert_eq!(p[0].1.points(), w.points());
    assert_eq!(p[1].1.points(), w.points());
    assert_eq!(p[2].1.points(), r.points());
    assert_eq!(steps[0].metrics.wheels.left.max_depth_mm, 0.0);
}

#[test]
fn same_spec_twice_is_bit_identical_and_resume_matches() {
    let s = short(
        r#"{"simulation": {"irregularity_rms_mm": 0.5, "seed": 3, "time_per_step_s": 0.5, "settle_s": 0.5, "sample_dt_s": 0.01}}"#,
    );
    let (a, _) = collect(&s, None);
    let (b, _) = collect(&s, None);
    let ja: Vec<String> = a
        .iter()
        .map(|x| serde_json::to_string(&x.checkpoint).unwrap())
        .collect();
    let jb: Vec<String> = b
        .iter()
        .map(|x| serde_json::to_string(&x.checkpoint).unwrap())
        .collect();
    assert_eq!(ja, jb);
    assert_eq!(
        serde_json::to_string(&a.last().unwrap().metrics).unwrap(),
        serde_json::to_string(&b.last().unwrap().metrics).unwrap()
    );
    // Resume from the checkpoint of step 1 (through JSON, as the service stores it).
    let ck: Checkpoint = serde_json::from_str(&ja[1]).unwrap();
    let (c, status) = collect(&s, Some(&ck));
    assert_eq!(status, EndStatus::Distance);
    assert_eq!(c.first().unwrap().step, 2, "resuming does not repeat step 1");
    let jc: Vec<String> = c
        .iter()
        .map(|x| serde_json::to_string(&x.checkpoint).unwrap())
        .collect();
    assert_eq!(&ja[2..], &jc[..]);
}

#[test]
fn mass_is_density_times_volume() {
    let (steps, _) = collect(&short("{}"), None);
    let w = steps.last().unwrap().metrics.wheels.left;
    assert!(w.worn_volume_mm3 > 0.0);
    // Steel 7800 kg/m³ (wear::laws::STEEL_DENSITY_KG_M3); 1 mm³ = 1e-9 m³.
    let expect = 7800.0 * w.worn_volume_mm3 * 1e-9;
    assert!(
        (w.mass_loss_kg - expect).abs() <= 1e-12 * expect.abs().max(1e-30),
        "{} vs {expect}",
        w.mass_loss_kg
    );
}

#[test]
fn cancel_stops_between_steps() {
    let s = short("{}");
    let cancel = AtomicBool::new(false);
    let mut n = 0;
    let end = run(
        &s,
        None,
        &mut |_s| {
            n += 1;
            cancel.store(true, std::sync::atomic::Ordering::SeqCst);
            Control::Continue
        },
        &cancel,
    )
    .unwrap();
    assert_eq!(end.status, EndStatus::Cancelled);
    assert_eq!(n, 1);
    assert_eq!(end.steps, 0);
}

#[test]
fn validation_names_fields() {
    let cases = [
        (r#"{"distance_m": 0.0}"#, "distance_m"),
        (r#"{"speed_m_s": -3.0}"#, "speed_m_s"),
        (r#"{"wear": {"hardness_pa": 0.0}}"#, "wear.hardness_pa"),
        (
            r#"{"conditions": [{"share": 0.5}, {"share": 0.4}]}"#,
            "conditions",
        ),
        (
            r#"{"conditions": [{"share": 1.0}, {"share": -0.1}]}"#,
            "conditions[1].share",
        ),
        (
            r#"{"wear": {"k_table": [{"p_min_pa": 0.0, "p_max_pa": 1e9, "v_min_m_s": 0.0, "v_max_m_s": null, "k": 1e-4},
                {"p_min_pa": 1e9, "p_max_pa": 5e8, "v_min_m_s": 0.0, "v_max_m_s": null, "k": 1e-3}]}}"#,
            "wear.k_table[1].p_max_pa",
        ),
        (
            r#"{"contact": {"fastsim_grid": [1, 81]}}"#,
            "contact.fastsim_grid",
        ),
        // |R| ≤ 1 000 000 m (dynamics::model::MAX_CURVE_RADIUS_M), as the curving analysis.
        (
            r#"{"conditions": [{"share": 1.0, "curve_radius_m": -2e6}]}"#,
            "conditions[0].curve_radius_m",
        ),
        (
            r#"{"contact": {"flange_lubrication": {"friction": 0.1, "wear_factor": 0.0}}}"#,
            "contact.flange_lubrication.wear_factor",
        ),
        (
            r#"{"contact": {"flange_lubrication": {"friction": 5.0, "wear_factor": 0.1}}}"#,
            "contact.flange_lubrication.friction",
        ),
        (
            r#"{"contact": {"flange_lubrication": {"friction": 0.1, "wear_factor": 0.1, "from_contact_angle_rad": 1.6}}}"#,
            "contact.flange_lubrication.from_contact_angle_rad",
        ),
    ];
    for (json, field) in cases {
        let e = spec(json).validate().expect_err(json);
        assert_eq!(e.field, field, "{json}: {e}");
    }
    // Gaps in the k-table are rejected by the wear module, under `wear.`.
    let gap = r#"{"wear": {"k_table": [{"p_min_pa": 0.0, "p_max_pa": 1e9, "v_min_m_s": 0.0, "v_max_m_s": null, "k": 1e-4},
        {"p_min_pa": 2e9, "p_max_pa": null, "v_min_m_s": 0.0, "v_max_m_s": null, "k": 1e-3}]}}"#;
    let e = spec(gap).validate().expect_err("gap");
    assert!(e.field.starts_with("wear.k_table"), "{e}");
    // Unknown fields are errors.
    assert!(serde_json::from_str::<CampaignSpec>(r#"{"distnce_m": 3.0}"#).is_err());
    // The defaults are the paper's full-scale case.
    let d = CampaignSpec::default();
    assert_eq!((d.speed_m_s, d.distance_m), (52.0, 772.0));
    d.validate().unwrap();
}

#[test]
fn paper_full_scale_example_runs_end_to_end() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/paper-full-scale.json"
    ))
    .unwrap();
    let s = spec(&text);
    let (steps, status) = collect(&s, None);
    assert_eq!(status, EndStatus::Distance);
    let last = steps.last().unwrap();
    assert_eq!(last.distance_m, 772.0);
    assert!(last.metrics.wheels.left.max_depth_mm > 0.0);
    assert!(last.metrics.tan_gamma_e.get("3").copied().flatten().is_some());
}

#[test]
fn vehicle_spec_rejects_unknown_fields_and_scales_presets() {
    assert!(
        serde_json::from_str::<CampaignSpec>(r#"{"vehicle": {"preset": "full-scale", "bogus": 1}}"#).is_err()
    );
    let s = spec(r#"{"vehicle": {"preset": "full-scale", "scale": 5.0}}"#);
    assert_eq!(s.validate().unwrap().params.scale_alpha, 5.0);
    let e = spec(r#"{"vehicle": {"preset": "nope"}}"#).validate().unwrap_err();
    assert_eq!(e.field, "vehicle.preset");
}

#[test]
fn normalised_spec_round_trips_through_json() {
    // The service stores the spec with defaults filled in and runs it later from that JSON.
    for text in [
        "{}".to_string(),
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/regional-100000km.json"
        ))
        .unwrap(),
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/paper-roller-rig-1-5.json"
        ))
        .unwrap(),
    ] {
        let s = spec(&text);
        let v = serde_json::to_value(&s).unwrap();
        let back: CampaignSpec = serde_json::from_value(v).unwrap();
        assert_eq!(back, s);
    }
}

/// The rail's exposure is a physical input, independent of the distance asked for: a 2 km run
/// is a prefix of a 3 km one, bit for bit, the rail included. And the rail's wear per step is
/// linear in its passages: twice the axles per passage doubles it, twice the line length halves
/// it (the laws are linear in the sliding distance, and with fixed steps the wheels and the
/// dynamics do not see the rail's few passages).
#[test]
fn rail_wear_does_not_depend_on_the_distance_asked_for() {
    let rail_depth = |steps: &[StepOutput], k: usize| steps[k].metrics.rail.unwrap().max_depth_mm;
    let (long, _) = collect(&short("{}"), None);
    let (prefix, _) = collect(&short(r#"{"distance_m": 2000.0}"#), None);
    assert_eq!(prefix.len(), 3);
    for k in 0..3 {
        assert_eq!(
            serde_json::to_string(&prefix[k].checkpoint).unwrap(),
            serde_json::to_string(&long[k].checkpoint).unwrap(),
            "step {k}"
        );
    }
    let base = rail_depth(&long, 1);
    assert!(base > 0.0);
    let (axles, _) = collect(
        &short(r#"{"distance_m": 1000.0, "rig": {"kind": "track", "axles_per_passage": 8}}"#),
        None,
    );
    let (line, _) = collect(
        &short(r#"{"distance_m": 1000.0, "rig": {"kind": "track", "line_length_m": 200000}}"#),
        None,
    );
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    println!(
        "rail depth after 1 km: {base:e} mm; 8 axles {:e}; 200 km line {:e}",
        rail_depth(&axles, 1),
        rail_depth(&line, 1)
    );
    assert!(rel(rail_depth(&axles, 1), 2.0 * base) < 1e-9);
    assert!(rel(rail_depth(&line, 1), 0.5 * base) < 1e-9);
}

/// `simulation.max_steps` is a stop the user chose: the run ends there without error.
#[test]
fn max_steps_ends_the_run_as_asked() {
    let mut s = short("{}");
    s.simulation.max_steps = 1;
    let (steps, status) = collect(&s, None);
    assert_eq!(status, EndStatus::StepLimit);
    assert_eq!(steps.len(), 2);
}
