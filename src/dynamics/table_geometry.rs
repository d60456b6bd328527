//! The contact set from the table: [`TableGeometry`] implements the dynamics'
//! [`WheelRailGeometry`] from a geometry [`ContactTable`], and [`build_geometry`] makes the table
//! for a vehicle preset from full-scale profiles (scaled by 1/α for a rig of scale α).
//!
//! # Conventions matched
//!
//! The contact table (mm, 1/mm) is converted to SI once, at construction. Both the table and
//! the dynamics have y positive to the left and contact angles positive when the normal on
//! the wheel leans toward the track centre, relative to the track plane (the table's angle
//! includes the wheelset roll). The table's roll is positive when the left wheel is *lower*;
//! the dynamics' when it is *higher*: [`TableGeometry::roll_angle`] negates it. The table's y
//! refers to a point on the roll axis, by default at rail level
//! ([`LateralReference::RailLevel`], r0 below the axle centre); the dynamics' y is the
//! lateral displacement of the wheelset's centre of mass, the axle centre. From the search's
//! kinematics (src/geometry/search.rs: a wheelset point at depth Q below the roll axis lies at
//! Y = u + P cos φ − Q sin φ) the axle centre (Q = −h) is at y_axle = y_table + h·sin φ_table;
//! the table is resampled onto a uniform grid in y_axle (an error if the map is not monotonic).
//! The lever arm of a contact about the wheelset's vertical axis is the contact's lateral
//! distance from the track centre minus s·y_axle (s = +1 left, −1 right).
//!
//! # The contact set
//!
//! Every row holds each separate contact of each wheel (tread, second tread point, flange root
//! or flank: the table's [`crate::geometry::TablePatch`]es) with its own undeformed gap.
//! [`WheelRailGeometry::contacts`] interpolates each contact with itself between two rows
//! ([`blend_sets`]): a jump of the lowest contact from tread to flange is never blended into a
//! point between them, where nothing touches. The normal loads of the set follow from one
//! elastic approach per wheel (`super::wheel`).
//!
//! # Scale
//!
//! A preset with `scale_alpha` = α (5 for `roller-rig-1:5`) gets the full-scale profiles
//! scaled by 1/α (`profile::ops::scale`), the wheelset and support dimensions of the EN 15302
//! standard-gauge setup scaled by 1/α (flange-back, back-face position, gauge-point depth,
//! lateral range and step), the gauge and wheel radius of the preset, and on a roller rig
//! rollers of the preset's radius. With `roller-rig-1:5-ideal` (G ×1/α², g ×1/α) the Hertz
//! patch then scales as a length and every creep coefficient as a force (×α⁻⁴).

use super::DynamicsError;
use super::interface::{ContactGeometryError, ContactPoint, ContactSet, WheelRailGeometry, WheelSide};
use super::model::Track;
use super::params::VehicleParams;
use crate::FieldError;
use crate::geometry::{
    self, ContactTable, GeometrySetup, LateralRange, LateralReference, RailInclination, SupportSetup,
    WheelsetSetup, blend_sets,
};
use crate::profile::Profile;

/// One row of the dynamics' table: the contact set of each wheel (SI) and the roll.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    left: Vec<ContactPoint>,
    right: Vec<ContactPoint>,
    /// Roll in the dynamics' sign (left wheel up positive), rad.
    roll: f64,
}

/// A contact table as the dynamics' [`WheelRailGeometry`]: uniform grid in the axle-centre
/// lateral shift, SI units, each wheel's contact set interpolated contact by contact
/// ([`blend_sets`]) by index arithmetic (no search).
#[derive(Debug, Clone, PartialEq)]
pub struct TableGeometry {
    y_min_m: f64,
    step_m: f64,
    inv_step: f64,
    rows: Vec<Row>,
    r0_m: f64,
    l0_m: f64,
    rail_longitudinal_curvature_per_m: f64,
    /// Matching tolerance between rows, mm of wheel y.
    match_mm: f64,
    /// Gap at which a contact present in one row only has faded out, m.
    fade_gap_m: f64,
}

fn blend_rows(a: &Row, b: &Row, t: f64, match_mm: f64, fade_gap_m: f64) -> Row {
    let side = |x: &[ContactPoint], y: &[ContactPoint]| {
        let mut out = Vec::with_capacity(x.len().max(y.len()));
        blend_sets(x, y, t, match_mm, fade_gap_m, |p| out.push(p));
        out.sort_by(|p, q| p.gap_m.total_cmp(&q.gap_m));
        out.truncate(super::interface::MAX_CONTACTS);
        out
    };
    Row {
        left: side(&a.left, &b.left),
        right: side(&a.right, &b.right),
        roll: a.roll + t * (b.roll - a.roll),
    }
}

