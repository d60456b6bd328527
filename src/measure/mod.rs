//! Measurement sets: what a wheel shop measured on worn wheels, beside a campaign's prediction.
//!
//! A set is a name and records `{distance_m, side, sd_mm, sh_mm, qr_mm, rolling_radius_mm,
//! hollow_mm, profile}`, any subset of the metrics; `profile` is any profile source
//! ([`ProfileSource`]) of the measured wheel, whose EN 15313 Sd, Sh, qR are measured by the
//! same code as the campaign's ([`crate::profile::flange::flange_metrics`]) and whose tread
//! hollowing is measured against the campaign's new wheel when compared
//! ([`crate::wear::metrics::hollow_wear_mm`]). A value given in the record is what the shop
//! read; it is kept even when a profile is given too, and the profile fills the rest.
//!
//! [`MeasurementInput::validate`] checks every record and names the field at fault
//! (`records[3].sd_mm`); [`read_csv`] reads the CLI's CSV form and names the line.
//! [`compare`] interpolates a campaign's history at each record's distance and returns the
//! residuals (prediction − measurement) and their RMS per metric. No I/O but the CSV text,
//! no async.

#![deny(missing_docs)]

pub mod calibration;
pub mod csv;
pub mod fit;
pub mod search;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::FieldError;
use crate::campaign::{History, ProfileEntry};
use crate::error::check_range;
use crate::profile::flange::{BACK_FACE_DISTANCE_MM, flange_metrics};
use crate::profile::source::ProfileSource;
use crate::profile::{Profile, ProfileKind};

pub use self::csv::read_csv;

/// Most records in one set.
pub const MAX_RECORDS: usize = 10_000;

/// Range of a plausible flange thickness Sd, mm: a new S1002 flange is 32.5 mm, EN 15313's
/// lowest limit 22 mm; outside 15–40 mm the number is a typo or another quantity.
pub const SD_RANGE_MM: (f64, f64) = (15.0, 40.0);
/// Range of a plausible flange height Sh, mm (new S1002 28 mm, EN 15313's limit 36 mm).
pub const SH_RANGE_MM: (f64, f64) = (20.0, 45.0);
/// Range of a plausible flange slope qR, mm (new S1002 10.8 mm, EN 15313's limit 6.5 mm).
pub const QR_RANGE_MM: (f64, f64) = (0.0, 25.0);
/// Range of a rolling radius, mm (a 1:5 rig wheel ≈ 90 mm, a full-scale wheel 300–630 mm).
pub const ROLLING_RADIUS_RANGE_MM: (f64, f64) = (20.0, 1000.0);
/// Range of a tread hollowing, mm (a measured value a little below 0 is measurement scatter
/// on an unworn tread).
pub const HOLLOW_RANGE_MM: (f64, f64) = (-1.0, 10.0);

/// Which wheel of the wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The left wheel (the campaign's `left` profile).
    Left,
    /// The right wheel.
    Right,
}

impl Side {
    /// `left` or `right`.
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// The metrics a record can carry, in the order they are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// EN 15313 flange thickness Sd, mm.
    SdMm,
    /// EN 15313 flange height Sh, mm.
    ShMm,
    /// EN 15313 flange slope qR, mm.
    QrMm,
    /// Rolling radius at the taping line, mm.
    RollingRadiusMm,
    /// Tread hollowing worn since the new profile, mm.
    HollowMm,
}

impl Metric {
    /// Every metric.
    pub const ALL: [Metric; 5] = [
        Metric::SdMm,
        Metric::ShMm,
        Metric::QrMm,
        Metric::RollingRadiusMm,
        Metric::HollowMm,
    ];

