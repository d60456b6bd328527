//! Two-point elastic contact and steady curving: the contact set of the table (each contact
//! interpolated with itself, never across a jump), the wheelset-contact analysis against
//! CONTACT's Manchester benchmark case, worn (conformal) profiles, and the steady-curving
//! analysis against the quasi-static balance of a curve.

mod common;

use railwear::dynamics::analysis::{CurvingRequest, WheelsetContactRequest};
use railwear::geometry::{GeometrySetup, RailInclination, contact_table};
use railwear::profile::builtin::builtin;
use railwear::profile::source::ProfileSource;

fn file(name: &str) -> Option<ProfileSource> {
    let path = common::reference_dir()?.join("profiles").join(name);
    Some(ProfileSource::from_cli(path.to_str().unwrap(), false, false).unwrap())
}

/// S1002 on UIC60 1:40: the right wheel's lowest contact jumps from the tread (y_w ≈ −17 mm) to
/// the flange root (≈ −29 mm) near y = −5.1 mm. Between the two rows of the jump, every contact
/// of the interpolated set lies within 1.5 mm of a contact of one of the rows: no contact point
/// where nothing touches (y_w ≈ −25 mm), which a blend of the lowest contacts would give.
#[test]
fn the_contact_set_is_never_interpolated_across_a_jump() {
    let w = builtin("S1002").unwrap();
    let r = builtin("UIC60-1:40").unwrap();
    let mut setup = GeometrySetup::default();
    setup.support.rail_inclination = RailInclination::None;
    let t = contact_table(&w, &w, &r, &setup).unwrap();
    // The row pair with the largest jump of the right wheel's lowest contact.
    let jumps = (0..t.len() - 1).map(|i| {
        (
            i,
            (t.right.contact_y_wheel_mm[i + 1] - t.right.contact_y_wheel_mm[i]).abs(),
        )
    });
    let (i, jump) = jumps.max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    println!(
        "largest jump {jump:.2} mm between y = {} and {} mm",
        t.y_mm[i],
        t.y_mm[i + 1]
    );
    assert!(jump > 5.0, "the table has its contact jump");
    let rows: Vec<f64> = t.right.patches[i]
        .iter()
        .chain(&t.right.patches[i + 1])
        .map(|p| p.contact_y_wheel_mm)
        .collect();
    for k in 1..10 {
        let y = t.y_mm[i] + (t.y_mm[i + 1] - t.y_mm[i]) * k as f64 / 10.0;
        let set = t.patches_at(false, y).unwrap();
        assert!(set.len() >= 2, "tread and flange both in the set at y = {y}");
        for p in &set {
            let near = rows
                .iter()
                .map(|&r| (r - p.contact_y_wheel_mm).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 1.5,
                "y {y}: contact at y_w = {} mm is no row's contact",
                p.contact_y_wheel_mm
            );
        }
        // The old single-point blend lies between the two: far from both.
        let blend = t.at(y).unwrap().right.contact_y_wheel_mm;
        let near = rows
            .iter()
            .map(|&r| (r - blend).abs())
            .fold(f64::INFINITY, f64::min);
        if (4..=6).contains(&k) {
            assert!(
                near > 2.0,
                "the lowest-point blend {blend} is where nothing touches"
            );
        }
    }
}