impl TableGeometry {
    /// Convert `table`, computed with the wheelset `reference` whose roll axis lies
    /// `roll_axis_depth_mm` below the axle centre (see [`WheelsetSetup::roll_axis_depth_mm`]),
    /// to the dynamics' axle-centre y in SI. `reference` only documents the intent; the depth
    /// decides (0 for [`LateralReference::AxleCentre`]). Errors when the table is too short or
    /// the axle-centre shift is not increasing along the table.
    pub fn new(
        table: &ContactTable,
        reference: LateralReference,
        roll_axis_depth_mm: f64,
    ) -> Result<Self, FieldError> {
        let n = table.len();
        if n < 3 {
            return Err(FieldError::new(
                "table",
                format!("needs at least 3 rows, got {n}"),
            ));
        }
        let h = match reference {
            LateralReference::AxleCentre => 0.0,
            LateralReference::RailLevel => roll_axis_depth_mm,
        };
        crate::error::check_range("roll_axis_depth_mm", h, 0.0, 1e4, "mm")?;
        // Axle-centre shift of every row, mm.
        let ya: Vec<f64> = (0..n)
            .map(|k| table.y_mm[k] + h * table.roll_rad[k].sin())
            .collect();
        if let Some(k) = (1..n).find(|&k| ya[k] <= ya[k - 1]) {
            return Err(FieldError::new(
                "table",
                format!(
                    "the axle-centre shift is not increasing at y = {} mm (flange climbing in the table?)",
                    table.y_mm[k]
                ),
            ));
        }
        if table.left.patches.len() != n || table.right.patches.len() != n {
            return Err(FieldError::new("table", "the table has no contact sets"));
        }
        let raw_row = |k: usize| -> Row {
            let side = |s: &geometry::SideTable, sgn: f64| -> Vec<ContactPoint> {
                s.patches[k]
                    .iter()
                    .map(|p| ContactPoint {
                        rolling_radius_m: p.rolling_radius_mm * 1e-3,
                        contact_angle_rad: p.contact_angle_rad,
                        axle_angle_rad: Some(p.axle_angle_rad),
                        // Lever arm for now; the offset from l0 is taken below.
                        lateral_offset_m: (p.contact_y_track_mm - sgn * ya[k]) * 1e-3,
                        wheel_transverse_curvature_per_m: p.wheel_curvature_per_mm * 1e3,
                        rail_transverse_curvature_per_m: p.rail_curvature_per_mm * 1e3,
                        transverse_curvature_sum_per_m: Some(p.curvature_sum_per_mm * 1e3),
                        gap_m: p.gap_mm * 1e-3,
                        wheel_y_mm: p.contact_y_wheel_mm,
                        rail_y_mm: p.contact_y_rail_mm,
                    })
                    .collect()
            };
            Row {
                left: side(&table.left, 1.0),
                right: side(&table.right, -1.0),
                roll: -table.roll_rad[k],
            }
        };
        let match_mm = table.patch_match_mm;
        let fade_gap_m = table.patch_gap_max_mm * 1e-3;
        let step_mm = (table.y_mm[n - 1] - table.y_mm[0]) / (n - 1) as f64;
        let mut rows: Vec<Row>;
        let y_min_mm;
        if h == 0.0 {
            rows = (0..n).map(raw_row).collect();
            y_min_mm = table.y_mm[0];
        } else {
            // Resample onto k·step, |k·step| within both ends (so y = 0 is a node).
            let half = ((ya[0].abs().min(ya[n - 1])) / step_mm + 1e-9).floor() as i64;
            if half < 1 {
                return Err(FieldError::new("table", "the table's axle-centre range is empty"));
            }
            rows = Vec::with_capacity(2 * half as usize + 1);
            let mut seg = 0usize;
            for k in -half..=half {
                let y = k as f64 * step_mm;
                while seg + 2 < n && ya[seg + 1] < y {
                    seg += 1;
                }
                let t = ((y - ya[seg]) / (ya[seg + 1] - ya[seg])).clamp(0.0, 1.0);
                rows.push(blend_rows(
                    &raw_row(seg),
                    &raw_row(seg + 1),
                    t,
                    match_mm,
                    fade_gap_m,
                ));
            }
            y_min_mm = -(half as f64) * step_mm;
        }
        let step_m = step_mm * 1e-3;
        let y_min_m = y_min_mm * 1e-3;
        // Centre row: y = 0 (the table grid is symmetric and contains 0); r0 and l0 from the
        // lowest contact of each wheel there.
        let c = (((0.0 - y_min_m) / step_m).round() as usize).min(rows.len() - 1);
        let lowest = |v: &[ContactPoint]| -> Result<ContactPoint, FieldError> {
            v.iter()
                .min_by(|a, b| a.gap_m.total_cmp(&b.gap_m))
                .copied()
                .ok_or_else(|| FieldError::new("table", "a row has no contact"))
        };
        let (cl, cr) = (lowest(&rows[c].left)?, lowest(&rows[c].right)?);
        let r0_m = 0.5 * (cl.rolling_radius_m + cr.rolling_radius_m);
        let l0_m = 0.5 * (cl.lateral_offset_m + cr.lateral_offset_m);
        for row in &mut rows {
            for p in row.left.iter_mut().chain(row.right.iter_mut()) {
                p.lateral_offset_m -= l0_m;
            }
        }
        let geo = Self {
            y_min_m,
            step_m,
            inv_step: 1.0 / step_m,
            rows,
            r0_m,
            l0_m,
            rail_longitudinal_curvature_per_m: table.rail_longitudinal_curvature_per_mm * 1e3,
            match_mm,
            fade_gap_m,
        };
        crate::error::check_range("table.r0", r0_m, 1e-3, 10.0, "m")?;
        crate::error::check_range("table.l0", l0_m, 1e-3, 10.0, "m")?;
        Ok(geo)
    }