    /// The field name (`sd_mm`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Metric::SdMm => "sd_mm",
            Metric::ShMm => "sh_mm",
            Metric::QrMm => "qr_mm",
            Metric::RollingRadiusMm => "rolling_radius_mm",
            Metric::HollowMm => "hollow_mm",
        }
    }

    /// The metric named `name` (`sd_mm`, …).
    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.as_str() == name)
    }

    /// Default standard uncertainty of a shop measurement of this metric, mm: the weight of a
    /// residual in a calibration is 1/σ². Our assumption, not a standard's figure: twice the
    /// 0.1 mm reading of the usual hand gauges for Sd, Sh and qR (flange gauges and MiniProf
    /// evaluations are reported to 0.1 mm); 0.1 mm for the rolling radius (a diameter tape read
    /// to 0.1 mm on the diameter, with the taping-line placement); 0.1 mm for the hollowing
    /// (a straightedge and feeler gauge). A user with better figures passes `sigma_mm`.
    pub fn default_sigma_mm(self) -> f64 {
        match self {
            Metric::SdMm | Metric::ShMm | Metric::QrMm => 0.2,
            Metric::RollingRadiusMm | Metric::HollowMm => 0.1,
        }
    }

    fn range(self) -> (f64, f64) {
        match self {
            Metric::SdMm => SD_RANGE_MM,
            Metric::ShMm => SH_RANGE_MM,
            Metric::QrMm => QR_RANGE_MM,
            Metric::RollingRadiusMm => ROLLING_RADIUS_RANGE_MM,
            Metric::HollowMm => HOLLOW_RANGE_MM,
        }
    }

    /// This metric of a history entry's wheel.
    pub fn of_entry(self, e: &ProfileEntry) -> Option<f64> {
        match self {
            Metric::SdMm => e.sd_mm,
            Metric::ShMm => e.sh_mm,
            Metric::QrMm => e.qr_mm,
            Metric::RollingRadiusMm => e.rolling_radius_mm,
            Metric::HollowMm => e.hollow_mm,
        }
    }
}

/// One measured wheel as submitted (`records[i]` of a set, one CSV line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordInput {
    /// Distance the wheel had run since the campaign's new profile, m.
    pub distance_m: f64,
    /// `left` or `right`.
    pub side: Side,
    /// Flange thickness Sd, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd_mm: Option<f64>,
    /// Flange height Sh, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sh_mm: Option<f64>,
    /// Flange slope qR, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qr_mm: Option<f64>,
    /// Rolling radius at the taping line, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_radius_mm: Option<f64>,
    /// Tread hollowing worn since the new profile, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hollow_mm: Option<f64>,
    /// The measured profile (any profile source; canonical wheel frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<ProfileSource>,
}

/// A measurement set as submitted (`POST /measurements`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementInput {
    /// Display name (default `measurements`).
    #[serde(default)]
    pub name: Option<String>,
    /// The records, at least one.
    pub records: Vec<RecordInput>,
}

/// A checked record, as stored: the values read and, with a profile, its points and the
/// metrics measured on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Distance run since the new profile, m.
    pub distance_m: f64,
    /// `left` or `right`.
    pub side: Side,
    /// The measured values, by metric name (`sd_mm`, …): given in the record, or measured on
    /// its profile (see `from_profile`).
    pub values: BTreeMap<Metric, f64>,
    /// The metrics of `values` that were measured on the profile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub from_profile: Vec<Metric>,
    /// The measured profile's points (y, z), mm, canonical wheel frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile_points_mm: Option<Vec<[f64; 2]>>,
}

impl Record {
    /// The measured profile, if the record has one.
    pub fn profile(&self) -> Option<Profile> {
        let pts = self.profile_points_mm.as_ref()?;
        crate::profile::io::from_points(pts, ProfileKind::Wheel, &Default::default()).ok()
    }
}

/// A checked measurement set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasurementSet {
    /// Display name.
    pub name: String,
    /// The records in the order given.
    pub records: Vec<Record>,
}

impl MeasurementSet {
    /// Largest distance of any record, m.
    pub fn max_distance_m(&self) -> f64 {
        self.records.iter().map(|r| r.distance_m).fold(0.0, f64::max)
    }

    /// How many records carry each metric (a profile's hollowing counts).
    pub fn metric_counts(&self) -> BTreeMap<Metric, usize> {
        let mut n = BTreeMap::new();
        for r in &self.records {
            for m in Metric::ALL {
                let has =
                    r.values.contains_key(&m) || (m == Metric::HollowMm && r.profile_points_mm.is_some());
                if has {
                    *n.entry(m).or_insert(0) += 1;
                }
            }
        }
        n
    }
}

impl MeasurementInput {
    /// Check every record (errors name `records[i].FIELD`; `name` when the name is too long)
    /// and measure each profile.
    pub fn validate(&self) -> Result<MeasurementSet, FieldError> {
        let name = self.name.clone().unwrap_or_else(|| "measurements".to_string());
        if name.chars().count() > 200 {
            return Err(FieldError::new("name", "must be at most 200 characters"));
        }
        if self.records.is_empty() {
            return Err(FieldError::new("records", "must hold at least one record"));
        }
        if self.records.len() > MAX_RECORDS {
            return Err(FieldError::new(
                "records",
                format!(
                    "holds {} records; at most {MAX_RECORDS} are accepted",
                    self.records.len()
                ),
            ));
        }
        let records = self
            .records
            .iter()
            .enumerate()
            .map(|(i, r)| r.validate().map_err(|e| e.within(&format!("records[{i}]"))))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MeasurementSet { name, records })
    }
}

