//! Scenario and instance files: round trips, strict checking, no panics on bad input.

use bdris_channel::{ChannelError, Instance, Preset, ScenarioConfig};
use proptest::prelude::*;

fn default_instance() -> Instance {
    ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance
}

#[test]
fn instance_json_round_trip_is_exact() {
    let inst = default_instance();
    let text = inst.to_json_string();
    let back = Instance::from_json_str(&text, "mem").unwrap();
    assert_eq!(inst, back);
    let dir = std::env::temp_dir().join(format!("bdris-channel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("inst.json");
    inst.save(&path).unwrap();
    assert_eq!(Instance::load(&path).unwrap(), inst);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn reads_the_cross_check_instances() {
    // The cross-check vectors of the workspace's tests/data (a missing file fails).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    // 201–203: 30 dBm, K = 3; 204 (where EH binds): 47 dBm, K = 4.
    for (n, k, p_max_w) in [
        (201, 3, 1.0),
        (202, 3, 1.0),
        (203, 3, 1.0),
        (204, 4, 50.118),
    ] {
        let inst = Instance::load(dir.join(format!("instance-{n}.json"))).unwrap();
        assert_eq!((inst.k(), inst.l(), inst.m()), (k, 30, 4));
        let p = inst.params().p_max_w;
        assert!((p - p_max_w).abs() <= 1e-3, "instance {n}: P_max {p} W");
        // Round trip of a file written by another tool.
        assert_eq!(
            Instance::from_json_str(&inst.to_json_string(), "mem").unwrap(),
            inst
        );
    }
}

#[test]
fn wrong_row_length_names_the_row() {
    let inst = default_instance();
    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    v["h_r"]["re"][2].as_array_mut().unwrap().pop();
    let err = Instance::from_json_str(&v.to_string(), "x.json").unwrap_err();
    assert_eq!(err.to_string(), "h_r[2]: expected 30 entries, found 29");
}

#[test]
fn bad_params_name_the_field() {
    let inst = default_instance();
    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    v["params"]["noise_w"] = serde_json::json!(-1.0);
    let err = Instance::from_json_str(&v.to_string(), "x.json").unwrap_err();
    assert!(
        err.to_string().starts_with("params.noise_w: must be > 0"),
        "{err}"
    );

    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    v["params"]["eh"]["threshold_w"] = serde_json::json!(1.0);
    let err = Instance::from_json_str(&v.to_string(), "x.json").unwrap_err();
    assert!(err.to_string().contains("params.eh.threshold_w"), "{err}");

    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    v["params"].as_object_mut().unwrap().remove("p_max_w");
    let err = Instance::from_json_str(&v.to_string(), "x.json").unwrap_err();
    assert!(err.to_string().contains("p_max_w"), "{err}");

    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    v["params"]["p_max_w"] = serde_json::json!("one watt");
    let err = Instance::from_json_str(&v.to_string(), "x.json").unwrap_err();
    assert!(err.to_string().contains("params.p_max_w"), "{err}");
}

#[test]
fn the_commented_template_reads_back_as_its_preset() {
    for (p, name) in [(Preset::Default, "default"), (Preset::Paper, "paper")] {
        let mut c = ScenarioConfig::preset(p);
        let text = c.to_commented_toml(name);
        assert!(
            text.contains("# transmit power budget P_max, dBm\np_max_dbm = 30.0"),
            "{text}"
        );
        assert!(text.contains("error_model = \"covariance\""), "{text}");
        assert_eq!(ScenarioConfig::from_toml_str(&text, "template").unwrap(), c);
        // Every field line has its comment.
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            if l.contains(" = ") && !l.starts_with('#') && !l.starts_with("preset") {
                assert!(lines[i - 1].starts_with("# "), "no comment for `{l}`");
            }
        }
        c.design.error_model = bdris_channel::ErrorModel::Vector;
        let back = ScenarioConfig::from_toml_str(&c.to_commented_toml(name), "t").unwrap();
        assert_eq!(back, c);
    }
}

#[test]
fn scenario_toml_round_trip_and_presets() {
    for p in [Preset::Default, Preset::Paper] {
        let c = ScenarioConfig::preset(p);
        let back = ScenarioConfig::from_toml_str(&c.to_toml_string(), "mem").unwrap();
        assert_eq!(c, back);
    }
    let c = ScenarioConfig::from_toml_str(
        "preset = \"paper\"\np_max_dbm = 40\n[links.ris_user]\nexponent = 2.2\n",
        "mem",
    )
    .unwrap();
    assert_eq!(c.p_max_dbm, 40.0);
    assert_eq!(c.eh.threshold_dbm, -28.0);
    assert_eq!(c.links.ris_user.exponent, 2.2);
    assert_eq!(c.links.ris_user.rician_factor, 5.0);
    let j = ScenarioConfig::from_json_str(r#"{"preset": "default", "users": 6}"#, "mem").unwrap();
    assert_eq!(j.users, 6);
}

#[test]
fn scenario_errors_name_the_field() {
    let e = ScenarioConfig::from_toml_str("preset = \"default\"\np_max_dbmm = 3\n", "s.toml")
        .unwrap_err();
    assert!(e.to_string().contains("p_max_dbmm"), "{e}");
    // A partial file patches the default preset; a wrong type still names the field.
    let c = ScenarioConfig::from_toml_str("users = 3\n", "s.toml").unwrap();
    let mut expected = ScenarioConfig::preset(Preset::Default);
    expected.users = 3;
    assert_eq!(c, expected);
    let e = ScenarioConfig::from_toml_str("users = \"three\"\n", "s.toml").unwrap_err();
    assert!(e.to_string().contains("users"), "{e}");
    let e = ScenarioConfig::from_toml_str("[eh]\nthreshold = -20\n", "s.toml").unwrap_err();
    assert!(e.to_string().contains("threshold"), "{e}");
    let e = ScenarioConfig::from_toml_str(
        "preset = \"default\"\n[links.bs_ris]\nexponent = \"two\"\n",
        "s.toml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("links.bs_ris.exponent"), "{e}");
    let e = ScenarioConfig::from_toml_str("preset = \"nope\"\n", "s.toml").unwrap_err();
    assert!(e.to_string().contains("preset"), "{e}");

    let mut c = ScenarioConfig::preset(Preset::Default);
    c.ris_shape = Some([4, 4]);
    let e = c.validate().unwrap_err();
    assert!(e.to_string().starts_with("ris_shape:"), "{e}");
    // Not a number, and a gain at 1 m (issue #30: 1e104 panicked when the channels were
    // drawn; 1e300 on bs_user too).
    for (link, bad) in [
        ("bs_user", f64::NAN),
        ("bs_ris", 1e104),
        ("ris_user", 1e104),
        ("bs_user", 1e300),
    ] {
        let mut c = ScenarioConfig::preset(Preset::Default);
        match link {
            "bs_ris" => c.links.bs_ris.path_loss_ref = bad,
            "ris_user" => c.links.ris_user.path_loss_ref = bad,
            _ => c.links.bs_user.path_loss_ref = bad,
        }
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with(&format!("links.{link}.path_loss_ref")), "{e}");
    }
    // The boundaries: ρ₀ = 1 (0 dB at 1 m) and ζ = 0 (pure NLoS) are valid; ζ < 0 or
    // NaN is an error naming the field.
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.links.bs_ris.path_loss_ref = 1.0;
    c.links.ris_user.rician_factor = 0.0;
    assert!(c.validate().is_ok());
    for bad in [-1.0, -1e-300, f64::NAN] {
        let mut c = ScenarioConfig::preset(Preset::Default);
        c.links.bs_user.rician_factor = bad;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with("links.bs_user.rician_factor"), "{bad}: {e}");
    }
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.users = 0;
    assert!(c.validate().unwrap_err().to_string().starts_with("users"));
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.csi_error_ratio = 1.0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .starts_with("csi_error_ratio")
    );
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.eh.threshold_dbm = 30.0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .starts_with("eh.threshold_dbm")
    );
}

