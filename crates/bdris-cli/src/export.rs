//! Solution export for numpy (`.npz`) and MATLAB (`.mat`, level 5), written by hand: the
//! formats are small and fixed, and a zip or MAT library would be a dependency for ~200
//! lines. Layout (docs/model.md, "Interchange files"): complex as complex, matrices as
//! their rows (v is M × K, row m is v_m), vectors 1-D in numpy and columns in MATLAB.

use crate::error::CliError;
use bdris_channel::Instance;
use bdris_system::{C64, CMat, CVec, Design, Evaluation};
use std::path::Path;

/// One exported variable: a name, a shape (row-major order of `data`), real or complex.
pub struct Var {
    name: &'static str,
    shape: Vec<usize>,
    data: Data,
}

enum Data {
    Real(Vec<f64>),
    Complex(Vec<C64>),
}

fn mat(name: &'static str, m: &CMat) -> Var {
    let (r, c) = m.shape();
    Var {
        name,
        shape: vec![r, c],
        data: Data::Complex(
            (0..r)
                .flat_map(|i| (0..c).map(move |j| m[(i, j)]))
                .collect(),
        ),
    }
}

fn rows(name: &'static str, rows: &[CVec], width: usize) -> Var {
    Var {
        name,
        shape: vec![rows.len(), width],
        data: Data::Complex(rows.iter().flat_map(|v| v.iter().copied()).collect()),
    }
}

fn cvec(name: &'static str, v: &CVec) -> Var {
    Var {
        name,
        shape: vec![v.len()],
        data: Data::Complex(v.iter().copied().collect()),
    }
}

fn reals(name: &'static str, v: Vec<f64>) -> Var {
    Var {
        name,
        shape: vec![v.len()],
        data: Data::Real(v),
    }
}

fn scalar(name: &'static str, x: f64) -> Var {
    Var {
        name,
        shape: vec![],
        data: Data::Real(vec![x]),
    }
}

/// The variables of a solution file: the design, its rates, and the instance solved.
pub fn variables(inst: &Instance, d: &Design, ev: &Evaluation) -> Vec<Var> {
    let p = inst.params();
    vec![
        mat("theta", &d.theta),
        cvec("v0", &d.v0),
        rows("V", &d.v, inst.k()),
        reals("beta", d.beta.clone()),
        reals(
            "common_rates",
            ev.users.iter().map(|u| u.common_rate).collect(),
        ),
        reals("rates", ev.users.iter().map(|u| u.rate).collect()),
        scalar("sum_rate_bps_hz", ev.sum_rate_bps_hz),
        mat("G", inst.g()),
        rows("h_r", inst.h_r(), inst.l()),
        rows("f", inst.f(), inst.k()),
        scalar("p_max_w", p.p_max_w),
        scalar("noise_w", p.noise_w),
        scalar("noise_dec_w", p.noise_dec_w),
        scalar("r_min_bps_hz", p.r_min_bps_hz),
        scalar("bandwidth_hz", p.bandwidth_hz),
        scalar("csi_error_ratio", p.csi_error_ratio),
        scalar(
            "vector_error_model",
            f64::from(u8::from(p.error_model == bdris_channel::ErrorModel::Vector)),
        ),
        scalar("eh_threshold_w", p.eh.threshold_w),
    ]
}

/// The bytes of `vars` as the file `path` names by its extension: `.npz` or `.mat`.
pub fn encode(path: &Path, vars: &[Var]) -> Result<Vec<u8>, CliError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("npz") => Ok(npz(vars)),
        Some("mat") => Ok(mat5(vars)),
        _ => Err(CliError::usage(format!(
            "--export {}: the extension must be .npz (numpy) or .mat (MATLAB)",
            path.display()
        ))),
    }
}

