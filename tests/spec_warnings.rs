//! Fields that do nothing: a campaign spec's top-level field that every condition overrides is
//! named in `warnings` (library, 202 and GET /campaigns/{id}), and a sweep that varies one, or
//! whose members are the same campaign once resolved, is refused naming `vary[i].path`.

#[path = "service_support/mod.rs"]
mod support;

use railwear::campaign::CampaignSpec;
use serde_json::{Value, json};

fn example(name: &str) -> Value {
    let text = std::fs::read_to_string(format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn spec(v: &Value) -> CampaignSpec {
    serde_json::from_value(v.clone()).unwrap()
}

fn fields(s: &CampaignSpec) -> Vec<String> {
    s.warnings().into_iter().map(|w| w.field).collect()
}

/// The regional example sets 33 m/s at the top and 33 m/s in each of its three conditions: the
/// top-level speed does nothing. Its friction is not overridden (no condition sets one).
#[test]
fn every_condition_overriding_a_field_is_a_warning() {
    let regional = example("regional-100000km.json");
    assert_eq!(fields(&spec(&regional)), ["speed_m_s"]);
    let w = &spec(&regional).warnings()[0];
    assert!(w.message.contains("conditions[i].speed_m_s"), "{w:?}");
    // One condition without its own speed uses the top-level one: no warning.
    let mut one = regional.clone();
    one["conditions"][0].as_object_mut().unwrap().remove("speed_m_s");
    assert!(fields(&spec(&one)).is_empty());
    // The default speed (not set) is no warning, though unused.
    let mut unset = regional.clone();
    unset.as_object_mut().unwrap().remove("speed_m_s");
    assert!(fields(&spec(&unset)).is_empty());
    // Friction set at the top and in every condition; a rig curve under conditions that set
    // their own radius or cant.
    let mut all = regional.clone();
    for c in all["conditions"].as_array_mut().unwrap() {
        c["friction"] = json!(0.25);
    }
    all["rig"] = json!({"kind": "track", "curve_radius_m": 800.0, "cant_mm": 50.0});
    all["conditions"][0]["cant_mm"] = json!(0.0);
    assert_eq!(
        fields(&spec(&all)),
        ["speed_m_s", "friction", "rig.curve_radius_m"]
    );
    // Without conditions every top-level field is used.
    let mut single = regional.clone();
    single.as_object_mut().unwrap().remove("conditions");
    assert!(fields(&spec(&single)).is_empty());
}

/// Two specs that differ only in a field without effect run the same campaign: their effective
/// specs are equal, and a field with effect makes them differ.
#[test]
fn the_effective_spec_forgets_what_is_overridden() {
    let a = example("regional-100000km.json");
    let mut b = a.clone();
    b["speed_m_s"] = json!(40.0);
    assert_ne!(spec(&a), spec(&b));
    assert_eq!(spec(&a).effective(), spec(&b).effective());
    let mut c = a.clone();
    c["conditions"][1]["speed_m_s"] = json!(30.0);
    assert_ne!(spec(&a).effective(), spec(&c).effective());
}

/// Over HTTP on the physics runner (`--role api`: nothing runs): the 202 and the campaign name
/// the overridden speed; a sweep of `speed_m_s` × `friction` on the regional example is refused
/// on `vary[0].path` and nothing is stored; a sweep of a field with effect is accepted.
#[tokio::test]
async fn the_service_names_fields_that_do_nothing() {
    let dir = support::temp_dir("spec_warnings");
    let server = support::Server::start_with_runner(&dir.join("db.sqlite"), "campaign", &["--role", "api"]);
    let c = reqwest::Client::new();
    let base = &server.base;
    let r = c
        .post(format!("{base}/campaigns"))
        .json(&example("regional-100000km.json"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["warnings"][0]["field"], "speed_m_s", "{v}");
    let id = v["id"].as_i64().unwrap();
    let shown = support::get_json(&c, &format!("{base}/campaigns/{id}")).await;
    assert_eq!(shown["warnings"], v["warnings"]);

    let before = support::get_json(&c, &format!("{base}/sweeps")).await;
    let body = json!({
        "base": example("regional-100000km.json"),
        "vary": [{"path": "speed_m_s", "values": [30.0, 36.0]}, {"path": "friction", "values": [0.2, 0.3]}],
    });
    let r = c.post(format!("{base}/sweeps")).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 422);
    let e: Value = r.json().await.unwrap();
    assert_eq!(e["error"]["field"], "vary[0].path", "{e}");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("conditions[i].speed_m_s"),
        "{e}"
    );
    assert_eq!(
        support::get_json(&c, &format!("{base}/sweeps")).await,
        before,
        "nothing stored"
    );
    // The same values twice are the same campaign too.
    let twice = json!({"base": example("regional-100000km.json"), "vary": [{"path": "wear.scale", "values": [1.0, 1.0]}]});
    let r = c
        .post(format!("{base}/sweeps"))
        .json(&twice)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 422);
    let e: Value = r.json().await.unwrap();
    assert_eq!(e["error"]["field"], "vary[0].path", "{e}");
    let fine = json!({"base": example("regional-100000km.json"), "vary": [{"path": "friction", "values": [0.2, 0.3]}]});
    let r = c.post(format!("{base}/sweeps")).json(&fine).send().await.unwrap();
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
}
