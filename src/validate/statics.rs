//! Statics checks: the two-point split of one wheel worked by hand, and the steady-curving
//! balance of a bogie in a curve (the lateral forces of the rails carry the unbalanced
//! lateral acceleration). Neither needs reference files: the references are hand statics.

use super::{Comparison, Figure, Series, Style, f};
use crate::dynamics::VehicleParams;
use crate::dynamics::analysis::CurvingRequest;
use crate::dynamics::wheel::two_point_split;

/// Q 80 kN, Y 30 kN, flange angle 70°, no tangential forces: N2 = Y/sin δ2 = 31.9 kN,
/// N1 = Q − N2·cos δ2 = 69.1 kN.
pub fn two_point() -> Comparison {
    let mut c = Comparison::new(
        "two_point",
        "Two-point contact: the split worked by hand",
        "One wheel under Q = 80 kN on a tread patch (δ1 = 0) and a flange patch (δ2 = 70°), no \
         tangential forces; railwear's elastic two-point solve (one shared approach, Hertz per \
         patch) with the flange gap bisected until the wheel's lateral force is Y = 30 kN.",
    );
    let (q, y, d2) = (80e3, 30e3, 70f64.to_radians());
    let hand_n2 = y / d2.sin();
    let hand_n1 = q - hand_n2 * d2.cos();
    let src = "hand statics: N2 = Y/sin δ2, N1 = Q − N2·cos δ2 (docs/analyses.md, Validation figures)";
    match two_point_split(q, y, d2) {
        Err(e) => c.row(
            "error",
            "two-point solve",
            e.to_string(),
            "—",
            src,
            "—",
            "—",
            false,
        ),
        Ok(s) => {
            for (id, what, ours, hand) in [
                ("n2", "flange normal force N2, kN", s.n2_n, hand_n2),
                ("n1", "tread normal force N1, kN", s.n1_n, hand_n1),
            ] {
                c.row(
                    id,
                    what,
                    f(ours * 1e-3, 2),
                    f(hand * 1e-3, 2),
                    src,
                    "0.1 kN",
                    "the figure's printed digit (31.9 / 69.1 kN)",
                    (ours - hand).abs() < 100.0,
                );
            }
            c.row(
                "q",
                "vertical balance Σ N·cos δ, kN",
                f(s.fz_n * 1e-3, 3),
                f(q * 1e-3, 3),
                "the load Q",
                "1e-6 relative",
                "the solve's balance (Newton to convergence)",
                (s.fz_n - q).abs() < 1e-6 * q,
            );
            c.figures.push(Figure {
                name: "two_point".into(),
                title: "Two-point split: normal forces".into(),
                x_label: "patch (1 tread, 2 flange)".into(),
                y_label: "normal force, kN".into(),
                series: vec![
                    Series {
                        label: "railwear".into(),
                        style: Style::Markers,
                        points: vec![(1.0, s.n1_n * 1e-3), (2.0, s.n2_n * 1e-3)],
                    },
                    Series {
                        label: "hand statics".into(),
                        style: Style::Line,
                        points: vec![(1.0, hand_n1 * 1e-3), (2.0, hand_n2 * 1e-3)],
                    },
                ],
            });
        }
    }
    c
}

/// R 3000 m, cant 50 mm, 40 m/s (the full-scale vehicle): Σ Y = 2·m_axle·a_cd within 1 %.
pub fn steady_curving() -> Comparison {
    let mut c = Comparison::new(
        "steady_curving",
        "Steady curving: the quasi-static balance",
        "The full-scale bogie on a left curve R = 3000 m with 50 mm cant at 40 m/s, run until \
         steady (`railwear curving`). In the steady state the rails' lateral forces on the four \
         wheels carry the unbalanced lateral acceleration: Σ Y = 2·m_axle·a_cd, \
         a_cd = V²/R·cos θ − g·sin θ.",
    );
    let src = "quasi-static balance of a curve: Σ Y = 2·m_axle·a_cd";
    let rep = match CurvingRequest::new(3000.0, 50.0, 40.0).run() {
        Ok(r) => r,
        Err(e) => {
            c.row(
                "error",
                "steady curving",
                e.to_string(),
                "—",
                src,
                "—",
                "—",
                false,
            );
            return c;
        }
    };
    let m_axle = VehicleParams::full_scale().axle_load_mass_kg;
    let a = rep.unbalanced_acceleration_m_s2;
    let want = 2.0 * m_axle * a;
    let sum_y: f64 = rep
        .wheelsets
        .iter()
        .map(|w| w.left.lateral_force_n + w.right.lateral_force_n)
        .sum();
    c.row(
        "sum_y",
        format!("Σ Y over the four wheels, kN (a_cd = {} m/s²)", f(a, 4)),
        f(sum_y * 1e-3, 3),
        f(want * 1e-3, 3),
        src,
        "1 %",
        "the dynamics' settling tolerance and the creep forces' yaw coupling",
        rep.steady && (sum_y - want).abs() < 0.01 * want.abs(),
    );
    let cd = 40.0f64.powi(2) * 1505.0 / (9.81 * 3000.0) - 50.0;
    c.row(
        "cant_deficiency",
        "cant deficiency, mm",
        f(rep.cant_deficiency_mm, 2),
        f(cd, 2),
        "V²·s/(g·R) − cant, s = 1505 mm",
        "1e-6 mm",
        "the same formula",
        (rep.cant_deficiency_mm - cd).abs() < 1e-6,
    );
    let mut ours = Vec::new();
    let mut shares = Vec::new();
    for (k, w) in rep.wheelsets.iter().enumerate() {
        ours.push((
            k as f64 + 1.0,
            (w.left.lateral_force_n + w.right.lateral_force_n) * 1e-3,
        ));
        shares.push((k as f64 + 1.0, m_axle * a * 1e-3));
    }
    c.figures.push(Figure {
        name: "steady_curving".into(),
        title: "Steady curving R 3000 m: lateral force per wheelset".into(),
        x_label: "wheelset (1 leading)".into(),
        y_label: "Y left + right, kN".into(),
        series: vec![
            Series {
                label: "railwear".into(),
                style: Style::Markers,
                points: ours,
            },
            Series {
                label: "m_axle·a_cd (balance, equal shares)".into(),
                style: Style::Dashed,
                points: shares,
            },
        ],
    });
    c
}
