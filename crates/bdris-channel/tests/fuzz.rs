//! Malformed inputs through the entry points the binary uses (issue #13): instance JSON,
//! scenario TOML/JSON, dotted `--set` on scenarios and on instance parameters. Over
//! 10 000+ generated cases none panics, and every error names a field or the source
//! (`field: reason` or `source: message`, with a non-empty name before the colon).

use bdris_channel::{Instance, Preset, ScenarioConfig};
use proptest::prelude::*;

fn names_something(e: &bdris_channel::ChannelError) -> bool {
    let text = e.to_string();
    text.split_once(": ")
        .is_some_and(|(head, reason)| !head.trim().is_empty() && !reason.trim().is_empty())
}

fn valid_instance_json() -> String {
    ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance
        .to_json_string()
}

/// Values a careless user types.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("abc".to_string()),
        Just("[1, 2]".to_string()),
        Just("{a = 1}".to_string()),
        Just("\"x\"".to_string()),
        Just("true".to_string()),
        Just("".to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|x| x.to_string()),
        "[ -~]{0,12}",
    ]
}

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("p_max_dbm"),
        Just("noise_dbm"),
        Just("r_min_mbps"),
        Just("csi_error_ratio"),
        Just("bandwidth_hz"),
        Just("ris_elements"),
        Just("ris_shape"),
        Just("users"),
        Just("bs_antennas"),
        Just("eh.enabled"),
        Just("eh.c"),
        Just("eh.d_w"),
        Just("eh.threshold_dbm"),
        Just("links.bs_ris.exponent"),
        Just("links.ris_user.rician_factor"),
        Just("geometry.ris"),
        Just("geometry"),
        Just("nonsense"),
        Just("eh.nonsense"),
        Just(""),
        Just("."),
    ]
    .prop_map(String::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// `--set KEY=VALUE` on a scenario, then validation.
    #[test]
    fn scenario_set_never_panics(k in key(), v in value()) {
        let mut c = ScenarioConfig::preset(Preset::Default);
        match c.set(&k, &v) {
            Ok(()) => {
                if let Err(e) = c.validate() {
                    prop_assert!(names_something(&e), "{e}");
                }
            }
            Err(e) => prop_assert!(names_something(&e), "{k}={v}: {e}"),
        }
    }

    /// `--set KEY=VALUE` on an instance's parameters (`solve --instance`).
    #[test]
    fn params_set_never_panics(k in key(), v in value()) {
        let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(2, 0).instance;
        let mut p = *inst.params();
        if let Err(e) = p.set(&k, &v) {
            prop_assert!(names_something(&e), "{k}={v}: {e}");
        } else {
            prop_assert!(inst.with_params(p).is_ok());
        }
    }

    /// Instance JSON cut short or with bytes replaced.
    #[test]
    fn instance_json_edits_never_panic(cut in 0usize..20_000, at in 0usize..20_000, byte in any::<u8>()) {
        let text = valid_instance_json();
        let mut bytes = text.into_bytes();
        if !bytes.is_empty() {
            let i = at % bytes.len();
            bytes[i] = byte;
        }
        bytes.truncate(cut.min(bytes.len()));
        let s = String::from_utf8_lossy(&bytes).into_owned();
        if let Err(e) = Instance::from_json_str(&s, "fuzz.json") {
            prop_assert!(names_something(&e), "{e}");
        }
    }

    /// Scenario files: TOML and JSON text with one key set to a careless value.
    #[test]
    fn scenario_files_never_panic(k in key(), v in value(), json in any::<bool>()) {
        let (text, what) = if json {
            (format!("{{\"preset\": \"default\", \"{k}\": {v}}}"), "fuzz.json")
        } else {
            (format!("preset = \"default\"\n{k} = {v}\n"), "fuzz.toml")
        };
        let r = if json {
            ScenarioConfig::from_json_str(&text, what)
        } else {
            ScenarioConfig::from_toml_str(&text, what)
        };
        match r {
            Ok(c) => {
                if let Err(e) = c.validate() {
                    prop_assert!(names_something(&e), "{e}");
                }
            }
            Err(e) => prop_assert!(names_something(&e), "{text}: {e}"),
        }
    }
}
