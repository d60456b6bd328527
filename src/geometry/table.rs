//! The contact table: for every lateral shift y of the rigid wheelset, the roll and vertical
//! position at which both wheels touch their rails, and per side the contact point, rolling
//! radius, contact angle and curvatures (DESIGN.md §3, "Contact geometry").

use serde::Serialize;

use super::GeometryError;
use super::search::{PatchGeom, Scratch, SideContact, SideGeometry};
use super::setup::GeometrySetup;
use crate::profile::{CubicSpline, Profile, ProfileKind};

/// Contact angle above which a contact counts as flange contact, rad (≈ 20°; tread contact
/// angles of worn and new profiles stay below ≈ 0.2 rad, flange flanks are at 1.0–1.3 rad).
pub const FLANGE_CONTACT_ANGLE_RAD: f64 = 0.35;
/// A second local minimum of the gap counts as a second contact point below this gap, mm
/// (DESIGN.md §3).
pub const SECOND_CONTACT_GAP_MM: f64 = 0.01;

/// Largest undeformed gap of a secondary contact kept in the contact set, as a fraction of the
/// taping-line radius (0.46 mm at r0 = 460 mm): well above the Hertz approach of any wheel load
/// (≈ 0.1 mm at 100 kN), so every contact that can carry load is in the set, and a contact that
/// enters or leaves the set between two rows does so unloaded.
pub const PATCH_GAP_MAX_PER_R0: f64 = 1e-3;
/// Half-width of the secant over which the gap's curvature is measured for the equivalent
/// ellipse, as a fraction of r0 (2 mm at r0 = 460 mm; a Hertz semi-axis of a tread contact is
/// 4–7 mm wide).
pub const SECANT_HALF_WIDTH_PER_R0: f64 = 2.0 / 460.0;
/// Two contacts of neighbouring rows are the same contact when their wheel positions differ by
/// less than this fraction of r0 (1.5 mm at r0 = 460 mm; contact jumps are 5–12 mm, a contact
/// moves continuously by less than 1 mm per 0.05 mm row).
pub const PATCH_MATCH_PER_R0: f64 = 1.5 / 460.0;

/// One separate contact of a wheel at one lateral shift (an element of the contact set: tread,
/// second tread point, flange root or flank). Profile coordinates of that side, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TablePatch {
    /// Vertical undeformed gap above the lowest contact of this wheel, mm (0 for the lowest).
    pub gap_mm: f64,
    /// Contact point on the wheel, wheel-profile y, mm.
    pub contact_y_wheel_mm: f64,
    /// Contact point on the rail, rail-profile y, mm.
    pub contact_y_rail_mm: f64,
    /// Lateral distance of the contact from the track centre, mm.
    pub contact_y_track_mm: f64,
    /// Rolling radius at this contact, mm.
    pub rolling_radius_mm: f64,
    /// Contact angle including the wheelset roll, rad (sign as [`SideTable::contact_angle_rad`]).
    pub contact_angle_rad: f64,
    /// Contact angle relative to the wheelset axle, rad: the wheel profile's own slope at the
    /// contact, −atan(z′), without the roll (same sign). The rolling wheel's angular velocity
    /// lies along the axle, so its spin about the contact normal is Ω·sin of this angle
    /// (Kalker 1990, §1.4; CONTACT's `m_wr` takes the same angle).
    pub axle_angle_rad: f64,
    /// Wheel transverse curvature at the contact, 1/mm (convex positive).
    pub wheel_curvature_per_mm: f64,
    /// Rail transverse curvature at the contact, 1/mm (convex positive).
    pub rail_curvature_per_mm: f64,
    /// Transverse curvature sum of the equivalent ellipse, 1/mm: the secant curvature of the
    /// gap over ±[`SECANT_HALF_WIDTH_PER_R0`]·r0 of surface around the contact (normal
    /// direction: g″·cos³δ), not the pointwise sum (wheel + rail). Worn, conformal pairs have
    /// a pointwise sum near zero or negative while the gap still opens across the patch, and a
    /// worn profile's pointwise curvature carries roughness on the scale of the wear grid
    /// (0.1 mm) that says nothing about a patch millimetres wide; the secant measures the
    /// opening at the patch's own scale. On new profiles the two agree (a parabola's secant is
    /// exact).
    pub curvature_sum_per_mm: f64,
}

/// A contact of a contact set that can be interpolated with itself between two rows
/// ([`blend_sets`]).
pub trait Blend: Copy {
    /// Position on the wheel profile that identifies the contact, mm.
    fn key_mm(&self) -> f64;
    /// The undeformed gap, in the set's length unit.
    fn gap(&self) -> f64;
    /// Replace the gap.
    fn with_gap(self, gap: f64) -> Self;
    /// Linear interpolation toward `other` at fraction `t` ∈ [0, 1].
    fn lerp(&self, other: &Self, t: f64) -> Self;
}

impl Blend for TablePatch {
    fn key_mm(&self) -> f64 {
        self.contact_y_wheel_mm
    }
    fn gap(&self) -> f64 {
        self.gap_mm
    }
    fn with_gap(mut self, gap: f64) -> Self {
        self.gap_mm = gap;
        self
    }
    fn lerp(&self, o: &Self, t: f64) -> Self {
        let l = |a: f64, b: f64| a + t * (b - a);
        TablePatch {
            gap_mm: l(self.gap_mm, o.gap_mm),
            contact_y_wheel_mm: l(self.contact_y_wheel_mm, o.contact_y_wheel_mm),
            contact_y_rail_mm: l(self.contact_y_rail_mm, o.contact_y_rail_mm),
            contact_y_track_mm: l(self.contact_y_track_mm, o.contact_y_track_mm),
            rolling_radius_mm: l(self.rolling_radius_mm, o.rolling_radius_mm),
            contact_angle_rad: l(self.contact_angle_rad, o.contact_angle_rad),
            axle_angle_rad: l(self.axle_angle_rad, o.axle_angle_rad),
            wheel_curvature_per_mm: l(self.wheel_curvature_per_mm, o.wheel_curvature_per_mm),
            rail_curvature_per_mm: l(self.rail_curvature_per_mm, o.rail_curvature_per_mm),
            curvature_sum_per_mm: l(self.curvature_sum_per_mm, o.curvature_sum_per_mm),
        }
    }
}

