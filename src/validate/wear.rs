//! The long comparisons (left out by `--quick`): the shipped wear laws on the regional line
//! beside the service figure for tread wear and on the curved line beside the one for severe
//! flange wear, and the curved line's convergence in the step depth and the FASTSIM grid. All
//! run the wear campaign ([`crate::campaign::run`]) on the shipped examples.

use std::sync::atomic::AtomicBool;

use super::{Comparison, Context, Figure, Series, Style, f};
use crate::campaign::spec::{CampaignSpec, LawName};
use crate::campaign::{Control, run};

/// The regional line's spec (examples/regional-100000km.json, as shipped).
const REGIONAL: &str = include_str!("../../examples/regional-100000km.json");
/// The curved line's spec (examples/curved-line-100000km.json, as shipped).
const CURVED: &str = include_str!("../../examples/curved-line-100000km.json");

/// Service experience of tread wear, mm per 100 000 km on mostly straight lines, as README.md
/// quotes it (section "How sure a figure is").
pub const SERVICE_TREAD_MM_PER_100000_KM: (f64, f64) = (0.3, 0.6);
const SERVICE_SRC: &str =
    "service experience on mostly straight lines, as quoted in README.md (How sure a figure is)";

/// One campaign's history: (distance km, max depth left mm, max depth right mm) per step, the
/// end status and the limit crossed, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Per-step (km, left max depth mm, right max depth mm, left Sd mm).
    pub steps: Vec<(f64, f64, f64, f64)>,
    /// Distance run, km.
    pub distance_km: f64,
    /// Whether it ended at a limit.
    pub limit: bool,
}

/// A spec's key in the run cache: its JSON text.
fn key(spec: &CampaignSpec) -> String {
    serde_json::to_string(spec).expect("a spec serialises")
}

/// `spec`'s run from `ctx`'s cache, or run now (and kept).
pub fn cached(ctx: &Context, spec: &CampaignSpec) -> Result<Run, String> {
    let key = key(spec);
    if let Some(r) = ctx.runs.lock().expect("the cache lock").get(&key) {
        return r.clone();
    }
    let r = campaign(spec);
    ctx.runs.lock().expect("the cache lock").insert(key, r.clone());
    r
}

/// Every long comparison's specs, each distinct one once, the longest (finest) first.
fn long_specs() -> Vec<CampaignSpec> {
    let mut all: Vec<CampaignSpec> = Vec::new();
    all.extend(step_variants().into_iter().map(|v| v.2));
    all.extend(grid_variants().into_iter().map(|v| v.2));
    all.extend(LAWS.iter().map(|&(law, _)| law_spec(CURVED, law)));
    all.extend(LAWS.iter().map(|&(law, _)| law_spec(REGIONAL, law)));
    let mut seen = std::collections::HashSet::new();
    all.retain(|s| seen.insert(key(s)));
    all
}

/// Run the long comparisons' distinct campaigns at once on the rayon pool into `ctx`'s cache
/// (the shipped curved line is one spec of three comparisons; each campaign's outputs do not
/// depend on the threads it runs on).
pub fn prefetch(ctx: &Context) {
    use rayon::prelude::*;
    let runs: Vec<(String, Result<Run, String>)> =
        long_specs().par_iter().map(|s| (key(s), campaign(s))).collect();
    ctx.runs.lock().expect("the cache lock").extend(runs);
}

/// The shipped wear laws, with their spec names.
const LAWS: [(LawName, &str); 3] = [
    (LawName::Kth, "kth"),
    (LawName::Usfd, "usfd"),
    (LawName::Brr, "brr"),
];

/// The example `text` with wear law `law`.
fn law_spec(text: &str, law: LawName) -> CampaignSpec {
    let mut s = spec(text);
    s.wear.law = law;
    s
}