    /// [`TableGeometry::new`] with the lateral reference and roll-axis depth of the `setup`
    /// the table was computed with.
    pub fn from_setup(table: &ContactTable, setup: &GeometrySetup) -> Result<Self, FieldError> {
        Self::new(
            table,
            setup.wheelset.lateral_reference,
            setup.wheelset.roll_axis_depth_mm(),
        )
    }

    /// Lateral range of the table in axle-centre shift, m (symmetric about 0).
    pub fn y_range_m(&self) -> (f64, f64) {
        (
            self.y_min_m,
            self.y_min_m + self.step_m * (self.rows.len() - 1) as f64,
        )
    }

    /// Longitudinal curvature of the rails/rollers recorded in the table, 1/m (0 on track).
    pub fn rail_longitudinal_curvature_per_m(&self) -> f64 {
        self.rail_longitudinal_curvature_per_m
    }

    /// Index and fraction of `y_m` on the grid, or the typed out-of-range error.
    #[inline]
    fn locate(&self, y_m: f64) -> Result<(usize, f64), ContactGeometryError> {
        let u = (y_m - self.y_min_m) * self.inv_step;
        let last = (self.rows.len() - 1) as f64;
        if !(u >= -1e-9 && u <= last + 1e-9) {
            let (lo, hi) = self.y_range_m();
            return Err(ContactGeometryError(format!(
                "lateral shift {:.4} mm is outside the contact table ({:.4}…{:.4} mm): flange climbing or derailment",
                y_m * 1e3,
                lo * 1e3,
                hi * 1e3
            )));
        }
        let u = u.clamp(0.0, last);
        let i = (u as usize).min(self.rows.len() - 2);
        Ok((i, u - i as f64))
    }
}

impl WheelRailGeometry for TableGeometry {
    fn contact(&self, side: WheelSide, y_m: f64) -> Result<ContactPoint, ContactGeometryError> {
        let mut set = ContactSet::default();
        self.contacts(side, y_m, &mut set)?;
        set.lowest()
            .copied()
            .ok_or_else(|| ContactGeometryError(format!("no contact at y = {:.4} mm", y_m * 1e3)))
    }

    #[inline]
    fn contacts(&self, side: WheelSide, y_m: f64, out: &mut ContactSet) -> Result<(), ContactGeometryError> {
        let (i, t) = self.locate(y_m)?;
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let (pa, pb) = match side {
            WheelSide::Left => (&a.left, &b.left),
            WheelSide::Right => (&a.right, &b.right),
        };
        out.clear();
        blend_sets(pa, pb, t, self.match_mm, self.fade_gap_m, |p| out.push(p));
        Ok(())
    }

    fn single_contact(&self) -> bool {
        false
    }