/// CONTACT's Manchester benchmark case (eve70a/CONTACT examples, MBench_S1002_v3 on
/// MBench_UIC60_v3, y = 0, vertical load 10 kN; CONTACT's non-Hertzian result: about 10.0 kN
/// normal, contact at y_r ≈ −8.7 mm on the rail, p_max ≈ 338 MPa). Hertz per patch lands at:
/// total normal 10.0 kN, the main tread patch's p_max 335 MPa at y_r = −7.3 mm, and a second
/// patch of 1.7 kN toward the gauge corner (the load-weighted position −9.13 mm). Tolerances: 1 % on the total (statics), 3 % on p_max, 2 mm on the main patch's
/// position and 0.5 mm on the weighted one.
#[test]
fn manchester_benchmark_at_the_centre_against_contact() {
    let (Some(wheel), Some(rail)) = (file("MBench_S1002_v3.prw"), file("MBench_UIC60_v3.prr")) else {
        return;
    };
    let mut r = WheelsetContactRequest::new(0.0, 10e3);
    r.wheel = wheel;
    r.rail = rail;
    r.wheel_radius_mm = Some(460.0); // CONTACT's nominal radius in case A-2.2
    let rep = r.run().unwrap();
    for side in [&rep.left, &rep.right] {
        let total: f64 = side.patches.iter().map(|p| p.normal_n).sum();
        let main = &side.patches[0];
        let weighted: f64 = side
            .patches
            .iter()
            .map(|p| p.normal_n * p.contact_y_rail_mm)
            .sum::<f64>()
            / total;
        println!(
            "N {total:.0} N, main {:.0} N at y_r {:.2} mm, pmax {:.1} MPa, weighted y_r {weighted:.2} mm, {} patches",
            main.normal_n,
            main.contact_y_rail_mm,
            main.p_max_pa * 1e-6,
            side.patches.len()
        );
        assert!((total / 10.0e3 - 1.0).abs() < 0.01, "{total}");
        assert!((main.p_max_pa / 338e6 - 1.0).abs() < 0.03, "{}", main.p_max_pa);
        assert!((main.contact_y_rail_mm + 8.7).abs() < 2.0);
        assert!((weighted + 8.7).abs() < 0.5, "{weighted}");
        assert!((side.vertical_force_n - 10e3).abs() < 10.0);
    }
    // Mirror symmetry of the centred wheelset.
    assert!((rep.left.lateral_force_n + rep.right.lateral_force_n).abs() < 1e-6 * 1e4);
}

/// A measured worn wheel (CONTACT's worn_high_mileage.prw): conformal and hollow parts must not
/// fail the contact model; every patch is a finite ellipse at any shift across the range.
#[test]
fn a_worn_wheel_never_fails_the_contact_model() {
    let Some(worn) = file("worn_high_mileage.prw") else {
        return;
    };
    for y in [-8.0, -5.0, -2.5, 0.0, 2.5, 5.0, 8.0] {
        let mut r = WheelsetContactRequest::new(y, 60e3);
        r.wheel = worn.clone();
        let rep = r.run().unwrap_or_else(|e| panic!("y {y}: {e}"));
        for side in [&rep.left, &rep.right] {
            assert!(!side.patches.is_empty());
            for p in &side.patches {
                assert!(
                    p.a_mm > 0.0 && p.b_mm > 0.0 && p.p_max_pa.is_finite(),
                    "y {y}: {p:?}"
                );
            }
            assert!((side.vertical_force_n - 60e3).abs() < 0.01 * 60e3, "y {y}");
        }
    }
}

/// Steady curving against the quasi-static balance of a curve: in the steady state the lateral
/// forces of the rails on the four wheels carry the bogie's unbalanced lateral acceleration,
/// Σ Y = 2·m_axle·a_cd (a_cd = V²/R·cos θ − g·sin θ), and each wheelset's wheels carry
/// 2Q·(cos θ + V²/(gR)·sin θ) with the outer one loaded more by 2ΔQ, ΔQ = Q·a_cd·h/(g·l0). A left
/// curve (R > 0) pushes the wheelsets outward (y < 0), and the mirror curve mirrors the result.
#[test]
fn steady_curving_carries_the_unbalanced_acceleration() {
    let rep = CurvingRequest::new(3000.0, 50.0, 40.0).run().unwrap();
    assert!(rep.steady, "settled");
    let p = railwear::dynamics::VehicleParams::full_scale();
    let m_axle = p.axle_load_mass_kg;
    let a = rep.unbalanced_acceleration_m_s2;
    let sum_y: f64 = rep
        .wheelsets
        .iter()
        .map(|w| w.left.lateral_force_n + w.right.lateral_force_n)
        .sum();
    println!(
        "cant deficiency {:.1} mm, a = {a:.4} m/s²: ΣY = {sum_y:.1} N vs {:.1} N",
        rep.cant_deficiency_mm,
        -2.0 * m_axle * a
    );
    // The rails push the bogie toward the curve centre (+y for a left curve): ΣY = +2·m·a.
    assert!(
        (sum_y - 2.0 * m_axle * a).abs() < 0.01 * 2.0 * m_axle * a,
        "{sum_y}"
    );
    let cd = 40.0f64.powi(2) * 1505.0 / (9.81 * 3000.0) - 50.0;
    assert!((rep.cant_deficiency_mm - cd).abs() < 1e-6);
    for w in &rep.wheelsets {
        assert!(
            w.lateral_displacement_mm < 0.0,
            "pushed outward: {}",
            w.lateral_displacement_mm
        );
        assert!(
            w.right.vertical_force_n > w.left.vertical_force_n,
            "outer wheel loaded more"
        );
    }
    // Mirror curve.
    let m = CurvingRequest::new(-3000.0, 50.0, 40.0).run().unwrap();
    for (a, b) in rep.wheelsets.iter().zip(&m.wheelsets) {
        assert!((a.lateral_displacement_mm + b.lateral_displacement_mm).abs() < 1e-3);
        assert!((a.angle_of_attack_mrad + b.angle_of_attack_mrad).abs() < 1e-3);
        assert!((a.right.vertical_force_n - b.left.vertical_force_n).abs() < 1e-3 * a.right.vertical_force_n);
    }
}

