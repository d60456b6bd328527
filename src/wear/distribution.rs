//! Wear depth on a profile: a [`WearAccumulator`] holds the accumulated depth (mm, normal to
//! the surface) on a fixed grid of profile lateral coordinate y (mm) and places patch wear on
//! it.
//!
//! **Placement.** Strip j of a patch (contact-frame lateral position s_j, width dy) lies on the
//! profile around the contact point y_c: the contact-frame lateral axis is the profile tangent,
//! inclined by the contact angle δ to the profile's y axis, so the strip covers profile
//! y ∈ y_c ± … = y_c + σ·(s_j ± dy/2)·cos δ, where σ = ±1 says whether the contact-frame
//! lateral axis points toward +y of the profile ([`LateralSense`]). The strip's depth is spread
//! over that interval conservatively: grid cell k (centre y_0 + k·h, width h) receives the depth
//! times the fraction of the cell the strip covers, so ∫depth dy is preserved exactly (parts
//! outside the grid are counted in [`WearAccumulator::outside_mm2`]).
//!
//! **Weights.** A strip's depth per passage times the number of passages the sample stands
//! for: `weight` = distance run during the sample / sweep length of the body ([`Body`]): the
//! circumference 2πr for a wheel (wear spread over the circumference), 2πR for a roller, and
//! for a rail the rail length L the campaign's wear is averaged over (depth per passage of this
//! wheel, averaged along L).

use serde::{Deserialize, Serialize};

use super::WearError;
use super::patch::PatchWear;
use crate::FieldError;
use crate::profile::Profile;

/// Largest number of grid cells of an accumulator.
pub const MAX_GRID_CELLS: usize = 1_000_000;
/// Default grid spacing, mm.
pub const DEFAULT_SPACING_MM: f64 = 0.1;

/// The body a profile belongs to, with the length its wear is spread over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "body", rename_all = "snake_case", deny_unknown_fields)]
pub enum Body {
    /// A wheel of rolling radius `radius_m` (m, > 0): sweep length 2πr.
    Wheel {
        /// Nominal rolling radius at the taping line, m.
        radius_m: f64,
    },
    /// A rig roller of radius `radius_m`: sweep length 2πR.
    Roller {
        /// Roller radius at the top of its head, m.
        radius_m: f64,
    },
    /// A rail; wear is averaged over `length_m` of rail (sweep length L).
    Rail {
        /// Rail length the wear is averaged over, m.
        length_m: f64,
    },
}

impl Body {
    /// Check the radius or length is positive and finite; the error names `radius_m`/`length_m`.
    pub fn validate(&self) -> Result<(), FieldError> {
        let (name, v) = match *self {
            Body::Wheel { radius_m } | Body::Roller { radius_m } => ("radius_m", radius_m),
            Body::Rail { length_m } => ("length_m", length_m),
        };
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(FieldError::new(
                name,
                format!("must be a positive finite number, got {v}"),
            ))
        }
    }

    /// Length of surface one passage of the patch sweeps per unit of depth spread, m: 2πr for a
    /// wheel or roller, L for a rail.
    pub fn sweep_length_m(&self) -> f64 {
        match *self {
            Body::Wheel { radius_m } | Body::Roller { radius_m } => std::f64::consts::TAU * radius_m,
            Body::Rail { length_m } => length_m,
        }
    }

    /// Passage weight of a sample during which the contact ran `distance_m` (m) over this body:
    /// distance / sweep length.
    pub fn weight(&self, distance_m: f64) -> f64 {
        distance_m / self.sweep_length_m()
    }
}

/// Whether the contact frame's lateral axis (FASTSIM y) points toward the profile's +y (field
/// side) or toward −y. It depends on the side of the track and on the dynamics' frame; the
/// caller states it per contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralSense {
    /// Contact-frame +y = profile +y.
    #[default]
    Same,
    /// Contact-frame +y = profile −y (mirrored).
    Opposite,
}

/// Accumulated wear depth (mm) on a fixed lateral grid of one profile: cell k has centre
/// y_0 + k·h (mm) and holds the mean normal depth over the cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WearAccumulator {
    y0_mm: f64,
    spacing_mm: f64,
    depth_mm: Vec<f64>,
    outside_mm2: f64,
}

