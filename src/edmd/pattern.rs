//! The pattern of an EDMD run: the radially averaged spectrum of the layer's
//! top-surface height field and its dominant wavelength.
//!
//! Each recorded field `h(x, y)` (one per chosen phase and cycle, see the
//! `height_field` observable) has its mean removed; a column with no particle
//! (no height) takes the mean. Its spectrum `S(k) = |ĥ(k)|²/A` (convention of
//! [`crate::analysis::spectrum`]) is averaged over shells of width `Δk = 2π/L`,
//! `L` the longer box side, and then over the samples; `S_err` is the standard
//! error over samples treated as independent. A standing wave flips sign every
//! pattern period, which `S` does not see, so samples at all phases are pooled.
//!
//! The dominant wavenumber `k*` is the `S`-weighted mean `|k|` of the modes in
//! the contiguous shells around the highest shell (`k > 0`) where `S ≥ S_max/2`, and
//! `λ = 2π/k*`. A periodic box only holds wavenumbers `2π n/L`, so `k*` is known to
//! about `Δk/2` at best: the box quantises the wavelength.
//!
//! The pattern's period in drive cycles shows in the correlation of fields
//! recorded at the same phase one and two cycles apart (`corr`), taken over the
//! Fourier modes of the dominant band only (the shells from which `k*` is read),
//! so that grain-scale roughness of the surface does not dilute it: a standing wave
//! at f/2 has `corr ≈ (−1, +1)`, one at f `(+1, +1)`, f/4 `(≈0, −1)`, and an
//! unpatterned layer `(≈0, ≈0)`.

use crate::analysis::grid::mode;
use crate::analysis::spectrum::{Fft2, PowerSpectrum2d, radial_average};
use crate::output::npy::read_npz_f64;
use crate::output::{Csv, Provenance, Table};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;
use std::path::Path;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// A sample-averaged radial height spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightSpectrum {
    /// Shell wavenumbers (mean `|k|` of the modes in each shell), 1/σ.
    pub k: Vec<f64>,
    /// Mean spectrum over the samples, σ⁴.
    pub s: Vec<f64>,
    /// Standard error of `s` over the samples.
    pub s_err: Vec<f64>,
    /// Number of fields averaged.
    pub samples: usize,
    /// Shell width `2π/L`.
    pub dk: f64,
    /// Per shell, the `S`-weighted mean `|k|` of its modes (pooled over samples).
    pub k_weighted: Vec<f64>,
    /// Per shell, the summed `S` of its modes (pooled over samples).
    pub s_total: Vec<f64>,
    /// Mean correlation of fields at the same phase one and two cycles apart
    /// (NaN where no such pairs were recorded).
    pub corr: [f64; 2],
}

/// The dominant wavelength read off a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dominant {
    /// `k*`, 1/σ.
    pub k: f64,
    /// `λ = 2π/k*`, σ.
    pub lambda: f64,
    /// Wavelengths one half shell either side, `2π/(k* ± Δk/2)`: the box's
    /// resolution.
    pub lambda_range: [f64; 2],
    /// Peak height over the mean of the spectrum at `k > 0` (near 1: no pattern).
    pub contrast: f64,
    /// The dominant band: the outer edges of the shells `k*` is read from.
    pub band: [f64; 2],
}

/// Mean of the finite cells of a field (columns without a particle are NaN).
pub(super) fn finite_mean(field: &[f64]) -> f64 {
    let (sum, n) = field
        .iter()
        .filter(|h| h.is_finite())
        .fold((0.0, 0usize), |(s, n), h| (s + h, n + 1));
    sum / n.max(1) as f64
}