    fn roll_angle(&self, y_m: f64) -> f64 {
        match self.locate(y_m) {
            Ok((i, t)) => self.rows[i].roll + t * (self.rows[i + 1].roll - self.rows[i].roll),
            Err(_) => f64::NAN,
        }
    }

    fn nominal_rolling_radius(&self) -> f64 {
        self.r0_m
    }

    fn contact_half_distance(&self) -> f64 {
        self.l0_m
    }
}

/// Error of a geometry computation as a dynamics error (setup fields stay field errors).
fn geometry_error(e: geometry::GeometryError) -> DynamicsError {
    match e {
        geometry::GeometryError::Setup(f) => DynamicsError::Field(f),
        geometry::GeometryError::Rail(m) => DynamicsError::Field(FieldError::new("rail", m)),
        other => DynamicsError::Geometry(ContactGeometryError(other.to_string())),
    }
}

/// Full-scale standard-gauge wheelset setup (EN 15302 Annex E: flange-back 1360 mm, back face
/// 70 mm inside the taping line, gauge point 14 mm below the rail top, ±12 mm at 0.05 mm)
/// scaled by 1/α = 1/`params.scale_alpha`, with the preset's wheel radius and gauge and, on
/// a roller rig, its roller radius. The lateral reference is the default (rail level).
pub fn geometry_setup(params: &VehicleParams, track: Track) -> GeometrySetup {
    let alpha = params.scale_alpha;
    GeometrySetup {
        wheelset: WheelsetSetup {
            flange_back_mm: 1360.0 / alpha,
            back_face_y_mm: -70.0 / alpha,
            nominal_radius_mm: params.wheel_radius_m * 1e3,
            left_radius_mm: None,
            right_radius_mm: None,
            lateral_reference: LateralReference::RailLevel,
        },
        support: SupportSetup {
            gauge_mm: params.track_gauge_m * 1e3,
            gauge_height_mm: 14.0 / alpha,
            rail_inclination: RailInclination::None,
            roller_radius_mm: matches!(track, Track::RollerRig).then(|| params.roller_radius_m * 1e3),
        },
        lateral: LateralRange {
            y_max_mm: 12.0 / alpha,
            y_step_mm: 0.05 / alpha,
        },
    }
}

/// Largest half-range of a dynamics contact table, mm (the geometry setup's own bound).
pub const MAX_TABLE_HALF_RANGE_MM: f64 = 60.0;

/// The dynamics' contact table of the `left` and `right` wheels on `rail` (profiles at the
/// setup's scale), built the one way the campaign and the analyses share: the axle-centre
/// shift over `rail_level`'s range widened by `widen_mm` (a flange thinner by ΔSd lets the
/// wheelset run ΔSd further out; at most [`MAX_TABLE_HALF_RANGE_MM`]); if that search fails on
/// a worn flange, the rail-level table converted to the axle centre. The error names both
/// failures. Returns the table, its dynamics geometry and the roll axis depth used, mm.
pub fn dynamics_table(
    left: &Profile,
    right: &Profile,
    rail: &Profile,
    rail_level: &GeometrySetup,
    widen_mm: f64,
) -> Result<(ContactTable, TableGeometry, f64), String> {
    let build = |setup: &GeometrySetup| -> Result<(ContactTable, TableGeometry, f64), String> {
        let t = geometry::contact_table(left, right, rail, setup).map_err(|e| e.to_string())?;
        let h = setup.wheelset.roll_axis_depth_mm();
        let g = TableGeometry::new(&t, setup.wheelset.lateral_reference, h).map_err(|e| e.to_string())?;
        Ok((t, g, h))
    };
    let widened = |reference: LateralReference| -> GeometrySetup {
        let mut s = rail_level.clone();
        s.wheelset.lateral_reference = reference;
        s.lateral.y_max_mm = (s.lateral.y_max_mm + widen_mm.max(0.0)).min(MAX_TABLE_HALF_RANGE_MM);
        s
    };
    match build(&widened(LateralReference::AxleCentre)) {
        Ok(r) => Ok(r),
        Err(first) => build(&widened(LateralReference::RailLevel))
            .map_err(|second| format!("{first}; rail-level table: {second}")),
    }
}

