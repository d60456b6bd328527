//! FASTSIM: Kalker's fast algorithm for the simplified theory of rolling contact
//! (Kalker, J.J. 1982, "A fast algorithm for the simplified theory of rolling contact",
//! Vehicle System Dynamics 11:1–13).
//!
//! The elliptic patch (x/a)² + (y/b)² ≤ 1 is cut into strips across y (centres y_j, widths
//! dy_j): `my` strips of equal width 2b/my, or Kalker's 1982 layout around the spin pole with
//! his strip tolerance ([`super::strips`]; [`Fastsim::with_layout`]); each strip, of half-length a_j = a√(1 − y_j²/b²), into `mx` elements of
//! length dx_j = 2a_j/mx with centres x_i = a_j − (i + ½)dx_j, marched from the leading edge
//! x = +a_j (traction zero) to the trailing edge. The traction lives at the element centres:
//!
//! ```text
//! p_x,trial(i) = p_x(i−1) − (ξ/L1 − φ y_j/L3)·h
//! p_y,trial(i) = p_y(i−1) − (η/L2 + φ x_m/L3)·h
//! ```
//!
//! with h = dx_j/2 and x_m = a_j − dx_j/4 for the first element (from the leading edge to its
//! centre), h = dx_j and x_m = a_j − i·dx_j (midway between two centres) for the others, and
//! Kalker's three flexibilities L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G),
//! L3 = πa√(a/b)/(4 C23 G) ([`super::kalker`]). Where |p_trial| exceeds the traction bound
//! g = μ p(x_i, y_j) the traction is scaled back onto it (slip), else kept (adhesion). Forces
//! and moment are midpoint sums over the cells. Traction and bound at the same point make the
//! scheme converge at second order: 81×81 is within 0.25 % of 400×400 in Fy on CONTACT's
//! example (integrating a whole element to its centre instead, as a naive port does, gives
//! 2.7 %). The fine-grid limit (Fy = −1.593e4 N there) is that of Kalker's strip scheme
//! (README: ≈ −1.59e4 N), 1.9 % from CONTACT's 220×220.
//!
//! The traction bound is Kalker's parabolic one, p = p0(1 − x²/a² − y²/b²) with
//! p0 = 2N/(πab) (so that ∫p = N), or optionally the elliptic (Hertzian) one,
//! p = p0 √(1 − x²/a² − y²/b²) with p0 = 3N/(2πab).
//!
//! Kalker's 1982 strip layout (split at the spin pole, strips halved toward it while wider than
//! twice the strip tolerance) with this element scheme reproduces all five of his normalised
//! 5×5 results to the printed digits (tests/contact_reference.rs); on CONTACT's example it
//! changes Fy and Mz by less than 1e-4 relative from the uniform layout at 40…400 strips.
//!
//! **Sign convention.** ξ, η (dimensionless) and φ (1/m) are the creepages and spin of the
//! wheel relative to the rail (rigid slip velocity of the wheel surface minus that of the rail,
//! divided by the rolling speed V); Fx, Fy (N) and Mz (N·m) are the force and moment of the
//! rail on the wheel, in the contact frame (x rolling direction, y lateral, z completing a
//! right-handed frame). For small creepages they equal Kalker's linear theory,
//! Fx = −G c² C11 ξ, Fy = −G c² C22 η − G c³ C23 φ. CONTACT (eve70a) states creepages of body 1
//! relative to body 2 and forces on body 1; with body 1 = rail both the creepages and the
//! forces change sign together, so the same numbers in give the same numbers out: a CONTACT
//! input (ξ, η, φ) with its result (Fx, Fy, Mz) reads, in railwear, as the wheel's creepage and
//! the force on the wheel with the same values.
//!
//! **Cell field.** Cell (i, j) reports its centre, area, the pressure of the bound, the
//! traction and the slip state there. In a slipping cell the micro-slip (a creepage, multiply
//! by V for a velocity) is s = (L1 (p_x − p_x,trial), L2 (p_y − p_y,trial))/h: the flexibility
//! times the traction the bound cut off, per unit rolling distance. It is zero in adhesion, opposite to the traction in
//! slip, and tends to the rigid slip (ξ, η) of a fully sliding patch (the spin part is scaled
//! by L1/L3 resp. L2/L3, FASTSIM's own flexibility for spin).
//!
//! **Speed.** For each element row the update sweeps all strips (lanes = strips; the per-strip state
//! is a few arrays that stay in L1), so independent strips overlap in the pipeline. Per-grid
//! constants live in the reusable [`Fastsim`] solver: a call allocates nothing. On x86-64 with
//! AVX2/FMA (detected at run time; no `-C target-cpu` needed) the row update uses intrinsics
//! and replaces g/√t² by a refined reciprocal square root; the portable loop gives the same
//! slip/adhesion decisions and totals to ~1e-13 relative.