/// The contact set between two rows `a` and `b` at fraction `t` ∈ [0, 1]: each contact of `a`
/// is matched with the contact of `b` nearest on the wheel (within `match_tol_mm`, one to one)
/// and interpolated with it, never with another contact, so a jump of the lowest contact from
/// tread to flange is never blended into a point between them. A contact present in one row
/// only keeps that row's values while its gap rises linearly to `fade_gap` at the other row, so
/// its load goes to zero continuously where it leaves the set. `push` receives the contacts.
pub fn blend_sets<P: Blend>(
    a: &[P],
    b: &[P],
    t: f64,
    match_tol_mm: f64,
    fade_gap: f64,
    mut push: impl FnMut(P),
) {
    const CAP: usize = 8;
    let mut pair: [Option<usize>; CAP] = [None; CAP];
    let mut used = [false; CAP];
    // First the contacts that are close on the wheel (the same contact in both rows); then a
    // contact whose local minimum vanished is paired with one that appeared, within
    // MOVED_FACTOR × the tolerance: the minimum moved fast between the rows. A jump of the
    // lowest contact leaves both contacts in both rows, so they are paired with themselves in
    // the first pass and never with each other.
    for (tol, pass) in [(match_tol_mm, 0), (MOVED_FACTOR * match_tol_mm, 1)] {
        for (i, p) in a.iter().enumerate().take(CAP) {
            if pair[i].is_some() {
                continue;
            }
            if pass == 1 && b.iter().take(CAP).enumerate().all(|(j, _)| used[j]) {
                break;
            }
            let mut best: Option<(usize, f64)> = None;
            for (j, q) in b.iter().enumerate().take(CAP) {
                let d = (q.key_mm() - p.key_mm()).abs();
                if !used[j] && d < tol && best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((j, d));
                }
            }
            if let Some((j, _)) = best {
                used[j] = true;
                pair[i] = Some(j);
            }
        }
    }
    for (i, p) in a.iter().enumerate().take(CAP) {
        match pair[i] {
            Some(j) => push(p.lerp(&b[j], t)),
            None => {
                let g = p.gap();
                push(p.with_gap(g + t * (fade_gap.max(g) - g)));
            }
        }
    }
    for (j, q) in b.iter().enumerate().take(CAP) {
        if used[j] {
            continue;
        }
        let g = q.gap();
        push(q.with_gap(g + (1.0 - t) * (fade_gap.max(g) - g)));
    }
}

/// Second-pass matching tolerance of [`blend_sets`], as a multiple of the first: a local
/// minimum that vanished from one row is the one that appeared in the next when they are
/// within 4 × 1.5 = 6 mm at full scale.
pub const MOVED_FACTOR: f64 = 4.0;

/// Per-side columns of the table (one value per lateral position).
///
/// Sign conventions: lateral coordinates in that side's profile coordinates (canonical
/// orientation, positive toward the field side); contact angle positive when the rail's
/// normal force on the wheel has a component toward the track centre (coned tread, flange);
/// curvatures positive when the surface is convex toward the other body (rail crown: +1/R;
/// wheel flange root, a hollow: negative).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct SideTable {
    /// Taping-line radius of this wheel, mm.
    pub r0_mm: f64,
    /// Contact point on the wheel, wheel-profile y, mm.
    pub contact_y_wheel_mm: Vec<f64>,
    /// Contact point on the rail, rail-profile y, mm.
    pub contact_y_rail_mm: Vec<f64>,
    /// Lateral distance of the contact point from the track centre, mm.
    pub contact_y_track_mm: Vec<f64>,
    /// Rolling radius r = r0 + z_wheel(contact) (z downward), mm.
    pub rolling_radius_mm: Vec<f64>,
    /// Contact angle including the wheelset roll, rad.
    pub contact_angle_rad: Vec<f64>,
    /// Transverse curvature of the wheel at the contact, 1/mm (convex positive).
    pub wheel_curvature_per_mm: Vec<f64>,
    /// Transverse curvature of the rail at the contact, 1/mm (convex positive).
    pub rail_curvature_per_mm: Vec<f64>,
    /// Gap at the second-lowest local minimum of the gap function, mm (`None`: none). Below
    /// [`SECOND_CONTACT_GAP_MM`] it is a second contact point.
    pub second_gap_mm: Vec<Option<f64>>,
    /// Wheel-profile y of that second minimum, mm.
    pub second_y_wheel_mm: Vec<Option<f64>>,
    /// Rail-profile y of that second minimum, mm.
    pub second_y_rail_mm: Vec<Option<f64>>,
    /// Signed lateral shift y (mm) at which flange contact starts on this side: the first
    /// table row, going outward from y = 0 in the direction that pushes this wheel's flange
    /// against its rail (y > 0 for the left wheel, y < 0 for the right), whose contact
    /// angle exceeds [`FLANGE_CONTACT_ANGLE_RAD`]. A jump of the contact into the flange
    /// root always passes this threshold. `None` when the range never reaches it.
    pub flange_contact_y_mm: Option<f64>,
    /// The contact set of every row: each separate contact of this wheel (lowest first) with a
    /// gap of at most [`PATCH_GAP_MAX_PER_R0`]·r0. The columns above describe the lowest one.
    #[serde(skip)]
    pub patches: Vec<Vec<TablePatch>>,
}

