//! NPY and NPZ writers for arrays that numpy loads with `allow_pickle=False`,
//! and a reader of the `float64` members of the archives written here.
//!
//! NPY format version 1.0: the magic string `\x93NUMPY`, version bytes, a
//! little-endian `u16` header length, and a Python-literal header dictionary padded
//! with spaces so that the data start on a 64-byte boundary; then the raw
//! little-endian data in C order. NPZ is a ZIP archive of `.npy` members; members
//! are stored uncompressed, which every ZIP reader accepts.

use super::write_atomic;
use std::io;
use std::path::Path;

/// The element data of one array.
#[derive(Debug, Clone, Copy)]
pub enum NpyData<'a> {
    /// `float64`
    F64(&'a [f64]),
    /// `int64`
    I64(&'a [i64]),
    /// `uint64`
    U64(&'a [u64]),
}

impl NpyData<'_> {
    fn len(&self) -> usize {
        match self {
            NpyData::F64(d) => d.len(),
            NpyData::I64(d) => d.len(),
            NpyData::U64(d) => d.len(),
        }
    }

    fn descr(&self) -> &'static str {
        match self {
            NpyData::F64(_) => "<f8",
            NpyData::I64(_) => "<i8",
            NpyData::U64(_) => "<u8",
        }
    }

    fn extend_le(&self, out: &mut Vec<u8>) {
        match self {
            NpyData::F64(d) => d
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes())),
            NpyData::I64(d) => d
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes())),
            NpyData::U64(d) => d
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes())),
        }
    }
}

/// One named array of an NPZ archive.
#[derive(Debug, Clone, Copy)]
pub struct NpyArray<'a> {
    /// Member name without the `.npy` suffix.
    pub name: &'a str,
    /// Shape in C order; `&[]` for a scalar.
    pub shape: &'a [usize],
    /// The elements, `shape.iter().product()` of them.
    pub data: NpyData<'a>,
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// The bytes of an NPY file holding `data` with `shape`.
pub fn npy_bytes(shape: &[usize], data: NpyData<'_>) -> io::Result<Vec<u8>> {
    let count: usize = shape.iter().product();
    if count != data.len() {
        return Err(invalid(format!(
            "array of shape {shape:?} needs {count} elements, got {}",
            data.len()
        )));
    }
    let dims = match shape {
        [] => "()".to_string(),
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {dims}, }}",
        data.descr()
    );
    // Pad so that magic (6) + version (2) + length (2) + header ends on 64 bytes.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let header_len =
        u16::try_from(header.len()).map_err(|_| invalid("NPY header too long".into()))?;
    let mut out = Vec::with_capacity(10 + header.len() + 8 * count);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&header_len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    data.extend_le(&mut out);
    Ok(out)
}

/// Writes one array as an NPY file, atomically.
pub fn write_npy(path: &Path, shape: &[usize], data: NpyData<'_>) -> io::Result<()> {
    write_atomic(path, &npy_bytes(shape, data)?)
}

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) as ZIP requires.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// The bytes of an NPZ archive of `arrays` (stored, not deflated).
pub fn npz_bytes(arrays: &[NpyArray<'_>]) -> io::Result<Vec<u8>> {
    const DOS_DATE_1980_01_01: u16 = 0x21;
    let mut out = Vec::new();
    let mut central = Vec::new();
    for array in arrays {
        let body = npy_bytes(array.shape, array.data)?;
        let name = format!("{}.npy", array.name);
        let size =
            u32::try_from(body.len()).map_err(|_| invalid("NPZ member over 4 GiB".into()))?;
        let offset = u32::try_from(out.len()).map_err(|_| invalid("NPZ over 4 GiB".into()))?;
        let crc = crc32(&body);
        let name_len =
            u16::try_from(name.len()).map_err(|_| invalid("member name too long".into()))?;
        let common = |v: &mut Vec<u8>| {
            v.extend_from_slice(&20u16.to_le_bytes()); // version needed: 2.0
            v.extend_from_slice(&0u16.to_le_bytes()); // flags
            v.extend_from_slice(&0u16.to_le_bytes()); // method: stored
            v.extend_from_slice(&0u16.to_le_bytes()); // time
            v.extend_from_slice(&DOS_DATE_1980_01_01.to_le_bytes());
            v.extend_from_slice(&crc.to_le_bytes());
            v.extend_from_slice(&size.to_le_bytes());
            v.extend_from_slice(&size.to_le_bytes());
            v.extend_from_slice(&name_len.to_le_bytes());
            v.extend_from_slice(&0u16.to_le_bytes()); // extra field length
        };
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        common(&mut out);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&body);

        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // made by
        common(&mut central);
        central.extend_from_slice(&[0u8; 8]); // comment len, disk, internal attrs
        central.extend_from_slice(&0u32.to_le_bytes()); // external attrs
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let entries =
        u16::try_from(arrays.len()).map_err(|_| invalid("too many NPZ members".into()))?;
    let cd_offset = u32::try_from(out.len()).map_err(|_| invalid("NPZ over 4 GiB".into()))?;
    let cd_size = u32::try_from(central.len()).map_err(|_| invalid("NPZ over 4 GiB".into()))?;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0u8; 4]); // disk numbers
    out.extend_from_slice(&entries.to_le_bytes());
    out.extend_from_slice(&entries.to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    Ok(out)
}