/// Fourier modes (FFT order, unnormalised) of a field with its mean removed
/// (non-finite cells at the mean), on an `l[0] × l[1]` box, with every mode
/// outside `band[0] ≤ |k| < band[1]` set to zero.
pub(super) fn band_modes(
    field: &[f64],
    nx: usize,
    ny: usize,
    l: [f64; 2],
    band: [f64; 2],
) -> Vec<Complex64> {
    let mean = finite_mean(field);
    let mut modes: Vec<Complex64> = field
        .iter()
        .map(|&h| Complex64::new(if h.is_finite() { h - mean } else { 0.0 }, 0.0))
        .collect();
    Fft2::new(nx, ny).forward(&mut modes);
    let wave = |i: usize, n: usize, l: f64| TAU * mode(i, n) as f64 / l;
    for iy in 0..ny {
        for ix in 0..nx {
            let k = wave(ix, nx, l[0]).hypot(wave(iy, ny, l[1]));
            if !(band[0] <= k && k < band[1]) {
                modes[iy * nx + ix] = Complex64::new(0.0, 0.0);
            }
        }
    }
    modes
}

/// Correlation of two band-limited fields from their modes (Parseval).
pub(super) fn mode_correlation(a: &[Complex64], b: &[Complex64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| (x * y.conj()).re).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    ab / (aa * bb).sqrt()
}

/// The pattern component of a field: its modes in `band` only, back in space.
pub fn pattern_component(
    field: &[f64],
    nx: usize,
    ny: usize,
    l: [f64; 2],
    band: [f64; 2],
) -> Vec<f64> {
    // The inverse transform as the conjugate of the forward transform of the
    // conjugate.
    let mut modes: Vec<Complex64> = band_modes(field, nx, ny, l, band)
        .iter()
        .map(|m| m.conj())
        .collect();
    Fft2::new(nx, ny).forward(&mut modes);
    let n = (nx * ny) as f64;
    modes.iter().map(|m| m.re / n).collect()
}

/// The fields of a `height_field.npz` written by `shaken edmd run`, its arrays
/// checked against each other.
pub struct HeightFields {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Box sides, σ.
    pub l: [f64; 2],
    height: Vec<f64>,
    /// Cycle of each field.
    pub cycle: Vec<f64>,
    /// Phase of each field.
    pub phase: Vec<f64>,
    /// The file, for messages.
    name: String,
}

impl HeightFields {
    /// Reads and checks the archive.
    pub fn read(path: &Path) -> Result<Self, BoxError> {
        let mut arrays = read_npz_f64(path)?;
        let mut take = |name: &str| {
            let at = arrays
                .iter()
                .position(|a| a.name == name)
                .ok_or_else(|| format!("{}: no `{name}` array", path.display()))?;
            Ok::<_, BoxError>(arrays.swap_remove(at))
        };
        let (height, cycle, phase, cell) = (
            take("height")?,
            take("cycle")?,
            take("phase")?,
            take("cell")?,
        );
        let [samples, ny, nx] = height.shape[..] else {
            return Err(format!("{}: `height` is not 3-dimensional", path.display()).into());
        };
        let ok = samples > 0
            && nx >= 2
            && ny >= 2
            && cycle.data.len() == samples
            && phase.data.len() == samples
            && cell.data.len() == 2
            && cell.data.iter().all(|c| *c > 0.0);
        if !ok {
            return Err(format!(
                "{}: inconsistent height-field arrays (or no field recorded)",
                path.display()
            )
            .into());
        }
        Ok(HeightFields {
            nx,
            ny,
            l: [nx as f64 * cell.data[0], ny as f64 * cell.data[1]],
            height: height.data,
            cycle: cycle.data,
            phase: phase.data,
            name: path.display().to_string(),
        })
    }

    /// Fields from their parts: `height` holds `cycle.len()` row-major
    /// `ny × nx` fields on an `l[0] × l[1]` box, recorded at `cycle` and `phase`.
    pub fn from_parts(
        nx: usize,
        ny: usize,
        l: [f64; 2],
        height: Vec<f64>,
        cycle: Vec<f64>,
        phase: Vec<f64>,
    ) -> Self {
        assert_eq!(height.len(), nx * ny * cycle.len(), "height-field parts");
        assert_eq!(phase.len(), cycle.len(), "height-field parts");
        HeightFields {
            nx,
            ny,
            l,
            height,
            cycle,
            phase,
            name: "height fields".into(),
        }
    }

