//! The Manchester contact benchmark, case A-2.2 (Shackleton & Iwnicki 2008, VSD 46:129–149),
//! against CONTACT's reference solutions (eve70a/CONTACT examples/mbench_a22_*, exact
//! non-Hertzian theory): MBench_S1002_v3 on MBench_UIC60_v3 (canted 1:40), 10 kN per wheel,
//! r0 = 460 mm, 21 positions of the wheelset centre Y = 0 : 0.5 : 10 mm with CONTACT's
//! prescribed roll and yaw (from the `.inp` files), both wheels. railwear's `wheelset-contact`
//! (Hertz per patch, two-point contact) is run in CONTACT's conventions: the wheelset centre's
//! shift, the prescribed roll and CONTACT's pitch rate `VPITCH`, so that both codes solve the
//! same kinematics; Tγ is also compared with railwear's own free-rolling pitch (the moments of
//! the longitudinal creep forces about the axle cancel), as its campaigns run.
//!
//! Axes: CONTACT's track y points to the right rail and z down; railwear's y to the left rail
//! and z up (a half turn about x). So y_ws = −Y, roll = −ROLL, yaw = −YAW, and CONTACT's forces
//! are on the rail, its FY(TR) the rail's force on the wheel toward the left rail. Its rail
//! coordinate YCP(R) points to the right on both rails; railwear's rail profile coordinate is the
//! side's own (field side positive): y_r = −s·YCP(R), s = +1 left.
//!
//! Tolerances (what a Hertz + FASTSIM code should reach against exact theory; CONTACT's own
//! KPEC/ANALYN rows differ from it by 1–16 %): normal force 5 %; lateral force 10 %, or 300 N
//! where it is under 3 kN; Tγ 15 % on the tread and 20 % on the flange; contact position
//! 0.5 mm outside the jump zone (Y = 4.5–6.5 mm, where the contact moves from tread to flange and
//! a tenth of a millimetre in y moves it by tens of millimetres). Where Hertz + FASTSIM does not
//! reach a tolerance, [`REACHED`] names the bound reached and why, and the row
//! [`Status::Deviates`](super::Status::Deviates) within it.

use super::{Comparison, Context, Figure, NO_REFERENCE, Series, Status, Style, f};
use crate::dynamics::analysis::wheelset_contact::Pitch;
use crate::dynamics::analysis::{WheelsetContactReport, WheelsetContactRequest};
use crate::profile::source::ProfileSource;

const SRC: &str = "CONTACT mbench_a22 reference output (`contact/mbench_a22_*.ref_out`)";
const TOL_SRC: &str = "what Hertz + FASTSIM reaches against exact theory (CONTACT's KPEC/ANALYN \
                       rows differ from it by 1–16 %)";
/// The jump zone of Y, mm: the contact moves from the tread to the flange.
const JUMP: std::ops::RangeInclusive<f64> = 4.5..=6.5;

/// One case of a CONTACT input (`.inp`), CONTACT's axes and units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct A22Input {
    /// Wheelset centre shift `Y`, mm.
    pub y_mm: f64,
    /// Vertical load `FZ`, N.
    pub fz_n: f64,
    /// `ROLL`, rad.
    pub roll: f64,
    /// `YAW`, rad.
    pub yaw: f64,
    /// Rolling speed `VS`, mm/s.
    pub vs_mm_s: f64,
    /// Pitch rate `VPITCH`, rad/s.
    pub vpitch: f64,
}

/// The cases of an `.inp`: the lines ending in `S, Y, FZ, ROLL, YAW, PITCH` and
/// `VS,VY,VZ, VROLL,VYAW,VPITCH`.
pub fn parse_inp(text: &str) -> Vec<A22Input> {
    let nums = |l: &str| -> Vec<f64> {
        l.split_whitespace()
            .map_while(|t| t.trim_end_matches(',').parse::<f64>().ok())
            .collect()
    };
    let mut out = Vec::new();
    let mut pos: Option<Vec<f64>> = None;
    for l in text.lines() {
        if l.contains("S, Y, FZ, ROLL, YAW, PITCH") {
            pos = Some(nums(l));
        } else if l.contains("VS,VY,VZ, VROLL,VYAW,VPITCH") {
            let v = nums(l);
            if let Some(p) = pos.take().filter(|p| p.len() >= 5 && v.len() >= 6) {
                out.push(A22Input {
                    y_mm: p[1],
                    fz_n: p[2],
                    roll: p[3],
                    yaw: p[4],
                    vs_mm_s: v[0],
                    vpitch: v[5],
                });
            }
        }
    }
    out
}