impl WearAccumulator {
    /// A zero accumulator with cells of `spacing_mm` (> 0) covering `y_min_mm…y_max_mm`
    /// (the first and last cell centres are at the ends).
    pub fn new(y_min_mm: f64, y_max_mm: f64, spacing_mm: f64) -> Result<Self, WearError> {
        if !(spacing_mm.is_finite() && spacing_mm > 0.0) {
            return Err(FieldError::new(
                "spacing_mm",
                format!("must be a positive finite number, got {spacing_mm}"),
            )
            .into());
        }
        if !(y_min_mm.is_finite() && y_max_mm.is_finite() && y_max_mm > y_min_mm) {
            return Err(FieldError::new(
                "y_range_mm",
                format!("need finite y_min < y_max, got {y_min_mm} … {y_max_mm}"),
            )
            .into());
        }
        let n = ((y_max_mm - y_min_mm) / spacing_mm - 1e-9).ceil() + 1.0;
        if n > MAX_GRID_CELLS as f64 {
            return Err(FieldError::new(
                "spacing_mm",
                format!(
                    "{n} cells over {} mm: at most {MAX_GRID_CELLS}",
                    y_max_mm - y_min_mm
                ),
            )
            .into());
        }
        let n = n as usize;
        Ok(WearAccumulator {
            y0_mm: y_min_mm,
            spacing_mm: (y_max_mm - y_min_mm) / (n - 1) as f64,
            depth_mm: vec![0.0; n],
            outside_mm2: 0.0,
        })
    }

    /// An accumulator over the lateral range of `profile`, spacing at most `spacing_mm`.
    pub fn for_profile(profile: &Profile, spacing_mm: f64) -> Result<Self, WearError> {
        let (a, b) = profile.y_range();
        Self::new(a, b, spacing_mm)
    }

    /// Grid spacing h, mm.
    pub fn spacing_mm(&self) -> f64 {
        self.spacing_mm
    }

    /// Lateral coordinate of cell `k`'s centre, mm.
    pub fn y_mm(&self, k: usize) -> f64 {
        self.y0_mm + k as f64 * self.spacing_mm
    }

    /// Cell centres, mm.
    pub fn grid_y_mm(&self) -> Vec<f64> {
        (0..self.depth_mm.len()).map(|k| self.y_mm(k)).collect()
    }

    /// Accumulated depth per cell, mm.
    pub fn depths_mm(&self) -> &[f64] {
        &self.depth_mm
    }

    /// Largest accumulated depth, mm.
    pub fn max_depth_mm(&self) -> f64 {
        self.depth_mm.iter().copied().fold(0.0, f64::max)
    }

    /// ∫ depth dy over the grid, mm² (profile-y measure; see [`super::metrics`] for the area
    /// along the surface).
    pub fn integral_mm2(&self) -> f64 {
        self.depth_mm.iter().sum::<f64>() * self.spacing_mm
    }

    /// ∫ depth dy of wear placed outside the grid (lost), mm².
    pub fn outside_mm2(&self) -> f64 {
        self.outside_mm2
    }

    /// Depth at `y_mm` by linear interpolation between cell centres (edge value outside), mm.
    pub fn depth_at(&self, y_mm: f64) -> f64 {
        let n = self.depth_mm.len();
        let u = (y_mm - self.y0_mm) / self.spacing_mm;
        if u.is_nan() || u <= 0.0 {
            return self.depth_mm[0];
        }
        if u >= (n - 1) as f64 {
            return self.depth_mm[n - 1];
        }
        let k = u as usize;
        let f = u - k as f64;
        self.depth_mm[k] * (1.0 - f) + self.depth_mm[k + 1] * f
    }

