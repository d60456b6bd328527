//! `wheelset-contact` against CONTACT's Manchester benchmark case A-2.2 (eve70a/CONTACT
//! examples/mbench_a22_*; Shackleton & Iwnicki 2008, VSD 46(1-2):129-149), read from
//! `../shared/reference/contact`: 21 positions of the wheelset centre Y = 0 : 0.5 : 10 mm with
//! CONTACT's prescribed roll, yaw and pitch rate (from the `.inp` files), both wheels compared
//! with CONTACT's reference output (`.ref_out`, exact non-Hertzian theory), and Tγ once more
//! with railwear's free-rolling pitch.
//!
//! The comparison is `railwear::validate::mbench` (the report's own rows, so this test and
//! docs/VALIDATION.md cannot disagree). Tolerances (the module's docs): normal force 5 %; lateral
//! force 10 % or 300 N where it is under 3 kN; Tγ 15 % tread, 20 % flange; contact position
//! 0.5 mm outside the jump zone Y 4.5–6.5 mm; angle, p_max and creepages as the report states.
//! Where Hertz + FASTSIM does not reach a tolerance, `mbench::REACHED` names the bound reached and
//! why: such a row deviates, and one beyond its bound fails.

mod common;

use railwear::profile::source::ProfileSource;

/// A-2.2's wheel and rail (the benchmark's S1002 and UIC60 1:40 files) and its 21 inputs.
fn case(dir: &std::path::Path) -> (ProfileSource, ProfileSource, Vec<mbench::A22Input>) {
    let src = |n: &str| {
        ProfileSource::from_cli(dir.join("profiles").join(n).to_str().unwrap(), false, false).unwrap()
    };
    let inp = std::fs::read_to_string(dir.join("contact/mbench_a22_left.inp")).unwrap();
    (
        src("MBench_S1002_v3.prw"),
        src("MBench_UIC60_v3.prr"),
        mbench::parse_inp(&inp),
    )
}

use railwear::dynamics::analysis::wheelset_contact::Pitch;
use railwear::validate::{Context, Status, mbench};

#[test]
fn manchester_a22_both_wheels_at_all_positions() {
    let Some(dir) = common::reference_dir() else {
        return;
    };
    let ctx = Context::new(&dir, true, true).unwrap();
    let c = mbench::compare(&ctx);
    for r in &c.rows {
        println!(
            "{:?} {} | {} | {} | {}",
            r.status, r.id, r.railwear, r.reference, r.note
        );
    }
    let failed: Vec<_> = c
        .failures()
        .map(|r| format!("{}: {} vs {}", r.id, r.railwear, r.reference))
        .collect();
    assert!(failed.is_empty(), "outside tolerance: {failed:#?}");
    // Every quantity of both wheels has its row over the positions, and the forces and Tγ are
    // compared at all 21 (the others outside the jump zone, 16).
    for wheel in ["left", "right"] {
        for (q, n) in [
            ("normal", 21),
            ("lateral", 21),
            ("tgamma", 21),
            ("tgamma_free", 21),
            ("position", 16),
            ("angle", 16),
            ("pmax", 16),
            ("xi", 16),
            ("eta", 16),
            ("spin", 16),
        ] {
            let id = format!("mbench_a22/{wheel}_{q}");
            let row = c
                .rows
                .iter()
                .find(|r| r.id == id)
                .unwrap_or_else(|| panic!("no row {id}"));
            // Positions taken out into rows of their own (REACHED), among those compared.
            let reached = (0..=20)
                .map(|k| f64::from(k) * 0.5)
                .filter(|y| n == 21 || !(4.5..=6.5).contains(y))
                .filter(|y| {
                    mbench::REACHED
                        .iter()
                        .any(|e| (e.0..=e.1).contains(y) && (e.2 == wheel || e.2 == "both") && e.3 == q)
                })
                .count();
            assert!(
                row.what.contains(&format!("{} positions", n - reached)),
                "{id}: {}",
                row.what
            );
            assert_eq!(row.status, Status::Pass, "{id}");
        }
    }
    // Each deviation is one of REACHED's, within its bound.
    for r in c.rows.iter().filter(|r| r.status == Status::Deviates) {
        assert!(r.note.starts_with("reached "), "{}: {}", r.id, r.note);
    }
}