use crate::FieldError;

use super::kalker;
use super::strips::{self, StripLayout};

/// Smallest and largest number of elements per direction.
pub const GRID_MIN: usize = 2;
/// Largest number of elements per direction (401 × 401 cells).
pub const GRID_MAX: usize = 401;

/// Strips are padded to a multiple of this (the SIMD width, with room for wider vectors).
const LANES: usize = 8;

/// The traction bound g = μ p of FASTSIM.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TractionBound {
    /// Kalker's original: parabolic pressure p0(1 − x²/a² − y²/b²), p0 = 2N/(πab).
    #[default]
    Parabolic,
    /// Hertzian pressure p0√(1 − x²/a² − y²/b²), p0 = 3N/(2πab).
    Elliptic,
}

/// Discretisation: `mx` elements along each strip (rolling direction), `my` strips.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Grid {
    /// Elements per strip, along x (2…=401).
    pub mx: usize,
    /// Strips across y (2…=401).
    pub my: usize,
}

impl Default for Grid {
    /// 81 × 81, as in Kalker's paper.
    fn default() -> Self {
        Grid { mx: 81, my: 81 }
    }
}

impl Grid {
    /// Check 2 ≤ mx, my ≤ 401; the error names the field `grid`.
    pub fn validate(&self) -> Result<(), FieldError> {
        for (n, what) in [(self.mx, "mx"), (self.my, "my")] {
            if !(GRID_MIN..=GRID_MAX).contains(&n) {
                return Err(FieldError::new(
                    "grid",
                    format!("{what} = {n} elements: must be between {GRID_MIN} and {GRID_MAX}"),
                ));
            }
        }
        Ok(())
    }
}

/// One FASTSIM problem in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastsimInput {
    /// Semi-axis along the rolling direction, m.
    pub a: f64,
    /// Lateral semi-axis, m.
    pub b: f64,
    /// Normal load, N (> 0).
    pub normal: f64,
    /// Coefficient of friction (> 0).
    pub mu: f64,
    /// Shear modulus G, Pa (default steel 8.2e10).
    pub g_mod: f64,
    /// Poisson's ratio ν ∈ [0, 0.5) (default 0.28).
    pub nu: f64,
    /// Longitudinal creepage ξ of the wheel relative to the rail (dimensionless).
    pub xi: f64,
    /// Lateral creepage η (dimensionless).
    pub eta: f64,
    /// Spin creepage φ, 1/m.
    pub phi: f64,
    /// Traction bound.
    pub bound: TractionBound,
}

impl FastsimInput {
    /// Validate every value; errors name the API field (`a_mm`, `normal_n`, `mu`, …).
    pub fn validate(&self) -> Result<(), FieldError> {
        let pos = |field: &str, v: f64| -> Result<(), FieldError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FieldError::new(
                    field,
                    format!("must be a positive finite number, got {v}"),
                ))
            }
        };
        pos("a_mm", self.a)?;
        pos("b_mm", self.b)?;
        pos("normal_n", self.normal)?;
        pos("g_pa", self.g_mod)?;
        crate::error::check_range("mu", self.mu, 1e-6, 10.0, "")?;
        if !(self.nu.is_finite() && (0.0..0.5).contains(&self.nu)) {
            return Err(FieldError::new(
                "nu",
                format!("must be in [0, 0.5), got {}", self.nu),
            ));
        }
        self.validate_creepages()?;
        let r = self.a / self.b;
        if !(1e-3..=1e3).contains(&r) {
            return Err(FieldError::new(
                "b_mm",
                format!("a/b = {r} is outside 0.001…1000"),
            ));
        }
        Ok(())
    }

    /// Validate the creepages alone (ξ, η within ±10, spin within ±10 /mm): what changes
    /// between calls on one prepared patch ([`crate::contact::creep::LinearPatch`]).
    pub fn validate_creepages(&self) -> Result<(), FieldError> {
        crate::error::check_range("xi", self.xi, -10.0, 10.0, "")?;
        crate::error::check_range("eta", self.eta, -10.0, 10.0, "")?;
        crate::error::check_range("spin_per_mm", self.phi * 1e-3, -10.0, 10.0, "1/mm")?;
        Ok(())
    }

    /// Kalker's three flexibilities (L1, L2, L3), m/Pa, of the simplified theory.
    pub fn flexibilities(&self) -> Result<(f64, f64, f64), FieldError> {
        let c = kalker::coefficients(self.a / self.b, self.nu)?;
        let l1 = 8.0 * self.a / (3.0 * c.c11 * self.g_mod);
        let l2 = 8.0 * self.a / (3.0 * c.c22 * self.g_mod);
        let l3 = std::f64::consts::PI * self.a * (self.a / self.b).sqrt() / (4.0 * c.c23 * self.g_mod);
        Ok((l1, l2, l3))
    }
}