/// Run `spec` to its end, recording every step.
pub fn campaign(spec: &CampaignSpec) -> Result<Run, String> {
    let mut steps = Vec::new();
    let mut on_step = |o: crate::campaign::StepOutput| {
        let w = &o.metrics.wheels;
        steps.push((
            o.distance_m * 1e-3,
            w.left.max_depth_mm,
            w.right.max_depth_mm,
            w.left.sd_mm.unwrap_or(f64::NAN),
        ));
        Control::Continue
    };
    let end = run(spec, None, &mut on_step, &AtomicBool::new(false)).map_err(|e| e.to_string())?;
    Ok(Run {
        steps,
        distance_km: end.distance_m * 1e-3,
        limit: end.limit.is_some(),
    })
}

fn spec(text: &str) -> CampaignSpec {
    serde_json::from_str(text).expect("the shipped example parses")
}

/// KTH, USFD and BRR on the regional line: the wheels' largest tread depth per 100 000 km
/// against the service band.
pub fn regional_laws(ctx: &Context) -> Comparison {
    let mut c = Comparison::new(
        "regional_wear",
        "Tread wear on the regional line: the three wear laws",
        "`examples/regional-100000km.json` (S1002 on UIC60 1:40, full-scale vehicle, 33 m/s, 90 % \
         straight, 10 % R 5000 m) run to 100 000 km with each shipped wear law (`wear.law`: kth, \
         usfd, brr); the wheels' largest wear depth beside the service figure.",
    );
    let (lo, hi) = SERVICE_TREAD_MM_PER_100000_KM;
    if ctx.quick {
        for (_, name) in LAWS {
            c.not_run(
                &format!("{name}_max_depth"),
                format!("{name}: largest wheel wear depth per 100 000 km, mm"),
                SERVICE_SRC,
                "long; not run with --quick",
            );
        }
        return c;
    }
    let mut series = Vec::new();
    for (law, name) in LAWS {
        match cached(ctx, &law_spec(REGIONAL, law)) {
            Err(e) => c.row(
                &format!("{name}_max_depth"),
                format!("{name}: campaign"),
                e,
                "—",
                SERVICE_SRC,
                "—",
                "—",
                false,
            ),
            Ok(r) => {
                let per = 100_000.0 / r.distance_km.max(1e-9);
                let depth = r.steps.last().map_or(0.0, |s| s.1.max(s.2)) * per;
                c.row(
                    &format!("{name}_max_depth"),
                    format!("{name}: largest wheel wear depth per 100 000 km, mm"),
                    f(depth, 2),
                    format!("{lo}–{hi}"),
                    SERVICE_SRC,
                    format!("within {lo}–{hi} mm"),
                    "the service range itself",
                    (lo..=hi).contains(&depth),
                );
                series.push(Series {
                    label: format!("railwear, {name} (worse wheel)"),
                    style: Style::Line,
                    points: r.steps.iter().map(|s| (s.0, s.1.max(s.2))).collect(),
                });
            }
        }
    }
    series.push(Series {
        label: "service 0.3–0.6 mm per 100 000 km".into(),
        style: Style::Dashed,
        points: vec![(0.0, 0.0), (100_000.0, hi)],
    });
    series.push(Series {
        label: String::new(),
        style: Style::Dashed,
        points: vec![(0.0, 0.0), (100_000.0, lo)],
    });
    c.figures.push(Figure {
        name: "regional_wear".into(),
        title: "Regional line: largest wheel wear depth".into(),
        x_label: "distance, km".into(),
        y_label: "max wear depth, mm".into(),
        series,
    });
    c
}

/// Service experience of flange wear where it is severe: about 15 000 km between re-profilings,
/// as README.md quotes it (service figures supplied with the requirements; no primary source).
pub const SERVICE_SEVERE_FLANGE_KM: f64 = 15_000.0;

