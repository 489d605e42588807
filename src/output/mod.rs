//! Writing results: atomic files, CSV with a provenance header, NPY/NPZ arrays,
//! figures and progress bars.
//!
//! Every file is written to a temporary name beside its destination and renamed
//! into place, so a failed or interrupted run never leaves a partial file and
//! never clobbers an earlier result with half of a new one.

pub mod interrupt;
pub mod npy;
pub mod plot;
mod progress;

pub use progress::Progress;

use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary sibling file is written,
/// flushed and renamed over `path`. Missing parent directories are created. The
/// error names `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_unnamed(path, bytes)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display())))
}

fn write_atomic_unnamed(path: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::io::Write as _;
    let tmp = temporary_sibling(path)?;
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The temporary file beside `path` that is renamed onto it; its directory
/// is created.
fn temporary_sibling(path: &Path) -> io::Result<std::path::PathBuf> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// Checks, before any work is done, that a file can be written at `path`: it is
/// not a directory, and its directory exists and takes new files or can be
/// created (see [`check_output_dir`]). The error names `path`.
pub fn check_output_file(path: &Path) -> io::Result<()> {
    let named =
        |e: io::Error| io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display()));
    if path.is_dir() {
        return Err(named(io::Error::new(
            io::ErrorKind::IsADirectory,
            "it is a directory; give a file name",
        )));
    }
    if path.file_name().is_none() {
        return Err(named(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path has no file name",
        )));
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => check_output_dir(dir).map_err(named),
        None => check_output_dir(Path::new(".")).map_err(named),
    }
}

/// Checks, before any work is done, that files can be written in `dir`: it is a
/// directory that takes new files, or it is missing and its nearest existing
/// ancestor is a directory that does (so it can be created). The test creates
/// and removes an empty file, which also catches read-only mounts and the
/// pseudo-filesystems (`/proc`) where permission bits say nothing. The error
/// names `dir` and, when it is missing, the ancestor that refused.
pub fn check_output_dir(dir: &Path) -> io::Result<()> {
    let mut existing = dir;
    while !existing.exists() {
        match existing.parent() {
            Some(p) if !p.as_os_str().is_empty() => existing = p,
            _ => {
                existing = Path::new(".");
                break;
            }
        }
    }
    let context = |e: io::Error| {
        let what = if existing == dir {
            format!("cannot write in {}", dir.display())
        } else {
            format!(
                "{} does not exist and cannot be created in {}",
                dir.display(),
                existing.display()
            )
        };
        io::Error::new(e.kind(), format!("{what}: {e}"))
    };
    if !existing.is_dir() {
        let file = format!("{} is a file, not a directory", existing.display());
        let message = if existing == dir {
            file
        } else {
            format!("cannot create {}: {file}", dir.display())
        };
        return Err(io::Error::new(io::ErrorKind::NotADirectory, message));
    }
    let probe = existing.join(format!(".shaken-write-test-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => std::fs::remove_file(&probe).map_err(context),
        // Left by an earlier run of this process id: the directory took it.
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(context(e)),
    }
}

/// [`check_output_file`] for each path given; `None`s are skipped.
pub fn check_output_files<'a>(paths: impl IntoIterator<Item = Option<&'a Path>>) -> io::Result<()> {
    paths.into_iter().flatten().try_for_each(check_output_file)
}

/// Where a result came from: recorded at the top of every CSV file.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    /// What the file holds, in a few words.
    pub what: String,
    /// The scene file or command line that produced it.
    pub source: String,
    /// The random seed, for stochastic runs.
    pub seed: Option<u64>,
    /// Further `key: value` lines (parameters, tolerances, wall time).
    pub extra: Vec<(String, String)>,
}

impl Provenance {
    /// A provenance record for `what`, produced by `source`.
    pub fn new(what: impl Into<String>, source: impl Into<String>) -> Self {
        Self {
            what: what.into(),
            source: source.into(),
            ..Self::default()
        }
    }

    /// Adds the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    /// Adds a `key: value` line.
    pub fn with(mut self, key: impl Into<String>, value: impl ToString) -> Self {
        self.extra.push((key.into(), value.to_string()));
        self
    }