    /// Where the fields came from, for messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The fields of a run directory and of its resumes, in cycle order:
    /// `height_field.npz`, then each `height_field-from-CYCLE.npz`, whose fields
    /// replace any of the earlier segments from that cycle on.
    pub fn read_run(dir: &Path) -> Result<Self, BoxError> {
        let parts = super::run_dir::segments(dir, "height_field", "npz")?;
        let Some(((_, first), rest)) = parts.split_first() else {
            return Err(format!(
                "{}: no height_field.npz: this run recorded no height fields (its scene \
                 needs `height_field = {{ phases = [...], cell = ... }}` under [observe])",
                dir.display()
            )
            .into());
        };
        let mut all = HeightFields::read(first)?;
        for (start, path) in rest {
            let next = HeightFields::read(path)?;
            if (next.nx, next.ny) != (all.nx, all.ny) {
                return Err(format!(
                    "{}: fields of {} × {} cells after {} × {}",
                    path.display(),
                    next.nx,
                    next.ny,
                    all.nx,
                    all.ny
                )
                .into());
            }
            let keep = all.cycle.iter().take_while(|&&c| c < *start as f64).count();
            all.cycle.truncate(keep);
            all.phase.truncate(keep);
            all.height.truncate(keep * all.nx * all.ny);
            all.cycle.extend_from_slice(&next.cycle);
            all.phase.extend_from_slice(&next.phase);
            all.height.extend_from_slice(&next.height);
        }
        all.name = dir.display().to_string();
        Ok(all)
    }

    /// The `s`-th field, row-major `ny × nx`.
    pub fn field(&self, s: usize) -> &[f64] {
        let n = self.nx * self.ny;
        &self.height[s * n..(s + 1) * n]
    }
}

impl HeightSpectrum {
    /// Spectrum of the fields recorded at cycles `≥ from_cycle`; by default from
    /// the middle of the recorded cycles on. Returns the cycle it started from.
    pub fn from_fields(r: &HeightFields, from_cycle: Option<f64>) -> Result<(Self, f64), BoxError> {
        let (nx, ny, samples) = (r.nx, r.ny, r.cycle.len());
        let (first, last) = (r.cycle[0], r.cycle[samples - 1]);
        let from_cycle = from_cycle.unwrap_or(((first + last) / 2.0).ceil());
        let chosen: Vec<usize> = (0..samples).filter(|&s| r.cycle[s] >= from_cycle).collect();
        let fields: Vec<&[f64]> = chosen.iter().map(|&s| r.field(s)).collect();
        if fields.is_empty() {
            return Err(format!(
                "{}: no field recorded at cycle >= {from_cycle} (the last is at cycle {last})",
                r.name
            )
            .into());
        }
        let mut out = Self::of_fields(&fields, nx, ny, r.l);
        let Some(band) = out.dominant().map(|d| d.band) else {
            return Ok((out, from_cycle));
        };
        // Partners lie later than their fields, so the chosen fields are all
        // that the correlations need.
        let mut modes: Vec<Option<Vec<Complex64>>> = vec![None; samples];
        for &s in &chosen {
            modes[s] = Some(band_modes(r.field(s), nx, ny, r.l, band));
        }
        for (lag, corr) in out.corr.iter_mut().enumerate() {
            let lag = (lag + 1) as f64;
            let c: Vec<f64> = chosen
                .iter()
                .filter_map(|&s| {
                    let t = (0..samples)
                        .find(|&t| r.cycle[t] == r.cycle[s] + lag && r.phase[t] == r.phase[s])?;
                    Some(mode_correlation(modes[s].as_ref()?, modes[t].as_ref()?))
                })
                .filter(|c| c.is_finite())
                .collect();
            *corr = c.iter().sum::<f64>() / c.len() as f64;
        }
        Ok((out, from_cycle))
    }

