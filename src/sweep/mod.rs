//! Parameter sweeps: one scene run over a grid of overridden values.
//!
//! A sweep is a scene, the `--set` overrides every point shares and one
//! [`Axis`] per `--over KEY=VALUES`, a range `a:b:step` or a list
//! `v1,v2,…`. The grid is their Cartesian product, the first axis varying
//! slowest; point `K` is the scene with the shared overrides and then its
//! own values applied ([`crate::scene::Override`]), so a value is checked
//! exactly as in a file.
//!
//! # The sweep directory
//!
//! ```text
//! DIR/sweep.json       the arguments (scene, --set, --over: a rerun must match;
//!                      the EDMD --checkpoint minutes, which a rerun may change)
//! DIR/scene.toml       the scene as given; every point runs from this copy
//! DIR/manifest.csv     point, dir, parameters, status, exit_code, wall_seconds
//! DIR/summary.csv      parameters, status, then each run's summary numbers
//! DIR/gamma=2.05/      one run: its outputs, status.json, summary.json, log.txt
//! ```
//!
//! Each point is an independent process, the `shaken` binary itself run as
//! `shaken -q run DIR/scene.toml --set … --out DIR/NAME --json` (an EDMD
//! scene as `shaken -q edmd run`, with `--checkpoint`; [`point::run_point`]):
//! its stdout, the run's numbers
//! ([`crate::scene::RunReport::numbers`]), goes to `summary.json`, its stderr
//! to `log.txt`. The point's `status.json` (running, done or failed, with the
//! exit code and wall time) is written by whoever runs the point and is the
//! record the rest is built from: [`local::run_local`] runs `--jobs` points
//! at a time and rewrites the manifest as they finish; a Slurm array task runs
//! one point through `shaken sweep --point DIR K` ([`slurm`]), and
//! `shaken sweep --collect DIR` ([`manifest::collect`]) merges what the tasks
//! left. A point that is not done is run again from an empty directory, or,
//! if it is an EDMD run that left a checkpoint, resumed from it (the events
//! of the uninterrupted run, bit for bit), so a sweep stopped in any way
//! (Ctrl-C, `kill -9`, a cancelled job) goes on where it stopped when run
//! again with the same arguments.

pub mod local;
pub mod manifest;
pub mod point;
pub mod slurm;

use crate::scene::Override;
use crate::scene::overrides::{parse_key, parse_value};
use std::fmt;

/// The most points a sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// One `--over KEY=VALUES`: a key and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The key path.
    pub path: Vec<String>,
    /// The values, in order.
    pub values: Vec<toml::Value>,
    /// The argument as given, for the record in `sweep.json`.
    pub given: String,
}

impl Axis {
    /// The key path as written: `drive.gamma`.
    pub fn key(&self) -> String {
        self.path.join(".")
    }
}

impl std::str::FromStr for Axis {
    type Err = String;

    /// Parses `KEY=a:b:step` (from a to b in steps of step, b included when
    /// it falls on the grid) or `KEY=v1,v2,…` (TOML values; one alone is a
    /// list of one).
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, spec) = s.split_once('=').ok_or_else(|| {
            format!(
                "`{s}` has no `=`: give KEY=a:b:step or KEY=v1,v2,…, e.g. drive.gamma=2.0:3.0:0.05"
            )
        })?;
        let path = parse_key(key.trim())?;
        let spec = spec.trim();
        let parts = split_top(spec, ',');
        let values = if parts.len() == 1 && split_top(spec, ':').len() > 1 {
            range(spec)?
        } else {
            parts
                .iter()
                .map(|p| parse_value(p.trim()))
                .collect::<Result<Vec<_>, _>>()?
        };
        Ok(Self {
            path,
            values,
            given: s.to_string(),
        })
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.given)
    }
}