/// One contact patch of a CONTACT case (forces on the rail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct A22Patch {
    /// `FN`, N.
    pub normal_n: f64,
    /// Contact angle `DELTCP(TR)`, rad.
    pub delta_rad: f64,
    /// `YCP(R)`, mm (CONTACT's rail coordinates).
    pub ycp_rail_mm: f64,
    /// `PMAX`, N/mm².
    pub pmax_mpa: f64,
    /// Creepages `CKSI`, `CETA` and `CPHI` (1/mm).
    pub cksi: f64,
    /// See `cksi`.
    pub ceta: f64,
    /// See `cksi`.
    pub cphi_per_mm: f64,
    /// `FRIC.POWER`, W (N·m/s: forces in N, velocities in mm/s, printed in 10⁻³ of N·mm/s).
    pub fric_power_w: f64,
}

/// One case (wheelset position) of a CONTACT output file.
#[derive(Debug, Clone, PartialEq)]
pub struct A22Case {
    /// Case number (1…21).
    pub case: u32,
    /// `Y_WS`: lateral position of the wheelset centre, mm.
    pub y_ws_mm: f64,
    /// `FY(TR)`: total lateral force on the rail, track coordinates, N.
    pub fy_tr_n: f64,
    /// The patches.
    pub patches: Vec<A22Patch>,
}

fn values(line: Option<&&str>) -> Vec<f64> {
    line.map(|l| l.split_whitespace().filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_default()
}

/// The cases of a CONTACT `.ref_out` file (positions, total lateral force, patches).
pub fn parse_ref_out(text: &str) -> Vec<A22Case> {
    let lines: Vec<&str> = text.lines().collect();
    let mut cases: Vec<A22Case> = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim();
        if let Some(n) = t.strip_prefix("Case") {
            cases.push(A22Case {
                case: n.trim().parse().unwrap_or(0),
                y_ws_mm: f64::NAN,
                fy_tr_n: f64::NAN,
                patches: Vec::new(),
            });
            continue;
        }
        let Some(c) = cases.last_mut() else { continue };
        let next = values(lines.get(i + 1));
        if t.starts_with("S_WS") {
            if let Some(&y) = next.get(1) {
                c.y_ws_mm = y;
            }
        } else if t.starts_with("FX(TR)") && t.contains("FY(TR)") {
            if let Some(&v) = next.get(1) {
                c.fy_tr_n = v;
            }
        } else if t.starts_with("XCP(TR)") && next.len() >= 5 {
            c.patches.push(A22Patch {
                normal_n: f64::NAN,
                delta_rad: next[3],
                ycp_rail_mm: next[4],
                pmax_mpa: f64::NAN,
                cksi: f64::NAN,
                ceta: f64::NAN,
                cphi_per_mm: f64::NAN,
                fric_power_w: f64::NAN,
            });
        } else if let Some(p) = c.patches.last_mut() {
            if t.starts_with("CHI") && t.contains("CKSI") && next.len() >= 6 {
                (p.cksi, p.ceta, p.cphi_per_mm) = (next[3], next[4], next[5]);
            } else if t.starts_with("FN ") && t.contains("FRIC.POWER") && next.len() >= 6 {
                (p.normal_n, p.fric_power_w) = (next[0], next[5]);
            } else if t.starts_with("FN/G") && next.len() >= 5 {
                p.pmax_mpa = next[4];
            }
        }
    }
    cases
}

/// railwear's rail y (field side positive) of a CONTACT `YCP(R)` on the left or right rail.
fn rail_y(ycp: f64, right: bool) -> f64 {
    if right { ycp } else { -ycp }
}