/// KTH, USFD and BRR on the curved line: the distance to its first limit against the service
/// figure for severe flange wear, within a factor 2.
pub fn curved_laws(ctx: &Context) -> Comparison {
    let mut c = Comparison::new(
        "curved_wear",
        "Flange wear on the curved line: the three wear laws",
        "`examples/curved-line-100000km.json` (dry; 60 % tangent, curves of 600 to 3000 m) run \
         to its first limit or 100 000 km with each shipped wear law (`wear.law`: kth, usfd, \
         brr); the distance at which it ends beside the service figure where flange wear is \
         severe.",
    );
    let src = "service experience where flange wear is severe, about 15 000 km between \
               re-profilings, as quoted in README.md (How sure a figure is)";
    if ctx.quick {
        for (_, name) in LAWS {
            c.not_run(
                &format!("{name}_reprofile"),
                format!("{name}: distance to the first limit, km"),
                src,
                "long; not run with --quick",
            );
        }
        return c;
    }
    let mut series = Vec::new();
    for (law, name) in LAWS {
        match cached(ctx, &law_spec(CURVED, law)) {
            Err(e) => c.row(
                &format!("{name}_reprofile"),
                format!("{name}: campaign"),
                e,
                "—",
                src,
                "—",
                "—",
                false,
            ),
            Ok(r) => {
                let d = r.distance_km;
                c.row(
                    &format!("{name}_reprofile"),
                    format!(
                        "{name}: distance to the end, km{}",
                        if r.limit {
                            " (limit)"
                        } else {
                            " (no limit reached)"
                        }
                    ),
                    f(d, 0),
                    f(SERVICE_SEVERE_FLANGE_KM, 0),
                    src,
                    "within a factor 2",
                    "railwear's choice: the service figure is a round value of a range",
                    r.limit && (0.5..=2.0).contains(&(d / SERVICE_SEVERE_FLANGE_KM)),
                );
                series.push(Series {
                    label: format!("railwear, {name}: Sd left"),
                    style: Style::Line,
                    points: r.steps.iter().map(|s| (s.0, s.3)).collect(),
                });
            }
        }
    }
    c.figures.push(Figure {
        name: "curved_wear".into(),
        title: "Curved line: flange thickness by wear law".into(),
        x_label: "distance, km".into(),
        y_label: "Sd, mm".into(),
        series,
    });
    c
}

/// Distance over which the self-convergence studies compare Sd's loss, km (at most; less
/// where a run ends sooner).
const SD_LOSS_KM: f64 = 10_000.0;

/// The left wheel's Sd lost in the first `km` of `r`, mm (linear between its steps).
fn sd_lost(r: &Run, km: f64) -> f64 {
    let sd0 = r.steps.first().map_or(f64::NAN, |s| s.3);
    let at = r
        .steps
        .windows(2)
        .find(|w| w[1].0 >= km)
        .map(|w| {
            let t = if w[1].0 > w[0].0 {
                (km - w[0].0) / (w[1].0 - w[0].0)
            } else {
                1.0
            };
            w[0].3 + t * (w[1].3 - w[0].3)
        })
        .or_else(|| r.steps.last().map(|s| s.3))
        .unwrap_or(f64::NAN);
    sd0 - at
}