/// Widening of the contact table for worn wheels of unknown new profile, mm at full scale: the
/// flange thickness the thinner flange has lost against
/// [`crate::profile::flange::NOMINAL_FLANGE_THICKNESS_MM`], where it is at least 0.1 mm (a new
/// wheel's table keeps the setup's range); 0 where a flange cannot be measured.
pub fn nominal_flange_loss_mm(wheels: &[&Profile]) -> f64 {
    use crate::profile::flange::{BACK_FACE_DISTANCE_MM, NOMINAL_FLANGE_THICKNESS_MM, flange_metrics};
    let loss = wheels
        .iter()
        .filter_map(|w| flange_metrics(w, BACK_FACE_DISTANCE_MM).ok())
        .map(|f| NOMINAL_FLANGE_THICKNESS_MM - f.sd_mm)
        .fold(0.0f64, f64::max);
    if loss >= 0.1 { loss } else { 0.0 }
}

/// The contact geometry of `params`' wheelset on `track` (tangent track or its roller rig)
/// with full-scale profiles `wheel` (both wheels) and `rail` (scaled here by 1/α; see the
/// module docs): [`dynamics_table`] widened by the [`nominal_flange_loss_mm`] of the wheel.
/// Returns the dynamics' geometry and the table it came from. A curve uses the tangent-track
/// table (the table does not depend on the curvature).
pub fn build_geometry(
    params: &VehicleParams,
    wheel: &Profile,
    rail: &Profile,
    track: Track,
) -> Result<(TableGeometry, ContactTable), DynamicsError> {
    build_geometry_pair(params, wheel, wheel, rail, track)
}