impl RecordInput {
    /// Check this record (field names relative to it) and measure its profile.
    pub fn validate(&self) -> Result<Record, FieldError> {
        let d = check_range("distance_m", self.distance_m, 0.0, 1e10, "m")?;
        let mut values = BTreeMap::new();
        for (m, v) in [
            (Metric::SdMm, self.sd_mm),
            (Metric::ShMm, self.sh_mm),
            (Metric::QrMm, self.qr_mm),
            (Metric::RollingRadiusMm, self.rolling_radius_mm),
            (Metric::HollowMm, self.hollow_mm),
        ] {
            if let Some(v) = v {
                let (lo, hi) = m.range();
                values.insert(m, check_range(m.as_str(), v, lo, hi, "mm")?);
            }
        }
        let mut from_profile = Vec::new();
        let mut points = None;
        if let Some(src) = &self.profile {
            let p = src.load(ProfileKind::Wheel, "profile")?;
            let f = flange_metrics(&p, BACK_FACE_DISTANCE_MM).map_err(|e| e.within("profile"))?;
            for (m, v) in [
                (Metric::SdMm, f.sd_mm),
                (Metric::ShMm, f.sh_mm),
                (Metric::QrMm, f.qr_mm),
            ] {
                let (lo, hi) = m.range();
                if !(lo..=hi).contains(&v) {
                    return Err(FieldError::new(
                        "profile",
                        format!(
                            "the measured profile's {} is {v:.2} mm, outside {lo}–{hi} mm: not a wheel in the canonical frame?",
                            m.as_str()
                        ),
                    ));
                }
                if let std::collections::btree_map::Entry::Vacant(e) = values.entry(m) {
                    e.insert(v);
                    from_profile.push(m);
                }
            }
            points = Some(p.points().to_vec());
        }
        if values.is_empty() && points.is_none() {
            return Err(FieldError::new(
                "",
                "has no measured value: give at least one of sd_mm, sh_mm, qr_mm, rolling_radius_mm, hollow_mm, profile",
            ));
        }
        Ok(Record {
            distance_m: d,
            side: self.side,
            values,
            from_profile,
            profile_points_mm: points,
        })
    }
}

/// One record's metric beside the prediction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Residual {
    /// Index of the record in the set.
    pub record: usize,
    /// The record's distance, m.
    pub distance_m: f64,
    /// The record's side.
    pub side: Side,
    /// What was measured, mm.
    pub measured_mm: f64,
    /// What the campaign predicts at that distance and side, mm (history interpolated
    /// linearly in distance between the two steps about it).
    pub predicted_mm: f64,
    /// `predicted_mm − measured_mm`, mm.
    pub residual_mm: f64,
}

/// One metric's residuals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricComparison {
    /// Records compared.
    pub n: usize,
    /// Root mean square of the residuals, mm.
    pub rms_mm: f64,
    /// Mean residual (the bias: > 0 where the campaign predicts more than was measured), mm.
    pub mean_mm: f64,
    /// Each record's residual, in record order.
    pub residuals: Vec<Residual>,
}

/// A campaign's history beside a measurement set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Per metric (`sd_mm`, …), those with at least one comparable record.
    pub metrics: BTreeMap<Metric, MetricComparison>,
    /// Records (index) beyond the history's last step, not compared.
    pub beyond_history: Vec<usize>,
    /// Distance of the history's last step, m.
    pub history_distance_m: f64,
}

/// The metric `m` of `side`'s wheel at `distance_m` in `history`, linear between the steps
/// about it; `None` beyond the last step or where the metric is not computed.
pub fn predicted(history: &History, side: Side, m: Metric, distance_m: f64) -> Option<f64> {
    let value = |i: usize| -> Option<f64> {
        let w = &history.steps[i].wheels;
        m.of_entry(match side {
            Side::Left => &w.left,
            Side::Right => &w.right,
        })
    };
    let steps = &history.steps;
    let last = steps.last()?;
    if distance_m > last.distance_m * (1.0 + 1e-12) {
        return None;
    }
    let j = steps.partition_point(|s| s.distance_m < distance_m);
    if j == 0 {
        return value(0);
    }
    if j >= steps.len() {
        return value(steps.len() - 1);
    }
    let (d0, d1) = (steps[j - 1].distance_m, steps[j].distance_m);
    let (v0, v1) = (value(j - 1)?, value(j)?);
    if d1 <= d0 {
        return Some(v1);
    }
    let t = (distance_m - d0) / (d1 - d0);
    Some(v0 + t * (v1 - v0))
}