impl SideTable {
    fn push(&mut self, c: &SideContact, phi_local: f64, patches: &[PatchGeom]) {
        let set = patches
            .iter()
            .map(|p| {
                let (_, zw1, zw2) = p.zw;
                let (_, zr1, zr2) = p.zr;
                let kw = -zw2 / (1.0 + zw1 * zw1).powf(1.5);
                let kr = zr2 / (1.0 + zr1 * zr1).powf(1.5);
                let angle = -(zw1.atan() + phi_local);
                let secant = p.secant_g2 * angle.cos().powi(3);
                TablePatch {
                    gap_mm: p.gap,
                    contact_y_wheel_mm: p.yw,
                    contact_y_rail_mm: p.yr,
                    contact_y_track_mm: p.y_local,
                    rolling_radius_mm: self.r0_mm + p.zw.0,
                    contact_angle_rad: angle,
                    axle_angle_rad: -zw1.atan(),
                    wheel_curvature_per_mm: kw,
                    rail_curvature_per_mm: kr,
                    curvature_sum_per_mm: secant,
                }
            })
            .collect();
        self.patches.push(set);
        let (_, zw1, zw2) = c.zw;
        let (_, zr1, zr2) = c.zr;
        self.contact_y_wheel_mm.push(c.main.yw);
        self.contact_y_rail_mm.push(c.main.yr);
        self.contact_y_track_mm.push(c.y_local);
        self.rolling_radius_mm.push(self.r0_mm + c.zw.0);
        self.contact_angle_rad.push(-(zw1.atan() + phi_local));
        self.wheel_curvature_per_mm
            .push(-zw2 / (1.0 + zw1 * zw1).powf(1.5));
        self.rail_curvature_per_mm.push(zr2 / (1.0 + zr1 * zr1).powf(1.5));
        self.second_gap_mm.push(c.second.map(|m| m.g - c.main.g));
        self.second_y_wheel_mm.push(c.second.map(|m| m.yw));
        self.second_y_rail_mm.push(c.second.map(|m| m.yr));
    }

    fn reverse(&mut self) {
        self.contact_y_wheel_mm.reverse();
        self.contact_y_rail_mm.reverse();
        self.contact_y_track_mm.reverse();
        self.rolling_radius_mm.reverse();
        self.contact_angle_rad.reverse();
        self.wheel_curvature_per_mm.reverse();
        self.rail_curvature_per_mm.reverse();
        self.second_gap_mm.reverse();
        self.second_y_wheel_mm.reverse();
        self.second_y_rail_mm.reverse();
        self.patches.reverse();
    }

    /// Append row `i` of `other`.
    fn push_row(&mut self, other: &SideTable, i: usize) {
        self.contact_y_wheel_mm.push(other.contact_y_wheel_mm[i]);
        self.contact_y_rail_mm.push(other.contact_y_rail_mm[i]);
        self.contact_y_track_mm.push(other.contact_y_track_mm[i]);
        self.rolling_radius_mm.push(other.rolling_radius_mm[i]);
        self.contact_angle_rad.push(other.contact_angle_rad[i]);
        self.wheel_curvature_per_mm.push(other.wheel_curvature_per_mm[i]);
        self.rail_curvature_per_mm.push(other.rail_curvature_per_mm[i]);
        self.second_gap_mm.push(other.second_gap_mm[i]);
        self.second_y_wheel_mm.push(other.second_y_wheel_mm[i]);
        self.second_y_rail_mm.push(other.second_y_rail_mm[i]);
        self.patches.push(other.patches[i].clone());
    }

    fn len(&self) -> usize {
        self.contact_y_wheel_mm.len()
    }
}

/// The contact table over the lateral shift y (positive: wheelset toward the LEFT, so the
/// left flange approaches its rail and Δr = r_L − r_R > 0 for y > 0; EN 15302 convention,
/// its case E1 has Δr(−6.8 mm) = −10.954 mm).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactTable {
    /// Lateral shifts of the wheelset centre, mm, increasing, symmetric about 0.
    pub y_mm: Vec<f64>,
    /// Δr = r_L − r_R, mm.
    pub delta_r_mm: Vec<f64>,
    /// Roll angle of the wheelset, rad, positive when the left wheel is lower.
    pub roll_rad: Vec<f64>,
    /// Vertical displacement of the axle centre relative to y = 0, mm, positive downward.
    pub vertical_mm: Vec<f64>,
    /// Left side.
    pub left: SideTable,
    /// Right side.
    pub right: SideTable,
    /// Half the lateral distance between the two contact points at y = 0, mm (the `e` of
    /// Klingel's formula; ≈ 750 mm on standard gauge).
    pub e_mm: f64,
    /// Longitudinal curvature of the rail/roller running surface, 1/mm (0 on track, 1/R on a
    /// roller rig), for the Hertz contact.
    pub rail_longitudinal_curvature_per_mm: f64,
    /// Lateral position of the wheel-profile origins from the wheelset centre, mm.
    pub wheel_origin_offset_mm: f64,
    /// Lateral position of the rail-profile origins from the track centre, mm.
    pub rail_origin_offset_mm: f64,
    /// Largest gap of a contact kept in the contact sets, mm ([`PATCH_GAP_MAX_PER_R0`]·r0).
    pub patch_gap_max_mm: f64,
    /// Matching tolerance of contacts between rows, mm ([`PATCH_MATCH_PER_R0`]·r0).
    pub patch_match_mm: f64,
    /// Remarks (range not reaching flange contact, contact at a profile end, …).
    pub notes: Vec<String>,
}