    /// Spectrum averaged over `fields` (row-major `ny × nx`) on an `l[0] × l[1]` box.
    pub fn of_fields(fields: &[&[f64]], nx: usize, ny: usize, l: [f64; 2]) -> Self {
        let dk = TAU / l[0].max(l[1]);
        let mut sum: Vec<f64> = Vec::new();
        let mut sum2: Vec<f64> = Vec::new();
        let mut k = Vec::new();
        let mut sk: Vec<f64> = Vec::new();
        let mut st: Vec<f64> = Vec::new();
        for field in fields {
            let mean = finite_mean(field);
            let centred: Vec<f64> = field
                .iter()
                .map(|&h| if h.is_finite() { h - mean } else { 0.0 })
                .collect();
            let ps = PowerSpectrum2d::of_field(&centred, nx, ny, l[0], l[1]);
            let radial = ps.radial(dk);
            let moment = radial_average(
                ps.modes()
                    .map(|(kx, ky, s)| (kx.hypot(ky), s * kx.hypot(ky), 1.0)),
                dk,
            );
            if sum.is_empty() {
                sum = vec![0.0; radial.value.len()];
                sum2 = vec![0.0; radial.value.len()];
                sk = vec![0.0; radial.value.len()];
                st = vec![0.0; radial.value.len()];
                k = radial.k.clone();
            }
            for (b, v) in radial.value.iter().enumerate() {
                sum[b] += v;
                sum2[b] += v * v;
                sk[b] += moment.value[b] * radial.weight[b];
                st[b] += v * radial.weight[b];
            }
        }
        let n = fields.len() as f64;
        let s: Vec<f64> = sum.iter().map(|x| x / n).collect();
        let s_err = sum2
            .iter()
            .zip(&s)
            .map(|(x2, m)| {
                if n > 1.0 {
                    ((x2 / n - m * m).max(0.0) * n / (n - 1.0) / n).sqrt()
                } else {
                    f64::NAN
                }
            })
            .collect();
        let k_weighted = sk
            .iter()
            .zip(&st)
            .zip(&k)
            .map(|((a, t), k)| if *t > 0.0 { a / t } else { *k })
            .collect();
        HeightSpectrum {
            k,
            s,
            s_err,
            samples: fields.len(),
            dk,
            k_weighted,
            s_total: st,
            corr: [f64::NAN; 2],
        }
    }

    /// Parses a spectrum CSV as `HeightSpectrum::table` writes it;
    /// `samples` and `dk` come from its provenance lines; `name` is for errors.
    pub fn parse(text: &str, name: &str) -> Result<Self, BoxError> {
        let t = Table::parse(text, name)?;
        let col = |name: &str| t.column(name).ok_or(format!("no `{name}` column"));
        let (ck, cs, ce) = (col("k")?, col("S")?, col("S_err")?);
        let (cw, ct) = (col("k_weighted")?, col("S_total")?);
        let meta = |key: &str| -> Result<f64, BoxError> {
            Table::meta(text, key)
                .ok_or(format!("{name}: no `# {key}:` line"))?
                .parse::<f64>()
                .map_err(|_| format!("{name}: `{key}` is not a number").into())
        };
        let out = HeightSpectrum {
            k: t.rows.iter().map(|r| r[ck]).collect(),
            s: t.rows.iter().map(|r| r[cs]).collect(),
            s_err: t.rows.iter().map(|r| r[ce]).collect(),
            samples: meta("samples")? as usize,
            dk: meta("dk")?,
            k_weighted: t.rows.iter().map(|r| r[cw]).collect(),
            s_total: t.rows.iter().map(|r| r[ct]).collect(),
            corr: [meta("corr_1")?, meta("corr_2")?],
        };
        let shells = meta("shells")?;
        if shells != out.k.len() as f64 {
            return Err(format!(
                "{name}: {} shells, its header says {shells} (truncated file?)",
                out.k.len()
            )
            .into());
        }
        let ok = out.k.len() >= 3
            && out.dk > 0.0
            && out.k.windows(2).all(|w| w[1] > w[0])
            && out.s.iter().all(|s| s.is_finite() && *s >= 0.0);
        if !ok {
            return Err(format!(
                "{name}: a spectrum needs 3 or more shells, ascending k, finite S >= 0"
            )
            .into());
        }
        Ok(out)
    }