/// Totals of one FASTSIM call.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct FastsimResult {
    /// Longitudinal force of the rail on the wheel, N.
    pub fx: f64,
    /// Lateral force, N.
    pub fy: f64,
    /// Spin moment about the patch centre, N·m.
    pub mz: f64,
    /// Fraction of the discretised patch area that slips (0…1).
    pub slip_fraction: f64,
}

/// Per-cell result, structure of arrays; cell (i, j) — element i from the leading edge of
/// strip j — is at index `i * my + j`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CellField {
    /// Elements per strip.
    pub mx: usize,
    /// Strips.
    pub my: usize,
    /// Cell centre x (rolling direction), m.
    pub x: Vec<f64>,
    /// Cell centre y (lateral), m.
    pub y: Vec<f64>,
    /// Cell area dx_j·dy_j, m².
    pub area: Vec<f64>,
    /// Width dy_j of each strip, m (length `my`; all equal for the uniform layout).
    pub strip_width: Vec<f64>,
    /// Pressure of the traction bound (parabolic or Hertzian), Pa.
    pub pressure: Vec<f64>,
    /// Tangential traction of the rail on the wheel, x, Pa.
    pub tx: Vec<f64>,
    /// Tangential traction, y, Pa.
    pub ty: Vec<f64>,
    /// True where the cell slips, false in adhesion.
    pub slip: Vec<bool>,
    /// Micro-slip of the wheel relative to the rail, x, as a creepage (× V for m/s).
    pub sx: Vec<f64>,
    /// Micro-slip, y, as a creepage.
    pub sy: Vec<f64>,
}

impl CellField {
    fn resize(&mut self, mx: usize, my: usize) {
        let n = mx * my;
        self.mx = mx;
        self.my = my;
        for v in [
            &mut self.x,
            &mut self.y,
            &mut self.area,
            &mut self.pressure,
            &mut self.tx,
            &mut self.ty,
            &mut self.sx,
            &mut self.sy,
        ] {
            v.resize(n, 0.0);
        }
        self.slip.resize(n, false);
        self.strip_width.resize(my, 0.0);
    }
}

/// Dimensionless kernel parameters: adhesion slope −(cx + cxy·y, cy + cyx·x), bound factor.
#[derive(Clone, Copy)]
struct KernelParams {
    cx: f64,
    cxy: f64,
    cy: f64,
    cyx: f64,
    /// Bound scale: g = gmax·(1 − x²/a² − y²/b²) (parabolic) or its square root (elliptic).
    gmax: f64,
    a: f64,
    b: f64,
    elliptic: bool,
    /// L1, L2 for the slip field.
    l1: f64,
    l2: f64,
    /// Friction coefficient (to report the pressure).
    mu: f64,
}

/// Sums per strip written by the kernel.
#[derive(Default, Clone)]
struct StripSums {
    spx: Vec<f64>,
    spy: Vec<f64>,
    sipy: Vec<f64>,
    nslip: Vec<f64>,
}

/// Per-strip working arrays of the kernel (length `padded`).
#[derive(Default, Clone)]
struct Work {
    dpx: Vec<f64>,
    dpy: Vec<f64>,
    kdy: Vec<f64>,
    gj: Vec<f64>,
    dx: Vec<f64>,
    px: Vec<f64>,
    py: Vec<f64>,
    scale: Vec<f64>,
    tpx: Vec<f64>,
    tpy: Vec<f64>,
}

/// Reusable FASTSIM solver for one grid: holds the per-grid constants and the output buffers,
/// so repeated calls allocate nothing.
#[derive(Clone)]
pub struct Fastsim {
    grid: Grid,
    /// Strip layout across y (uniform, or Kalker's, laid per call from the spin pole).
    layout: StripLayout,
    /// Strips of the current layout.
    nstrips: usize,
    /// `nstrips` padded to a multiple of LANES (padding strips have zero length).
    padded: usize,
    /// Normalised strip centres y_j/b (padding lanes: 0, their sums are ignored).
    yn: Vec<f64>,
    /// √(1 − yn²) (padding lanes: 0).
    an: Vec<f64>,
    /// Normalised strip widths (the patch spans 2; padding lanes: 0).
    wn: Vec<f64>,
    /// Scratch for laying Kalker's strips (capacity reserved in `with_layout`).
    lay_c: Vec<f64>,
    lay_w: Vec<f64>,
    /// Element centres in units of dx from the leading edge: i + ½.
    ci: Vec<f64>,
    /// (i + ½)(mx − i − ½) (parabolic bound weights at the element centres).
    wpar: Vec<f64>,
    /// √wpar (elliptic weights).
    well: Vec<f64>,
    sums: StripSums,
    work: Work,
    field: CellField,
    kind: KernelKind,
}