/// One interpolated row of the table (see [`ContactTable::at`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactRow {
    /// Lateral shift, mm.
    pub y_mm: f64,
    /// Δr, mm.
    pub delta_r_mm: f64,
    /// Roll, rad.
    pub roll_rad: f64,
    /// Vertical displacement, mm (down positive).
    pub vertical_mm: f64,
    /// Left side.
    pub left: SideRow,
    /// Right side.
    pub right: SideRow,
}

/// One side of a [`ContactRow`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SideRow {
    /// Contact on the wheel, mm.
    pub contact_y_wheel_mm: f64,
    /// Contact on the rail, mm.
    pub contact_y_rail_mm: f64,
    /// Rolling radius, mm.
    pub rolling_radius_mm: f64,
    /// Contact angle, rad.
    pub contact_angle_rad: f64,
    /// Wheel transverse curvature, 1/mm.
    pub wheel_curvature_per_mm: f64,
    /// Rail transverse curvature, 1/mm.
    pub rail_curvature_per_mm: f64,
}

impl ContactTable {
    /// Number of lateral positions.
    pub fn len(&self) -> usize {
        self.y_mm.len()
    }

    /// Never true for a computed table.
    pub fn is_empty(&self) -> bool {
        self.y_mm.is_empty()
    }

    /// Index of the row at y = 0.
    pub fn centre_index(&self) -> usize {
        self.y_mm.len() / 2
    }

    /// The table at lateral shift `y_mm`, linearly interpolated between the two neighbouring
    /// rows (every column; across a contact jump this blends the two contact points, which
    /// is fine for the dynamics at 0.05 mm spacing). Outside the table → `OutOfRange`.
    pub fn at(&self, y_mm: f64) -> Result<ContactRow, GeometryError> {
        let (i, t) = self.segment(y_mm)?;
        let l = |v: &[f64]| v[i] + t * (v[i + 1] - v[i]);
        let side = |s: &SideTable| SideRow {
            contact_y_wheel_mm: l(&s.contact_y_wheel_mm),
            contact_y_rail_mm: l(&s.contact_y_rail_mm),
            rolling_radius_mm: l(&s.rolling_radius_mm),
            contact_angle_rad: l(&s.contact_angle_rad),
            wheel_curvature_per_mm: l(&s.wheel_curvature_per_mm),
            rail_curvature_per_mm: l(&s.rail_curvature_per_mm),
        };
        Ok(ContactRow {
            y_mm,
            delta_r_mm: l(&self.delta_r_mm),
            roll_rad: l(&self.roll_rad),
            vertical_mm: l(&self.vertical_mm),
            left: side(&self.left),
            right: side(&self.right),
        })
    }
}

impl ContactTable {
    /// Row index i and fraction t ∈ [0, 1] of `y_mm` between rows i and i + 1; outside the
    /// table → `OutOfRange`.
    fn segment(&self, y_mm: f64) -> Result<(usize, f64), GeometryError> {
        let n = self.y_mm.len();
        let (lo, hi) = (self.y_mm[0], self.y_mm[n - 1]);
        if !(y_mm >= lo && y_mm <= hi) {
            return Err(GeometryError::OutOfRange {
                y_mm,
                min_mm: lo,
                max_mm: hi,
            });
        }
        let step = (hi - lo) / (n - 1) as f64;
        let i = (((y_mm - lo) / step).floor() as usize).min(n - 2);
        let t = ((y_mm - self.y_mm[i]) / (self.y_mm[i + 1] - self.y_mm[i])).clamp(0.0, 1.0);
        Ok((i, t))
    }

    /// The contact set of the `left` (or right) wheel at lateral shift `y_mm`, each contact
    /// interpolated with itself between the two neighbouring rows ([`blend_sets`]), lowest gap
    /// first. Outside the table → `OutOfRange`.
    pub fn patches_at(&self, left: bool, y_mm: f64) -> Result<Vec<TablePatch>, GeometryError> {
        let (i, t) = self.segment(y_mm)?;
        let side = if left { &self.left } else { &self.right };
        let mut out = Vec::new();
        blend_sets(
            &side.patches[i],
            &side.patches[i + 1],
            t,
            self.patch_match_mm,
            self.patch_gap_max_mm,
            |p| out.push(p),
        );
        out.sort_by(|a, b| a.gap_mm.total_cmp(&b.gap_mm));
        Ok(out)
    }
}

/// Rotate rail points about the rail origin so the head tilts toward the track centre by
/// `angle` rad (a horizontal line becomes z = −y·tan(angle), z down), keeping the longest
/// strictly increasing run of points containing the point nearest the origin.
fn incline(points: &[[f64; 2]], angle: f64) -> Vec<[f64; 2]> {
    if angle == 0.0 {
        return points.to_vec();
    }
    let (s, c) = angle.sin_cos();
    let rot: Vec<[f64; 2]> = points
        .iter()
        .map(|p| [p[0] * c + p[1] * s, -p[0] * s + p[1] * c])
        .collect();
    let centre = rot
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1[0].abs()).total_cmp(&b.1[0].abs()))
        .map_or(0, |(i, _)| i);
    let mut lo = centre;
    while lo > 0 && rot[lo - 1][0] < rot[lo][0] {
        lo -= 1;
    }
    let mut hi = centre;
    while hi + 1 < rot.len() && rot[hi + 1][0] > rot[hi][0] {
        hi += 1;
    }
    rot[lo..=hi].to_vec()
}