    /// Depth at `y_mm` by a Catmull–Rom cubic through the cell centres (C¹, exact for
    /// quadratics; edge value outside), never below zero where the four cells around it are all
    /// ≥ 0, mm. This is what the profile update reads: the linear interpolant's slope jumps at
    /// every cell centre, and since the cells stay put in y from one update to the next, those
    /// kinks (≈ 2° per 0.1 mm update on a 70° flank, where a 0.1 mm cell of y is 0.29 mm of
    /// surface) added up at the same places until the flank folded.
    pub fn depth_at_smooth(&self, y_mm: f64) -> f64 {
        let n = self.depth_mm.len();
        let u = (y_mm - self.y0_mm) / self.spacing_mm;
        if n < 4 || u.is_nan() || u <= 0.0 || u >= (n - 1) as f64 {
            return self.depth_at(y_mm);
        }
        let k = u as usize;
        let t = u - k as f64;
        let d = &self.depth_mm;
        let p1 = d[k];
        let p2 = d[k + 1];
        let p0 = if k > 0 { d[k - 1] } else { 2.0 * p1 - p2 };
        let p3 = if k + 2 < n { d[k + 2] } else { 2.0 * p2 - p1 };
        if p0 == 0.0 && p1 == 0.0 && p2 == 0.0 && p3 == 0.0 {
            return 0.0;
        }
        let (m1, m2) = (0.5 * (p2 - p0), 0.5 * (p3 - p1));
        let [h00, h10, h01, h11] = crate::profile::ops::hermite_basis(t);
        let v = h00 * p1 + h10 * m1 + h01 * p2 + h11 * m2;
        if p0 >= 0.0 && p1 >= 0.0 && p2 >= 0.0 && p3 >= 0.0 {
            v.max(0.0)
        } else {
            v
        }
    }

    /// The grid of `like` with the depths `depth_mm` (same length).
    pub(crate) fn from_parts(like: &WearAccumulator, depth_mm: Vec<f64>) -> Self {
        debug_assert_eq!(depth_mm.len(), like.depth_mm.len());
        WearAccumulator {
            depth_mm,
            ..like.clone()
        }
    }

    /// Multiply every depth by `factor` (e.g. to extrapolate to a step distance).
    pub fn scale(&mut self, factor: f64) {
        for d in &mut self.depth_mm {
            *d *= factor;
        }
        self.outside_mm2 *= factor;
    }

    /// Reset all depths to zero (keeping the grid).
    pub fn clear(&mut self) {
        self.depth_mm.fill(0.0);
        self.outside_mm2 = 0.0;
    }

    /// Add another accumulator on the same grid (e.g. from a parallel worker). Error
    /// `accumulator` when the grids differ.
    pub fn merge(&mut self, other: &WearAccumulator) -> Result<(), WearError> {
        if self.depth_mm.len() != other.depth_mm.len()
            || self.y0_mm != other.y0_mm
            || self.spacing_mm != other.spacing_mm
        {
            return Err(FieldError::new("accumulator", "grids differ").into());
        }
        for (a, b) in self.depth_mm.iter_mut().zip(&other.depth_mm) {
            *a += b;
        }
        self.outside_mm2 += other.outside_mm2;
        Ok(())
    }

    /// Add a uniform depth `depth_mm` (finite) over `y_lo_mm…y_hi_mm` (y_lo < y_hi), with the
    /// same conservative cell weighting as [`WearAccumulator::add_patch`].
    pub fn add_band(&mut self, y_lo_mm: f64, y_hi_mm: f64, depth_mm: f64) -> Result<(), WearError> {
        if !(y_lo_mm.is_finite() && y_hi_mm.is_finite() && y_lo_mm < y_hi_mm) {
            return Err(FieldError::new(
                "band_mm",
                format!("need finite y_lo < y_hi, got {y_lo_mm} … {y_hi_mm}"),
            )
            .into());
        }
        if !depth_mm.is_finite() {
            return Err(FieldError::new("depth_mm", format!("must be finite, got {depth_mm}")).into());
        }
        self.place(y_lo_mm, y_hi_mm, depth_mm);
        Ok(())
    }

    /// Spread depth `val` over profile y ∈ [a, b] onto the cells (cell k spans
    /// u ∈ [k, k+1) with u = (y − y0)/h + ½), each cell getting `val` × covered fraction.
    #[inline]
    fn place(&mut self, a: f64, b: f64, val: f64) {
        let inv_h = 1.0 / self.spacing_mm;
        let nf = self.depth_mm.len() as f64;
        let ua = (a - self.y0_mm) * inv_h + 0.5;
        let ub = (b - self.y0_mm) * inv_h + 0.5;
        let (ca, cb) = (ua.max(0.0), ub.min(nf));
        if cb <= ca {
            self.outside_mm2 += val * (b - a);
            return;
        }
        self.outside_mm2 += val * ((ca - ua) + (ub - cb)) * self.spacing_mm;
        cover(&mut self.depth_mm, ca, cb, val);
    }