    /// The header as `# key: value` lines.
    pub fn header(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# {}", self.what);
        let _ = writeln!(s, "# shaken {}", env!("CARGO_PKG_VERSION"));
        if !self.source.is_empty() {
            let _ = writeln!(s, "# source: {}", self.source);
        }
        if let Some(seed) = self.seed {
            let _ = writeln!(s, "# seed: {seed}");
        }
        for (k, v) in &self.extra {
            let _ = writeln!(s, "# {k}: {v}");
        }
        s
    }
}

/// A CSV table built in memory and written atomically. Numbers are written with
/// Rust's shortest round-trip formatting, so reading them back is exact. Fields
/// go through the `csv` crate: one holding a comma, a quote, a line break or the
/// comment character `#` is quoted (as RFC 4180 has it), so a reader that skips
/// `#` comment lines, such as `pandas.read_csv(path, comment='#')`, sees every
/// row as wide as the header.
#[derive(Debug, Clone)]
pub struct Csv {
    columns: Vec<String>,
    body: Vec<u8>,
    rows: usize,
}

/// Appends one record to `out`, quoting the fields that need it.
fn write_record<I, S>(out: &mut Vec<u8>, fields: I)
where
    I: IntoIterator<Item = S>,
    S: AsRef<[u8]>,
{
    let mut w = csv::WriterBuilder::new()
        .comment(Some(b'#'))
        .buffer_capacity(256)
        .from_writer(out);
    // Writing into a `Vec` cannot fail.
    let _ = w.write_record(fields);
    let _ = w.flush();
}

impl Csv {
    /// An empty table with the given column names.
    pub fn new<S: AsRef<str>>(columns: &[S]) -> Self {
        Self {
            columns: columns.iter().map(|c| c.as_ref().to_string()).collect(),
            body: Vec::new(),
            rows: 0,
        }
    }

    /// Appends a row of numbers. Panics if the width is wrong (a programming error).
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.columns.len(), "CSV row width");
        Self::format_row(&mut self.body, row);
        self.rows += 1;
    }

    /// Appends a row of already formatted fields (quoted where they need it).
    pub fn push_fields<S: AsRef<str>>(&mut self, row: &[S]) {
        assert_eq!(row.len(), self.columns.len(), "CSV row width");
        write_record(&mut self.body, row.iter().map(|f| f.as_ref().as_bytes()));
        self.rows += 1;
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// True when the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The whole file: provenance comment lines, the column row, the data.
    pub fn render(&self, provenance: &Provenance) -> String {
        let mut bytes = provenance.header().into_bytes();
        write_record(&mut bytes, &self.columns);
        bytes.extend_from_slice(&self.body);
        // Every piece is UTF-8: the header and fields are `str`, and the writer
        // adds only ASCII quotes, commas and line ends.
        String::from_utf8_lossy(&bytes).into_owned()
    }

    /// Writes the table atomically to `path`.
    pub fn write(&self, path: &Path, provenance: &Provenance) -> io::Result<()> {
        write_atomic(path, self.render(provenance).as_bytes())
    }

    /// Appends the CSV text of a row of numbers to `out`, exactly as
    /// [`Csv::push`] renders it: for rows formatted in parallel and written by
    /// a [`CsvFile`].
    /// A number never needs quoting, so the row is written directly.
    pub fn format_row(out: &mut Vec<u8>, row: &[f64]) {
        RowFormatter::default().push(out, row);
    }
}

/// Formats rows as [`Csv::format_row`] does, keeping the text of the first
/// field while it repeats from row to row (a sweep's parameter column, the
/// same over all the rows of one parameter value).
#[derive(Default)]
pub struct RowFormatter {
    buf: ryu::Buffer,
    first: Option<(u64, Vec<u8>)>,
}