/// In a tight curve the leading wheelset's outer wheel runs on its flange: a patch with a
/// contact angle above 0.35 rad carries load, and its Y/Q exceeds the trailing wheels'. For a
/// wheel on one patch of angle δ with a tangential force F (|F| ≤ μN), the statics give
/// Y/Q = (tan δ − F/N)/(1 + (F/N)·tan δ) — at most (tan δ + μ)/(1 − μ·tan δ) (Nadal's relation
/// with the friction reversed), which bounds it for μ = 0.3.
#[test]
fn tight_curve_puts_the_leading_outer_wheel_on_its_flange() {
    let rep = CurvingRequest::new(600.0, 0.0, 20.0).run().unwrap();
    let lead = &rep.wheelsets[0];
    let outer = &lead.right;
    let flange = outer
        .patches
        .iter()
        .find(|p| p.contact_angle_rad > 0.35)
        .expect("a flange patch");
    println!(
        "leading outer wheel: Y/Q {:.3}, flange patch N {:.0} N at δ {:.3} rad, {} patches",
        outer.y_over_q,
        flange.normal_n,
        flange.contact_angle_rad,
        outer.patches.len()
    );
    for (k, w) in rep.wheelsets.iter().enumerate() {
        println!(
            "wheelset {}: Y/Q left {:.3}, right {:.3}",
            k + 1,
            w.left.y_over_q,
            w.right.y_over_q
        );
    }
    // The leading outer wheel flanges harder than either wheel of the trailing wheelset.
    let trailing = &rep.wheelsets[1];
    assert!(outer.y_over_q > trailing.left.y_over_q.max(trailing.right.y_over_q));
    let t = flange.contact_angle_rad.tan();
    assert!(outer.y_over_q > 0.1 && outer.y_over_q < (t + 0.3) / (1.0 - 0.3 * t));
}

