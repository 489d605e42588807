//! NPY and NPZ writers for arrays that numpy loads with `allow_pickle=False`,
//! and a reader of the `float64` members of NPZ archives.
//!
//! NPY format version 1.0: the magic string `\x93NUMPY`, version bytes, a
//! little-endian `u16` header length, and a Python-literal header dictionary padded
//! with spaces so that the data start on a 64-byte boundary; then the raw
//! little-endian data in C order. NPZ is a ZIP archive of `.npy` members; the
//! container is written and read by the `zip` crate, with deflated members as
//! `numpy.savez_compressed` writes them. `tests/numpy_reads.rs` loads every kind of
//! array file the models write with numpy itself.

use super::write_atomic;
use std::io;
use std::path::Path;

/// The element data of one array.
#[derive(Debug, Clone, Copy)]
pub enum NpyData<'a> {
    /// `float64`
    F64(&'a [f64]),
    /// `float32`
    F32(&'a [f32]),
    /// `int64`
    I64(&'a [i64]),
    /// `uint64`
    U64(&'a [u64]),
}

impl NpyData<'_> {
    fn len(&self) -> usize {
        match self {
            NpyData::F64(d) => d.len(),
            NpyData::F32(d) => d.len(),
            NpyData::I64(d) => d.len(),
            NpyData::U64(d) => d.len(),
        }
    }

    fn descr(&self) -> &'static str {
        match self {
            NpyData::F64(_) => "<f8",
            NpyData::F32(_) => "<f4",
            NpyData::I64(_) => "<i8",
            NpyData::U64(_) => "<u8",
        }
    }

    fn extend_le(&self, out: &mut Vec<u8>) {
        match self {
            NpyData::F64(d) => d
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes())),
            NpyData::F32(d) => d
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

/// The bytes of an NPZ archive of `arrays`: a ZIP archive (written by the `zip`
/// crate) of deflated `.npy` members, as `numpy.savez_compressed` makes them.
pub fn npz_bytes(arrays: &[NpyArray<'_>]) -> io::Result<Vec<u8>> {
    use zip::write::SimpleFileOptions;
    let mut zip = zip::ZipWriter::new(io::Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(false);
    for array in arrays {
        let body = npy_bytes(array.shape, array.data)?;
        let options = options.large_file(body.len() >= u32::MAX as usize);
        zip.start_file(format!("{}.npy", array.name), options)
            .map_err(io::Error::other)?;
        io::Write::write_all(&mut zip, &body)?;
    }
    Ok(zip.finish().map_err(io::Error::other)?.into_inner())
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

/// Reads the `float64` members of an NPZ archive (stored or deflated), in the
/// order they stand in the archive. The ZIP reader checks each member's CRC-32;
/// errors name the file and say what is wrong (truncated, damaged, another dtype).
pub fn read_npz_f64(path: &Path) -> io::Result<Vec<F64Array>> {
    let bad = |m: String| invalid(format!("{}: {m}", path.display()));
    let file = std::fs::File::open(path)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))
        .map_err(|e| bad(format!("not a complete NPZ archive (truncated file?): {e}")))?;
    if zip.is_empty() {
        return Err(bad("the archive holds no arrays".into()));
    }
    let mut out = Vec::with_capacity(zip.len());
    for k in 0..zip.len() {
        let mut member = zip
            .by_index(k)
            .map_err(|e| bad(format!("member {k} cannot be read: {e}")))?;
        let name = member.name().trim_end_matches(".npy").to_string();
        let mut body = Vec::with_capacity(member.size() as usize);
        io::Read::read_to_end(&mut member, &mut body)
            .map_err(|e| bad(format!("member `{name}` is damaged or truncated: {e}")))?;
        let (shape, data) = parse_npy_f64(&name, &body).map_err(bad)?;
        out.push(F64Array { name, shape, data });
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
        assert!(e.contains("damaged"), "{e}");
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
    fn npz_members_are_listed_in_the_central_directory() {
        let bytes = npz_bytes(&[
            NpyArray {
                name: "x",
                shape: &[2],
                data: NpyData::F64(&[1.0, 2.0]),
            },
            NpyArray {
                name: "t",
                shape: &[],
                data: NpyData::F32(&[0.5]),
            },
        ])
        .unwrap();
        let n = bytes.len();
        // End of central directory: signature, then two entries on this disk.
        assert_eq!(&bytes[n - 22..n - 18], &0x0605_4b50u32.to_le_bytes());
        assert_eq!(u16::from_le_bytes([bytes[n - 12], bytes[n - 11]]), 2);
        let zip = zip::ZipArchive::new(io::Cursor::new(bytes)).unwrap();
        let names: Vec<&str> = zip.file_names().collect();
        assert_eq!(names, ["x.npy", "t.npy"]);
    }
}