impl RowFormatter {
    /// Appends the CSV text of `row` to `out`.
    pub fn push(&mut self, out: &mut Vec<u8>, row: &[f64]) {
        let Some((&x, rest)) = row.split_first() else {
            out.push(b'\n');
            return;
        };
        match &self.first {
            Some((bits, text)) if *bits == x.to_bits() => out.extend_from_slice(text),
            _ => {
                let mut text = Vec::new();
                push_number(&mut text, &mut self.buf, x);
                out.extend_from_slice(&text);
                self.first = Some((x.to_bits(), text));
            }
        }
        for &x in rest {
            out.push(b',');
            push_number(out, &mut self.buf, x);
        }
        out.push(b'\n');
    }
}

/// True if the shortest digits of `x` cannot be a tie between two candidates
/// of the same length, the one case where `ryu` (ties to even) and `Display`
/// (ties away from zero) write different digits. A tie needs `x` to be exactly
/// the midpoint of two decimals of at most 17 digits, so its exact decimal
/// expansion has at most 18 significant digits. With `x = m 2^k`, `m` odd,
/// that expansion is the integer itself for `k ≥ 0` (ties need `|x| ≥ 2^53`,
/// where the last digits round away) and has exactly `−k` decimals for `k < 0`,
/// hence at least `−k + ⌊log10 |x|⌋ + 1` significant digits.
fn no_tie(x: f64) -> bool {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, k) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    if m == 0 {
        return true;
    }
    let shift = m.trailing_zeros();
    let (m, k) = (m >> shift, k + i64::from(shift));
    // ⌊log2 |x|⌋, and ⌊⌊log2 |x|⌋ log10 2⌋ ≤ ⌊log10 |x|⌋; requiring 19 digits
    // without the `+ 1` leaves a digit to spare.
    let log2 = i64::from(63 - m.leading_zeros()) + k;
    if k >= 0 {
        return log2 < 53;
    }
    let log10 = (log2 as f64 * std::f64::consts::LOG10_2).floor() as i64;
    -k + log10 >= 19
}

/// Appends `x` as `f64`'s `Display` writes it — the shortest digits that read
/// back exactly, in positional notation (`0.0000001`, `2`, `-0`, `1e300` in
/// full). The digits come from `ryu`, several times faster, except where the
/// two could break a tie differently ([`no_tie`]).
fn push_number(out: &mut Vec<u8>, buf: &mut ryu::Buffer, x: f64) {
    use std::io::Write as _;
    // Writing into a `Vec` cannot fail.
    if !x.is_finite() || !no_tie(x) {
        let _ = write!(out, "{x}");
        return;
    }
    // A whole number below 2^53 (a count, an index) is its integer's digits;
    // `-0` keeps its sign through the general path.
    if x.fract() == 0.0 && x.abs() < 9_007_199_254_740_992.0 && (x != 0.0 || x.is_sign_positive()) {
        let _ = write!(out, "{}", x as i64);
        return;
    }
    // `ryu` writes `d.ddd` or `0.000ddd` (as `Display` does, but for the `.0`
    // of a whole number), or `d.ddde±k`.
    let text = buf.format_finite(x).as_bytes();
    let Some(at) = text.iter().position(|&b| b == b'e') else {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    };
    // Gather the digits and the place of the decimal point.
    let (mantissa, exponent) = (&text[..at], parse_exponent(&text[at + 1..]));
    let (negative, mantissa) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    let mut digits = [0u8; 32];
    let mut n = 0;
    let mut point = None;
    for &b in mantissa {
        if b == b'.' {
            point = Some(n);
        } else if n < digits.len() {
            digits[n] = b;
            n += 1;
        }
    }
    // The value is 0.d1 d2 … dn × 10^place.
    let mut place = point.unwrap_or(n) as i32 + exponent;
    let lead = digits[..n].iter().take_while(|&&d| d == b'0').count();
    let trail = digits[lead..n]
        .iter()
        .rev()
        .take_while(|&&d| d == b'0')
        .count();
    let digits = &digits[lead..n - trail];
    place -= lead as i32;
    if negative {
        out.push(b'-');
    }
    if digits.is_empty() {
        out.push(b'0');
    } else if place <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-place) as usize));
        out.extend_from_slice(digits);
    } else if (place as usize) < digits.len() {
        let (whole, frac) = digits.split_at(place as usize);
        out.extend_from_slice(whole);
        out.push(b'.');
        out.extend_from_slice(frac);
    } else {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', place as usize - digits.len()));
    }
}