/// Gauge point of a rail: the first crossing of depth `gauge_height` met when walking from
/// the top of the rail (smallest z) toward the track centre (decreasing y), on the spline.
pub fn gauge_point_y_mm(rail_points: &[[f64; 2]], gauge_height_mm: f64) -> Option<f64> {
    let top = rail_points
        .iter()
        .enumerate()
        .min_by(|a, b| a.1[1].total_cmp(&b.1[1]))
        .map(|(i, _)| i)?;
    let spline = CubicSpline::new(rail_points).ok()?;
    let mut i = top;
    while i > 0 {
        let (z_in, z_out) = (rail_points[i - 1][1], rail_points[i][1]);
        if z_in >= gauge_height_mm && z_out < gauge_height_mm {
            // Bisection on the spline between the two points.
            let (mut a, mut b) = (rail_points[i - 1][0], rail_points[i][0]);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if spline.eval(m) >= gauge_height_mm {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Some(0.5 * (a + b));
        }
        i -= 1;
    }
    None
}

/// Contact geometry of a wheelset with wheel profiles `left_wheel` and `right_wheel` (both in
/// canonical right-hand orientation; the left one is mirrored onto the left side) on two
/// rails of profile `rail` (the left rail is its mirror image).
///
/// Placement: wheel-profile origin at `flange_back/2 − back_face_y` from the wheelset centre;
/// rail-profile origin at `gauge/2 − y_gp` from the track centre, y_gp the gauge point
/// (see [`gauge_point_y_mm`]) of the (inclined) rail. For each y the roll φ is solved by a
/// safeguarded Newton iteration (warm-started from the previous row) on
/// min-gap_left(φ) = min-gap_right(φ); both wheels then touch. When both wheels are the same
/// profile with the same radius, only y ≥ 0 is solved and y < 0 is its exact mirror image,
/// so Δr(−y) = −Δr(y) holds bit for bit.
pub fn contact_table(
    left_wheel: &Profile,
    right_wheel: &Profile,
    rail: &Profile,
    setup: &GeometrySetup,
) -> Result<ContactTable, GeometryError> {
    setup.validate()?;
    for (field, p, kind) in [
        ("left_wheel", left_wheel, ProfileKind::Wheel),
        ("right_wheel", right_wheel, ProfileKind::Wheel),
        ("rail", rail, ProfileKind::Rail),
    ] {
        if p.kind != kind {
            return Err(GeometryError::Setup(crate::FieldError::new(
                field,
                format!(
                    "profile '{}' is a {:?} profile, expected {:?}",
                    p.name, p.kind, kind
                ),
            )));
        }
    }
    let ws = &setup.wheelset;
    let sup = &setup.support;
    let rail_pts = incline(rail.points(), sup.rail_inclination.angle_rad());
    if rail_pts.len() < 4 {
        return Err(GeometryError::Rail(format!(
            "the rail profile '{}' has too few points left after the {:?} inclination",
            rail.name, sup.rail_inclination
        )));
    }
    let y_gp = gauge_point_y_mm(&rail_pts, sup.gauge_height_mm).ok_or_else(|| {
        GeometryError::Setup(crate::FieldError::new(
            "support.gauge_height_mm",
            format!(
                "the rail profile '{}' does not reach {} mm below its origin on the gauge side",
                rail.name, sup.gauge_height_mm
            ),
        ))
    })?;
    let a = ws.wheel_origin_offset_mm();
    let b = 0.5 * sup.gauge_mm - y_gp;
    let rail_spline = CubicSpline::new(&rail_pts).map_err(|e| GeometryError::Rail(e.to_string()))?;
    let (r0_l, r0_r) = (ws.left_r0_mm(), ws.right_r0_mm());
    let h = ws.roll_axis_depth_mm();
    let left = SideGeometry::new(left_wheel.spline(), rail_spline.clone(), a, b, r0_l, h);
    let symmetric = left_wheel.points() == right_wheel.points() && r0_l == r0_r;
    let right = if symmetric {
        left.clone()
    } else {
        SideGeometry::new(right_wheel.spline(), rail_spline, a, b, r0_r, h)
    };
    let n = setup.lateral.half_count() as i64;
    let lat = &setup.lateral;
    let new_solver = || Solver {
        left: &left,
        right: &right,
        sl: Scratch::default(),
        sr: Scratch::default(),
        scanned: None,
    };
    // Rows k of one half (sign +1: y ≥ 0; −1: y ≤ 0), each solved from the roll of the one
    // before; returns the last roll.
    let rows =
        |solver: &mut Solver, half: &mut Half, sign: i64, ks: std::ops::RangeInclusive<i64>, mut phi: f64| {
            for k in ks {
                let y = lat.y_at(sign * k);
                let (p, cl, cr) = solver.solve(y, phi)?;
                phi = p;
                let (pl, pr) = solver.patches(y, p, r0_l.min(r0_r));
                half.push(y, p, &cl, &cr, &pl, &pr);
            }
            Ok::<f64, GeometryError>(phi)
        };

    // The centre row, then k = 1..=n (y > 0) and, unless symmetric, k = 0..=n going negative
    // from the centre's roll: the two halves are independent, so they are solved in parallel.
    let mut solver = new_solver();
    let mut pos = Half::new(r0_l, r0_r, h);
    let phi0 = rows(&mut solver, &mut pos, 1, 0..=0, 0.0)?;
    let neg = if symmetric {
        rows(&mut solver, &mut pos, 1, 1..=n, phi0)?;
        None
    } else {
        let mut h = Half::new(r0_l, r0_r, pos.h);
        let mut solver_neg = new_solver();
        let (a, b) = rayon::join(
            || rows(&mut solver, &mut pos, 1, 1..=n, phi0),
            || rows(&mut solver_neg, &mut h, -1, 0..=n, phi0),
        );
        a?;
        b?;
        Some(h)
    };

    // Assemble increasing y.
    let zc0 = pos.zc[0];
    let mut t = ContactTable {
        y_mm: Vec::new(),
        delta_r_mm: Vec::new(),
        roll_rad: Vec::new(),
        vertical_mm: Vec::new(),
        left: SideTable {
            r0_mm: r0_l,
            ..Default::default()
        },
        right: SideTable {
            r0_mm: r0_r,
            ..Default::default()
        },
        e_mm: 0.5 * (pos.left.contact_y_track_mm[0] + pos.right.contact_y_track_mm[0]),
        rail_longitudinal_curvature_per_mm: sup.longitudinal_curvature_per_mm(),
        wheel_origin_offset_mm: a,
        rail_origin_offset_mm: b,
        patch_gap_max_mm: PATCH_GAP_MAX_PER_R0 * r0_l.min(r0_r),
        patch_match_mm: PATCH_MATCH_PER_R0 * r0_l.min(r0_r),
        notes: Vec::new(),
    };
    match neg {
        None => {
            // Mirror: the row at −y has left ↔ right swapped and the roll negated.
            for k in (1..=n as usize).rev() {
                t.y_mm.push(-pos.y[k]);
                t.roll_rad.push(-pos.roll[k]);
                t.vertical_mm.push(pos.zc[k] - zc0);
                t.left.push_row(&pos.right, k);
                t.right.push_row(&pos.left, k);
            }
        }
        Some(mut h) => {
            h.left.reverse();
            h.right.reverse();
            for k in 0..n as usize {
                let j = n as usize - k;
                t.y_mm.push(h.y[j]);
                t.roll_rad.push(h.roll[j]);
                t.vertical_mm.push(h.zc[j] - zc0);
                t.left.push_row(&h.left, k);
                t.right.push_row(&h.right, k);
            }
        }
    }
    for k in 0..=n as usize {
        t.y_mm.push(pos.y[k]);
        t.roll_rad.push(pos.roll[k]);
        t.vertical_mm.push(pos.zc[k] - zc0);
        t.left.push_row(&pos.left, k);
        t.right.push_row(&pos.right, k);
    }
    debug_assert_eq!(t.left.len(), t.y_mm.len());
    t.delta_r_mm = (0..t.y_mm.len())
        .map(|i| t.left.rolling_radius_mm[i] - t.right.rolling_radius_mm[i])
        .collect();
    let c = t.centre_index();
    t.left.flange_contact_y_mm = (c..t.len())
        .find(|&i| t.left.contact_angle_rad[i] > FLANGE_CONTACT_ANGLE_RAD)
        .map(|i| t.y_mm[i]);
    t.right.flange_contact_y_mm = (0..=c)
        .rev()
        .find(|&i| t.right.contact_angle_rad[i] > FLANGE_CONTACT_ANGLE_RAD)
        .map(|i| t.y_mm[i]);
    for (name, side) in [("left", &t.left), ("right", &t.right)] {
        if side.flange_contact_y_mm.is_none() {
            t.notes.push(format!(
                "{name} wheel: no flange contact (contact angle > {FLANGE_CONTACT_ANGLE_RAD} rad) within ±{} mm",
                lat.y_max_mm
            ));
        }
    }
    let (rl, rh) = (rail_pts[0][0], rail_pts[rail_pts.len() - 1][0]);
    let at_end = |v: &[f64]| {
        v.iter()
            .any(|&yr| (yr - rl).abs() < 1e-9 || (yr - rh).abs() < 1e-9)
    };
    for (name, side) in [("left", &t.left), ("right", &t.right)] {
        if at_end(&side.contact_y_rail_mm) {
            t.notes.push(format!(
                "{name} wheel: the contact reaches an end of the rail profile in part of the range"
            ));
        }
    }
    Ok(t)
}

/// Rows of one half of the table, in solving order.
struct Half {
    /// Roll-axis depth below the axle centre, mm.
    h: f64,
    y: Vec<f64>,
    roll: Vec<f64>,
    zc: Vec<f64>,
    left: SideTable,
    right: SideTable,
}

impl Half {
    fn new(r0_l: f64, r0_r: f64, h: f64) -> Self {
        Self {
            h,
            y: Vec::new(),
            roll: Vec::new(),
            zc: Vec::new(),
            left: SideTable {
                r0_mm: r0_l,
                ..Default::default()
            },
            right: SideTable {
                r0_mm: r0_r,
                ..Default::default()
            },
        }
    }

    fn push(
        &mut self,
        y: f64,
        phi: f64,
        cl: &SideContact,
        cr: &SideContact,
        pl: &[PatchGeom],
        pr: &[PatchGeom],
    ) {
        self.y.push(y);
        self.roll.push(phi);
        // The axle centre lies h above the roll axis: Z_axle = Z_axis − h·cosφ.
        self.zc.push(cl.main.g - self.h * phi.cos());
        self.left.push(cl, phi, pl);
        self.right.push(cr, -phi, pr);
    }
}

struct Solver<'a> {
    left: &'a SideGeometry,
    right: &'a SideGeometry,
    sl: Scratch,
    sr: Scratch,
    /// (y, φ) of the last coarse scan.
    scanned: Option<(f64, f64)>,
}