/// Splits `s` at each `sep` outside quotes, brackets and braces.
fn split_top(s: &str, sep: char) -> Vec<&str> {
    let (mut depth, mut quote, mut start) = (0i32, None, 0);
    let mut parts = Vec::new();
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, _) if c == sep && depth == 0 => {
                parts.push(&s[start..i]);
                start = i + c.len_utf8();
            }
            _ => {}
        }
    }
    parts.push(&s[start..]);
    parts
}

/// The values of `a:b:step`: `a + i·step` for i = 0, 1, … while within b
/// (to a relative tolerance of 1e-9 of a step), each rounded to 12
/// significant digits so that 2.0 + 3·0.05 is 2.15, not 2.1500000000000004.
/// Integers when a, b and step are all integers.
fn range(spec: &str) -> Result<Vec<toml::Value>, String> {
    let bad = |why: &str| {
        format!("`{spec}` is not a range a:b:step ({why}), e.g. 2.0:3.0:0.05 or 10:50:10")
    };
    let parts = split_top(spec, ':');
    if parts.len() != 3 {
        return Err(bad("three numbers separated by `:`"));
    }
    let nums = parts
        .iter()
        .map(|p| parse_value(p.trim()))
        .collect::<Result<Vec<_>, _>>()?;
    let float = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        _ => None,
    };
    let [a, b, step] = [float(&nums[0]), float(&nums[1]), float(&nums[2])];
    let (Some(a), Some(b), Some(step)) = (a, b, step) else {
        return Err(bad("each of a, b and step must be a number"));
    };
    if ![a, b, step].iter().all(|x| x.is_finite()) {
        return Err(bad("finite numbers"));
    }
    if step == 0.0 || (b - a) * step < 0.0 {
        return Err(bad("step must be non-zero and lead from a towards b"));
    }
    let count = ((b - a) / step + 1e-9).floor() + 1.0;
    if count > MAX_POINTS as f64 {
        return Err(bad(&format!("it has {count} values, above {MAX_POINTS}")));
    }
    let ints = nums.iter().all(toml::Value::is_integer);
    Ok((0..count as usize)
        .map(|i| {
            let x = a + i as f64 * step;
            if ints {
                toml::Value::Integer(x.round() as i64)
            } else {
                toml::Value::Float(clean(x))
            }
        })
        .collect())
}

/// `x` rounded to 12 significant digits: the float nearest that decimal.
fn clean(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// A value as names and tables show it: strings bare, floats shortest
/// (`2`, `2.05`), everything else as TOML.
pub fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => format!("{x}"),
        other => other.to_string(),
    }
}

/// The grid of a sweep: its axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The axes, the first varying slowest.
    pub axes: Vec<Axis>,
}

/// One point of a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Its index, 0-based, in grid order.
    pub index: usize,
    /// Its directory's name, e.g. `gamma=2.05_mu=0`.
    pub name: String,
    /// The point's overrides, one per axis.
    pub overrides: Vec<Override>,
}

