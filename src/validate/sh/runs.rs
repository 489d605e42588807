//! The runs of one Γ: the bundle `GAMMA/` itself and the independent runs
//! bundled below it as `GAMMA/seed-SEED/` (same scene, another seed), read and
//! combined into one measurement.
//!
//! Independent runs of the same scene are samples of the same stationary
//! state, so their time averages combine as one longer record would: each
//! ring's and shell's `S` is the mean of the runs' weighted by their frames
//! `N_i`, with the error `√(Σ (N_i e_i)²)/Σ N_i`; `τ_int` is the
//! frame-weighted mean; a shell's decay rate is the inverse-variance weighted
//! mean of the rates the runs resolve. The peak shell is chosen again on the
//! combined `S_{f/2}` (the highest at `1.5 Δk ≤ k ≤ K_MAX`, as `shaken edmd
//! fluctuations` chooses it by default), and its relative error and decay
//! rate are the combined ones. The runs must share the box (the same rings and
//! shells).

use crate::edmd::fluctuations::K_MAX;
use crate::output::Table;
use std::path::{Path, PathBuf};

/// A Γ's measurement, from one run or several combined.
#[derive(Debug, Clone)]
pub(super) struct Measured {
    /// The bundles, the Γ's own first.
    pub dirs: Vec<PathBuf>,
    /// Frames of each bundle.
    pub frames: Vec<usize>,
    /// Rings `k,S,S_err,S_half,S_half_err,modes`.
    pub rings: Table,
    /// Shells, the rings' columns and `tau_int,rate,rate_err`.
    pub shells: Table,
    /// The peak shell's wavenumber, 1/σ.
    pub k_peak: f64,
    /// Relative error of `S` at the peak shell.
    pub peak_error: f64,
    /// The peak shell's decay rate per cycle and its error.
    pub peak_decay: Option<(f64, f64)>,
    /// The wavenumber spacing `2π/L`, 1/σ.
    pub dk: Option<f64>,
}

/// Reads the bundle `dir` and its `seed-*/` runs and combines them.
pub(super) fn read_level(dir: &Path) -> Result<Measured, String> {
    let mut runs = vec![read_run(dir)?];
    let mut extra: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("seed-"))
                && p.join("fluctuations.csv").is_file()
        })
        .collect();
    extra.sort();
    for d in extra {
        runs.push(read_run(&d)?);
    }
    if runs.len() == 1 {
        return Ok(runs.swap_remove(0));
    }
    combine(runs)
}

fn read_run(dir: &Path) -> Result<Measured, String> {
    let read = |f: &str| Table::read(&dir.join(f)).map_err(|e| e.to_string());
    let (rings, shells) = (read("fluctuations.csv")?, read("shells.csv")?);
    let path = dir.join("fluctuations.json");
    let summary: serde_json::Value = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let number = |key: &str| summary.get(key).and_then(serde_json::Value::as_f64);
    let k_peak = number("k_peak").ok_or_else(|| format!("{}: no k_peak", path.display()))?;
    Ok(Measured {
        dirs: vec![dir.to_path_buf()],
        frames: vec![number("frames").unwrap_or(0.0) as usize],
        rings,
        shells,
        k_peak,
        peak_error: number("s_peak_relative_error").unwrap_or(f64::NAN),
        peak_decay: summary
            .get("decay")
            .and_then(|d| Some((d.get("rate")?.as_f64()?, d.get("error")?.as_f64()?))),
        dk: number("dk"),
    })
}

/// How a column of independent runs combines.
enum Rule {
    /// The same in every run (`k`, `modes`).
    Same,
    /// Frame-weighted mean.
    Mean,
    /// The error of a frame-weighted mean.
    MeanError,
    /// The inverse-variance weighted mean of the finite values in column
    /// `value` with their errors in column `error`, or (`of_error`) its error.
    Weighted {
        value: usize,
        error: usize,
        of_error: bool,
    },
}