/// The rows where Hertz + FASTSIM does not reach the stated tolerance: (Y from, Y to, mm;
/// wheel; quantity id; the bound reached, in the quantity's difference measure; why).
pub const REACHED: &[(f64, f64, &str, &str, f64, &str)] = &[
    (
        0.0,
        0.0,
        "both",
        "tgamma",
        1.15,
        "centred, no yaw: Tγ = 0.23 N, 1 % of the next position's. railwear's two Hertz patches \
         (8.3 kN at y_r −7.3 mm, 1.7 kN at −18.2 mm) roll on radii 0.46 mm apart, so their Fx \
         oppose (±440 N) and the small one dissipates 0.38 N; CONTACT's one non-Hertzian patch has \
         no such pair. Not the creep law: FASTSIM, SHE, Polach and linear all give 0.49–0.80 N",
    ),
    (
        0.0,
        0.0,
        "both",
        "tgamma_free",
        1.15,
        "as Tγ at CONTACT's pitch: the centred two-patch pair",
    ),
    (
        0.5,
        0.5,
        "right",
        "position",
        2.6,
        "the small tread jump of S1002 on UIC60 1:40 near the centre: railwear's right wheel has \
         two Hertz patches (y_r −18.5 and −9.9 mm) up to y = −0.47 mm and the −18.5 mm one alone \
         at −0.51 mm; CONTACT's one non-Hertzian patch spans them, its reference at −16.0 mm",
    ),
    (
        0.5,
        0.5,
        "right",
        "lateral",
        0.13,
        "same position: the Hertz patch sits at the outer point (δ 0.067 rad, p_max 672 MPa) where \
         CONTACT's conformal patch has δ 0.057 rad, p_max 633 MPa; 370 N off, the floor is 300 N",
    ),
    (
        0.5,
        0.5,
        "right",
        "xi",
        0.17,
        "same position: the outer Hertz patch's rolling radius is not the conformal patch's",
    ),
];

/// One wheel at one position: railwear's and CONTACT's values of each compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelPair {
    /// CONTACT's wheelset centre shift Y, mm.
    pub y_mm: f64,
    /// "left" or "right".
    pub wheel: &'static str,
    /// CONTACT has a flange patch (|δ| > 0.35 rad).
    pub flange: bool,
    /// Total normal force, N: (railwear, CONTACT).
    pub normal_n: (f64, f64),
    /// Lateral force of the rail on the wheel toward the left rail, N.
    pub lateral_n: (f64, f64),
    /// Wear number Tγ = Σ|Fx ξ + Fy η + Mz φ| (CONTACT: Σ|FRIC.POWER| / V), N.
    pub tgamma_n: (f64, f64),
    /// Tγ with railwear's free-rolling pitch against CONTACT's, N.
    pub tgamma_free_n: (f64, f64),
    /// Load-weighted contact position on the rail, railwear's rail y (field side +), mm.
    pub position_mm: (f64, f64),
    /// The most loaded patch's contact angle, |δ|, rad.
    pub angle_rad: (f64, f64),
    /// The most loaded patch's peak pressure, MPa.
    pub pmax_mpa: (f64, f64),
    /// The most loaded patch's longitudinal creepage ξ (−CKSI: CONTACT's is the rail's relative
    /// to the wheel's).
    pub xi: (f64, f64),
    /// The most loaded patch's lateral creepage, |η| (CONTACT's |CETA|).
    pub eta: (f64, f64),
    /// The most loaded patch's spin, |φ|, 1/m (CONTACT's |CPHI|).
    pub spin_per_m: (f64, f64),
}

/// railwear's wheelset-contact analysis at CONTACT's case `inp`, in CONTACT's conventions (its
/// centre shift, roll and yaw), with `pitch`: CONTACT's own `Pitch::Rate(inp.vpitch)`, or
/// `Pitch::Free`.
pub fn run_case(
    inp: &A22Input,
    pitch: Pitch,
    wheel: &ProfileSource,
    rail: &ProfileSource,
) -> Result<WheelsetContactReport, String> {
    let mut r = WheelsetContactRequest::at_centre(-inp.y_mm, -inp.roll * 1e3, inp.fz_n);
    r.wheel = wheel.clone();
    r.rail = rail.clone();
    r.wheel_radius_mm = Some(460.0);
    r.yaw_mrad = -inp.yaw * 1e3;
    r.speed_m_s = inp.vs_mm_s * 1e-3;
    r.friction = 0.3;
    r.pitch = pitch;
    r.run().map_err(|e| format!("Y = {} mm: {e}", inp.y_mm))
}