impl Solver<'_> {
    fn eval(&mut self, y: f64, phi: f64) -> Result<(f64, f64, SideContact, SideContact), GeometryError> {
        // A new coarse scan for every lateral position, and whenever the roll has moved by
        // more than 0.1 mrad since the last one; in between only the kept minima are refined.
        let rescan = self
            .scanned
            .is_none_or(|(ys, ps)| ys != y || (phi - ps).abs() > 1e-4);
        if rescan {
            self.scanned = Some((y, phi));
        }
        let cl = self
            .left
            .contact(y, phi, &mut self.sl, rescan)
            .ok_or(GeometryError::NoOverlap {
                y_mm: y,
                side: "left",
            })?;
        let cr = self
            .right
            .contact(-y, -phi, &mut self.sr, rescan)
            .ok_or(GeometryError::NoOverlap {
                y_mm: y,
                side: "right",
            })?;
        let f = cl.main.g - cr.main.g;
        let df = cl.dg_dphi + cr.dg_dphi;
        Ok((f, df, cl, cr))
    }

    /// The contact sets of both sides at the converged roll `phi` of lateral shift `y`.
    fn patches(&mut self, y: f64, phi: f64, r0: f64) -> (Vec<PatchGeom>, Vec<PatchGeom>) {
        let (gap, sec) = (PATCH_GAP_MAX_PER_R0 * r0, SECANT_HALF_WIDTH_PER_R0 * r0);
        (
            self.left.patches(y, phi, &mut self.sl, gap, sec),
            self.right.patches(-y, -phi, &mut self.sr, gap, sec),
        )
    }

    /// Roll φ at which both wheels touch, starting from `phi0`.
    fn solve(&mut self, y: f64, phi0: f64) -> Result<(f64, SideContact, SideContact), GeometryError> {
        let mut phi = phi0;
        let (mut f, mut df, mut cl, mut cr) = self.eval(y, phi)?;
        let mut pos: Option<f64> = None; // a φ with f > 0
        let mut neg: Option<f64> = None; // a φ with f < 0
        // |f| before the last step: a Newton step that does not halve it is followed by a
        // bisection, so a kink of f (a contact jumping on a worn profile) cannot stall the
        // bracketed iteration.
        let mut last_abs_f = f64::INFINITY;
        let mut good_df: Option<f64> = None;
        for _ in 0..200 {
            if f.abs() < 1e-10 {
                return Ok((phi, cl, cr));
            }
            let stalled = f.abs() > 0.5 * last_abs_f;
            last_abs_f = f.abs();
            if f > 0.0 {
                pos = Some(phi);
            } else {
                neg = Some(phi);
            }
            // Rolling the wheelset lifts one wheel and lowers the other, so f falls with φ
            // (df ≈ −2·l0). A contact that has just jumped (worn flange root) can report a
            // derivative of the wrong sign; Newton with it cycles between two points on the same
            // side of the root, so the last derivative of the right sign is used instead.
            if df.is_finite() && df < 0.0 {
                good_df = Some(df);
            }
            let slope = if df.is_finite() && df < 0.0 {
                Some(df)
            } else {
                good_df
            };
            let mut next = if let Some(df) = slope {
                phi - f / df
            } else {
                f64::NAN
            };
            if let (Some(p), Some(q)) = (pos, neg) {
                let (lo, hi) = (p.min(q), p.max(q));
                if stalled || !(next > lo && next < hi) {
                    next = 0.5 * (lo + hi);
                }
                if hi - lo < 1e-15 {
                    return Ok((phi, cl, cr));
                }
            } else if !next.is_finite() {
                next = phi + 1e-4 * f.signum();
            } else {
                next = phi + (next - phi).clamp(-0.02, 0.02);
            }
            if next == phi {
                return Ok((phi, cl, cr));
            }
            phi = next;
            (f, df, cl, cr) = self.eval(y, phi)?;
        }
        Err(GeometryError::NoConvergence { y_mm: y })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::setup::LateralReference;

    /// A conical wheel z = −t·y (no flange), −60…70 mm.
    fn cone(t: f64) -> Profile {
        let pts = (-120..=140)
            .map(|i| [i as f64 * 0.5, -t * i as f64 * 0.5])
            .collect();
        Profile::new(ProfileKind::Wheel, "cone", pts).unwrap()
    }

    /// A rail whose head is a circle of radius `r` (z = r − sqrt(r² − y²)), ±0.98 r.
    fn circle_rail(r: f64) -> Profile {
        let n = 400;
        let pts = (-n..=n)
            .map(|i| {
                let y = 0.98 * r * i as f64 / n as f64;
                [y, r - (r * r - y * y).sqrt()]
            })
            .collect();
        Profile::new(ProfileKind::Rail, "circle", pts).unwrap()
    }

    /// Exact contact of a cone (slope t) on a circular rail head (radius R), both sides, by
    /// bisection on the roll: the rolled cone is a straight line of slope tan(±φ − atan t)
    /// and touches the circle where the circle has that slope. Returns (Δr, φ, yr_L).
    fn exact(t: f64, rr: f64, a: f64, b: f64, r0: f64, h: f64, y: f64) -> (f64, f64, f64) {
        let side = |u: f64, phi: f64| {
            let (s, c) = phi.sin_cos();
            let beta = phi - t.atan();
            let yw = (b + rr * beta.sin() - u - a * c + (r0 - h) * s) / (c + t * s);
            let (p, q) = (a + yw, r0 - t * yw - h);
            let zp = rr * (1.0 - beta.cos()) - (p * s + q * c);
            (zp, yw, rr * beta.sin())
        };
        let f = |phi: f64| side(y, phi).0 - side(-y, -phi).0;
        let (mut lo, mut hi) = (-0.05, 0.05);
        assert!(f(lo) * f(hi) < 0.0);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if f(m) * f(lo) > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let phi = 0.5 * (lo + hi);
        let (_, yl, yr_l) = side(y, phi);
        let (_, yr, _) = side(-y, -phi);
        (-t * (yl - yr), phi, yr_l)
    }

    #[test]
    fn cone_on_circular_rail_matches_the_closed_form_contact() {
        let t = 0.05;
        let rr = 100.0;
        for reference in [LateralReference::RailLevel, LateralReference::AxleCentre] {
            let mut setup = GeometrySetup::default();
            setup.wheelset.lateral_reference = reference;
            let w = cone(t);
            let table = contact_table(&w, &w, &circle_rail(rr), &setup).unwrap();
            let y_gp = -(rr * rr - (rr - 14.0) * (rr - 14.0)).sqrt();
            assert!((table.rail_origin_offset_mm - (717.5 - y_gp)).abs() < 1e-6);
            let h = setup.wheelset.roll_axis_depth_mm();
            for (i, &y) in table.y_mm.iter().enumerate() {
                let (dr, phi, yr_l) = exact(t, rr, 750.0, table.rail_origin_offset_mm, 460.0, h, y);
                assert!(
                    (table.delta_r_mm[i] - dr).abs() < 1e-7,
                    "y {y}: {} vs {dr}",
                    table.delta_r_mm[i]
                );
                assert!((table.roll_rad[i] - phi).abs() < 1e-10, "y {y}");
                assert!((table.left.contact_y_rail_mm[i] - yr_l).abs() < 1e-5, "y {y}");
                // Cone: contact angle = atan t ∓ φ, wheel curvature 0, rail curvature 1/R.
                assert!((table.left.contact_angle_rad[i] - (t.atan() - phi)).abs() < 1e-9);
                assert!(table.left.wheel_curvature_per_mm[i].abs() < 1e-9);
                assert!((table.left.rail_curvature_per_mm[i] - 1.0 / rr).abs() < 1e-6);
            }
            assert!(table.left.flange_contact_y_mm.is_none());
            assert_eq!(table.notes.len(), 2, "{:?}", table.notes);
        }
    }

    #[test]
    fn cone_on_knife_edge_rail_gives_two_t_y_and_its_cone_as_conicity() {
        // Nearly a knife edge: a 5 mm circle, gauge point 2 mm down. The contact stays at the
        // rail crest up to R·φ ≤ 2e-3 mm, so Δr = 2·t·y to 1e-3 relative (EN 15302 linear
        // limit), and Klingel's formula returns the cone slope t at every amplitude.
        let t = 0.05;
        let mut setup = GeometrySetup::default();
        setup.support.gauge_height_mm = 2.0;
        let w = cone(t);
        let table = contact_table(&w, &w, &circle_rail(5.0), &setup).unwrap();
        for (i, &y) in table.y_mm.iter().enumerate() {
            let lin = 2.0 * t * y;
            assert!(
                (table.delta_r_mm[i] - lin).abs() <= 1e-3 * lin.abs() + 1e-12,
                "y {y}"
            );
        }
        let report = crate::geometry::GeometryReport::new(&table);
        assert_eq!(report.conicity.len(), 76);
        for p in report.conicity.iter().chain(&report.conicity_regression) {
            assert!((p.tan_gamma_e - t).abs() < 1e-3 * t, "{p:?}");
        }
    }

    #[test]
    fn asymmetric_radii_solve_both_halves() {
        // Different wheel radii (EN 15302 E5-like 920/918): Δr(0) = r_L − r_R ≈ 1 mm for a
        // cone and the table is no longer odd; both halves are solved, both wheels touch.
        let mut setup = GeometrySetup::default();
        setup.wheelset.right_radius_mm = Some(459.0);
        let w = cone(0.05);
        let table = contact_table(&w, &w, &circle_rail(100.0), &setup).unwrap();
        let c = table.centre_index();
        assert_eq!(table.y_mm[c], 0.0);
        assert!(
            (table.delta_r_mm[c] - 1.0).abs() < 0.01,
            "{}",
            table.delta_r_mm[c]
        );
        let row = table.at(0.025).unwrap();
        assert!(row.delta_r_mm > table.delta_r_mm[c] && row.delta_r_mm < table.delta_r_mm[c + 1]);
        assert!(matches!(table.at(12.5), Err(GeometryError::OutOfRange { .. })));
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let w = cone(0.05);
        let r = circle_rail(100.0);
        // Wheel and rail swapped: the field is named.
        let e = contact_table(&r, &w, &r, &GeometrySetup::default()).unwrap_err();
        assert!(
            matches!(&e, GeometryError::Setup(f) if f.field == "left_wheel"),
            "{e}"
        );
        // Setup errors pass through with their dotted field.
        let mut s = GeometrySetup::default();
        s.lateral.y_step_mm = 1.0;
        let e = contact_table(&w, &w, &r, &s).unwrap_err();
        assert!(
            matches!(&e, GeometryError::Setup(f) if f.field == "lateral.y_step_mm"),
            "{e}"
        );
        // Gauge point deeper than the rail: named field.
        let mut s = GeometrySetup::default();
        s.support.gauge_height_mm = 39.0;
        let e = contact_table(&w, &w, &circle_rail(20.0), &s).unwrap_err();
        assert!(
            matches!(&e, GeometryError::Setup(f) if f.field == "support.gauge_height_mm"),
            "{e}"
        );
        // A wheel 230 mm beside its rail never touches it.
        let mut s = GeometrySetup::default();
        s.wheelset.back_face_y_mm = -300.0;
        let e = contact_table(&w, &w, &r, &s).unwrap_err();
        assert!(matches!(e, GeometryError::NoOverlap { .. }), "{e}");
    }

    #[test]
    fn roller_rig_carries_the_roller_curvature() {
        let mut s = GeometrySetup::default();
        s.support.roller_radius_mm = Some(500.0);
        let w = cone(0.05);
        let t = contact_table(&w, &w, &circle_rail(100.0), &s).unwrap();
        assert_eq!(t.rail_longitudinal_curvature_per_mm, 1.0 / 500.0);
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["y_mm"].as_array().unwrap().len(), 481);
        assert!(json["left"]["rolling_radius_mm"].is_array());
    }

    #[test]
    fn inclination_tilts_a_flat_topped_rail_toward_the_centre() {
        // A horizontal line rotated by atan(1/40) becomes z = −y/40 (z down).
        let pts: Vec<[f64; 2]> = (-10..=10).map(|i| [i as f64, 0.0]).collect();
        let r = incline(&pts, (1.0f64 / 40.0).atan());
        assert_eq!(r.len(), pts.len());
        for p in &r {
            assert!((p[1] + p[0] / 40.0).abs() < 1e-12);
        }
    }
}