fn rule(columns: &[String], c: usize) -> Rule {
    let at = |n: &str| columns.iter().position(|x| x == n);
    match columns[c].as_str() {
        "k" | "modes" => Rule::Same,
        "rate" => at("rate_err").map_or(Rule::Mean, |error| Rule::Weighted {
            value: c,
            error,
            of_error: false,
        }),
        "rate_err" => at("rate").map_or(Rule::MeanError, |value| Rule::Weighted {
            value,
            error: c,
            of_error: true,
        }),
        n if n.ends_with("_err") => Rule::MeanError,
        _ => Rule::Mean,
    }
}

/// Combines the tables of several runs row by row.
fn combine_tables(tables: &[&Table], frames: &[f64], what: &str) -> Result<Table, String> {
    let first = tables[0];
    for t in &tables[1..] {
        if t.columns != first.columns || t.rows.len() != first.rows.len() {
            return Err(format!(
                "the runs' {what} differ in their columns or rows: they are not of the same box"
            ));
        }
    }
    let total: f64 = frames.iter().sum();
    let mut rows = Vec::with_capacity(first.rows.len());
    for (i, row) in first.rows.iter().enumerate() {
        let mut out = row.clone();
        for (c, name) in first.columns.iter().enumerate() {
            let values: Vec<f64> = tables.iter().map(|t| t.rows[i][c]).collect();
            out[c] = match rule(&first.columns, c) {
                Rule::Same => {
                    if values
                        .iter()
                        .any(|v| (v - values[0]).abs() > 1e-9 * values[0].abs())
                    {
                        return Err(format!(
                            "the runs' {what} differ in {name} at row {}: they are not of \
                             the same box",
                            i + 1
                        ));
                    }
                    values[0]
                }
                Rule::Mean => values.iter().zip(frames).map(|(v, n)| v * n).sum::<f64>() / total,
                Rule::MeanError => {
                    values
                        .iter()
                        .zip(frames)
                        .map(|(e, n)| (e * n).powi(2))
                        .sum::<f64>()
                        .sqrt()
                        / total
                }
                Rule::Weighted {
                    value,
                    error,
                    of_error,
                } => {
                    let (mut w, mut wx) = (0.0, 0.0);
                    for t in tables {
                        let (x, e) = (t.rows[i][value], t.rows[i][error]);
                        if x.is_finite() && e.is_finite() && e > 0.0 {
                            w += 1.0 / (e * e);
                            wx += x / (e * e);
                        }
                    }
                    match (w > 0.0, of_error) {
                        (false, _) => f64::NAN,
                        (true, false) => wx / w,
                        (true, true) => w.sqrt().recip(),
                    }
                }
            };
        }
        rows.push(out);
    }
    Ok(Table {
        columns: first.columns.clone(),
        rows,
    })
}