/// The free-rolling pitch that railwear's campaigns use, against CONTACT's prescribed one: the
/// spin radius r_e = V/Ω found by `--pitch free` leaves no net torque about the axle, and it is
/// within 0.5 % of CONTACT's (−V/VPITCH) at every position (CONTACT's pitch rates come from its
/// own solution; the codes' creep forces on the flange differ by a few %, and with them the
/// torque balance).
#[test]
fn the_free_pitch_is_near_contacts_and_leaves_no_torque() {
    let Some(dir) = common::reference_dir() else {
        return;
    };
    let (wheel, rail, inputs) = case(&dir);
    assert_eq!(inputs.len(), 21);
    for i in &inputs {
        let rep = mbench::run_case(i, Pitch::Free, &wheel, &rail).unwrap();
        let contact_re = i.vs_mm_s / -i.vpitch;
        println!(
            "Y {:4.1} mm: r_e {:.3} mm (CONTACT {:.3}), torque {:.2e} N·m",
            i.y_mm, rep.spin_radius_mm, contact_re, rep.spin_torque_nm
        );
        assert!(
            (rep.spin_radius_mm / contact_re - 1.0).abs() < 0.005,
            "Y {}: r_e {} against CONTACT's {contact_re}",
            i.y_mm,
            rep.spin_radius_mm
        );
        let scale: f64 = [&rep.left, &rep.right]
            .iter()
            .flat_map(|w| w.patches.iter())
            .map(|p| (p.fx_n * p.rolling_radius_mm * 1e-3).abs())
            .fold(1.0, f64::max);
        assert!(
            rep.spin_torque_nm.abs() <= 1e-3 * scale,
            "Y {}: torque {}",
            i.y_mm,
            rep.spin_torque_nm
        );
    }
}

/// The spin creepage takes the contact angle to the wheelset axle: the wheel spins about its
/// axle, so the spin about the contact normal is Ω·sin δ_axle (Kalker 1990, §1.4; CONTACT's
/// CPHI). On the left wheel's tread at Y = 7…10 mm the wheelset's roll (CONTACT's ROLL, −5 to
/// −11 mrad) is as large as the tread's own angle, and the track-plane angle gives half of
/// CONTACT's spin (0.024 against 0.049 /m at Y = 10 mm). The prescribed kinematics are CONTACT's
/// (its Y, roll, yaw and VPITCH), so the two spins are one formula on two geometries: within
/// 10 %, the report's spin tolerance.
#[test]
fn the_spin_takes_the_angle_to_the_axle() {
    let Some(dir) = common::reference_dir() else {
        return;
    };
    let (wheel, rail, inputs) = case(&dir);
    let read = |n: &str| std::fs::read_to_string(dir.join("contact").join(n)).unwrap();
    let refs = [
        mbench::parse_ref_out(&read("mbench_a22_left.ref_out")),
        mbench::parse_ref_out(&read("mbench_a22_right.ref_out")),
    ];
    let mut checked = 0;
    for (k, i) in inputs.iter().enumerate().filter(|(_, i)| i.y_mm >= 7.0) {
        let rep = mbench::run_case(i, Pitch::Rate(i.vpitch), &wheel, &rail).unwrap();
        let [left, _] = mbench::pairs(i, &rep, &rep, [&refs[0][k], &refs[1][k]]);
        assert!(!left.flange, "Y {}: the left wheel is on its tread", i.y_mm);
        let (ours, contact) = left.spin_per_m;
        println!(
            "Y {:4.1} mm: left spin {ours:.4} /m, CONTACT {contact:.4} /m",
            i.y_mm
        );
        assert!(
            (ours / contact - 1.0).abs() <= 0.10,
            "Y {}: left tread spin {ours} /m against CONTACT's {contact} /m",
            i.y_mm
        );
        checked += 1;
    }
    assert_eq!(checked, 7, "positions Y = 7 … 10 mm");
}