/// As [`build_geometry`] with different left and right wheel profiles (e.g. worn wheels),
/// both in canonical right-hand orientation at full scale.
pub fn build_geometry_pair(
    params: &VehicleParams,
    left_wheel: &Profile,
    right_wheel: &Profile,
    rail: &Profile,
    track: Track,
) -> Result<(TableGeometry, ContactTable), DynamicsError> {
    params.validate().map_err(|e| e.within("vehicle"))?;
    let alpha = params.scale_alpha;
    let scaled = |p: &Profile, field: &str| -> Result<Profile, FieldError> {
        if alpha == 1.0 {
            Ok(p.clone())
        } else {
            crate::profile::ops::scale(p, 1.0 / alpha).map_err(|e| FieldError::new(field, e.to_string()))
        }
    };
    let wl = scaled(left_wheel, "wheel")?;
    let wr = if std::ptr::eq(left_wheel, right_wheel) {
        wl.clone()
    } else {
        scaled(right_wheel, "right_wheel")?
    };
    let r = scaled(rail, "rail")?;
    let setup = geometry_setup(params, track);
    let widen = nominal_flange_loss_mm(&[left_wheel, right_wheel]) / alpha;
    match dynamics_table(&wl, &wr, &r, &setup, widen) {
        Ok((table, geo, _)) => Ok((geo, table)),
        // The typed error of the plain search where it has one (a bad setup or rail names its
        // field), else both searches' messages.
        Err(m) => Err(match geometry::contact_table(&wl, &wr, &r, &setup) {
            Err(e) => geometry_error(e),
            Ok(_) => DynamicsError::Geometry(ContactGeometryError(m)),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::builtin::builtin;

    fn s1002_uic60(params: &VehicleParams, track: Track) -> (TableGeometry, ContactTable) {
        build_geometry(
            params,
            &builtin("S1002").unwrap(),
            &builtin("UIC60-1:40").unwrap(),
            track,
        )
        .unwrap()
    }

    /// Sign conventions of TableGeometry on S1002/UIC60 1:40: a wheelset shifted to the left
    /// (y > 0) rolls on a larger left radius, its left wheel rises (dynamics: roll > 0), and
    /// the left contact moves toward the wheelset centre (shorter lever arm); the symmetric
    /// wheelset is mirror-symmetric; outside the table the error is typed.
    #[test]
    fn table_geometry_signs_and_symmetry() {
        let p = VehicleParams::full_scale();
        let (g, t) = s1002_uic60(&p, Track::Tangent);
        assert!(
            (g.nominal_rolling_radius() - 0.5).abs() < 2e-3,
            "{}",
            g.nominal_rolling_radius()
        );
        assert!((g.contact_half_distance() - t.e_mm * 1e-3).abs() < 1e-9);
        for y in [1e-3, 3e-3, 5e-3] {
            let l = g.contact(WheelSide::Left, y).unwrap();
            let r = g.contact(WheelSide::Right, y).unwrap();
            assert!(l.rolling_radius_m > r.rolling_radius_m, "y {y}");
            // Gravitational stiffness restores: −Q(tan δ_L − tan δ_R) < 0 for y > 0.
            assert!(l.contact_angle_rad > r.contact_angle_rad, "y {y}");
            assert!(g.roll_angle(y) > 0.0);
            assert!(l.lateral_offset_m < 0.0 && r.lateral_offset_m > 0.0);
            let lm = g.contact(WheelSide::Left, -y).unwrap();
            let rm = g.contact(WheelSide::Right, -y).unwrap();
            assert!((lm.rolling_radius_m - r.rolling_radius_m).abs() < 1e-12);
            assert!((rm.contact_angle_rad - l.contact_angle_rad).abs() < 1e-12);
            assert!((lm.lateral_offset_m - r.lateral_offset_m).abs() < 1e-12);
            assert!((g.roll_angle(-y) + g.roll_angle(y)).abs() < 1e-15);
        }
        // The axle-centre table ends at ±12 mm, in flange-root contact on the left wheel
        // (S1002 on UIC60 1:40 leaves the tread for the flange root near 5–6 mm).
        let (_, hi) = g.y_range_m();
        assert!((hi - 0.012).abs() < 1e-9, "{hi}");
        let at_end = g.contact(WheelSide::Left, hi).unwrap().contact_angle_rad;
        assert!(at_end > 0.6, "{at_end}");
        let e = g.contact(WheelSide::Left, hi + 1e-4).unwrap_err();
        assert!(e.0.contains("outside the contact table"), "{e}");
        assert!(g.contact(WheelSide::Left, f64::NAN).is_err());
    }

    /// The rail-level table resampled to axle-centre y equals the table computed directly with
    /// the axle-centre reference (same rigid configurations, other parametrisation), up to
    /// the linear-interpolation error; with the opposite sign of the h·sin φ term the rolling
    /// radii would differ by ≈ 2h·φ·tanγ (≈ 0.1 mm at 3 mm), far beyond the tolerance.
    #[test]
    fn rail_level_table_resamples_onto_axle_centre_y() {
        let p = VehicleParams::full_scale();
        let (g_rail, _) = s1002_uic60(&p, Track::Tangent);
        let mut setup = geometry_setup(&p, Track::Tangent);
        setup.wheelset.lateral_reference = LateralReference::AxleCentre;
        setup.lateral.y_max_mm = 7.0;
        let w = builtin("S1002").unwrap();
        let r = builtin("UIC60-1:40").unwrap();
        let t = geometry::contact_table(&w, &w, &r, &setup).unwrap();
        let g_axle = TableGeometry::new(&t, LateralReference::AxleCentre, 0.0).unwrap();
        for y in [-4e-3, -1.3e-3, 0.0, 0.7e-3, 2.9e-3, 4.4e-3] {
            for side in [WheelSide::Left, WheelSide::Right] {
                let a = g_rail.contact(side, y).unwrap();
                let b = g_axle.contact(side, y).unwrap();
                assert!(
                    (a.rolling_radius_m - b.rolling_radius_m).abs() < 2e-6,
                    "{y} {a:?} {b:?}"
                );
                assert!(
                    (a.lateral_offset_m - b.lateral_offset_m).abs() < 2e-5,
                    "{y} {a:?} {b:?}"
                );
            }
            assert!((g_rail.roll_angle(y) - g_axle.roll_angle(y)).abs() < 1e-6);
        }
    }

    #[test]
    fn rig_geometry_is_the_scaled_full_scale_one() {
        // Exact similarity of the geometry: profiles and setup ×1/5 give lengths ×1/5 and the
        // same angles (the contact search is scale-free up to its tolerances).
        let (gf, _) = s1002_uic60(&VehicleParams::full_scale(), Track::Tangent);
        let (gr, tr) = s1002_uic60(&VehicleParams::roller_rig_1_5(false), Track::RollerRig);
        assert!((tr.rail_longitudinal_curvature_per_mm - 1.0 / 180.0).abs() < 1e-15);
        assert!((gr.rail_longitudinal_curvature_per_m() - 1.0 / 0.18).abs() < 1e-9);
        assert!((gr.nominal_rolling_radius() * 5.0 / gf.nominal_rolling_radius() - 1.0).abs() < 1e-6);
        for y in [0.5e-3, 2e-3, 4e-3] {
            let f = gf.contact(WheelSide::Left, y).unwrap();
            let r = gr.contact(WheelSide::Left, y / 5.0).unwrap();
            assert!(
                (r.contact_angle_rad - f.contact_angle_rad).abs() < 1e-4,
                "{y}: {f:?} {r:?}"
            );
            assert!((5.0 * r.lateral_offset_m - f.lateral_offset_m).abs() < 1e-5);
        }
    }
}
