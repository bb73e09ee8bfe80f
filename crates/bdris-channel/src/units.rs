//! Unit conversions. Inside bdris powers are in watts and rates in bit/s/Hz; these are
//! the only places where dBm and Mbit/s are converted.

/// dBm → watts.
pub fn dbm_to_w(dbm: f64) -> f64 {
    10f64.powf((dbm - 30.0) / 10.0)
}

/// watts → dBm (−∞ for 0 W).
pub fn w_to_dbm(w: f64) -> f64 {
    10.0 * w.log10() + 30.0
}

/// Mbit/s at a bandwidth in Hz → bit/s/Hz.
pub fn mbps_to_bps_hz(mbps: f64, bandwidth_hz: f64) -> f64 {
    mbps * 1e6 / bandwidth_hz
}

/// bit/s/Hz at a bandwidth in Hz → Mbit/s.
pub fn bps_hz_to_mbps(rate: f64, bandwidth_hz: f64) -> f64 {
    rate * bandwidth_hz / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((dbm_to_w(30.0) - 1.0).abs() < 1e-15);
        assert!((dbm_to_w(-80.0) - 1e-11).abs() < 1e-25);
        assert!((w_to_dbm(1e-3)).abs() < 1e-12);
        assert!((mbps_to_bps_hz(0.1, 1e6) - 0.1).abs() < 1e-15);
        assert!((bps_hz_to_mbps(2.0, 2e6) - 4.0).abs() < 1e-15);
    }
}