impl Grid {
    /// Checks the axes: at least one, no key twice, at most [`MAX_POINTS`]
    /// points, and point names that differ.
    pub fn new(axes: Vec<Axis>) -> Result<Self, String> {
        if axes.is_empty() {
            return Err("a sweep needs at least one --over KEY=VALUES".to_string());
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.path == a.path) {
                return Err(format!("--over {} is given twice", a.key()));
            }
        }
        let len = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        if len.is_none_or(|n| n > MAX_POINTS) {
            return Err(format!("the grid has more than {MAX_POINTS} points"));
        }
        let grid = Self { axes };
        let mut names: Vec<String> = grid.points().into_iter().map(|p| p.name).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!(
                "two points would share the directory `{}`: give values that differ as text",
                w[0]
            ));
        }
        Ok(grid)
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Always false: a grid has at least one point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column name of each axis: its key path.
    pub fn columns(&self) -> Vec<String> {
        self.axes.iter().map(Axis::key).collect()
    }

    /// The short name of each axis in directory names: its last key, or the
    /// whole path where two axes end in the same key.
    fn short_names(&self) -> Vec<String> {
        let last = |a: &Axis| a.path.last().cloned().unwrap_or_default();
        self.axes
            .iter()
            .map(|a| {
                let clash = self.axes.iter().filter(|b| last(b) == last(a)).count() > 1;
                if clash { a.key() } else { last(a) }
            })
            .collect()
    }

    /// The points in grid order.
    pub fn points(&self) -> Vec<Point> {
        let short = self.short_names();
        (0..self.len())
            .map(|index| {
                let mut rest = index;
                let mut picks = vec![0; self.axes.len()];
                for (i, a) in self.axes.iter().enumerate().rev() {
                    picks[i] = rest % a.values.len();
                    rest /= a.values.len();
                }
                let overrides: Vec<Override> = self
                    .axes
                    .iter()
                    .zip(&picks)
                    .map(|(a, &j)| Override {
                        path: a.path.clone(),
                        value: a.values[j].clone(),
                    })
                    .collect();
                let name = short
                    .iter()
                    .zip(&overrides)
                    .map(|(s, o)| format!("{s}={}", safe(&show(&o.value))))
                    .collect::<Vec<_>>()
                    .join("_");
                Point {
                    index,
                    name,
                    overrides,
                }
            })
            .collect()
    }
}

/// `s` with every character that does not belong in a file name replaced by `-`.
fn safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_alphanumeric() || "+-.,".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(s: &str) -> Axis {
        s.parse().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_range_includes_its_end_without_accumulated_error() {
        let a = axis("drive.gamma=2.0:3.0:0.05");
        assert_eq!(a.values.len(), 21);
        let shown: Vec<String> = a.values.iter().map(show).collect();
        assert_eq!(shown[0], "2");
        assert_eq!(shown[1], "2.05");
        assert_eq!(shown[3], "2.15");
        assert_eq!(shown[20], "3");
        assert_eq!(axis("x=0:1:0.1").values.len(), 11);
        assert_eq!(axis("x=0:0.95:0.1").values.len(), 10);
        assert_eq!(
            axis("run.cycles=10:50:20").values,
            [10, 30, 50].map(toml::Value::Integer)
        );
        assert_eq!(axis("x=3:1:-1").values.len(), 3);
        for bad in [
            "x=1:2",
            "x=1:2:0",
            "x=1:2:-1",
            "x=a:2:1",
            "x=0:1e9:1e-3",
            "x",
        ] {
            assert!(bad.parse::<Axis>().is_err(), "{bad}");
        }
    }

    #[test]
    fn lists_are_toml_values_split_outside_brackets() {
        let a = axis("layer.box=[10.0, 10.0],[20.0, 20.0]");
        assert_eq!(a.values.len(), 2);
        let a = axis("effects.friction={ mu = 0.5, beta0 = 0.35 },{ mu = 0.1, beta0 = 0.35 }");
        assert_eq!(a.values.len(), 2);
        assert_eq!(
            axis("layer.sides=walls,periodic").values[1],
            "periodic".into()
        );
    }

    #[test]
    fn points_run_in_row_major_order_and_are_named_by_their_values() {
        let g = Grid::new(vec![
            axis("drive.gamma=2:2.1:0.05"),
            axis("effects.friction.mu=0,0.5"),
        ])
        .unwrap();
        let names: Vec<String> = g.points().into_iter().map(|p| p.name).collect();
        assert_eq!(
            names,
            [
                "gamma=2_mu=0",
                "gamma=2_mu=0.5",
                "gamma=2.05_mu=0",
                "gamma=2.05_mu=0.5",
                "gamma=2.1_mu=0",
                "gamma=2.1_mu=0.5"
            ]
        );
        let g = Grid::new(vec![axis("a.x=1,2"), axis("b.x=3")]).unwrap();
        assert_eq!(g.points()[1].name, "a.x=2_b.x=3");
        assert!(Grid::new(vec![axis("a=1"), axis("a=2")]).is_err());
        assert!(Grid::new(vec![]).is_err());
    }
}