#[derive(Clone, Copy, Debug)]
enum KernelKind {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl std::fmt::Debug for Fastsim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fastsim")
            .field("grid", &self.grid)
            .field("layout", &self.layout)
            .field("kernel", &self.kind)
            .finish()
    }
}

impl Fastsim {
    /// Build a solver for `grid` (validated: 2…401 per direction) with `my` uniform strips.
    pub fn new(grid: Grid) -> Result<Self, FieldError> {
        Self::with_layout(grid, StripLayout::Uniform)
    }

    /// Build a solver for `grid` whose strips follow `layout` ([`super::strips`]): uniform, or
    /// Kalker's 1982 layout around the spin pole (then `my` is his nominal strip count and the
    /// strips are laid again on each call).
    pub fn with_layout(grid: Grid, layout: StripLayout) -> Result<Self, FieldError> {
        grid.validate()?;
        layout.validate()?;
        let Grid { mx, my } = grid;
        let cap = layout.capacity(my).div_ceil(LANES) * LANES;
        let mut yn = vec![0.0; cap];
        let mut an = vec![0.0; cap];
        let mut wn = vec![0.0; cap];
        let (mut lay_c, mut lay_w) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        strips::lay(StripLayout::Uniform, my, None, &mut lay_c, &mut lay_w);
        for j in 0..my {
            yn[j] = lay_c[j];
            an[j] = (1.0 - lay_c[j] * lay_c[j]).sqrt();
            wn[j] = lay_w[j];
        }
        let padded = my.div_ceil(LANES) * LANES;
        let ci: Vec<f64> = (0..mx).map(|i| i as f64 + 0.5).collect();
        let wpar: Vec<f64> = ci.iter().map(|&c| c * (mx as f64 - c)).collect();
        let well = wpar.iter().map(|w| w.sqrt()).collect();
        let sums = StripSums {
            spx: vec![0.0; cap],
            spy: vec![0.0; cap],
            sipy: vec![0.0; cap],
            nslip: vec![0.0; cap],
        };
        let z = vec![0.0; cap];
        let work = Work {
            dpx: z.clone(),
            dpy: z.clone(),
            kdy: z.clone(),
            gj: z.clone(),
            dx: z.clone(),
            px: z.clone(),
            py: z.clone(),
            scale: z.clone(),
            tpx: z.clone(),
            tpy: z,
        };
        Ok(Fastsim {
            work,
            grid,
            layout,
            nstrips: my,
            padded,
            yn,
            an,
            wn,
            lay_c,
            lay_w,
            ci,
            wpar,
            well,
            sums,
            field: CellField::default(),
            kind: detect_kernel(),
        })
    }

    /// Use the portable (non-SIMD-specialised) kernel from now on; for tests that check the
    /// run-time-selected kernels give the same answers.
    pub fn use_portable_kernel(&mut self) {
        self.kind = KernelKind::Portable;
    }

