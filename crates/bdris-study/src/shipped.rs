//! The paper's figures (Figs. 3–11) and ours (12–19) as the sweep files shipped in
//! `sweeps/` (embedded; ranges from docs/model.md).

use crate::error::StudyError;
use crate::sweep::{Sweep, quick};

/// The shipped sweep files, by stem.
const SHIPPED: [(&str, &str); 17] = [
    ("fig3", include_str!("../../../sweeps/fig3.toml")),
    ("fig4", include_str!("../../../sweeps/fig4.toml")),
    ("fig5", include_str!("../../../sweeps/fig5.toml")),
    ("fig6", include_str!("../../../sweeps/fig6.toml")),
    ("fig7", include_str!("../../../sweeps/fig7.toml")),
    ("fig8", include_str!("../../../sweeps/fig8.toml")),
    ("fig9", include_str!("../../../sweeps/fig9.toml")),
    ("fig10", include_str!("../../../sweeps/fig10.toml")),
    ("fig11", include_str!("../../../sweeps/fig11.toml")),
    ("fig12", include_str!("../../../sweeps/fig12.toml")),
    ("fig13", include_str!("../../../sweeps/fig13.toml")),
    ("fig14", include_str!("../../../sweeps/fig14.toml")),
    ("fig15", include_str!("../../../sweeps/fig15.toml")),
    ("fig16", include_str!("../../../sweeps/fig16.toml")),
    ("fig17", include_str!("../../../sweeps/fig17.toml")),
    ("fig18", include_str!("../../../sweeps/fig18.toml")),
    ("fig19", include_str!("../../../sweeps/fig19.toml")),
];

/// Every figure's sweep, from the shipped files `sweeps/figN.toml`.
pub fn all() -> Vec<Sweep> {
    SHIPPED
        .iter()
        .map(|(stem, text)| {
            crate::sweep_file::parse(text, &format!("sweeps/{stem}.toml"), stem)
                .expect("the shipped sweep files are valid (a unit test parses each)")
        })
        .collect()
}

/// The sweep of figure `fig`, its quick variant if `quick` ([`quick`]).
///
/// ```
/// let s = bdris_study::shipped::figure(6, false)?;
/// assert_eq!(s.x_key.as_deref(), Some("p_max_dbm"));
/// assert!(bdris_study::shipped::figure(2, false).is_err());
/// # Ok::<(), bdris_study::StudyError>(())
/// ```
pub fn figure(fig: u32, quick_variant: bool) -> Result<Sweep, StudyError> {
    let s = all().into_iter().find(|s| s.fig == fig).ok_or_else(|| {
        StudyError::invalid(format!(
            "no figure {fig} (the paper's figures are 3–11; 12 is the group-size sweep, 13 and 14 outage vs ϱ, 15 the price of robustness, 16 reciprocal vs non-reciprocal groups, 17 every architecture, 18 and 19 sum-rate against tunable impedances at L = 32 and 64)"
        ))
    })?;
    Ok(if quick_variant { quick(s) } else { s })
}