    /// Add `factor` × another accumulator on the same grid (e.g. a step's extrapolated wear
    /// into the campaign's cumulative depth). Error `accumulator` when the grids differ, `factor`
    /// when it is not finite.
    pub fn add_scaled(&mut self, other: &WearAccumulator, factor: f64) -> Result<(), WearError> {
        if !factor.is_finite() {
            return Err(FieldError::new("factor", format!("must be finite, got {factor}")).into());
        }
        if self.depth_mm.len() != other.depth_mm.len()
            || self.y0_mm != other.y0_mm
            || self.spacing_mm != other.spacing_mm
        {
            return Err(FieldError::new("accumulator", "grids differ").into());
        }
        for (a, b) in self.depth_mm.iter_mut().zip(&other.depth_mm) {
            *a += factor * b;
        }
        self.outside_mm2 += factor * other.outside_mm2;
        Ok(())
    }

    /// Place one patch's wear: strips at profile y = `contact_y_mm` + σ·s·cos(`contact_angle_rad`)
    /// (s the strip position, σ from `sense`), depth × `weight` (number of passages, ≥ 0; see
    /// [`Body::weight`]). Errors name `contact_y_mm`, `contact_angle_rad` (|δ| < π/2) or
    /// `weight`. Allocates nothing.
    pub fn add_patch(
        &mut self,
        contact_y_mm: f64,
        contact_angle_rad: f64,
        patch: &PatchWear,
        sense: LateralSense,
        weight: f64,
    ) -> Result<(), WearError> {
        self.add_patch_spread(contact_y_mm, contact_angle_rad, patch, sense, weight, 0.0)
    }