#[test]
fn set_by_dotted_path() {
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.set("p_max_dbm", "40").unwrap();
    c.set("links.bs_ris.exponent", "2.1").unwrap();
    c.set("geometry.ris", "[50.0, 10.0, 3.0]").unwrap();
    c.set("ris_shape", "[10, 3]").unwrap();
    c.set("eh.enabled", "false").unwrap();
    assert_eq!(c.p_max_dbm, 40.0);
    assert_eq!(c.links.bs_ris.exponent, 2.1);
    assert_eq!(c.geometry.ris, [50.0, 10.0, 3.0]);
    assert_eq!(c.ris_shape, Some([10, 3]));
    assert!(!c.eh.enabled);
    assert_eq!(c.validate().unwrap().params().eh.threshold_w, 0.0);
    assert!(
        c.set("p_max", "40")
            .unwrap_err()
            .to_string()
            .contains("unknown field")
    );
    assert!(c.set("users", "-1").is_err());
    assert!(c.set("links.nope.exponent", "1").is_err());
}

/// A structured corruption of a valid instance file.
#[derive(Debug, Clone)]
enum Break {
    DropEntry { field: usize, row: usize },
    Nan { field: usize },
    NegativeNoise(f64),
    RemoveField(usize),
    WrongCount(usize),
    Truncate(usize),
}