/// Writes an NPZ archive atomically.
pub fn write_npz(path: &Path, arrays: &[NpyArray<'_>]) -> io::Result<()> {
    write_atomic(path, &npz_bytes(arrays)?)
}

/// One `float64` array read back from an NPZ archive.
#[derive(Debug, Clone, PartialEq)]
pub struct F64Array {
    /// Member name without the `.npy` suffix.
    pub name: String,
    /// Shape in C order.
    pub shape: Vec<usize>,
    /// Elements in C order.
    pub data: Vec<f64>,
}

fn le_u16(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

/// Parses one NPY member holding little-endian `float64` in C order.
fn parse_npy_f64(name: &str, b: &[u8]) -> Result<(Vec<usize>, Vec<f64>), String> {
    if b.get(..6) != Some(b"\x93NUMPY".as_slice()) {
        return Err(format!("member `{name}` is not an NPY array"));
    }
    let (major, header_at) = (b.get(6).copied(), 10);
    let header_len = match major {
        Some(1) => le_u16(b, 8).map(usize::from),
        _ => None,
    }
    .ok_or_else(|| format!("member `{name}`: only NPY version 1.0 is read"))?;
    let header = b
        .get(header_at..header_at + header_len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| format!("member `{name}`: truncated NPY header"))?;
    if !header.contains("'descr': '<f8'") || !header.contains("'fortran_order': False") {
        return Err(format!(
            "member `{name}`: only little-endian float64 in C order is read (header {})",
            header.trim()
        ));
    }
    let dims = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| format!("member `{name}`: no shape in the NPY header"))?;
    let shape = dims
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| format!("member `{name}`: bad shape ({dims})"))?;
    let count: usize = shape.iter().product();
    let body = &b[header_at + header_len..];
    if body.len() != 8 * count {
        return Err(format!(
            "member `{name}`: shape {shape:?} needs {} data bytes, found {} (truncated file?)",
            8 * count,
            body.len()
        ));
    }
    let data = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("chunks of 8")))
        .collect();
    Ok((shape, data))
}