/// Both wheels' [`WheelPair`]s of one position: `rep` at CONTACT's pitch, `free` at railwear's
/// free-rolling pitch.
pub fn pairs(
    inp: &A22Input,
    rep: &WheelsetContactReport,
    free: &WheelsetContactReport,
    cases: [&A22Case; 2],
) -> [WheelPair; 2] {
    let tgamma = |w: &crate::dynamics::analysis::wheelset_contact::WheelReport| -> f64 {
        w.patches
            .iter()
            .map(|p| (p.fx_n * p.xi + p.fy_n * p.eta + p.mz_nmm * 1e-3 * p.spin_per_m).abs())
            .sum()
    };
    let one = |right: bool| {
        let (w, wf, c, name) = if right {
            (&rep.right, &free.right, cases[1], "right")
        } else {
            (&rep.left, &free.left, cases[0], "left")
        };
        let n: f64 = w.patches.iter().map(|p| p.normal_n).sum();
        let cn: f64 = c.patches.iter().map(|p| p.normal_n).sum();
        let tg = tgamma(w);
        let ctg = c.patches.iter().map(|p| p.fric_power_w.abs()).sum::<f64>() / (inp.vs_mm_s * 1e-3);
        let y = w
            .patches
            .iter()
            .map(|p| p.contact_y_rail_mm * p.normal_n)
            .sum::<f64>()
            / n;
        let cy = c
            .patches
            .iter()
            .map(|p| rail_y(p.ycp_rail_mm, right) * p.normal_n)
            .sum::<f64>()
            / cn;
        let m = w.patches.iter().max_by(|a, b| a.normal_n.total_cmp(&b.normal_n));
        let cm = c.patches.iter().max_by(|a, b| a.normal_n.total_cmp(&b.normal_n));
        let pair = |a: Option<f64>, b: Option<f64>| (a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN));
        WheelPair {
            y_mm: inp.y_mm,
            wheel: name,
            flange: c.patches.iter().any(|p| p.delta_rad.abs() > 0.35),
            normal_n: (n, cn),
            lateral_n: (w.lateral_force_n, c.fy_tr_n),
            tgamma_n: (tg, ctg),
            tgamma_free_n: (tgamma(wf), ctg),
            position_mm: (y, cy),
            angle_rad: pair(
                m.map(|p| p.contact_angle_rad.abs()),
                cm.map(|p| p.delta_rad.abs()),
            ),
            pmax_mpa: pair(m.map(|p| p.p_max_pa * 1e-6), cm.map(|p| p.pmax_mpa)),
            xi: pair(m.map(|p| p.xi), cm.map(|p| -p.cksi)),
            eta: pair(m.map(|p| p.eta.abs()), cm.map(|p| p.ceta.abs())),
            spin_per_m: pair(
                m.map(|p| p.spin_per_m.abs()),
                cm.map(|p| p.cphi_per_mm.abs() * 1e3),
            ),
        }
    };
    [one(false), one(true)]
}

/// How one quantity is compared: its id, label, the pair, the measure of the difference and
/// its allowed value, whether it is compared at this position, and how it prints.
struct Quantity {
    id: &'static str,
    label: &'static str,
    get: fn(&WheelPair) -> (f64, f64),
    /// (difference measure, allowed); `None` where the quantity is not compared.
    diff: fn(&WheelPair) -> Option<(f64, f64)>,
    tolerance: &'static str,
    tolerance_source: &'static str,
    decimals: usize,
    scale: f64,
}

fn rel(p: (f64, f64)) -> f64 {
    (p.0 - p.1).abs() / p.1.abs()
}

fn outside_jump(w: &WheelPair) -> bool {
    !JUMP.contains(&w.y_mm)
}