/// The measured value of `m` on record `r`: the record's, or for the hollowing the measured
/// profile's against `new_wheel`.
pub fn measured(r: &Record, m: Metric, new_wheel: Option<&Profile>) -> Option<f64> {
    if let Some(v) = r.values.get(&m) {
        return Some(*v);
    }
    if m == Metric::HollowMm
        && let (Some(new), Some(p)) = (new_wheel, r.profile())
    {
        return crate::wear::metrics::hollow_wear_mm(new, &p).ok();
    }
    None
}

/// `history` beside `set`: every record's metrics against the prediction at its distance and
/// side. `new_wheel` (the campaign's new wheel profile, full scale) measures the hollowing of
/// records that carry a profile and no `hollow_mm`; `alpha` is the campaign's length scale
/// (1 on track; a rig's history is at 1/α, and its predictions are compared × α, at full
/// scale as the records are).
pub fn compare(
    history: &History,
    set: &MeasurementSet,
    new_wheel: Option<&Profile>,
    alpha: f64,
) -> Comparison {
    let mut metrics: BTreeMap<Metric, MetricComparison> = BTreeMap::new();
    let mut beyond = Vec::new();
    let last_d = history.steps.last().map_or(0.0, |s| s.distance_m);
    for (i, r) in set.records.iter().enumerate() {
        if r.distance_m > last_d * (1.0 + 1e-12) {
            beyond.push(i);
            continue;
        }
        for m in Metric::ALL {
            let (Some(meas), Some(pred)) = (
                measured(r, m, new_wheel),
                predicted(history, r.side, m, r.distance_m),
            ) else {
                continue;
            };
            let pred = pred * alpha;
            let e = metrics.entry(m).or_insert_with(|| MetricComparison {
                n: 0,
                rms_mm: 0.0,
                mean_mm: 0.0,
                residuals: Vec::new(),
            });
            e.residuals.push(Residual {
                record: i,
                distance_m: r.distance_m,
                side: r.side,
                measured_mm: meas,
                predicted_mm: pred,
                residual_mm: pred - meas,
            });
        }
    }
    for c in metrics.values_mut() {
        c.n = c.residuals.len();
        let n = c.n as f64;
        c.rms_mm = (c
            .residuals
            .iter()
            .map(|r| r.residual_mm * r.residual_mm)
            .sum::<f64>()
            / n)
            .sqrt();
        c.mean_mm = c.residuals.iter().map(|r| r.residual_mm).sum::<f64>() / n;
    }
    Comparison {
        metrics,
        beyond_history: beyond,
        history_distance_m: last_d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::{StepMetrics, Wheels};

    fn entry(sd: f64) -> ProfileEntry {
        ProfileEntry {
            max_depth_mm: 0.0,
            max_depth_y_mm: None,
            mean_depth_mm: 0.0,
            worn_area_mm2: 0.0,
            worn_volume_mm3: 0.0,
            mass_loss_kg: 0.0,
            rolling_radius_mm: Some(460.0),
            sh_mm: Some(28.0),
            sd_mm: Some(sd),
            qr_mm: Some(10.8),
            hollow_mm: Some(0.0),
        }
    }

    fn history(points: &[(f64, f64)]) -> History {
        History {
            end_reason: None,
            limit: None,
            steps: points
                .iter()
                .enumerate()
                .map(|(i, &(d, sd))| StepMetrics {
                    step: i as u32,
                    distance_m: d,
                    wheels: Wheels {
                        left: entry(sd),
                        right: entry(sd + 1.0),
                    },
                    roller: None,
                    rail: None,
                    tan_gamma_e: Default::default(),
                    critical_speed_m_s: None,
                    y_over_q_max: None,
                    step_halvings: 0,
                })
                .collect(),
        }
    }

    fn record(json: &str) -> Result<Record, FieldError> {
        serde_json::from_str::<RecordInput>(json).unwrap().validate()
    }

    /// The prediction is linear between steps, exact at them, and absent beyond the last.
    #[test]
    fn the_prediction_interpolates_the_history_linearly() {
        let h = history(&[(0.0, 32.5), (1000.0, 32.0), (3000.0, 31.0)]);
        assert_eq!(predicted(&h, Side::Left, Metric::SdMm, 0.0), Some(32.5));
        assert_eq!(predicted(&h, Side::Left, Metric::SdMm, 1000.0), Some(32.0));
        assert_eq!(predicted(&h, Side::Left, Metric::SdMm, 2000.0), Some(31.5));
        assert_eq!(predicted(&h, Side::Right, Metric::SdMm, 500.0), Some(33.25));
        assert_eq!(predicted(&h, Side::Left, Metric::SdMm, 3000.1), None);
    }

    /// Residuals are prediction − measurement; the RMS and the mean are theirs.
    #[test]
    fn residuals_are_prediction_minus_measurement() {
        let h = history(&[(0.0, 32.5), (2000.0, 31.5), (4000.0, 30.5)]);
        let set = MeasurementInput {
            name: None,
            records: vec![
                serde_json::from_str(r#"{"distance_m": 1000, "side": "left", "sd_mm": 32.3}"#).unwrap(),
                serde_json::from_str(r#"{"distance_m": 3000, "side": "left", "sd_mm": 30.8}"#).unwrap(),
                serde_json::from_str(r#"{"distance_m": 9000, "side": "left", "sd_mm": 28.0}"#).unwrap(),
            ],
        }
        .validate()
        .unwrap();
        let c = compare(&h, &set, None, 1.0);
        let sd = &c.metrics[&Metric::SdMm];
        // 32.0 − 32.3 = −0.3, 31.0 − 30.8 = +0.2.
        assert_eq!(sd.n, 2);
        assert!((sd.residuals[0].residual_mm + 0.3).abs() < 1e-12);
        assert!((sd.residuals[1].residual_mm - 0.2).abs() < 1e-12);
        assert!((sd.rms_mm - (0.13f64 / 2.0).sqrt()).abs() < 1e-12);
        assert!((sd.mean_mm + 0.05).abs() < 1e-12);
        assert_eq!(c.beyond_history, vec![2]);
    }

    /// A profile's Sd, Sh, qR are the EN 15313 code's: the new S1002 gives 32.5 and 28 mm
    /// (EN 13715); a value in the record wins over the profile's.
    #[test]
    fn a_measured_profile_gives_its_en15313_metrics() {
        let r = record(r#"{"distance_m": 0, "side": "right", "profile": "S1002", "sd_mm": 31.9}"#).unwrap();
        assert_eq!(r.values[&Metric::SdMm], 31.9);
        assert!((r.values[&Metric::ShMm] - 28.0).abs() < 0.05, "{:?}", r.values);
        assert_eq!(r.from_profile, vec![Metric::ShMm, Metric::QrMm]);
        let new = crate::profile::builtin::builtin("S1002").unwrap();
        assert!(measured(&r, Metric::HollowMm, Some(&new)).unwrap().abs() < 1e-9);
    }

    /// Bad records are refused by field: negative distance, Sd outside 15–40 mm, unknown side,
    /// a rail as the measured profile, nothing measured.
    #[test]
    fn bad_records_name_their_field() {
        for (json, field) in [
            (r#"{"distance_m": -1, "side": "left", "sd_mm": 30}"#, "distance_m"),
            (r#"{"distance_m": 1, "side": "left", "sd_mm": 41}"#, "sd_mm"),
            (r#"{"distance_m": 1, "side": "left", "sd_mm": 14.9}"#, "sd_mm"),
            (
                r#"{"distance_m": 1, "side": "left", "profile": "UIC60"}"#,
                "profile",
            ),
            (r#"{"distance_m": 1, "side": "left"}"#, ""),
        ] {
            let e = record(json).expect_err(json);
            assert_eq!(e.field, field, "{json}: {e}");
        }
        assert!(
            serde_json::from_str::<RecordInput>(r#"{"distance_m": 1, "side": "middle", "sd_mm": 30}"#)
                .is_err()
        );
        let set = MeasurementInput {
            name: None,
            records: vec![
                serde_json::from_str(r#"{"distance_m": 1, "side": "left", "sd_mm": 30}"#).unwrap(),
                serde_json::from_str(r#"{"distance_m": 1, "side": "left", "qr_mm": 30}"#).unwrap(),
            ],
        };
        assert_eq!(set.validate().unwrap_err().field, "records[1].qr_mm");
    }
}