/// The exponent after `e` in `ryu`'s output (`-7`, `16`).
fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &d| 10 * acc + i32::from(d - b'0'))
}

/// A CSV file written as its rows come, for tables too large to hold: the
/// same text as [`Csv::write`], written to a temporary sibling that
/// [`CsvFile::finish`] renames into place (dropped unfinished, it is removed).
#[derive(Debug)]
pub struct CsvFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    file: Option<io::BufWriter<std::fs::File>>,
}

impl CsvFile {
    /// Starts the file at `path` with the provenance and the column row.
    pub fn create<S: AsRef<str>>(
        path: &Path,
        columns: &[S],
        provenance: &Provenance,
    ) -> io::Result<Self> {
        let named = |e: io::Error| {
            io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display()))
        };
        let tmp = temporary_sibling(path).map_err(named)?;
        let file = std::fs::File::create(&tmp).map_err(named)?;
        let mut out = Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(io::BufWriter::with_capacity(1 << 20, file)),
        };
        let mut head = provenance.header().into_bytes();
        write_record(&mut head, columns.iter().map(|c| c.as_ref().as_bytes()));
        out.append(&head)?;
        Ok(out)
    }

    /// Appends rows already rendered (see [`Csv::format_row`]).
    pub fn append(&mut self, rows: &[u8]) -> io::Result<()> {
        use std::io::Write as _;
        match &mut self.file {
            Some(f) => f.write_all(rows).map_err(|e| self.named(e)),
            None => Ok(()),
        }
    }

    fn named(&self, e: io::Error) -> io::Error {
        io::Error::new(
            e.kind(),
            format!("cannot write {}: {e}", self.path.display()),
        )
    }

    /// Flushes the file to disk and moves it into place.
    pub fn finish(mut self) -> io::Result<()> {
        let Some(file) = self.file.take() else {
            return Ok(());
        };
        let result = file
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&self.tmp, &self.path));
        result.map_err(|e| {
            let _ = std::fs::remove_file(&self.tmp);
            self.named(e)
        })
    }
}

impl Drop for CsvFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A numeric table read back from CSV: `#` comment lines are skipped, the first
/// other line names the columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, in file order.
    pub columns: Vec<String>,
    /// Rows of values, each as wide as `columns`.
    pub rows: Vec<Vec<f64>>,
}