/// `railwear wheelset-contact` prints the JSON of the library's report, and `POST
/// /analyses/wheelset-contact` / `/analyses/curving` answer the same; bad values name their
/// field with 422 (never 500) and the CLI exits 2 naming the flag.
#[tokio::test]
async fn cli_and_http_answer_like_the_library() {
    let (code, out, err) = common::run_cli(&[
        "wheelset-contact",
        "--y-mm",
        "-5.5",
        "--yaw-mrad",
        "-2",
        "--vertical-load-n",
        "70000",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mut req = WheelsetContactRequest::new(-5.5, 70e3);
    req.yaw_mrad = -2.0;
    let lib = req.run().unwrap();
    assert_eq!(
        v["right"]["patches"].as_array().unwrap().len(),
        lib.right.patches.len()
    );
    let n = v["right"]["patches"][0]["normal_n"].as_f64().unwrap();
    assert!((n / lib.right.patches[0].normal_n - 1.0).abs() < 1e-12);
    for k in ["roll_rad", "approach_mm"] {
        assert!(v[k].is_number(), "{k}");
    }
    for k in [
        "normal_n",
        "contact_angle_rad",
        "contact_y_wheel_mm",
        "contact_y_rail_mm",
        "penetration_mm",
        "a_mm",
        "b_mm",
        "p_max_pa",
        "fx_n",
        "fy_n",
        "mz_nmm",
    ] {
        assert!(v["left"]["patches"][0][k].is_number(), "{k}");
    }
    let (code, _, err) = common::run_cli(&["wheelset-contact", "--y-mm", "0", "--vertical-load-n", "-5"]);
    assert_eq!(code, 2);
    assert!(err.contains("--vertical-load-n"), "{err}");
    let (code, _, err) = common::run_cli(&["wheelset-contact", "--y-ws-mm", "1", "--vertical-load-n", "1e4"]);
    assert_eq!(code, 2);
    assert!(err.contains("roll"), "{err}");

    let base = common::serve_app().await;
    let (status, v) = common::post_json(
        &format!("{base}/analyses/wheelset-contact"),
        r#"{"y_mm": -5.5, "yaw_mrad": -2, "vertical_load_n": 70000}"#,
    )
    .await;
    assert_eq!(status, 200, "{v}");
    assert_eq!(
        v["right"]["patches"].as_array().unwrap().len(),
        lib.right.patches.len()
    );
    let (status, v) = common::post_json(
        &format!("{base}/analyses/curving"),
        r#"{"curve_radius_m": 1000, "cant_mm": 100, "speed_m_s": 25, "duration_s": 3}"#,
    )
    .await;
    assert_eq!(status, 200, "{v}");
    assert_eq!(v["wheelsets"].as_array().unwrap().len(), 2);
    assert!(v["wheelsets"][0]["left"]["y_over_q"].is_number());
    for (url, body, field) in [
        (
            "wheelset-contact",
            r#"{"y_mm": 40, "vertical_load_n": 1e4}"#,
            "y_mm",
        ),
        ("wheelset-contact", r#"{"y_mm": 0}"#, "vertical_load_n"),
        (
            "wheelset-contact",
            r#"{"y_mm": 1, "y_ws_mm": 1, "roll_mrad": 0, "vertical_load_n": 1e4}"#,
            "y_ws_mm",
        ),
        (
            "wheelset-contact",
            r#"{"y_ws_mm": 1, "vertical_load_n": 1e4}"#,
            "roll_mrad",
        ),
        ("wheelset-contact", r#"{"vertical_load_n": 1e4}"#, "y_mm"),
        (
            "wheelset-contact",
            r#"{"y_mm": 0, "vertical_load_n": 1e4, "pitch": "fast"}"#,
            "pitch",
        ),
        (
            "wheelset-contact",
            r#"{"y_mm": 0, "vertical_load_n": 1e4, "pitch": 60}"#,
            "pitch",
        ),
        (
            "wheelset-contact",
            r#"{"y_mm": 0, "vertical_load_n": 1e4, "creep": "magic"}"#,
            "creep",
        ),
        (
            "curving",
            r#"{"curve_radius_m": 5, "speed_m_s": 20}"#,
            "curve_radius_m",
        ),
        // Beyond api/openapi.yaml's ±1 000 000 m (straight track has no radius).
        (
            "curving",
            r#"{"curve_radius_m": -1e300, "speed_m_s": 20}"#,
            "curve_radius_m",
        ),
        (
            "curving",
            r#"{"curve_radius_m": 1000001, "speed_m_s": 20}"#,
            "curve_radius_m",
        ),
        (
            "curving",
            r#"{"curve_radius_m": 500, "speed_m_s": 20, "cant_mm": -10}"#,
            "cant_mm",
        ),
        (
            "curving",
            r#"{"curve_radius_m": 500, "speed_m_s": 20, "gauge": 1}"#,
            "gauge",
        ),
    ] {
        let (status, v) = common::post_json(&format!("{base}/analyses/{url}"), body).await;
        assert!((400..500).contains(&status), "{body}: {status} {v}");
        let e = &v["error"];
        assert!(
            e["field"].as_str().unwrap_or("").contains(field)
                || e["message"].as_str().unwrap().contains(field),
            "{body}: {v}"
        );
    }
}

/// The wheelset spins freely (no traction or braking torque): its longitudinal creep forces have
/// no net torque about the axle, Σ Fx·r ≈ 0 over the patches of both wheels. On S1002/UIC60 1:40
/// at the centre each wheel touches at two points of different rolling radius, so the patches
/// must slip against each other (Fx of opposite signs), and in a curve the wheelset shifts to
/// roll on different radii: both are checked against the largest patch torque.
#[test]
fn the_free_spin_leaves_no_net_torque_on_the_axle() {
    use railwear::dynamics::adapters::{ContactCreep, CreepLaw, TableGeometry, geometry_setup};
    use railwear::dynamics::{Configuration, Model, Track, VehicleParams};
    let p = VehicleParams::full_scale();
    let setup = geometry_setup(&p, Track::Tangent);
    let w = builtin("S1002").unwrap();
    let r = builtin("UIC60-1:40").unwrap();
    let t = contact_table(&w, &w, &r, &setup).unwrap();
    let g = TableGeometry::from_setup(&t, &setup).unwrap();
    for (track, y_mm) in [
        (Track::Tangent, 0.0),
        (
            Track::Curve {
                radius_m: 1500.0,
                cant_rad: 0.0,
            },
            -4.0,
        ),
    ] {
        let law = ContactCreep::new(CreepLaw::She.model(40.0).unwrap(), &p).unwrap();
        let m = Model::new(p.clone(), g.clone(), law, track, Configuration::Bogie, None).unwrap();
        let mut x = vec![0.0; 12];
        x[0] = y_mm * 1e-3;
        let c = m.wheel_contacts(40.0, 0.0, &x).unwrap();
        let ws = &c[..2];
        let torque: f64 = ws
            .iter()
            .flat_map(|w| &w.patches)
            .map(|p| p.forces.fx_n * p.contact.rolling_radius_m)
            .sum();
        let largest = ws
            .iter()
            .flat_map(|w| &w.patches)
            .map(|p| (p.forces.fx_n * p.contact.rolling_radius_m).abs())
            .fold(0.0, f64::max);
        let patches: usize = ws.iter().map(|w| w.patches.len()).sum();
        println!(
            "{track:?} y {y_mm} mm: {patches} patches, net torque {torque:.2} N·m, largest {largest:.1} N·m, spin radius {:.6} m",
            ws[0].spin_radius_m
        );
        assert!(largest > 100.0, "the patches carry longitudinal forces");
        assert!(torque.abs() < 1e-3 * largest, "net torque {torque} vs {largest}");
        if y_mm == 0.0 {
            assert_eq!(patches, 4, "two points per wheel at the centre");
            let fx: Vec<f64> = ws[0].patches.iter().map(|p| p.forces.fx_n).collect();
            assert!(
                fx[0] * fx[1] < 0.0,
                "the two patches of a wheel slip against each other: {fx:?}"
            );
        }
    }
}

/// An unpowered wheelset rolls freely in flange contact too: the net torque of its creep
/// forces about the axle, Σ Fx·r over both wheels' patches, vanishes to 1e-3 of the largest
/// patch torque in the steady state of tight curves, where the flange patch rolls on a radius
/// several mm larger than the tread's and the patches saturate (R = −600 m / 120 mm / 22 m/s is
/// the curved-line example's sharpest condition; R = 300 m at 15 m/s without cant puts the
/// leading outer wheel hard on its flange).
#[test]
fn the_wheelset_rolls_freely_in_flange_contact() {
    for (r_m, cant, v) in [(-600.0, 120.0, 22.0), (300.0, 0.0, 15.0), (-1000.0, 100.0, 28.0)] {
        let rep = CurvingRequest::new(r_m, cant, v).run().unwrap();
        let mut flange = false;
        for (k, ws) in rep.wheelsets.iter().enumerate() {
            let patches: Vec<_> = ws.left.patches.iter().chain(&ws.right.patches).collect();
            let torque: f64 = patches.iter().map(|p| p.fx_n * p.rolling_radius_mm * 1e-3).sum();
            let largest = patches
                .iter()
                .map(|p| (p.fx_n * p.rolling_radius_mm * 1e-3).abs())
                .fold(0.0, f64::max);
            let (rmin, rmax) = patches.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
                (a.min(p.rolling_radius_mm), b.max(p.rolling_radius_mm))
            });
            flange |= patches.iter().any(|p| p.contact_angle_rad.abs() > 0.35);
            println!(
                "R {r_m} m wheelset {}: net {torque:.3} N·m of {largest:.1} N·m, spin radius {:.3} mm in {rmin:.3}…{rmax:.3}",
                k + 1,
                ws.spin_radius_mm
            );
            // The leading wheelset steers against the rails; the trailing one can run nearly
            // radial in a mild curve (27 N·m at R = −1000 m), so only the leader must carry them.
            if k == 0 {
                assert!(largest > 100.0, "R {r_m}: the patches carry longitudinal forces");
            }
            assert!(
                torque.abs() <= 1e-3 * largest,
                "R {r_m} wheelset {}: net torque {torque} N·m vs largest {largest} N·m",
                k + 1
            );
        }
        if r_m.abs() <= 600.0 {
            assert!(flange, "R {r_m}: a flange patch (δ > 0.35 rad) carries load");
        }
    }
}