    /// [`WearAccumulator::add_patch`] with the patch's depth spread by a Hann (raised-cosine)
    /// kernel of full width 2·`spread_mm` (profile y, ≥ 0; standard deviation
    /// spread·√(1/3 − 2/π²) = 0.36·spread, about that of a box of width spread). The strips are
    /// first placed on the grid's cells as by `add_patch`, then that cell distribution is
    /// convolved with the kernel sampled at the cell spacing h and normalised to sum 1, so
    /// ∫depth dy is kept exactly (what leaves the grid is counted in
    /// [`WearAccumulator::outside_mm2`]). A spread narrower than one cell places the strips
    /// unspread. With the patch's own width (2b·cos δ) no wear feature is narrower than the
    /// patch that made it, which ties the smoothing of the profile update to the patch size
    /// (DESIGN.md §3, "Wear"); the smooth kernel, unlike a box, leaves no strip-scale steps
    /// whose curvature the next contact search would read. Allocates two buffers of the
    /// patch's and the kernel's width.
    pub fn add_patch_spread(
        &mut self,
        contact_y_mm: f64,
        contact_angle_rad: f64,
        patch: &PatchWear,
        sense: LateralSense,
        weight: f64,
        spread_mm: f64,
    ) -> Result<(), WearError> {
        if !contact_y_mm.is_finite() {
            return Err(
                FieldError::new("contact_y_mm", format!("must be finite, got {contact_y_mm}")).into(),
            );
        }
        if !(contact_angle_rad.is_finite() && contact_angle_rad.abs() < std::f64::consts::FRAC_PI_2) {
            return Err(FieldError::new(
                "contact_angle_rad",
                format!("must be finite with |δ| < π/2, got {contact_angle_rad}"),
            )
            .into());
        }
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(
                FieldError::new("weight", format!("must be a finite number ≥ 0, got {weight}")).into(),
            );
        }
        if !(spread_mm.is_finite() && spread_mm >= 0.0) {
            return Err(FieldError::new(
                "spread_mm",
                format!("must be a finite number ≥ 0, got {spread_mm}"),
            )
            .into());
        }
        if weight == 0.0 {
            return Ok(());
        }
        let sigma = match sense {
            LateralSense::Same => 1.0,
            LateralSense::Opposite => -1.0,
        };
        let c = 1e3 * contact_angle_rad.cos() * sigma; // m along the tangent → mm of profile y
        let scale = 1e3 * weight; // m → mm, × passages
        // Each strip with depth: (lower y, upper y, depth) on the profile, mm.
        let strips = patch
            .strip_y_m()
            .iter()
            .zip(patch.depths_m())
            .zip(patch.strip_width_m())
            .filter(|&((_, &d), _)| d != 0.0)
            .map(|((&s, &d), &w)| {
                let half = 0.5 * w * c.abs();
                let yc = contact_y_mm + s * c;
                (yc - half, yc + half, d * scale)
            });
        let h = self.spacing_mm;
        let m = (spread_mm / h).floor() as usize; // kernel half-width, cells
        if m == 0 {
            for (a, b, v) in strips {
                self.place(a, b, v);
            }
            return Ok(());
        }
        // 1. The strips on the cells of a local window (cell index base + i), not clipped.
        let inv_h = 1.0 / h;
        let cell = |y: f64| (y - self.y0_mm) * inv_h + 0.5;
        let (lo, hi) = strips
            .clone()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b, _)| {
                (lo.min(cell(a)), hi.max(cell(b)))
            });
        if lo >= hi {
            return Ok(());
        }
        let base = lo.floor();
        let mut bins = vec![0.0; (hi.ceil() - base) as usize];
        for (a, b, v) in strips {
            cover(&mut bins, cell(a) - base, cell(b) - base, v);
        }
        // 2. The kernel at cell offsets −m … m, normalised to sum 1: cos²(θj/2) = (1 + cos θj)/2
        // with θ = πh/S, cos θj by the Chebyshev recurrence cos θ(j+1) = 2 cos θ · cos θj −
        // cos θ(j−1) (one cosine per patch; its error grows as m²·ε, 1e-11 of the peak at a
        // 20 mm spread, and the normalisation keeps the area exact).
        let theta = std::f64::consts::PI * h / spread_mm;
        let two_cos = 2.0 * theta.cos();
        let mut kernel = vec![0.0; 2 * m + 1];
        let (mut prev, mut cur) = (two_cos * 0.5, 1.0); // cos θ(−1), cos θ·0
        for j in 0..=m {
            let w = f64::max(0.5 * (1.0 + cur), 0.0); // ≥ 0: near θj = π the sum rounds either way
            kernel[m + j] = w;
            kernel[m - j] = w;
            (prev, cur) = (cur, two_cos * cur - prev);
        }
        let total: f64 = kernel.iter().sum();
        for w in &mut kernel {
            *w /= total;
        }
        // 3. Bin i (cell base + i) spreads onto cells base + i − m … base + i + m.
        let n = self.depth_mm.len() as f64;
        let len = kernel.len() as f64;
        for (i, &v) in bins.iter().enumerate() {
            if v == 0.0 {
                continue;
            }
            let start = base + i as f64 - m as f64; // cell of kernel[0]
            let j0 = (-start).clamp(0.0, len) as usize;
            let j1 = (n - start).clamp(j0 as f64, len) as usize;
            if j1 > j0 {
                let k0 = (start + j0 as f64) as usize;
                for (d, &w) in self.depth_mm[k0..k0 + j1 - j0].iter_mut().zip(&kernel[j0..j1]) {
                    *d += v * w;
                }
            }
            if j0 > 0 || j1 < kernel.len() {
                let off: f64 = kernel[..j0].iter().chain(&kernel[j1..]).sum();
                self.outside_mm2 += v * off * h;
            }
        }
        Ok(())
    }
}

/// Add `val` × the covered fraction of each cell k (spanning u ∈ [k, k + 1)) to `cells` for
/// u ∈ [`ua`, `ub`], 0 ≤ ua (cells past the end are left out).
#[inline]
fn cover(cells: &mut [f64], ua: f64, ub: f64, val: f64) {
    let (ka, kb) = (ua as usize, (ub.ceil() as usize).min(cells.len()));
    for (k, c) in cells.iter_mut().enumerate().take(kb).skip(ka) {
        let covered = ub.min(k as f64 + 1.0) - ua.max(k as f64);
        if covered > 0.0 {
            *c += val * covered;
        }
    }
}
