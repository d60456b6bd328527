//! Hertz normal contact of two elastic bodies of the same material: contact ellipse, maximum
//! pressure and approach from the normal load and the principal relative curvatures.
//!
//! Source: Johnson, *Contact Mechanics* (1985), §4.2, eqs. (4.26)–(4.29) with the complete
//! elliptic integrals K(e), E(e) of the eccentricity e² = 1 − (minor/major)²; Kalker 1990,
//! appendix E. The eccentricity is found by bisection on the curvature ratio (to 1e-14 in the
//! axis ratio, so the semi-axes are good to better than 1e-10 relative), the integrals by the
//! arithmetic–geometric mean (machine precision). No lookup table.
//!
//! Units: SI (m, N, Pa). Same material on both bodies: E* = G/(1 − ν), i.e.
//! 1/E* = 2(1 − ν²)/E with E = 2G(1 + ν).

use crate::FieldError;
use crate::error::Num;

/// Complete elliptic integrals K(k) and E(k) of modulus k (0 ≤ k < 1), by the AGM
/// (Abramowitz & Stegun 17.6); relative error at machine precision.
pub fn elliptic_ke(k: f64) -> (f64, f64) {
    let g = ((1.0 - k) * (1.0 + k)).max(0.0).sqrt();
    let (kk, tail) = agm_tail(g);
    (kk, kk * (1.0 - 0.5 * k * k - tail))
}

/// AGM with complementary modulus g = √(1 − k²): returns K and the tail Σ_{n≥1} 2^(n−1) c_n²
/// of the E series (E = K (1 − k²/2 − tail)), computed without cancellation near g = 1.
fn agm_tail(g: f64) -> (f64, f64) {
    let mut a = 1.0_f64;
    let mut b = g;
    let mut tail = 0.0;
    let mut pow = 0.5;
    for _ in 0..40 {
        let c = 0.5 * (a - b);
        if c.abs() <= 1e-17 * a {
            break;
        }
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
        pow *= 2.0;
        tail += pow * c * c;
    }
    (std::f64::consts::PI / (2.0 * a), tail)
}

/// Curvature ratio min(A,B)/max(A,B) of the gap z = A x² + B y² that gives a Hertz ellipse of
/// axis ratio `g` = minor/major (Johnson eq. 4.28): (K − E)/((E/g²) − K), evaluated as
/// g²(k²/2 + tail)/(k²/2 − tail) so that it stays accurate as g → 1.
fn curvature_ratio(g: f64) -> f64 {
    if g >= 1.0 {
        return 1.0;
    }
    let k2 = (1.0 - g) * (1.0 + g);
    let (_, tail) = agm_tail(g);
    g * g * (0.5 * k2 + tail) / (0.5 * k2 - tail)
}

/// Solution of a Hertz point contact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Hertz {
    /// Semi-axis along the rolling direction x, m.
    pub a: f64,
    /// Semi-axis along the lateral direction y, m.
    pub b: f64,
    /// Maximum pressure p0 = 3N/(2πab), Pa.
    pub pmax: f64,
    /// Approach of distant points of the two bodies (normal compression), m.
    pub approach: f64,
    /// Normal load, N.
    pub normal: f64,
    /// Gap coefficient A along x (z = A x² + B y²), 1/m; half the sum of the x curvatures.
    pub a1: f64,
    /// Gap coefficient B along y, 1/m; half the sum of the y curvatures.
    pub b1: f64,
}

/// Principal curvatures of the two bodies at the contact point, 1/m; positive where convex,
/// negative where concave, zero where flat. Axes aligned: x rolling, y lateral.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Curvatures {
    /// Wheel, rolling direction: 1/rolling radius.
    pub wheel_x: f64,
    /// Wheel, transverse (profile) curvature (negative in a concave throat).
    pub wheel_y: f64,
    /// Rail (or roller), longitudinal: 0 on track, 1/R_roller on a rig.
    pub rail_x: f64,
    /// Rail (or roller), transverse (profile) curvature.
    pub rail_y: f64,
}