    /// Name of the kernel picked at run time (`portable` or `avx2`).
    pub fn kernel_name(&self) -> &'static str {
        match self.kind {
            KernelKind::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            KernelKind::Avx2 => "avx2",
        }
    }

    /// The grid of this solver.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// The strip layout of this solver.
    pub fn layout(&self) -> StripLayout {
        self.layout
    }

    /// Number of strips of the last call (`my` for the uniform layout).
    pub fn strip_count(&self) -> usize {
        self.nstrips
    }

    /// Lay Kalker's strips for the spin pole of `p` (no-op for the uniform layout, laid once).
    fn lay_strips(&mut self, p: &KernelParams) {
        if self.layout == StripLayout::Uniform {
            return;
        }
        // Adhesion slope −(cx + cxy·y, cy + cyx·x): in Kalker's normalised terms (x' = x/a,
        // y' = y/b) ux = cx, fx = −cxy·b, uy = cy, fy = cyx·a.
        let pole = strips::spin_pole(p.cx, p.cy, -p.cxy * p.b, p.cyx * p.a);
        strips::lay(self.layout, self.grid.my, pole, &mut self.lay_c, &mut self.lay_w);
        let n = self.lay_c.len();
        let padded = n.div_ceil(LANES) * LANES;
        for j in 0..padded {
            let (y, w) = if j < n {
                (self.lay_c[j], self.lay_w[j])
            } else {
                (0.0, 0.0)
            };
            self.yn[j] = y;
            self.an[j] = if j < n { (1.0 - y * y).max(0.0).sqrt() } else { 0.0 };
            self.wn[j] = w;
        }
        self.nstrips = n;
        self.padded = padded;
    }

    /// Solve one problem: totals only.
    pub fn solve(&mut self, input: &FastsimInput) -> Result<FastsimResult, FieldError> {
        let p = self.params(input)?;
        self.lay_strips(&p);
        Ok(self.run::<false>(&p, input.a, input.b))
    }

    /// Solve one problem and fill the per-cell field (positions, pressure, traction, slip flag,
    /// micro-slip); the field is borrowed from the solver's buffer.
    pub fn solve_with_field(
        &mut self,
        input: &FastsimInput,
    ) -> Result<(FastsimResult, &CellField), FieldError> {
        let p = self.params(input)?;
        self.lay_strips(&p);
        self.field.resize(self.grid.mx, self.nstrips);
        for j in 0..self.nstrips {
            self.field.strip_width[j] = input.b * self.wn[j];
        }
        let r = self.run::<true>(&p, input.a, input.b);
        Ok((r, &self.field))
    }

    /// After [`Fastsim::solve_with_field`]: replace the field's pressure by Hertz's ellipsoidal
    /// distribution p0·√(1 − x²/a² − y²/b²), p0 = 3N/(2πab) (Johnson 1985 eq. 4.25), for the
    /// patch of semi-axes `a`, `b` (m) under `normal` (N), and return the field. The tractions
    /// and the slip keep the bound they were solved with (Kalker's parabolic one by default):
    /// the parabolic bound exists to make FASTSIM's totals right, but its peak is 4/3 of
    /// Hertz's, and the wear maps (KTH: Jendel 2002, Wear 253) are drawn in the Hertzian
    /// contact pressure.
    pub fn field_with_hertz_pressure(&mut self, a: f64, b: f64, normal: f64) -> &CellField {
        let p0 = 1.5 * normal / (std::f64::consts::PI * a * b);
        let f = &mut self.field;
        for ((p, &x), &y) in f.pressure.iter_mut().zip(&f.x).zip(&f.y) {
            let u = 1.0 - (x / a).powi(2) - (y / b).powi(2);
            *p = if u > 0.0 { p0 * u.sqrt() } else { 0.0 };
        }
        &self.field
    }

    /// Kalker's normalised problem (Kalker 1982): unit circle, traction bound 1 − x² − y²
    /// (parabolic) or √(1 − x² − y²) (elliptic), adhesion slope −(ux − fx·y, uy + fy·x) per unit
    /// rolling distance; returns the normalised totals (Tx, Ty) = F/(μN).
    ///
    /// Relation to the dimensional form (parabolic bound, P = p/(μp0), x' = x/a, y' = y/b):
    /// ux = aξ/(μp0L1), uy = aη/(μp0L2), fx = abφ/(μp0L3), fy = a²φ/(μp0L3). The totals oppose
    /// the creepage, like the dimensional forces; Kalker's 1982 table lists Tx with the sign of
    /// ux (and Ty against uy), so compare his Tx with −Tx from here.
    pub fn solve_normalised(
        &mut self,
        ux: f64,
        uy: f64,
        fx: f64,
        fy: f64,
        bound: TractionBound,
    ) -> (f64, f64) {
        let p = KernelParams {
            cx: ux,
            cxy: -fx,
            cy: uy,
            cyx: fy,
            gmax: 1.0,
            a: 1.0,
            b: 1.0,
            elliptic: bound == TractionBound::Elliptic,
            l1: 1.0,
            l2: 1.0,
            mu: 1.0,
        };
        self.lay_strips(&p);
        let r = self.run::<false>(&p, 1.0, 1.0);
        let mun = match bound {
            TractionBound::Parabolic => std::f64::consts::FRAC_PI_2,
            TractionBound::Elliptic => 2.0 * std::f64::consts::PI / 3.0,
        };
        (r.fx / mun, r.fy / mun)
    }

    fn params(&self, input: &FastsimInput) -> Result<KernelParams, FieldError> {
        input.validate()?;
        let (l1, l2, l3) = input.flexibilities()?;
        let area = std::f64::consts::PI * input.a * input.b;
        let p0 = match input.bound {
            TractionBound::Parabolic => 2.0 * input.normal / area,
            TractionBound::Elliptic => 1.5 * input.normal / area,
        };
        Ok(KernelParams {
            cx: input.xi / l1,
            cxy: -input.phi / l3,
            cy: input.eta / l2,
            cyx: input.phi / l3,
            gmax: input.mu * p0,
            a: input.a,
            b: input.b,
            elliptic: input.bound == TractionBound::Elliptic,
            l1,
            l2,
            mu: input.mu,
        })
    }

    fn run<const FIELD: bool>(&mut self, p: &KernelParams, a: f64, b: f64) -> FastsimResult {
        match self.kind {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the kind was chosen by run-time detection of these CPU features.
            KernelKind::Avx2 => unsafe { kernel_avx2::<FIELD>(self, p) },
            KernelKind::Portable => kernel::<FIELD>(self, p),
        }
        // Totals from the strip sums.
        let mx = self.grid.mx;
        let (mut fx, mut fy, mut mz, mut aslip, mut atot) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for j in 0..self.nstrips {
            let aj = a * self.an[j];
            let dx = 2.0 * aj / mx as f64;
            let y = b * self.yn[j];
            let da = dx * b * self.wn[j];
            fx += da * self.sums.spx[j];
            fy += da * self.sums.spy[j];
            mz += da * (aj * self.sums.spy[j] - dx * self.sums.sipy[j] - y * self.sums.spx[j]);
            aslip += da * self.sums.nslip[j];
            atot += da * mx as f64;
        }
        FastsimResult {
            fx,
            fy,
            mz,
            slip_fraction: aslip / atot,
        }
    }
}