/// A `.npy` file (format 1.0): magic, header dict padded to a multiple of 64, data in C
/// order, little endian.
pub fn npy(v: &Var) -> Vec<u8> {
    let descr = match v.data {
        Data::Real(_) => "<f8",
        Data::Complex(_) => "<c16",
    };
    let shape = match v.shape.len() {
        0 => "()".to_string(),
        1 => format!("({},)", v.shape[0]),
        _ => format!(
            "({})",
            v.shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // 10 bytes of magic, version and length, then the header ending in '\n'.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    match &v.data {
        Data::Real(x) => x
            .iter()
            .for_each(|f| out.extend_from_slice(&f.to_le_bytes())),
        Data::Complex(z) => z.iter().for_each(|c| {
            out.extend_from_slice(&c.re.to_le_bytes());
            out.extend_from_slice(&c.im.to_le_bytes());
        }),
    }
    out
}

/// CRC-32 (IEEE 802.3, the zip checksum).
pub fn crc32(data: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (i, t) in table.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    !data.iter().fold(!0u32, |c, &b| {
        table[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// An uncompressed zip of one `.npy` per variable (what `numpy.savez` writes).
fn npz(vars: &[Var]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for v in vars {
        let name = format!("{}.npy", v.name);
        let data = npy(v);
        let crc = crc32(&data);
        let offset = out.len() as u32;
        let size = data.len() as u32;
        // Local file header: version 2.0, no flags, stored, no time.
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        out.extend_from_slice(&20u16.to_le_bytes());
        out.extend_from_slice(&[0; 6]); // flags, method, time
        out.extend_from_slice(&0x0021u16.to_le_bytes()); // date 1980-01-01
        for x in [crc, size, size] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&(name.len() as u16).to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&data);
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // made by
        central.extend_from_slice(&20u16.to_le_bytes()); // needed
        central.extend_from_slice(&[0; 6]);
        central.extend_from_slice(&0x0021u16.to_le_bytes());
        for x in [crc, size, size] {
            central.extend_from_slice(&x.to_le_bytes());
        }
        central.extend_from_slice(&(name.len() as u16).to_le_bytes());
        central.extend_from_slice(&[0; 12]); // extra, comment, disk, attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let cd_offset = out.len() as u32;
    let cd_size = central.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0; 4]); // disk numbers
    let n = vars.len() as u16;
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MX_DOUBLE_CLASS: u32 = 6;
const COMPLEX_FLAG: u32 = 0x0800;

/// A data element: tag (type, byte count) and the bytes, padded to 8.
fn element(out: &mut Vec<u8>, ty: u32, bytes: &[u8]) {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(bytes);
    out.resize(out.len().next_multiple_of(8), 0);
}

/// A MATLAB level-5 MAT-file: a 128-byte header, then one double matrix per variable
/// (column-major; vectors as columns, scalars 1 × 1).
fn mat5(vars: &[Var]) -> Vec<u8> {
    let mut text = format!(
        "MATLAB 5.0 MAT-file, Platform: bdris {}, Created by: bdris solve --export",
        env!("CARGO_PKG_VERSION")
    )
    .into_bytes();
    text.resize(116, b' ');
    let mut out = text;
    out.extend_from_slice(&[0; 8]); // no subsystem data
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM"); // little endian
    for v in vars {
        let (r, c) = match v.shape.len() {
            0 => (1, 1),
            1 => (v.shape[0], 1),
            _ => (v.shape[0], v.shape[1]),
        };
        // Row-major data → column-major.
        let at = |i: usize, j: usize| i * c + j;
        let mut body = Vec::new();
        let complex = matches!(v.data, Data::Complex(_));
        let flags = MX_DOUBLE_CLASS | if complex { COMPLEX_FLAG } else { 0 };
        element(
            &mut body,
            MI_UINT32,
            &[flags.to_le_bytes(), 0u32.to_le_bytes()].concat(),
        );
        element(
            &mut body,
            MI_INT32,
            &[(r as i32).to_le_bytes(), (c as i32).to_le_bytes()].concat(),
        );
        element(&mut body, MI_INT8, v.name.as_bytes());
        let column_major = |f: &dyn Fn(usize) -> f64| -> Vec<u8> {
            (0..c)
                .flat_map(|j| (0..r).map(move |i| (i, j)))
                .flat_map(|(i, j)| f(at(i, j)).to_le_bytes())
                .collect()
        };
        match &v.data {
            Data::Real(x) => element(&mut body, MI_DOUBLE, &column_major(&|k| x[k])),
            Data::Complex(z) => {
                element(&mut body, MI_DOUBLE, &column_major(&|k| z[k].re));
                element(&mut body, MI_DOUBLE, &column_major(&|k| z[k].im));
            }
        }
        element(&mut out, MI_MATRIX, &body);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_known_answer() {
        // The check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn npy_header_is_aligned_and_data_follows() {
        let v = Var {
            name: "x",
            shape: vec![2, 3],
            data: Data::Complex((0..6).map(|k| C64::new(k as f64, -(k as f64))).collect()),
        };
        let b = npy(&v);
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
        assert!(header.contains("'descr': '<c16'") && header.contains("'shape': (2, 3)"));
        assert!(header.ends_with('\n'));
        assert_eq!(b.len(), 10 + hlen + 6 * 16);
        // Element (1, 2) = 5 − 5i in C order: index 5.
        let at = 10 + hlen + 5 * 16;
        assert_eq!(f64::from_le_bytes(b[at..at + 8].try_into().unwrap()), 5.0);
        assert_eq!(
            f64::from_le_bytes(b[at + 8..at + 16].try_into().unwrap()),
            -5.0
        );
    }

    #[test]
    fn mat5_elements_are_8_byte_aligned_and_column_major() {
        let v = Var {
            name: "ab",
            shape: vec![2, 3],
            data: Data::Real(vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]),
        };
        let b = mat5(std::slice::from_ref(&v));
        assert_eq!(&b[126..128], b"IM");
        assert_eq!(b.len() % 8, 0);
        let size = u32::from_le_bytes(b[132..136].try_into().unwrap()) as usize;
        assert_eq!(128 + 8 + size, b.len());
        // Flags (16) + dims (16) + name (16) + the real part's tag (8): then data in
        // column order 0, 3, 1, 4, 2, 5.
        let data = 136 + 16 + 16 + 16 + 8;
        let got: Vec<f64> = (0..6)
            .map(|k| f64::from_le_bytes(b[data + 8 * k..data + 8 * k + 8].try_into().unwrap()))
            .collect();
        assert_eq!(got, vec![0.0, 3.0, 1.0, 4.0, 2.0, 5.0]);
    }
}