/// A self-convergence study: `variants` (row id, label, spec) run to their end, the first the
/// reference; each other's end distance, and its left wheel's Sd lost in the first 10 000 km
/// (or up to the shortest run's end), within `tol` of the reference's. A figure of the left
/// wheel's Sd against distance, named after the comparison.
pub fn self_convergence(
    ctx: &Context,
    c: &mut Comparison,
    variants: &[(String, String, CampaignSpec)],
    tol: f64,
    tol_source: &str,
) {
    let src = format!("railwear at {} (self-convergence)", variants[0].1);
    let runs: Vec<(&String, &String, Result<Run, String>)> = variants
        .iter()
        .map(|(id, l, s)| (id, l, cached(ctx, s)))
        .collect();
    let fine = match &runs[0].2 {
        Ok(r) => r.distance_km,
        Err(e) => {
            c.row("error", runs[0].1.clone(), e.clone(), "—", src, "—", "—", false);
            return;
        }
    };
    // Sd's loss over the same distance in every run: the first 10 000 km, or less where a
    // run ends sooner.
    let sd_km = runs
        .iter()
        .filter_map(|r| r.2.as_ref().ok().map(|r| r.distance_km))
        .fold(SD_LOSS_KM, f64::min);
    let fine_sd = runs[0].2.as_ref().ok().map(|r| sd_lost(r, sd_km));
    let mut series = Vec::new();
    for (k, (id, label, r)) in runs.iter().enumerate() {
        match r {
            Err(e) => c.row(id, (*label).clone(), e.clone(), "—", src.clone(), "—", "—", false),
            Ok(r) => {
                if k > 0
                    && let Some(fine_sd) = fine_sd
                {
                    let sd = sd_lost(r, sd_km);
                    c.row(
                        &format!("{id}_sd"),
                        format!(
                            "Sd lost on the left wheel in the first {} km at {label}, mm",
                            f(sd_km, 0)
                        ),
                        f(sd, 2),
                        format!("{} ({})", f(fine_sd, 2), variants[0].1),
                        src.clone(),
                        format!("{} %", f(tol * 100.0, 0)),
                        tol_source,
                        fine_sd > 0.0 && (sd / fine_sd - 1.0).abs() <= tol,
                    );
                }
                if k > 0 {
                    c.row(
                        id,
                        format!(
                            "distance to the end at {label}, km{}",
                            if r.limit { " (limit)" } else { "" }
                        ),
                        f(r.distance_km, 0),
                        format!("{} ({})", f(fine, 0), variants[0].1),
                        src.clone(),
                        format!("{} %", f(tol * 100.0, 0)),
                        tol_source,
                        (r.distance_km / fine - 1.0).abs() <= tol,
                    );
                }
                series.push(Series {
                    label: format!("{label}: Sd left"),
                    style: Style::Line,
                    points: r.steps.iter().map(|s| (s.0, s.3)).collect(),
                });
            }
        }
    }
    c.figures.push(Figure {
        name: c.id.clone(),
        title: c.title.clone(),
        x_label: "distance, km".into(),
        y_label: "Sd, mm".into(),
        series,
    });
}

/// A self-convergence study's two rows for one variant (Sd's loss, then the end distance),
/// listed as not run by `--quick`.
fn not_run_study_rows(c: &mut Comparison, id: &str, label: &str, reference: &str) {
    for (suffix, what) in [
        ("_sd", "Sd lost in the first 10000 km"),
        ("", "distance to the limit"),
    ] {
        c.not_run(
            &format!("{id}{suffix}"),
            format!("{what} at {label}"),
            format!("railwear at {reference} (self-convergence)"),
            "long; not run with --quick",
        );
    }
}

const REPRO: &str = "docs/campaigns.md: the curved line is reproducible to ±4 %";

/// The curved line's distance to its re-profiling limit and Sd's loss at step depths 0.025,
/// 0.05, 0.1 (shipped) and 0.2 mm: each within 5 % of the finest.
pub fn step_convergence(ctx: &Context) -> Comparison {
    let mut c = Comparison::new(
        "step_convergence",
        "Curved line: convergence in the step depth",
        "`examples/curved-line-100000km.json` (dry, runs to its qR limit) with \
         `wear.max_depth_per_step_mm` 0.025, 0.05, 0.1 (shipped) and 0.2: the distance at \
         which it ends and the flange thickness Sd lost in the first 10 000 km. The finest \
         step is the reference; the tolerance is the line's reproducibility \
         (docs/campaigns.md: ±4 % between codes that differ only in rounding), rounded up to 5 %.",
    );
    let label = |d: f64| format!("{d} mm per step");
    if ctx.quick {
        for d in STEPS[1..].iter() {
            not_run_study_rows(&mut c, &format!("depth_{d}"), &label(*d), &label(STEPS[0]));
        }
        return c;
    }
    self_convergence(ctx, &mut c, &step_variants(), 0.05, REPRO);
    c
}

/// The step depths of the step study, mm, the finest (the reference) first.
const STEPS: [f64; 4] = [0.025, 0.05, 0.1, 0.2];

/// The step-depth study's (row id, label, spec), the finest first.
fn step_variants() -> Vec<(String, String, CampaignSpec)> {
    STEPS
        .iter()
        .map(|&d| {
            let mut s = spec(CURVED);
            s.wear.max_depth_per_step_mm = d;
            (format!("depth_{d}"), format!("{d} mm per step"), s)
        })
        .collect()
}