fn check_material(g_mod: f64, nu: f64) -> Result<f64, FieldError> {
    if !(g_mod.is_finite() && g_mod > 0.0) {
        return Err(FieldError::new(
            "g_pa",
            format!("shear modulus must be positive, got {}", Num(g_mod)),
        ));
    }
    if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
        return Err(FieldError::new(
            "nu",
            format!("Poisson ratio must be in [0, 0.5), got {}", Num(nu)),
        ));
    }
    Ok(g_mod / (1.0 - nu))
}

fn check_load(n: f64) -> Result<(), FieldError> {
    if !(n.is_finite() && n > 0.0) {
        return Err(FieldError::new(
            "normal_n",
            format!("normal load must be positive, got {}", Num(n)),
        ));
    }
    Ok(())
}

impl Hertz {
    /// Hertz solution from the four principal curvatures (1/m), the normal load `n` (N), the
    /// shear modulus `g_mod` (Pa) and Poisson's ratio `nu` of both bodies.
    ///
    /// Errors (naming the field) when a curvature sum is not positive, the load is not
    /// positive, or a value is not finite.
    pub fn from_curvatures(c: Curvatures, n: f64, g_mod: f64, nu: f64) -> Result<Self, FieldError> {
        let e_star = check_material(g_mod, nu)?;
        check_load(n)?;
        for (name, v) in [
            ("wheel_x", c.wheel_x),
            ("wheel_y", c.wheel_y),
            ("rail_x", c.rail_x),
            ("rail_y", c.rail_y),
        ] {
            if !v.is_finite() {
                return Err(FieldError::new(format!("curvature.{name}"), "must be finite"));
            }
        }
        let a1 = 0.5 * (c.wheel_x + c.rail_x);
        let b1 = 0.5 * (c.wheel_y + c.rail_y);
        if a1 <= 0.0 {
            return Err(FieldError::new(
                "rolling_radius_mm",
                format!(
                    "the sum of the longitudinal curvatures must be positive, got {}",
                    2.0 * a1
                ),
            ));
        }
        if b1 <= 0.0 {
            return Err(FieldError::new(
                "wheel_transverse_radius_mm",
                format!(
                    "the sum of the transverse curvatures (wheel + rail) must be positive, got {} 1/m",
                    2.0 * b1
                ),
            ));
        }
        let ratio = a1.min(b1) / a1.max(b1);
        if ratio < 1e-6 {
            return Err(FieldError::new(
                "curvature",
                format!("curvature ratio {ratio:e} is too extreme for a Hertz ellipse (below 1e-6)"),
            ));
        }
        // Bisection on g = minor/major in (0, 1]: curvature_ratio is increasing in g.
        let (mut lo, mut hi) = (1e-9_f64, 1.0_f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if curvature_ratio(mid) < ratio {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 * hi {
                break;
            }
        }
        let g = 0.5 * (lo + hi);
        let k = (1.0 - g * g).max(0.0).sqrt();
        let (_, ee) = elliptic_ke(k);
        // Johnson 4.27: A + B = 3 N E(e) / (2π E* a_maj³ g²).
        let major = (3.0 * n * ee / (2.0 * std::f64::consts::PI * e_star * (a1 + b1) * g * g)).cbrt();
        let minor = major * g;
        // The major axis lies along the direction of the smaller curvature.
        let (a, b) = if a1 <= b1 { (major, minor) } else { (minor, major) };
        Self::finish(a, b, n, e_star, a1, b1)
    }

    /// Hertz solution from given semi-axes `a` (rolling) and `b` (lateral), m, and load `n`, N:
    /// the curvatures A, B that produce this ellipse are returned too (as CONTACT does).
    pub fn from_semi_axes(a: f64, b: f64, n: f64, g_mod: f64, nu: f64) -> Result<Self, FieldError> {
        let e_star = check_material(g_mod, nu)?;
        check_load(n)?;
        if !(a.is_finite() && a > 0.0) {
            return Err(FieldError::new(
                "a_mm",
                format!("semi-axis must be positive, got {}", Num(a)),
            ));
        }
        if !(b.is_finite() && b > 0.0) {
            return Err(FieldError::new(
                "b_mm",
                format!("semi-axis must be positive, got {}", Num(b)),
            ));
        }
        let (major, minor) = if a >= b { (a, b) } else { (b, a) };
        let g = minor / major;
        if g < 1e-6 {
            return Err(FieldError::new(
                "b_mm",
                "axis ratio below 1e-6 is not a Hertz ellipse",
            ));
        }
        let k = (1.0 - g * g).sqrt();
        let (_, ee) = elliptic_ke(k);
        let sum = 3.0 * n * ee / (2.0 * std::f64::consts::PI * e_star * major.powi(3) * g * g);
        let r = curvature_ratio(g); // small/large curvature
        let large = sum / (1.0 + r);
        let small = r * large;
        let (a1, b1) = if a >= b { (small, large) } else { (large, small) };
        Self::finish(a, b, n, e_star, a1, b1)
    }

    fn finish(a: f64, b: f64, n: f64, e_star: f64, a1: f64, b1: f64) -> Result<Self, FieldError> {
        let (major, minor) = if a >= b { (a, b) } else { (b, a) };
        let g = minor / major;
        let k = (1.0 - g * g).max(0.0).sqrt();
        let (kk, _) = elliptic_ke(k);
        let pmax = 3.0 * n / (2.0 * std::f64::consts::PI * a * b);
        // Johnson 4.29: δ = p0 b_minor K(e) / E*.
        let approach = pmax * minor * kk / e_star;
        let h = Hertz {
            a,
            b,
            pmax,
            approach,
            normal: n,
            a1,
            b1,
        };
        if [a, b, pmax, approach].iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(h)
        } else {
            Err(FieldError::new(
                "normal_n",
                "the Hertz solution is not finite for these inputs",
            ))
        }
    }