fn breaks() -> impl Strategy<Value = Break> {
    prop_oneof![
        (0usize..3, 0usize..4).prop_map(|(field, row)| Break::DropEntry { field, row }),
        (0usize..3).prop_map(|field| Break::Nan { field }),
        (-1e3f64..=0.0).prop_map(Break::NegativeNoise),
        (0usize..7).prop_map(Break::RemoveField),
        (0usize..3).prop_map(Break::WrongCount),
        (0usize..5000).prop_map(Break::Truncate),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn broken_instance_files_are_errors_not_panics(b in breaks()) {
        let inst = default_instance();
        let text = inst.to_json_string();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let names = ["G", "h_r", "f"];
        let broken = match b {
            Break::DropEntry { field, row } => {
                let row = row.min(v[names[field]]["re"].as_array().unwrap().len() - 1);
                v[names[field]]["im"][row].as_array_mut().unwrap().pop();
                v.to_string()
            }
            // JSON has no NaN: a serializer that writes one produces `NaN`, which must be
            // a parse error; a huge exponent overflows to infinity in some parsers.
            Break::Nan { field } => {
                let s = text.clone();
                let key = format!("\"{}\":{{\"re\":[[", names[field]);
                let key2 = format!("\"{}\":{{\"re\":[", names[field]);
                let out = if s.contains(&key) {
                    s.replacen(&key, &format!("{key}NaN,"), 1)
                } else {
                    s.replacen(&key2, &format!("{key2}1e999,"), 1)
                };
                assert_ne!(out, s, "the corruption must change the file");
                out
            }
            Break::NegativeNoise(x) => { v["params"]["noise_dec_w"] = serde_json::json!(x); v.to_string() }
            Break::RemoveField(i) => {
                let keys = ["K", "L", "M", "G", "h_r", "f", "params"];
                v.as_object_mut().unwrap().remove(keys[i]);
                v.to_string()
            }
            Break::WrongCount(i) => {
                let keys = ["K", "L", "M"];
                let n = v[keys[i]].as_u64().unwrap();
                v[keys[i]] = serde_json::json!(n + 1);
                v.to_string()
            }
            Break::Truncate(n) => text[..n.min(text.len() - 1)].to_string(),
        };
        let r = Instance::from_json_str(&broken, "broken.json");
        prop_assert!(r.is_err(), "accepted a broken file: {:?}", b);
    }

    #[test]
    fn broken_scenario_files_are_errors_not_panics(
        field in prop::sample::select(vec!["p_max_dbm", "noise_dbm", "bandwidth_hz", "csi_error_ratio",
            "users", "ris_elements", "geometry.user_radius", "links.bs_ris.path_loss_ref", "eh.c"]),
        bad in prop::sample::select(vec!["nan", "-inf", "-1", "\"x\"", "[1]", "1e999"]),
    ) {
        let mut c = ScenarioConfig::preset(Preset::Default);
        // Either `set` or `validate` must refuse; none may panic.
        let refused = c.set(field, bad).is_err() || c.validate().is_err();
        // −1 dBm is a legitimate power; every other combination must be refused.
        let legit = bad == "-1" && ["p_max_dbm", "noise_dbm"].contains(&field);
        prop_assert!(refused || legit, "{} = {} accepted", field, bad);
    }

    #[test]
    fn arbitrary_text_never_panics(s in ".{0,200}") {
        let _ = Instance::from_json_str(&s, "fuzz");
        let _ = ScenarioConfig::from_toml_str(&s, "fuzz");
        let _ = ScenarioConfig::from_json_str(&s, "fuzz");
    }
}

#[test]
fn io_errors_name_the_path() {
    let e = Instance::load("/nonexistent/inst.json").unwrap_err();
    assert!(matches!(e, ChannelError::Io { .. }));
    assert!(e.to_string().starts_with("/nonexistent/inst.json"));
}

/// `inf` is accepted where it means something (a pure-LoS Rician factor) in TOML files,
/// JSON files (as "inf") and `--set`, survives a round trip, and is refused elsewhere
/// with the field named (issue #13, class 10: it gave "invalid type: null").
#[test]
fn infinite_rician_factor_in_toml_json_and_set() {
    use bdris_channel::{Preset, ScenarioConfig};
    let toml_text = "preset = \"default\"\n[links.ris_user]\npath_loss_ref = 1e-3\nexponent = 2.2\nrician_factor = inf\n";
    let a = ScenarioConfig::from_toml_str(toml_text, "a.toml").unwrap();
    assert!(a.links.ris_user.rician_factor.is_infinite());
    let json_text = r#"{"preset": "default", "links": {"ris_user": {"path_loss_ref": 1e-3, "exponent": 2.2, "rician_factor": "inf"}}}"#;
    let b = ScenarioConfig::from_json_str(json_text, "b.json").unwrap();
    assert_eq!(a, b);
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.set("links.ris_user.rician_factor", "inf").unwrap();
    c.set("p_max_dbm", "40").unwrap();
    assert!(c.links.ris_user.rician_factor.is_infinite() && c.p_max_dbm == 40.0);
    let back = ScenarioConfig::from_toml_str(&c.to_toml_string(), "round trip").unwrap();
    assert_eq!(back, c);
    // Pure LoS: the RIS–user channel is a scaled steering vector, the same on every draw.
    let s = c.validate().unwrap();
    let (r1, r2) = (s.realize(1, 0), s.realize(2, 0));
    let ratio = r1.instance.h_r()[0][1] / r1.instance.h_r()[0][0];
    assert!(
        (ratio.norm() - 1.0).abs() < 1e-12,
        "unit-modulus LoS entries"
    );
    assert_ne!(
        r1.instance.h_r()[0],
        r2.instance.h_r()[0],
        "users move between seeds"
    );
    let err = ScenarioConfig::preset(Preset::Default)
        .set("p_max_dbm", "inf")
        .unwrap_err()
        .to_string();
    assert!(err.contains("p_max_dbm"), "{err}");
    // Only the spellings of +∞ are infinite: another string is an error naming it.
    for (text, ok) in [
        ("Infinity", true),
        ("+inf", true),
        ("-inf", false),
        ("huge", false),
    ] {
        let j = json_text.replace("\"inf\"", &format!("\"{text}\""));
        match ScenarioConfig::from_json_str(&j, "c.json") {
            Ok(c) => assert!(
                ok && c.links.ris_user.rician_factor == f64::INFINITY,
                "{text}"
            ),
            Err(e) => assert!(!ok && e.to_string().contains(text), "{text}: {e}"),
        }
    }
}

/// A finite but absurd channel entry (1e308) is refused at load with its field, instead
/// of overflowing inside the SDP ("a coefficient … is not finite").
#[test]
fn absurd_channel_entries_are_refused_at_load() {
    use bdris_channel::{Instance, Preset, ScenarioConfig};
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let mut v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    let text = v.to_string();
    assert!(Instance::from_json_str(&text, "ok").is_ok());
    // Entry 0 of h_r[1] (the file keeps real and imaginary parts as M × L arrays).
    v["h_r"]["re"][1][0] = serde_json::json!(1e308);
    let err = Instance::from_json_str(&v.to_string(), "bad")
        .unwrap_err()
        .to_string();
    assert!(err.contains("h_r[1]") && err.contains("beyond"), "{err}");
}

/// A key given twice in a JSON config or instance is an error naming it (serde_json
/// silently kept the last one: issue #13, class 1).
#[test]
fn duplicate_json_keys_are_refused() {
    use bdris_channel::{Instance, Preset, ScenarioConfig};
    let err = ScenarioConfig::from_json_str(
        r#"{"preset": "default", "p_max_dbm": 30, "p_max_dbm": 40}"#,
        "dup.json",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with("dup.json") && err.contains("duplicate key `p_max_dbm`"),
        "{err}"
    );
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let text = inst.to_json_string();
    let doubled = text.replacen("{", "{\"K\": 3, ", 1);
    let err = Instance::from_json_str(&doubled, "inst.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("duplicate key `K`"), "{err}");
    // The strict parser reads a normal file to the same bits.
    assert_eq!(Instance::from_json_str(&text, "ok").unwrap(), inst);
}

/// A top-level field that differs from one of the schema's only in case is a typo, named
/// (issue #30: a file with `"Params"` beside `params` passed); other unknown top-level
/// fields are metadata and pass.
#[test]
fn a_miscased_top_level_field_is_a_typo() {
    use bdris_channel::{Instance, Preset, ScenarioConfig};
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let v: serde_json::Value = serde_json::from_str(&inst.to_json_string()).unwrap();
    for (key, suggestion) in [("Params", "params"), ("k", "K"), ("H_R", "h_r")] {
        let mut w = v.clone();
        w[key] = v[suggestion].clone();
        let e = Instance::from_json_str(&w.to_string(), "i.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && e.contains(suggestion), "{e}");
    }
    let mut w = v.clone();
    w["generator"] = "someone's tool".into();
    assert!(Instance::from_json_str(&w.to_string(), "i.json").is_ok());
}

/// An EH target of −1e300 dBm is 0 W in floating point: refused in dBm, in a scenario and
/// on an instance's parameters, instead of switching EH off (issue #30); with EH off the
/// target is not used and not checked.
#[test]
fn an_eh_target_of_no_power_is_refused_not_switched_off() {
    use bdris_channel::{Preset, ScenarioConfig};
    let mut c = ScenarioConfig::preset(Preset::Default);
    c.set("eh.threshold_dbm", "-1e300").unwrap();
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.starts_with("eh.threshold_dbm") && e.contains("0 W"),
        "{e}"
    );
    c.set("eh.enabled", "false").unwrap();
    assert!(c.validate().is_ok());
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    for (key, bad) in [("eh.threshold_dbm", "-1e300"), ("p_max_dbm", "1e300")] {
        let mut params = *inst.params();
        let e = params.set(key, bad).unwrap_err().to_string();
        assert!(e.starts_with(key) && e.contains("floating point"), "{e}");
    }
}

/// Numbers in messages are in scientific notation far from 1 (issue #30: 1e300 printed
/// with 300 digits, 5e-324 with 324).
#[test]
fn messages_print_extreme_numbers_short() {
    use bdris_channel::{Preset, ScenarioConfig};
    for (key, value, shown) in [
        ("csi_error_ratio", "1e300", "1e300"),
        ("eh.c_max_w", "5e-324", "5e-324"),
    ] {
        let mut c = ScenarioConfig::preset(Preset::Default);
        c.set(key, value).unwrap();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(shown) && e.len() < 200, "{e}");
    }
}

/// A value with a line break that would carry a second key is refused, not half applied
/// (issue #30: in a sweep file's `set`, `"0.5\nusers = 9"` set r_min and dropped the rest).
#[test]
fn a_value_with_a_second_key_is_refused() {
    use bdris_channel::{Preset, ScenarioConfig};
    let mut c = ScenarioConfig::preset(Preset::Default);
    let e = c
        .set("r_min_mbps", "0.5\nusers = 9")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r_min_mbps") && e.contains("one value"),
        "{e}"
    );
    c.set("r_min_mbps", "0.5").unwrap();
}