/// The curved line's distance to its re-profiling limit with FASTSIM grids 161 × 49, 81 × 25
/// (shipped) and 41 × 13: each within 5 % of the finest.
pub fn grid_convergence(ctx: &Context) -> Comparison {
    let mut c = Comparison::new(
        "grid_convergence",
        "Curved line: convergence in the FASTSIM grid",
        "`examples/curved-line-100000km.json` (dry, runs to its qR limit) with \
         `contact.fastsim_grid` 161 × 49, 81 × 25 (shipped) and 41 × 13, the grid on which each \
         patch's wear is distributed: the distance at which it ends and the flange thickness Sd \
         lost in the first 10 000 km. The finest grid is the reference; the tolerance is the \
         line's reproducibility rounded up to 5 %.",
    );
    let grids = GRIDS;
    let label = |g: [usize; 2]| format!("a {} × {} grid", g[0], g[1]);
    let id = |g: [usize; 2]| format!("grid_{}x{}", g[0], g[1]);
    if ctx.quick {
        for g in &grids[1..] {
            not_run_study_rows(&mut c, &id(*g), &label(*g), &label(grids[0]));
        }
        return c;
    }
    self_convergence(ctx, &mut c, &grid_variants(), 0.05, REPRO);
    c
}

/// The FASTSIM grids of the grid study.
const GRIDS: [[usize; 2]; 3] = [[161, 49], [81, 25], [41, 13]];

/// The grid study's (row id, label, spec), the finest first.
fn grid_variants() -> Vec<(String, String, CampaignSpec)> {
    GRIDS
        .iter()
        .map(|&g| {
            let mut s = spec(CURVED);
            s.contact.fastsim_grid = g;
            (
                format!("grid_{}x{}", g[0], g[1]),
                format!("a {} × {} grid", g[0], g[1]),
                s,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::Status;

    /// The study on a cheap case (R = −600 m at 1 mm per update, a 15 × 15 grid, to its qR
    /// limit): a variant identical to the reference ends at the same distance and passes; one
    /// with a tenth of the wear ends ten times farther and fails.
    #[test]
    fn a_self_convergence_study_passes_its_own_spec_and_fails_another() {
        let base: CampaignSpec = serde_json::from_value(serde_json::json!({
            "distance_m": 1e8,
            "rig": {"kind": "track", "curve_radius_m": -600.0, "cant_mm": 120.0},
            "speed_m_s": 22.0,
            "wear": {"max_depth_per_step_mm": 1.0},
            "contact": {"fastsim_grid": [15, 15]},
            "simulation": {"time_per_step_s": 0.3, "settle_s": 1.5, "sample_dt_s": 0.01, "max_steps": 200}
        }))
        .unwrap();
        let mut tenth = base.clone();
        tenth.wear.scale = 0.1;
        let mut c = Comparison::new("study", "a study", "");
        let variants = vec![
            ("reference".to_string(), "the base".to_string(), base.clone()),
            ("same".to_string(), "the base again".to_string(), base),
            ("tenth".to_string(), "a tenth of the wear".to_string(), tenth),
        ];
        let ctx = Context::new(std::path::Path::new("/nonexistent/reference"), false, false).unwrap();
        self_convergence(&ctx, &mut c, &variants, 0.05, "test");
        let st: Vec<(&str, Status)> = c.rows.iter().map(|r| (r.id.as_str(), r.status)).collect();
        assert_eq!(
            st,
            [
                ("study/same_sd", Status::Pass),
                ("study/same", Status::Pass),
                ("study/tenth_sd", Status::Fail),
                ("study/tenth", Status::Fail)
            ],
            "{:?}",
            c.rows
        );
        assert_eq!(c.rows[1].railwear, c.rows[1].reference.split(' ').next().unwrap());
        assert_eq!(c.rows[0].railwear, c.rows[0].reference.split(' ').next().unwrap());
        assert_eq!(c.figures.len(), 1);
        assert_eq!(c.figures[0].series.len(), 3);
    }
}