    /// Effective radius c = √(ab), m.
    pub fn c(&self) -> f64 {
        (self.a * self.b).sqrt()
    }
}

/// Number of nodes of the shape table in ln(ρ).
const SHAPE_NODES: usize = 4097;
/// Smallest curvature ratio ρ = min(A, B)/max(A, B) of the shape table (Hertz's own limit here).
pub const SHAPE_RHO_MIN: f64 = 1e-6;

/// The Hertz ellipse as shape functions of the curvature ratio ρ = min(A, B)/max(A, B) ∈ (0, 1]
/// (A, B the gap coefficients along x and y, Johnson 1985 §4.2): axis ratio g(ρ) = minor/major,
/// F(ρ) = (3E(e)/(2π g²))^(1/3), so that major = F·(N/(E*(A + B)))^(1/3) (Johnson eq. 4.27), and
/// D(ρ) = 3K(e)/(2πF), so that the approach is δ = D·N^(2/3)·(A + B)^(1/3)/E*^(2/3) (eq. 4.29
/// with p0 = 3N/(2πab)), for any load N and material E* = G/(1 − ν). Tabulated on a uniform grid
/// in ln ρ from [`Hertz::from_curvatures`] itself and evaluated by 4-point Lagrange
/// interpolation (error O(Δ⁴) with Δ = 0.0034: ≈ 1e-10 relative, checked in the tests).
#[derive(Debug, Clone)]
pub struct HertzShape {
    g: Vec<f64>,
    f: Vec<f64>,
    d: Vec<f64>,
    du: f64,
}

/// A Hertz patch from [`HertzShape::patch`]: semi-axes, approach and peak pressure (SI).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct HertzPatch {
    /// Semi-axis along the rolling direction x, m.
    pub a_m: f64,
    /// Semi-axis along the lateral direction y, m.
    pub b_m: f64,
    /// Normal approach (compression) of the two bodies, m.
    pub approach_m: f64,
    /// Maximum pressure p0 = 3N/(2πab), Pa.
    pub pmax_pa: f64,
}