/// Why a CSV file could not be read as a numeric table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: io::Error,
    },
    /// The file has no header line.
    #[error("{path}: no header line with column names")]
    NoHeader {
        /// The file.
        path: String,
    },
    /// A row has the wrong width or a field is not a number.
    #[error("{path}, line {line}: {message}")]
    Bad {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl Table {
    /// Reads a CSV file of numbers.
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let text = std::fs::read_to_string(path).map_err(|source| TableError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses CSV text; `name` is used in error messages. Fields may be quoted
    /// (as [`Csv`] writes those that need it); blank lines and lines starting
    /// with `#` are skipped.
    pub fn parse(text: &str, name: &str) -> Result<Self, TableError> {
        let bad = |line: u64, message: String| TableError::Bad {
            path: name.to_string(),
            line: line as usize,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut columns: Option<Vec<String>> = None;
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, csv::Position::line);
                bad(line, e.to_string())
            })?;
            let line = record.position().map_or(0, csv::Position::line);
            // A line of spaces, or a comment indented past the first column.
            let first = record.get(0).unwrap_or("");
            if (record.len() == 1 && first.is_empty()) || first.starts_with('#') {
                continue;
            }
            let Some(columns) = &columns else {
                columns = Some(record.iter().map(str::to_string).collect());
                continue;
            };
            if record.len() != columns.len() {
                return Err(bad(
                    line,
                    format!(
                        "{} fields, the header has {} ({}); the file may be truncated",
                        record.len(),
                        columns.len(),
                        columns.join(",")
                    ),
                ));
            }
            let row = record
                .iter()
                .map(|f| {
                    f.parse::<f64>()
                        .map_err(|_| bad(line, format!("`{f}` is not a number")))
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        let columns = columns.ok_or_else(|| TableError::NoHeader {
            path: name.to_string(),
        })?;
        Ok(Self { columns, rows })
    }

    /// Index of a column by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The value of a `# key: value` provenance line in `text` (as
    /// [`Provenance::header`] writes them).
    pub fn meta<'a>(text: &'a str, key: &str) -> Option<&'a str> {
        text.lines()
            .take_while(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
            .filter_map(|l| l.trim_start().strip_prefix('#')?.trim().split_once(':'))
            .find(|(k, _)| k.trim() == key)
            .map(|(_, v)| v.trim())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The oracle: each number through `Display` and the `csv` crate's writer.
    fn displayed(row: &[f64]) -> Vec<u8> {
        let mut out = Vec::new();
        write_record(&mut out, row.iter().map(f64::to_string));
        out
    }

    #[test]
    fn numbers_are_written_as_display_writes_them() {
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -2.0,
            0.1,
            1e-7,
            1.5e-7,
            123.456,
            1e15,
            1e16,
            1.2345e20,
            1e300,
            -1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            std::f64::consts::PI,
            1.0 / 3.0,
            // Ties: exactly halfway between two shortest candidates.
            605_740_859_747_879.0 + 0.25,
            0.125e17 + 0.5e1,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Random bit patterns (every exponent) and random values of the sizes
        // the models write, from a fixed splitmix64 stream.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        // Whole numbers on both sides of 2^53, where the integer path ends.
        for k in [0.0, 1.0, 7.0, 1999.0, 4_503_599_627_370_497.0] {
            cases.extend([
                k,
                -k,
                9_007_199_254_740_992.0 - k,
                9_007_199_254_740_992.0 + 2.0 * k,
            ]);
        }
        for _ in 0..200_000 {
            cases.push(f64::from_bits(next()));
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let decade = (next() % 40) as i32 - 20;
            cases.push(unit * 10f64.powi(decade));
        }
        for row in cases.chunks(3) {
            let mut fast = Vec::new();
            Csv::format_row(&mut fast, row);
            assert_eq!(
                String::from_utf8_lossy(&fast),
                String::from_utf8_lossy(&displayed(row)),
                "{row:?}"
            );
        }
        // One formatter over rows whose first field repeats, then changes.
        let mut format = RowFormatter::default();
        let (mut kept, mut each) = (Vec::new(), Vec::new());
        for (i, row) in cases.chunks(3).enumerate().take(1000) {
            let row = [cases[i / 7], row[0], row[row.len() - 1]];
            format.push(&mut kept, &row);
            Csv::format_row(&mut each, &row);
        }
        assert_eq!(kept, each);
    }

    #[test]
    fn streamed_csv_is_the_same_file() {
        let dir = std::env::temp_dir().join(format!("shaken-csvfile-{}", std::process::id()));
        let prov = Provenance::new("rows", "test").with("k", 1);
        let rows = [[0.1, 2.0, -3.5e-12], [f64::NAN, 1e300, 0.0]];
        let mut held = Csv::new(&["a", "b,c", "d"]);
        rows.iter().for_each(|r| held.push(r));
        held.write(&dir.join("held.csv"), &prov).unwrap();
        let mut streamed =
            CsvFile::create(&dir.join("streamed.csv"), &["a", "b,c", "d"], &prov).unwrap();
        for r in &rows {
            let mut text = Vec::new();
            Csv::format_row(&mut text, r);
            streamed.append(&text).unwrap();
        }
        assert!(
            !dir.join("streamed.csv").exists(),
            "in place only when finished"
        );
        streamed.finish().unwrap();
        assert_eq!(
            std::fs::read(dir.join("held.csv")).unwrap(),
            std::fs::read(dir.join("streamed.csv")).unwrap()
        );
        let dropped = CsvFile::create(&dir.join("dropped.csv"), &["a"], &prov).unwrap();
        drop(dropped);
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            2,
            "no file left behind"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn csv_round_trips_exactly() {
        let mut csv = Csv::new(&["a", "b"]);
        csv.push(&[0.1, 1.0 / 3.0]);
        csv.push(&[-2.5e-300, 7.0]);
        let prov = Provenance::new("test table", "unit test")
            .seed(7)
            .with("tol", 1e-12);
        let text = csv.render(&prov);
        assert!(text.starts_with("# test table\n# shaken "));
        assert!(text.contains("# seed: 7\n"));
        let table = Table::parse(&text, "mem").unwrap();
        assert_eq!(table.columns, vec!["a", "b"]);
        assert_eq!(table.rows[0], vec![0.1, 1.0 / 3.0]);
        assert_eq!(table.rows[1], vec![-2.5e-300, 7.0]);
    }

    #[test]
    fn fields_with_commas_quotes_and_hashes_are_quoted() {
        let mut csv = Csv::new(&["curve", "note", "x"]);
        csv.push_fields(&["plate_tol (7σ box, 30 cycles)", "say \"hi\"", "1"]);
        csv.push_fields(&["two\nlines", "n#3", "2"]);
        let text = csv.render(&Provenance::new("t", "s"));
        let body: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(body[0], "curve,note,x");
        assert_eq!(
            body[1],
            "\"plate_tol (7σ box, 30 cycles)\",\"say \"\"hi\"\"\",1"
        );
        assert!(text.contains("\"two\nlines\",\"n#3\",2\n"), "{text}");
    }

    #[test]
    fn reader_takes_quoted_fields() {
        let text = "# made by hand\n\n\"k\",\"S, total\"\n  # indented note\n\"1.5\", 2\n3,4\n";
        let t = Table::parse(text, "q.csv").unwrap();
        assert_eq!(t.columns, vec!["k", "S, total"]);
        assert_eq!(t.rows, vec![vec![1.5, 2.0], vec![3.0, 4.0]]);
        let err = Table::parse("a,b\n\"1,2\n", "open.csv").unwrap_err();
        assert!(err.to_string().contains("open.csv, line 2"), "{err}");
    }

    #[test]
    fn truncated_row_is_reported_with_its_line() {
        let err = Table::parse("k,S\n1,2\n3\n", "spec.csv").unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("spec.csv, line 3") && text.contains("truncated"),
            "{text}"
        );
        assert!(Table::parse("k,S\n1,x\n", "f").is_err());
        assert!(Table::parse("# only a comment\n", "f").is_err());
    }

    #[test]
    fn output_checks_name_the_path_and_catch_unwritable_places() {
        let dir = std::env::temp_dir().join(format!("shaken-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A missing directory under a writable one can be created: fine, and
        // nothing is created by the check.
        check_output_file(&dir.join("new/sub/x.csv")).unwrap();
        check_output_dir(&dir.join("new")).unwrap();
        assert!(!dir.join("new").exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        // A file where a directory should be.
        std::fs::write(dir.join("plain"), b"x").unwrap();
        let err = check_output_file(&dir.join("plain/x.csv")).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("plain/x.csv") && text.contains("plain is a file, not a directory"),
            "{text}"
        );
        // A directory where a file should be.
        let err = check_output_file(&dir).unwrap_err().to_string();
        assert!(err.contains("is a directory"), "{err}");
        // A pseudo-filesystem that takes no new files.
        if Path::new("/proc/self").exists() {
            let err = check_output_file(Path::new("/proc/x/o.png")).unwrap_err();
            assert!(err.to_string().contains("/proc/x/o.png"), "{err}");
            let err = write_atomic(Path::new("/proc/x/o.png"), b"").unwrap_err();
            assert!(
                err.to_string().contains("cannot write /proc/x/o.png"),
                "{err}"
            );
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn atomic_write_replaces_whole_file() {
        let dir = std::env::temp_dir().join(format!("shaken-out-{}", std::process::id()));
        let path = dir.join("sub").join("x.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let leftovers = std::fs::read_dir(path.parent().unwrap()).unwrap().count();
        assert_eq!(leftovers, 1);
        std::fs::remove_dir_all(dir).unwrap();
    }
}
