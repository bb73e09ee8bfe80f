//! One name table per option enum (`Effort`, `Stage1Engine`, `BetaMode`): the names that
//! `FromStr` reads, `Display` writes and serde uses, declared once.

/// "a", "a or b", "a, b or c": the names an error message offers.
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_string(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// Implements `NAMES`, `name()`, `Display`, `FromStr` (an unknown name is
/// `SystemError::Invalid` naming `$field` and the names) and serde (as the name) for a
/// unit-only enum, from its table of variants and names.
macro_rules! named_enum {
    ($ty:ident, $field:literal, { $($var:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The name that `FromStr` reads, `Display` writes and serde uses.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$var => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::SystemError;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($name => Ok($ty::$var),)+
                    other => Err($crate::SystemError::invalid(
                        $field,
                        format!(
                            "unknown `{other}` (expected {})",
                            $crate::names::one_of(Self::NAMES)
                        ),
                    )),
                }
            }
        }

        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = String::deserialize(d)?;
                s.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}
pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    use crate::stage1::Stage1Engine;
    use crate::stage3::BetaMode;
    use crate::{Effort, SystemError};

    /// Every name reads back as its value, through `FromStr` and through serde, and an
    /// unknown name lists them all.
    fn round_trips<T>(values: &[T], names: &[&str], field: &str)
    where
        T: std::str::FromStr<Err = SystemError>
            + std::fmt::Display
            + serde::Serialize
            + serde::de::DeserializeOwned
            + PartialEq
            + std::fmt::Debug,
    {
        assert_eq!(values.len(), names.len());
        for (v, n) in values.iter().zip(names) {
            assert_eq!(v.to_string(), *n);
            assert_eq!(&n.parse::<T>().unwrap(), v);
            let json = serde_json::to_string(v).unwrap();
            assert_eq!(json, format!("\"{n}\""));
            assert_eq!(&serde_json::from_str::<T>(&json).unwrap(), v);
        }
        let e = "nope".parse::<T>().unwrap_err().to_string();
        assert!(
            e.contains(field) && names.iter().all(|n| e.contains(n)),
            "{e}"
        );
        assert!(serde_json::from_str::<T>("\"nope\"").is_err());
    }

    #[test]
    fn every_option_name_round_trips() {
        use Effort::*;
        round_trips(&[Fast, Default, Thorough], Effort::NAMES, "effort");
        round_trips(
            &[Stage1Engine::Socp, Stage1Engine::Sdr],
            Stage1Engine::NAMES,
            "stage1",
        );
        round_trips(
            &[BetaMode::Implicit, BetaMode::Fixed, BetaMode::Both],
            BetaMode::NAMES,
            "beta-mode",
        );
        assert_eq!(super::one_of(&["a", "b", "c"]), "a, b or c");
        assert_eq!(super::one_of(&["a", "b"]), "a or b");
    }
}