/// Array axes are normalized at validation: an axis scaled by 4 (exact in floating point)
/// validates to the same unit vector, bit for bit, and gives the same channels; a zero or
/// non-finite axis is an error naming the field.
#[test]
fn array_axes_are_normalized_or_refused() {
    use bdris_channel::{Preset, ScenarioConfig};
    let base = ScenarioConfig::preset(Preset::Default);
    let unit = base.validate().unwrap();
    let mut scaled = base.clone();
    scaled.arrays.bs_axis = scaled.arrays.bs_axis.map(|v| 4.0 * v);
    scaled.arrays.ris_axis_y = scaled.arrays.ris_axis_y.map(|v| 4.0 * v);
    scaled.arrays.ris_axis_z = scaled.arrays.ris_axis_z.map(|v| 0.25 * v);
    let s = scaled.validate().unwrap();
    assert_eq!(s.bs_array().axis, unit.bs_array().axis);
    assert_eq!(s.ris_array().axis_y, unit.ris_array().axis_y);
    assert_eq!(s.ris_array().axis_z, unit.ris_array().axis_z);
    let n = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    assert!((n(s.bs_array().axis) - 1.0).abs() < 1e-15);
    assert_eq!(
        s.realize(3, 0).instance.g(),
        unit.realize(3, 0).instance.g()
    );
    for bad in [[0.0; 3], [f64::NAN, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0]] {
        let mut c = base.clone();
        c.arrays.ris_axis_z = bad;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.starts_with("arrays.ris_axis_z"), "{bad:?}: {e}");
    }
}