fn detect_kernel() -> KernelKind {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return KernelKind::Avx2;
        }
    }
    KernelKind::Portable
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn kernel_avx2<const FIELD: bool>(s: &mut Fastsim, p: &KernelParams) {
    kernel_impl::<FIELD, true>(s, p)
}

/// The marching loop (scheme in the module docs): for each element row i the sweep runs over
/// all strips (lanes = strips, state in small arrays that stay in L1), so independent strips
/// overlap in the pipeline instead of waiting on one strip's sqrt/div chain.
#[inline(always)]
fn kernel<const FIELD: bool>(s: &mut Fastsim, p: &KernelParams) {
    kernel_impl::<FIELD, false>(s, p)
}

/// [`kernel`]; with `SIMD` the row update uses AVX2/FMA intrinsics (caller guarantees the
/// CPU features).
#[inline(always)]
fn kernel_impl<const FIELD: bool, const SIMD: bool>(s: &mut Fastsim, p: &KernelParams) {
    let mx = s.grid.mx;
    let n = s.padded;
    let inv_mx = 1.0 / mx as f64;
    let ws = &mut s.work;
    {
        let (dpx, dpy, kdy, gj, dxv) = (
            &mut ws.dpx[..n],
            &mut ws.dpy[..n],
            &mut ws.kdy[..n],
            &mut ws.gj[..n],
            &mut ws.dx[..n],
        );
        for j in 0..n {
            let aj = p.a * s.an[j];
            let y = p.b * s.yn[j];
            let dx = 2.0 * aj * inv_mx;
            dxv[j] = dx;
            dpx[j] = -(p.cx + p.cxy * y) * dx;
            // full-step p_y increment with the slope taken at x = aj − c·dx:
            // −(cy + cyx (aj − c·dx))·dx = dpy + c·kdy
            dpy[j] = -(p.cy + p.cyx * aj) * dx;
            kdy[j] = p.cyx * dx * dx;
            // bound at centre i: g = gmax (aj² − x²)/a² = gmax dx²/a² · (i+½)(mx−i−½)  (parabolic)
            gj[j] = if p.elliptic {
                p.gmax * dx / p.a
            } else {
                p.gmax * dx * dx / (p.a * p.a)
            };
        }
        for v in [
            &mut ws.px,
            &mut ws.py,
            &mut s.sums.spx,
            &mut s.sums.spy,
            &mut s.sums.sipy,
            &mut s.sums.nslip,
        ] {
            v[..n].fill(0.0);
        }
    }
    // Element centres i = 0…mx−1, x_i = aj − (i+½)dx. The first step, from the leading edge
    // to the first centre, is half an element with the slope at its midpoint (aj − dx/4); the
    // others are whole elements with the slope midway between two centres (aj − i·dx).
    for i in 0..mx {
        let wk = if p.elliptic { s.well[i] } else { s.wpar[i] };
        let cm = s.ci[i];
        let (hf, cs) = if i == 0 { (0.5, 0.25) } else { (1.0, i as f64) };
        let ws = &mut s.work;
        {
            let (px, py) = (&mut ws.px[..n], &mut ws.py[..n]);
            let (dpx, dpy, kdy, gj) = (&ws.dpx[..n], &ws.dpy[..n], &ws.kdy[..n], &ws.gj[..n]);
            let (spx, spy, sipy, nsl) = (
                &mut s.sums.spx[..n],
                &mut s.sums.spy[..n],
                &mut s.sums.sipy[..n],
                &mut s.sums.nslip[..n],
            );
            let (sc_out, tpx, tpy) = (&mut ws.scale[..n], &mut ws.tpx[..n], &mut ws.tpy[..n]);
            #[cfg(target_arch = "x86_64")]
            let done = if SIMD {
                let rows = Rows {
                    px,
                    py,
                    dpx,
                    dpy,
                    kdy,
                    gj,
                    spx,
                    spy,
                    sipy,
                    nsl,
                    sc_out,
                    tpx,
                    tpy,
                };
                // SAFETY: SIMD is only set in kernel_avx2, chosen by run-time detection.
                unsafe { row_simd::<FIELD>(rows, StepConsts { hf, cs, cm, wk }) };
                true
            } else {
                false
            };
            #[cfg(not(target_arch = "x86_64"))]
            let done = false;
            if !done {
                for j in 0..n {
                    let qx = px[j] + dpx[j] * hf;
                    let qy = py[j] + (dpy[j] + kdy[j] * cs) * hf;
                    let g = gj[j] * wk;
                    let t2 = qx * qx + qy * qy;
                    // Saturated where |q| > g (padding lanes: 0 > 0 is false).
                    let sat = t2 > g * g;
                    let sc = if sat { g / t2.sqrt() } else { 1.0 };
                    let nx = qx * sc;
                    let ny = qy * sc;
                    px[j] = nx;
                    py[j] = ny;
                    spx[j] += nx;
                    spy[j] += ny;
                    sipy[j] += cm * ny;
                    nsl[j] += if sat { 1.0 } else { 0.0 };
                    if FIELD {
                        sc_out[j] = if sat { sc.min(1.0 - f64::EPSILON) } else { 1.0 };
                        tpx[j] = qx;
                        tpy[j] = qy;
                    }
                }
            }
        }
        if FIELD {
            fill_cells(s, p, i, hf);
        }
    }
}