impl HertzShape {
    /// The shared table (built once, ≈ 20 ms, on first use).
    pub fn get() -> &'static HertzShape {
        static SHAPE: std::sync::OnceLock<HertzShape> = std::sync::OnceLock::new();
        SHAPE.get_or_init(|| {
            let u0 = SHAPE_RHO_MIN.ln();
            let du = -u0 / (SHAPE_NODES - 1) as f64;
            let (g_mod, nu) = (1e10, 0.25);
            let e_star = g_mod / (1.0 - nu);
            let mut g = Vec::with_capacity(SHAPE_NODES);
            let mut f = Vec::with_capacity(SHAPE_NODES);
            let mut d = Vec::with_capacity(SHAPE_NODES);
            for k in 0..SHAPE_NODES {
                let rho = if k + 1 == SHAPE_NODES {
                    1.0
                } else {
                    (u0 + du * k as f64).exp().max(SHAPE_RHO_MIN)
                };
                let c = Curvatures {
                    wheel_x: rho,
                    wheel_y: 1.0,
                    rail_x: rho,
                    rail_y: 1.0,
                };
                // A = ρ, B = 1, N = 1: major = F·(1/(E*(1 + ρ)))^(1/3).
                let h = Hertz::from_curvatures(c, 1.0, g_mod, nu).expect("Hertz on a valid ratio");
                let (major, minor) = if h.a >= h.b { (h.a, h.b) } else { (h.b, h.a) };
                let sum = h.a1 + h.b1;
                g.push(minor / major);
                f.push(major * (e_star * sum).cbrt());
                d.push(h.approach * e_star.powf(2.0 / 3.0) / sum.cbrt());
            }
            HertzShape { g, f, d, du }
        })
    }

    /// (g, F, D) at curvature ratio `rho` ∈ [1e-6, 1].
    #[inline]
    pub fn eval(&self, rho: f64) -> (f64, f64, f64) {
        let u = (rho.ln() - SHAPE_RHO_MIN.ln()) / self.du;
        let n = self.g.len();
        let i = (u.floor() as isize).clamp(1, n as isize - 3) as usize;
        let t = u - i as f64;
        // Lagrange weights on nodes i−1, i, i+1, i+2 at offset t from node i.
        let w = [
            -t * (t - 1.0) * (t - 2.0) / 6.0,
            (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0,
            (t + 1.0) * t * (t - 1.0) / 6.0,
        ];
        let (mut g, mut f, mut d) = (0.0, 0.0, 0.0);
        for (k, wk) in w.iter().enumerate() {
            g += wk * self.g[i - 1 + k];
            f += wk * self.f[i - 1 + k];
            d += wk * self.d[i - 1 + k];
        }
        (g.min(1.0), f, d)
    }

    /// The Hertz patch for gap coefficients `a1` (along x) and `b1` (along y), 1/m (half the
    /// curvature sums), load `n` (N, ≥ 0) and E* = G/(1 − ν) (Pa). `None` when a coefficient is
    /// not positive and finite or their ratio is below [`SHAPE_RHO_MIN`].
    #[inline]
    pub fn patch(&self, a1: f64, b1: f64, n: f64, e_star: f64) -> Option<HertzPatch> {
        if !(a1 > 0.0 && b1 > 0.0 && a1.is_finite() && b1.is_finite() && n >= 0.0) {
            return None;
        }
        let rho = a1.min(b1) / a1.max(b1);
        if rho < SHAPE_RHO_MIN {
            return None;
        }
        let (g, f, d) = self.eval(rho);
        let sum = a1 + b1;
        let c = (n / (e_star * sum)).cbrt();
        let major = f * c;
        let minor = g * major;
        // The major axis lies along the direction of the smaller curvature.
        let (a, b) = if a1 <= b1 { (major, minor) } else { (minor, major) };
        // d·(n/E*)^⅔·(A+B)^⅓ = d·c²·(A+B), with one cube root for both.
        let approach = d * c * c * sum;
        let pmax = if n > 0.0 {
            1.5 * n / (std::f64::consts::PI * a * b)
        } else {
            0.0
        };
        Some(HertzPatch {
            a_m: a,
            b_m: b,
            approach_m: approach,
            pmax_pa: pmax,
        })
    }

    /// Compliance k of the patch (m/N^(2/3)): approach δ = k·N^(2/3), so N = (δ/k)^(3/2)
    /// (Johnson eq. 4.29). `None` as for [`HertzShape::patch`].
    #[inline]
    pub fn compliance(&self, a1: f64, b1: f64, e_star: f64) -> Option<f64> {
        self.patch(a1, b1, 1.0, e_star).map(|p| p.approach_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_known_values() {
        // K(0) = E(0) = π/2; K(1/√2) = 1.854074677301372, E(1/√2) = 1.350643881047675 (A&S table 17.1).
        let (k0, e0) = elliptic_ke(0.0);
        assert!((k0 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((e0 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let (k, e) = elliptic_ke(std::f64::consts::FRAC_1_SQRT_2);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-13);
    }

    #[test]
    fn round_trip_axes_curvatures() {
        // Physics: curvatures derived from an ellipse give back the same ellipse.
        for &(a, b) in &[(8e-3, 4e-3), (3e-3, 7e-3), (5e-3, 5e-3), (10e-3, 1e-3)] {
            let h = Hertz::from_semi_axes(a, b, 8.2e4, 8.2e10, 0.28).unwrap();
            let c = Curvatures {
                wheel_x: h.a1,
                rail_x: h.a1,
                wheel_y: h.b1,
                rail_y: h.b1,
            };
            let h2 = Hertz::from_curvatures(c, 8.2e4, 8.2e10, 0.28).unwrap();
            assert!((h2.a / a - 1.0).abs() < 1e-10, "{a} {b} {:?}", h2);
            assert!((h2.b / b - 1.0).abs() < 1e-10, "{a} {b} {:?}", h2);
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let c = Curvatures {
            wheel_x: 2.0,
            wheel_y: -5.0,
            rail_x: 0.0,
            rail_y: 3.0,
        };
        assert!(Hertz::from_curvatures(c, 1e4, 8.2e10, 0.28).is_err());
        let c = Curvatures {
            wheel_x: 2.0,
            wheel_y: 0.0,
            rail_x: 0.0,
            rail_y: 3.0,
        };
        assert!(Hertz::from_curvatures(c, 0.0, 8.2e10, 0.28).is_err());
        assert!(Hertz::from_curvatures(c, f64::NAN, 8.2e10, 0.28).is_err());
    }

    /// The tabulated shape reproduces Hertz::from_curvatures (same theory, Johnson 4.27, 4.29).
    #[test]
    fn tabulated_shape_matches_exact() {
        let (g, nu) = (8.2e10, 0.28);
        let e_star = g / (1.0 - nu);
        let mut worst: f64 = 0.0;
        for &a1 in &[0.05, 1.0, 1.09, 3.7] {
            for &b1 in &[0.02, 0.5, 1.6, 6.0, 38.0] {
                for &n in &[1.0, 5.3e4, 1.2e5] {
                    let c = Curvatures {
                        wheel_x: a1,
                        rail_x: a1,
                        wheel_y: b1,
                        rail_y: b1,
                    };
                    let h = Hertz::from_curvatures(c, n, g, nu).unwrap();
                    let p = HertzShape::get().patch(a1, b1, n, e_star).unwrap();
                    for (x, y) in [
                        (p.a_m, h.a),
                        (p.b_m, h.b),
                        (p.approach_m, h.approach),
                        (p.pmax_pa, h.pmax),
                    ] {
                        worst = worst.max((x / y - 1.0).abs());
                    }
                }
            }
        }
        assert!(worst < 1e-8, "worst relative difference {worst:e}");
        assert!(HertzShape::get().patch(1.0, -1.0, 1e4, e_star).is_none());
        assert!(HertzShape::get().patch(1.0, 1e-9, 1e4, e_star).is_none());
    }
}