const QUANTITIES: &[Quantity] = &[
    Quantity {
        id: "normal",
        label: "total normal force, kN",
        get: |w| w.normal_n,
        diff: |w| Some((rel(w.normal_n), 0.05)),
        tolerance: "5 %",
        tolerance_source: TOL_SRC,
        decimals: 3,
        scale: 1e-3,
    },
    Quantity {
        id: "lateral",
        label: "lateral force Y, kN",
        get: |w| w.lateral_n,
        diff: |w| {
            let (a, b) = w.lateral_n;
            Some(((a - b).abs() / b.abs().max(3000.0), 0.10))
        },
        tolerance: "10 %, or 300 N under 3 kN",
        tolerance_source: TOL_SRC,
        decimals: 3,
        scale: 1e-3,
    },
    Quantity {
        id: "tgamma",
        label: "wear number Tγ, N",
        get: |w| w.tgamma_n,
        diff: |w| Some((rel(w.tgamma_n), if w.flange { 0.20 } else { 0.15 })),
        tolerance: "15 % tread, 20 % flange",
        tolerance_source: TOL_SRC,
        decimals: 2,
        scale: 1.0,
    },
    Quantity {
        id: "tgamma_free",
        label: "wear number Tγ with railwear's free-rolling pitch (`--pitch free`, as in its campaigns), N",
        get: |w| w.tgamma_free_n,
        diff: |w| Some((rel(w.tgamma_free_n), if w.flange { 0.20 } else { 0.15 })),
        tolerance: "15 % tread, 20 % flange",
        tolerance_source: TOL_SRC,
        decimals: 2,
        scale: 1.0,
    },
    Quantity {
        id: "position",
        label: "load-weighted contact position on the rail, mm",
        get: |w| w.position_mm,
        diff: |w| outside_jump(w).then(|| ((w.position_mm.0 - w.position_mm.1).abs(), 0.5)),
        tolerance: "0.5 mm outside Y 4.5–6.5 mm",
        tolerance_source: TOL_SRC,
        decimals: 2,
        scale: 1.0,
    },
    Quantity {
        id: "angle",
        label: "most loaded patch's contact angle |δ|, rad",
        get: |w| w.angle_rad,
        diff: |w| outside_jump(w).then(|| ((w.angle_rad.0 - w.angle_rad.1).abs(), 0.02)),
        tolerance: "0.02 rad outside Y 4.5–6.5 mm",
        tolerance_source: "railwear's choice: the angle at the 0.5 mm position tolerance on the \
                           flange root's curvature",
        decimals: 4,
        scale: 1.0,
    },
    Quantity {
        id: "pmax",
        label: "most loaded patch's p_max, MPa",
        get: |w| w.pmax_mpa,
        diff: |w| outside_jump(w).then(|| (rel(w.pmax_mpa), 0.25)),
        tolerance: "25 % outside Y 4.5–6.5 mm",
        tolerance_source: "railwear's choice: a Hertz ellipse's peak against a conformal \
                           non-Hertzian patch's",
        decimals: 0,
        scale: 1.0,
    },
    Quantity {
        id: "xi",
        label: "most loaded patch's longitudinal creepage ξ, ‰",
        get: |w| w.xi,
        diff: |w| outside_jump(w).then(|| ((w.xi.0 - w.xi.1).abs() / w.xi.1.abs().max(2e-3), 0.05)),
        tolerance: "5 %, or 0.1 ‰ under 2 ‰, outside Y 4.5–6.5 mm",
        tolerance_source: "railwear's choice: 0.1 ‰ is the ξ of 0.05 mm of rolling radius; 5 % \
                           covers the 0.6–0.9 ‰ by which the codes' radii at a flanging patch differ",
        decimals: 3,
        scale: 1e3,
    },
    Quantity {
        id: "eta",
        label: "most loaded patch's lateral creepage |η|, ‰",
        get: |w| w.eta,
        diff: |w| outside_jump(w).then(|| ((w.eta.0 - w.eta.1).abs() / w.eta.1.max(1e-3), 0.05)),
        tolerance: "5 %, or 0.05 ‰ under 1 ‰, outside Y 4.5–6.5 mm",
        tolerance_source: "railwear's choice: η is the yaw over cos δ, so it follows the angle",
        decimals: 3,
        scale: 1e3,
    },
    Quantity {
        id: "spin",
        label: "most loaded patch's spin |φ|, 1/m",
        get: |w| w.spin_per_m,
        diff: |w| {
            outside_jump(w).then(|| {
                (
                    (w.spin_per_m.0 - w.spin_per_m.1).abs() / w.spin_per_m.1.max(0.43),
                    0.10,
                )
            })
        },
        tolerance: "10 %, or 0.043 /m under 0.43 /m, outside Y 4.5–6.5 mm",
        tolerance_source: "railwear's choice: 0.043 /m is the spin of the angle's 0.02 rad at r0 460 mm",
        decimals: 3,
        scale: 1.0,
    },
];