/// Write row `i` of the cell field from the strip arrays (traction in px/py, its scale and
/// trial value in scale/tpx/tpy); `hf` is the step length of this row in elements.
#[inline(always)]
fn fill_cells(s: &mut Fastsim, p: &KernelParams, i: usize, hf: f64) {
    let (mx, my) = (s.grid.mx, s.nstrips);
    let ws = &s.work;
    let wn = &s.wn[..my];
    let c = i as f64 + 0.5;
    // μ p at the cell centre: parabolic (i+½)(mx−i−½), elliptic its root.
    let wc = c * (mx as f64 - c);
    let wc = if p.elliptic { wc.sqrt() } else { wc };
    let f = &mut s.field;
    let r0 = i * my;
    let (dxs, an, yn) = (&ws.dx[..my], &s.an[..my], &s.yn[..my]);
    let (gj, px, py) = (&ws.gj[..my], &ws.px[..my], &ws.py[..my]);
    let (scale, tpx, tpy) = (&ws.scale[..my], &ws.tpx[..my], &ws.tpy[..my]);
    {
        let (fx, fy, fa, fp) = (
            &mut f.x[r0..r0 + my],
            &mut f.y[r0..r0 + my],
            &mut f.area[r0..r0 + my],
            &mut f.pressure[r0..r0 + my],
        );
        let (ftx, fty) = (&mut f.tx[r0..r0 + my], &mut f.ty[r0..r0 + my]);
        let pmu = wc / p.mu;
        for j in 0..my {
            let dx = dxs[j];
            fx[j] = p.a * an[j] - c * dx;
            fy[j] = p.b * yn[j];
            fa[j] = dx * p.b * wn[j];
            fp[j] = gj[j] * pmu;
            ftx[j] = px[j];
            fty[j] = py[j];
        }
    }
    let (fsl, fsx, fsy) = (
        &mut f.slip[r0..r0 + my],
        &mut f.sx[r0..r0 + my],
        &mut f.sy[r0..r0 + my],
    );
    for j in 0..my {
        let slip = scale[j] < 1.0;
        fsl[j] = slip;
        let inv = if slip { 1.0 / (hf * dxs[j]) } else { 0.0 };
        fsx[j] = p.l1 * (px[j] - tpx[j]) * inv;
        fsy[j] = p.l2 * (py[j] - tpy[j]) * inv;
    }
}

/// Per-row constants of the update: step fraction `hf` (½ for the first row), slope position
/// `cs` and moment arm `cm` (in elements from the leading edge), bound weight `wk`.
#[derive(Clone, Copy)]
struct StepConsts {
    hf: f64,
    cs: f64,
    cm: f64,
    wk: f64,
}

/// The per-strip arrays one row update reads and writes (all of length `padded`).
#[cfg(target_arch = "x86_64")]
struct Rows<'a> {
    px: &'a mut [f64],
    py: &'a mut [f64],
    dpx: &'a [f64],
    dpy: &'a [f64],
    kdy: &'a [f64],
    gj: &'a [f64],
    spx: &'a mut [f64],
    spy: &'a mut [f64],
    sipy: &'a mut [f64],
    nsl: &'a mut [f64],
    sc_out: &'a mut [f64],
    tpx: &'a mut [f64],
    tpy: &'a mut [f64],
}