/// Reads the `float64` members of an NPZ archive with stored (not deflated)
/// members, as [`write_npz`] writes them; each member's CRC-32 is checked.
/// Errors say what is wrong (truncated, compressed, another dtype).
pub fn read_npz_f64(path: &Path) -> io::Result<Vec<F64Array>> {
    let bytes = std::fs::read(path)?;
    let bad = |m: String| invalid(format!("{}: {m}", path.display()));
    let mut out = Vec::new();
    let mut at = 0;
    while le_u32(&bytes, at) == Some(0x0403_4b50) {
        let field = |off: usize| le_u16(&bytes, at + off);
        let (Some(method), Some(name_len), Some(extra_len)) = (field(8), field(26), field(28))
        else {
            return Err(bad("truncated ZIP header".into()));
        };
        let (Some(crc), Some(size)) = (le_u32(&bytes, at + 14), le_u32(&bytes, at + 18)) else {
            return Err(bad("truncated ZIP header".into()));
        };
        if method != 0 {
            return Err(bad(format!(
                "member {} is compressed (method {method}); only stored members are read",
                out.len()
            )));
        }
        let name_at = at + 30;
        let data_at = name_at + usize::from(name_len) + usize::from(extra_len);
        let name = bytes
            .get(name_at..name_at + usize::from(name_len))
            .map(|n| {
                String::from_utf8_lossy(n)
                    .trim_end_matches(".npy")
                    .to_string()
            })
            .ok_or_else(|| bad("truncated member name".into()))?;
        let body = bytes
            .get(data_at..data_at + size as usize)
            .ok_or_else(|| bad(format!("member `{name}` is truncated")))?;
        if crc32(body) != crc {
            return Err(bad(format!("member `{name}` fails its CRC-32 check")));
        }
        let (shape, data) = parse_npy_f64(&name, body).map_err(bad)?;
        out.push(F64Array { name, shape, data });
        at = data_at + size as usize;
    }
    // The end record closes the archive and counts its members.
    let end = bytes.len().saturating_sub(22);
    let complete = le_u32(&bytes, at) == Some(0x0201_4b50)
        && le_u32(&bytes, end) == Some(0x0605_4b50)
        && le_u16(&bytes, end + 10).map(usize::from) == Some(out.len());
    if !complete || out.is_empty() {
        return Err(bad("not a complete NPZ archive (truncated file?)".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npz_reads_back_and_rejects_damage() {
        let dir = std::env::temp_dir().join(format!("shaken-npz-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.npz");
        let field = [1.5, -2.0, 3.25, f64::NAN, 0.0, 7.0];
        write_npz(
            &path,
            &[
                NpyArray {
                    name: "field",
                    shape: &[2, 3],
                    data: NpyData::F64(&field),
                },
                NpyArray {
                    name: "t",
                    shape: &[],
                    data: NpyData::F64(&[4.0]),
                },
            ],
        )
        .unwrap();
        let back = read_npz_f64(&path).unwrap();
        assert_eq!(back[0].name, "field");
        assert_eq!(back[0].shape, vec![2, 3]);
        assert_eq!(back[0].data[2], 3.25);
        assert!(back[0].data[3].is_nan());
        assert_eq!((back[1].shape.len(), back[1].data[0]), (0, 4.0));
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 40]).unwrap();
        let e = read_npz_f64(&path).unwrap_err().to_string();
        assert!(e.contains("truncated"), "{e}");
        let mut flipped = bytes.clone();
        flipped[200] ^= 1;
        std::fs::write(&path, &flipped).unwrap();
        let e = read_npz_f64(&path).unwrap_err().to_string();
        assert!(e.contains("CRC"), "{e}");
        write_npz(
            &path,
            &[NpyArray {
                name: "n",
                shape: &[1],
                data: NpyData::I64(&[3]),
            }],
        )
        .unwrap();
        let e = read_npz_f64(&path).unwrap_err().to_string();
        assert!(e.contains("float64"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn crc32_check_value() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn npy_layout() {
        let bytes = npy_bytes(&[2, 3], NpyData::F64(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0])).unwrap();
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        assert_eq!(bytes.len(), 10 + header_len + 48);
        assert_eq!(
            &bytes[10 + header_len + 8..10 + header_len + 16],
            &1.0f64.to_le_bytes()
        );
        assert!(npy_bytes(&[4], NpyData::I64(&[1, 2])).is_err());
        let one = npy_bytes(&[3], NpyData::U64(&[1, 2, 3])).unwrap();
        assert!(
            std::str::from_utf8(&one[10..70])
                .unwrap()
                .contains("'shape': (3,)")
        );
    }

    #[test]
    fn npz_directory_points_at_members() {
        let a = NpyArray {
            name: "x",
            shape: &[2],
            data: NpyData::F64(&[1.0, 2.0]),
        };
        let b = NpyArray {
            name: "t",
            shape: &[],
            data: NpyData::F64(&[0.5]),
        };
        let bytes = npz_bytes(&[a, b]).unwrap();
        let n = bytes.len();
        assert_eq!(&bytes[n - 22..n - 18], &0x0605_4b50u32.to_le_bytes());
        let entries = u16::from_le_bytes([bytes[n - 12], bytes[n - 11]]);
        assert_eq!(entries, 2);
        let cd = u32::from_le_bytes(bytes[n - 6..n - 2].try_into().unwrap()) as usize;
        assert_eq!(&bytes[cd..cd + 4], &0x0201_4b50u32.to_le_bytes());
        // The first member's stored CRC matches its data.
        let size = u32::from_le_bytes(bytes[18..22].try_into().unwrap()) as usize;
        let crc = u32::from_le_bytes(bytes[14..18].try_into().unwrap());
        let name_len = u16::from_le_bytes([bytes[26], bytes[27]]) as usize;
        let start = 30 + name_len;
        assert_eq!(&bytes[30..start], b"x.npy");
        assert_eq!(crc32(&bytes[start..start + size]), crc);
    }
}