/// The comparison's rows from the wheel pairs of every position: per wheel and quantity, one
/// row over the positions not in [`REACHED`] (its worst position shown), and one row per
/// [`REACHED`] entry.
pub fn rows(c: &mut Comparison, all: &[WheelPair]) {
    for wheel in ["left", "right"] {
        for q in QUANTITIES {
            let reached = |w: &WheelPair| {
                REACHED
                    .iter()
                    .find(|r| (r.0..=r.1).contains(&w.y_mm) && (r.2 == wheel || r.2 == "both") && r.3 == q.id)
            };
            let mut worst: Option<(&WheelPair, f64, f64)> = None;
            let mut n = 0;
            for w in all.iter().filter(|w| w.wheel == wheel && reached(w).is_none()) {
                let Some((d, lim)) = (q.diff)(w) else { continue };
                n += 1;
                let score = if d.is_finite() { d / lim } else { f64::INFINITY };
                if worst.is_none_or(|(_, s, _)| score > s) {
                    worst = Some((w, score, d));
                }
            }
            if let Some((w, score, _)) = worst {
                let (a, b) = (q.get)(w);
                c.row(
                    &format!("{wheel}_{}", q.id),
                    format!(
                        "{wheel} wheel, {}: {n} positions, the farthest from its tolerance at Y = {} mm",
                        q.label,
                        f(w.y_mm, 1)
                    ),
                    f(a * q.scale, q.decimals),
                    f(b * q.scale, q.decimals),
                    SRC,
                    q.tolerance,
                    q.tolerance_source,
                    score <= 1.0,
                );
            }
            for w in all.iter().filter(|w| w.wheel == wheel) {
                let Some(r) = reached(w) else { continue };
                let Some((d, lim)) = (q.diff)(w) else { continue };
                let (a, b) = (q.get)(w);
                c.row(
                    &format!("{wheel}_{}_y{}", q.id, f(w.y_mm, 1)),
                    format!("{wheel} wheel, {} at Y = {} mm", q.label, f(w.y_mm, 1)),
                    f(a * q.scale, q.decimals),
                    f(b * q.scale, q.decimals),
                    SRC,
                    q.tolerance,
                    q.tolerance_source,
                    d <= lim,
                );
                if d > lim {
                    let row = c.rows.last_mut().expect("just pushed");
                    row.status = if d <= r.4 { Status::Deviates } else { Status::Fail };
                    row.note = format!("reached {}: {}", r.4, r.5);
                }
            }
        }
    }
}

/// The reference's inputs and outputs read, and railwear run at every position.
fn positions(ctx: &Context) -> Option<Result<Vec<WheelPair>, String>> {
    let inp = ctx.file("contact/mbench_a22_left.inp")?;
    let inp_right = ctx.file("contact/mbench_a22_right.inp")?;
    let left = ctx.file("contact/mbench_a22_left.ref_out")?;
    let right = ctx.file("contact/mbench_a22_right.ref_out")?;
    let pdir = ctx.reference.as_ref()?.join("profiles");
    Some((|| {
        let (inp, left, right) = (
            inp.map_err(|e| e.0)?,
            left.map_err(|e| e.0)?,
            right.map_err(|e| e.0)?,
        );
        let src = |n: &str| {
            ProfileSource::from_cli(&pdir.join(n).to_string_lossy(), false, false).map_err(|e| e.to_string())
        };
        let (wheel, rail) = (src("MBench_S1002_v3.prw")?, src("MBench_UIC60_v3.prr")?);
        let inputs = parse_inp(&inp);
        if parse_inp(&inp_right.map_err(|e| e.0)?) != inputs {
            return Err("the left and right wheels' inputs differ".into());
        }
        let refs = [parse_ref_out(&left), parse_ref_out(&right)];
        if inputs.len() != 21 || refs.iter().any(|r| r.len() != 21) {
            return Err(format!(
                "expected 21 cases, read {} inputs and {}/{} outputs",
                inputs.len(),
                refs[0].len(),
                refs[1].len()
            ));
        }
        let mut out = Vec::new();
        for (k, i) in inputs.iter().enumerate() {
            if refs.iter().any(|r| (r[k].y_ws_mm - i.y_mm).abs() > 1e-9) {
                return Err(format!(
                    "case {}: the input's Y {} is not the output's",
                    k + 1,
                    i.y_mm
                ));
            }
            let rep = run_case(i, Pitch::Rate(i.vpitch), &wheel, &rail)?;
            let free = run_case(i, Pitch::Free, &wheel, &rail)?;
            out.extend(pairs(i, &rep, &free, [&refs[0][k], &refs[1][k]]));
        }
        Ok(out)
    })())
}