fn combine(runs: Vec<Measured>) -> Result<Measured, String> {
    let frames: Vec<f64> = runs
        .iter()
        .map(|r| r.frames.iter().sum::<usize>() as f64)
        .collect();
    let name = runs[0].dirs[0].display().to_string();
    let rings: Vec<&Table> = runs.iter().map(|r| &r.rings).collect();
    let shells: Vec<&Table> = runs.iter().map(|r| &r.shells).collect();
    let rings = combine_tables(&rings, &frames, "rings").map_err(|e| format!("{name}: {e}"))?;
    let shells = combine_tables(&shells, &frames, "shells").map_err(|e| format!("{name}: {e}"))?;
    let dk = runs[0].dk;
    let col = |c: &str| {
        shells
            .column(c)
            .ok_or_else(|| format!("{name}: shells.csv has no column {c}"))
    };
    let (ck, cs, ce, ch) = (col("k")?, col("S")?, col("S_err")?, col("S_half")?);
    let k_min = 1.5 * dk.unwrap_or(0.0);
    let peak = shells
        .rows
        .iter()
        .filter(|r| r[ck] >= k_min && r[ck] <= K_MAX)
        .max_by(|a, b| a[ch].total_cmp(&b[ch]))
        .ok_or_else(|| format!("{name}: no shell at {k_min:.3} ≤ k ≤ {K_MAX}/σ"))?;
    let peak_decay = match (shells.column("rate"), shells.column("rate_err")) {
        (Some(r), Some(e)) if peak[r].is_finite() && peak[e].is_finite() => {
            Some((peak[r], peak[e]))
        }
        _ => None,
    };
    let (k_peak, peak_error) = (peak[ck], peak[ce] / peak[cs]);
    Ok(Measured {
        dirs: runs.iter().flat_map(|r| r.dirs.clone()).collect(),
        frames: runs.iter().flat_map(|r| r.frames.clone()).collect(),
        k_peak,
        peak_error,
        peak_decay,
        rings,
        shells,
        dk,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_run(dir: &Path, frames: usize, scale: f64, err: f64, rate: (f64, f64)) {
        std::fs::create_dir_all(dir).unwrap();
        let dk = 0.0628;
        let mut rings = String::from("k,S,S_err,S_half,S_half_err,modes\n");
        let mut shells = String::from("k,S,S_err,S_half,S_half_err,modes,tau_int,rate,rate_err\n");
        for i in 1..=4 {
            let k = dk * i as f64;
            let s = scale * if i == 2 { 10.0 } else { 1.0 };
            rings.push_str(&format!("{k},{s},{},{s},{},4\n", err * s, err * s));
            let (r, e) = if i == 2 { rate } else { (f64::NAN, f64::NAN) };
            shells.push_str(&format!(
                "{k},{s},{},{s},{},8,{frames},{r},{e}\n",
                err * s,
                err * s
            ));
        }
        std::fs::write(dir.join("fluctuations.csv"), rings).unwrap();
        std::fs::write(dir.join("shells.csv"), shells).unwrap();
        std::fs::write(
            dir.join("fluctuations.json"),
            format!(
                "{{\"k_peak\": {}, \"frames\": {frames}, \"s_peak_relative_error\": {err}, \
                 \"dk\": {dk}, \"decay\": {{\"rate\": {}, \"error\": {}}}}}",
                2.0 * dk,
                rate.0,
                rate.1
            ),
        )
        .unwrap();
    }

    #[test]
    fn independent_runs_combine_as_one_longer_record() {
        let root = std::env::temp_dir().join(format!("shaken-sh-runs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        // 100 frames at S = 1 (10% error), 300 at S = 2 (5% error); rates
        // 0.03 ± 0.004 and 0.02 ± 0.003.
        write_run(&root, 100, 1.0, 0.1, (0.03, 0.004));
        write_run(&root.join("seed-7"), 300, 2.0, 0.05, (0.02, 0.003));
        // A directory that is no run is passed over.
        std::fs::create_dir_all(root.join("seed-8")).unwrap();
        let m = read_level(&root).unwrap();
        assert_eq!(m.frames, vec![100, 300]);
        assert_eq!(m.dirs.len(), 2);
        let (cs, ce) = (
            m.rings.column("S").unwrap(),
            m.rings.column("S_err").unwrap(),
        );
        let peak = &m.rings.rows[1];
        // (100·10 + 300·20)/400 = 17.5; error √((100·1)² + (300·1)²)/400.
        assert!((peak[cs] - 17.5).abs() < 1e-12, "{}", peak[cs]);
        let err = (100f64.powi(2) + 300f64.powi(2)).sqrt() / 400.0;
        assert!((peak[ce] - err).abs() < 1e-12, "{}", peak[ce]);
        assert!((m.k_peak - 2.0 * 0.0628).abs() < 1e-12);
        assert!((m.peak_error - err / 17.5).abs() < 1e-12);
        let (w1, w2) = (1.0 / 0.004f64.powi(2), 1.0 / 0.003f64.powi(2));
        let (r, e) = m.peak_decay.unwrap();
        assert!((r - (0.03 * w1 + 0.02 * w2) / (w1 + w2)).abs() < 1e-12);
        assert!((e - (w1 + w2).sqrt().recip()).abs() < 1e-12);
        // Shells without a resolved rate stay unresolved.
        let cr = m.shells.column("rate").unwrap();
        assert!(m.shells.rows[0][cr].is_nan());
        // Runs of another box are refused.
        let other = root.join("seed-9");
        write_run(&other, 50, 1.0, 0.1, (0.03, 0.004));
        let mut text = std::fs::read_to_string(other.join("fluctuations.csv")).unwrap();
        text.push_str("0.5,1,0.1,1,0.1,4\n");
        std::fs::write(other.join("fluctuations.csv"), text).unwrap();
        let e = read_level(&root).unwrap_err();
        assert!(e.contains("not of the same box"), "{e}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