    /// Writes the spectrum as CSV (atomically), with `samples`, `dk` and
    /// `shells` added to the provenance so that [`HeightSpectrum::parse`] can
    /// read it back and tell a truncated file.
    pub fn write(&self, path: &Path, prov: Provenance) -> std::io::Result<()> {
        let prov = prov
            .with("samples", self.samples)
            .with("dk", self.dk)
            .with("shells", self.k.len())
            .with("corr_1", self.corr[0])
            .with("corr_2", self.corr[1]);
        self.table().write(path, &prov)
    }

    /// The spectrum as CSV columns `k,S,S_err,k_weighted,S_total`.
    fn table(&self) -> Csv {
        let mut csv = Csv::new(&["k", "S", "S_err", "k_weighted", "S_total"]);
        for b in 0..self.k.len() {
            csv.push(&[
                self.k[b],
                self.s[b],
                self.s_err[b],
                self.k_weighted[b],
                self.s_total[b],
            ]);
        }
        csv
    }

    /// The dominant wavelength (`None` if there is no shell at `k > 0`).
    pub fn dominant(&self) -> Option<Dominant> {
        let first = self.k.iter().position(|&k| k > 0.5 * self.dk)?;
        let s = &self.s[first..];
        let k = &self.k[first..];
        let top = (0..s.len()).max_by(|&a, &b| s[a].total_cmp(&s[b]))?;
        let half = 0.5 * s[top];
        let lo = (0..=top).rev().take_while(|&b| s[b] >= half).last()?;
        let hi = (top..s.len()).take_while(|&b| s[b] >= half).last()?;
        let (kw, st) = (&self.k_weighted[first..], &self.s_total[first..]);
        let (sk, sw) = (lo..=hi).fold((0.0, 0.0), |(a, w), b| (a + kw[b] * st[b], w + st[b]));
        let k_star = sk / sw;
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        Some(Dominant {
            k: k_star,
            lambda: TAU / k_star,
            lambda_range: [
                TAU / (k_star + 0.5 * self.dk),
                TAU / (k_star - 0.5 * self.dk),
            ],
            contrast: s[top] / mean,
            band: [
                ((k[lo] / self.dk).round() - 0.5) * self.dk,
                ((k[hi] / self.dk).round() + 0.5) * self.dk,
            ],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::npy::{NpyArray, NpyData, write_npz};

    #[test]
    fn an_f_over_2_wave_anticorrelates_one_cycle_apart() {
        // Stripes flipping sign every cycle, sampled at phases 0 and 0.5 of
        // cycles 0..6; the default average starts at cycle 3.
        let (nx, ny, cycles) = (16, 8, 6);
        let mut height = Vec::new();
        let (mut cycle, mut phase) = (Vec::new(), Vec::new());
        for c in 0..cycles {
            for p in [0.0, 0.5] {
                let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
                for i in 0..nx * ny {
                    let x = (i % nx) as f64;
                    height.push(4.0 + sign * (TAU * 2.0 * x / nx as f64).cos() + 0.01 * p);
                }
                cycle.push(c as f64);
                phase.push(p);
            }
        }
        let dir = std::env::temp_dir().join(format!("shaken-pattern-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("height_field.npz");
        write_npz(
            &path,
            &[
                NpyArray {
                    name: "height",
                    shape: &[2 * cycles, ny, nx],
                    data: NpyData::F64(&height),
                },
                NpyArray {
                    name: "cycle",
                    shape: &[2 * cycles],
                    data: NpyData::F64(&cycle),
                },
                NpyArray {
                    name: "phase",
                    shape: &[2 * cycles],
                    data: NpyData::F64(&phase),
                },
                NpyArray {
                    name: "cell",
                    shape: &[2],
                    data: NpyData::F64(&[1.0, 1.0]),
                },
            ],
        )
        .unwrap();
        let fields = HeightFields::read(&path).unwrap();
        let (sp, from) = HeightSpectrum::from_fields(&fields, None).unwrap();
        assert_eq!((from, sp.samples), (3.0, 6));
        assert!((sp.corr[0] + 1.0).abs() < 1e-9 && (sp.corr[1] - 1.0).abs() < 1e-9);
        assert!((sp.dominant().unwrap().lambda - 8.0).abs() < 1e-9);
        let e = HeightSpectrum::from_fields(&fields, Some(7.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no field recorded at cycle >= 7"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_standing_square_pattern_has_its_wavelength() {
        // Squares of wavelength L/4 on a 64 × 64 grid of a 100σ box, flipping
        // sign between samples, plus a little of another mode.
        let (n, l) = (64, 100.0);
        let kk = TAU * 4.0 / l;
        let fields: Vec<Vec<f64>> = (0..4)
            .map(|s| {
                let sign = if s % 2 == 0 { 1.0 } else { -1.0 };
                (0..n * n)
                    .map(|i| {
                        let (x, y) = ((i % n) as f64 * l / n as f64, (i / n) as f64 * l / n as f64);
                        3.0 + sign * ((kk * x).cos() + (kk * y).cos())
                            + 0.1 * (TAU * 9.0 * x / l).sin()
                    })
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = fields.iter().map(|f| f.as_slice()).collect();
        let sp = HeightSpectrum::of_fields(&refs, n, n, [l, l]);
        let d = sp.dominant().unwrap();
        assert!((d.lambda - 25.0).abs() < 1e-9, "λ = {}", d.lambda);
        assert!(d.lambda_range[0] < 25.0 && d.lambda_range[1] > 25.0);
        assert!(d.contrast > 10.0);
        assert_eq!(sp.samples, 4);
        // The CSV keeps everything the dominant wavelength needs.
        let path = std::env::temp_dir().join(format!("shaken-spectrum-{}.csv", std::process::id()));
        sp.write(&path, Provenance::new("test", "test")).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let back = HeightSpectrum::parse(&text, "test").unwrap();
        assert_eq!(back.dominant(), Some(d));
        let cut = &text[..text.len() / 2];
        let cut = &cut[..cut.rfind('\n').unwrap()];
        let e = HeightSpectrum::parse(cut, "test").unwrap_err().to_string();
        assert!(e.contains("truncated"), "{e}");
        assert!(HeightSpectrum::parse(&text.replace("# dk:", "# dx:"), "test").is_err());
    }

    /// A long strip (300σ × 12σ, the shallow-layer check's box): stripes
    /// across it are read in shells of 2π/300σ, so ten wavelengths resolve λ
    /// to half a shell, ±5%, and the 12σ side adds no shell below 2π/12σ.
    #[test]
    fn stripes_across_a_long_strip_are_read_on_its_long_side() {
        let (nx, ny, l) = (300, 12, [300.0, 12.0]);
        let k = TAU * 10.0 / l[0];
        let field: Vec<f64> = (0..nx * ny)
            .map(|i| {
                let x = (i % nx) as f64 + 0.5;
                5.0 + (k * x).cos() + 0.05 * (TAU * 37.0 * x / l[0]).sin()
            })
            .collect();
        let sp = HeightSpectrum::of_fields(&[&field], nx, ny, l);
        assert!((sp.dk - TAU / 300.0).abs() < 1e-15);
        let d = sp.dominant().unwrap();
        assert!((d.lambda - 30.0).abs() < 1e-9, "λ = {}", d.lambda);
        let [lo, hi] = d.lambda_range;
        assert!((lo - 300.0 / 10.5).abs() < 1e-9 && (hi - 300.0 / 9.5).abs() < 1e-9);
    }
}