/// One element row of all strips with AVX2/FMA: the same operations as the portable loop, except
/// that g/√t2 is computed as g·rsqrt(t2) — the single-precision estimate (12 bits) refined by
/// two Newton steps in double precision (relative error below 1e-13) — instead of a square root
/// and a division. The saturation test t2 > g² is the same comparison as the portable one, so
/// both kernels make the same slip/adhesion decisions.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn row_simd<const FIELD: bool>(r: Rows<'_>, k: StepConsts) {
    use std::arch::x86_64::*;
    let n = r.px.len();
    for len in [
        r.py.len(),
        r.dpx.len(),
        r.dpy.len(),
        r.kdy.len(),
        r.gj.len(),
        r.spx.len(),
        r.spy.len(),
    ] {
        assert_eq!(len, n);
    }
    assert!(
        r.sipy.len() == n && r.nsl.len() == n && r.sc_out.len() == n && r.tpx.len() == n && r.tpy.len() == n
    );
    assert!(n % 4 == 0);
    let vhf = _mm256_set1_pd(k.hf);
    let vcs = _mm256_set1_pd(k.cs);
    let vcm = _mm256_set1_pd(k.cm);
    let vwk = _mm256_set1_pd(k.wk);
    let one = _mm256_set1_pd(1.0);
    let half = _mm256_set1_pd(0.5);
    let three_half = _mm256_set1_pd(1.5);
    let below_one = _mm256_set1_pd(1.0 - f64::EPSILON);
    let tiny = _mm256_set1_pd(1e-300);
    let mut j = 0;
    while j < n {
        // SAFETY: j + 4 <= n for every array (asserted lengths, n a multiple of 4).
        unsafe {
            let px = _mm256_loadu_pd(r.px.as_ptr().add(j));
            let py = _mm256_loadu_pd(r.py.as_ptr().add(j));
            let qx = _mm256_add_pd(px, _mm256_mul_pd(_mm256_loadu_pd(r.dpx.as_ptr().add(j)), vhf));
            let slope = _mm256_add_pd(
                _mm256_loadu_pd(r.dpy.as_ptr().add(j)),
                _mm256_mul_pd(_mm256_loadu_pd(r.kdy.as_ptr().add(j)), vcs),
            );
            let qy = _mm256_add_pd(py, _mm256_mul_pd(slope, vhf));
            let g = _mm256_mul_pd(_mm256_loadu_pd(r.gj.as_ptr().add(j)), vwk);
            let t2 = _mm256_add_pd(_mm256_mul_pd(qx, qx), _mm256_mul_pd(qy, qy));
            let sat = _mm256_cmp_pd::<_CMP_GT_OQ>(t2, _mm256_mul_pd(g, g));
            // All four lanes in adhesion (common in the leading part): no scaling needed.
            let sc = if _mm256_movemask_pd(sat) == 0 {
                one
            } else {
                // f32 estimate: t2 is kept away from 0; tractions ≤ 1e12 Pa keep t2 ≤ 1e24,
                // inside the f32 range.
                let t2c = _mm256_max_pd(t2, tiny);
                let mut y = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(t2c)));
                let ht2 = _mm256_mul_pd(half, t2c);
                y = _mm256_mul_pd(y, _mm256_fnmadd_pd(ht2, _mm256_mul_pd(y, y), three_half));
                y = _mm256_mul_pd(y, _mm256_fnmadd_pd(ht2, _mm256_mul_pd(y, y), three_half));
                _mm256_blendv_pd(one, _mm256_min_pd(_mm256_mul_pd(g, y), one), sat)
            };
            let nx = _mm256_mul_pd(qx, sc);
            let ny = _mm256_mul_pd(qy, sc);
            _mm256_storeu_pd(r.px.as_mut_ptr().add(j), nx);
            _mm256_storeu_pd(r.py.as_mut_ptr().add(j), ny);
            let spx = r.spx.as_mut_ptr().add(j);
            _mm256_storeu_pd(spx, _mm256_add_pd(_mm256_loadu_pd(spx), nx));
            let spy = r.spy.as_mut_ptr().add(j);
            _mm256_storeu_pd(spy, _mm256_add_pd(_mm256_loadu_pd(spy), ny));
            let sipy = r.sipy.as_mut_ptr().add(j);
            _mm256_storeu_pd(sipy, _mm256_add_pd(_mm256_loadu_pd(sipy), _mm256_mul_pd(vcm, ny)));
            let nsl = r.nsl.as_mut_ptr().add(j);
            _mm256_storeu_pd(nsl, _mm256_add_pd(_mm256_loadu_pd(nsl), _mm256_and_pd(sat, one)));
            if FIELD {
                let scf = _mm256_blendv_pd(one, _mm256_min_pd(sc, below_one), sat);
                _mm256_storeu_pd(r.sc_out.as_mut_ptr().add(j), scf);
                _mm256_storeu_pd(r.tpx.as_mut_ptr().add(j), qx);
                _mm256_storeu_pd(r.tpy.as_mut_ptr().add(j), qy);
            }
        }
        j += 4;
    }
}