fn figure(
    all: &[WheelPair],
    name: &str,
    title: &str,
    y_label: &str,
    get: fn(&WheelPair) -> (f64, f64),
) -> Figure {
    let mut series = Vec::new();
    for wheel in ["left", "right"] {
        let of = |pick: fn((f64, f64)) -> f64| -> Vec<(f64, f64)> {
            all.iter()
                .filter(|w| w.wheel == wheel)
                .map(|w| (w.y_mm, pick(get(w))))
                .collect()
        };
        series.push(Series {
            label: format!("railwear, {wheel} wheel"),
            style: Style::Line,
            points: of(|p| p.0),
        });
        series.push(Series {
            label: format!("CONTACT, {wheel} wheel"),
            style: Style::Markers,
            points: of(|p| p.1),
        });
    }
    Figure {
        name: name.into(),
        title: title.into(),
        x_label: "wheelset centre shift Y (CONTACT's, toward the right rail), mm".into(),
        y_label: y_label.into(),
        series,
    }
}

/// The comparison: every position, both wheels, with figures of the lateral force, Tγ and
/// the contact position against Y.
pub fn compare(ctx: &Context) -> Comparison {
    let mut c = Comparison::new(
        "mbench_a22",
        "Manchester benchmark A-2.2 against CONTACT",
        "MBench_S1002_v3 on MBench_UIC60_v3 (canted 1:40), gauge 1435 mm, 10 kN per wheel, \
         r0 = 460 mm, μ = 0.30, V = 2 m/s; 21 positions of the wheelset centre Y = 0 … 10 mm \
         toward the right rail with CONTACT's roll, yaw and pitch rate, both wheels. railwear's \
         `wheelset-contact --y-ws-mm Y --roll-mrad R --pitch VPITCH` (Hertz per patch, two-point \
         contact, FASTSIM) against CONTACT's exact non-Hertzian solution. One row per wheel and \
         quantity over the positions (its worst shown); the creepages, angle and p_max are the \
         most loaded patch's. In the jump zone (Y 4.5–6.5 mm) the contact moves from tread to \
         flange and a tenth of a millimetre in y moves it by tens of millimetres, so positions, \
         angles and the patch quantities are not compared there; forces and Tγ are. Both codes take \
         the spin's angle to the rolled axle (the wheel spins about it), not to the track plane.",
    );
    let all = match positions(ctx) {
        None => {
            c.not_run("positions", "21 positions, both wheels", SRC, NO_REFERENCE);
            return c;
        }
        Some(Err(e)) => {
            c.row("error", "comparison could not run", e, "—", SRC, "—", "—", false);
            return c;
        }
        Some(Ok(all)) => all,
    };
    rows(&mut c, &all);
    c.figures.push(figure(
        &all,
        "mbench_a22_lateral",
        "A-2.2: lateral force of the rail on the wheel",
        "Y (toward the left rail), N",
        |w| w.lateral_n,
    ));
    c.figures.push(figure(
        &all,
        "mbench_a22_tgamma",
        "A-2.2: wear number Tγ",
        "Tγ, N",
        |w| w.tgamma_n,
    ));
    c.figures.push(figure(
        &all,
        "mbench_a22_position",
        "A-2.2: load-weighted contact position on the rail",
        "y_r (field side +), mm",
        |w| w.position_mm,
    ));
    c
}
