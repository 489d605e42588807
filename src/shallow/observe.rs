//! What a direct simulation of the layer records: observers of the running
//! [`Layer`] on the shared [`crate::observe::Observer`] trait.
//!
//! The run's interval is one period of the orbit; an observer samples at
//! its end and sees the layer and its field one period earlier
//! ([`Period`]). Each is built only when the scene asks for its files:
//! [`SeriesObserver`] for the per-period CSV, [`FieldsObserver`] for the
//! final fields (NPZ) and the figure of the layer.

use super::figures::layer_figure;
use super::scheme::Field;
use super::sim::{self, Layer};
use crate::observe::{At, Observer, Sink};
use crate::output::Csv;
use crate::output::npy::{NpyArray, NpyData, write_npz};
use crate::scene::BoxError;
use std::path::PathBuf;

/// The state at the end of a period: the layer and its field at the end of
/// the period before.
#[derive(Debug, Clone, Copy)]
pub struct Period<'a> {
    /// The layer now.
    pub layer: &'a Layer,
    /// Its field one period earlier.
    pub previous: &'a Field,
}

/// Columns of the simulation CSV.
pub const SIM_COLUMNS: [&str; 7] = [
    "cycle",
    "mass_rel_error",
    "h_min",
    "h_max",
    "h_rms",
    "dominant_lambda_over_h",
    "correlation_with_previous",
];

/// One CSV row per period ([`SIM_COLUMNS`]): mass error, depth range, rms,
/// dominant wavelength and the correlation with the period before.
#[derive(Debug, Clone)]
pub struct SeriesObserver {
    mass0: f64,
    csv: Csv,
    path: PathBuf,
}

impl SeriesObserver {
    /// Rows relative to the initial mass `mass0`, written to `path`.
    pub fn new(mass0: f64, path: PathBuf) -> Self {
        Self {
            mass0,
            csv: Csv::new(&SIM_COLUMNS),
            path,
        }
    }
}

impl Observer<Period<'_>> for SeriesObserver {
    fn moments(&self, _interval: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, view: &Period<'_>, _at: At) -> Result<(), BoxError> {
        let f = &view.layer.field;
        let rms = f.deviation_rms();
        self.csv.push(&[
            view.layer.cycles_done as f64,
            (f.mass() - self.mass0) / self.mass0,
            f.min_h(),
            f.max_h(),
            rms,
            if rms > 0.0 {
                sim::dominant_wavelength(f)
            } else {
                f64::NAN
            },
            if rms > 0.0 {
                sim::correlation(view.previous, f)
            } else {
                f64::NAN
            },
        ]);
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let path = sink.dir.join(&self.path);
        self.csv.write(&path, sink.provenance)?;
        Ok(vec![path])
    }
}

/// The last two fields of the run, taken at the end of its last period:
/// an NPZ of `h`, `h_previous_period`, `hu`, `hv`, and the figure of the
/// layer (PNG and SVG), each if a path is given.
#[derive(Debug, Clone)]
pub struct FieldsObserver {
    last: u64,
    title: (f64, f64),
    fields: Option<(Field, Field, u64, u64)>,
    npz: Option<PathBuf>,
    figures: [Option<PathBuf>; 2],
}

impl FieldsObserver {
    /// Samples at the end of interval `last`; `gamma` and `f_star` title the figure.
    pub fn new(
        last: u64,
        gamma: f64,
        f_star: f64,
        npz: Option<PathBuf>,
        figures: [Option<PathBuf>; 2],
    ) -> Self {
        Self {
            last,
            title: (gamma, f_star),
            fields: None,
            npz,
            figures,
        }
    }
}

impl Observer<Period<'_>> for FieldsObserver {
    fn moments(&self, interval: u64) -> Vec<f64> {
        if interval == self.last {
            vec![1.0]
        } else {
            Vec::new()
        }
    }

    fn sample(&mut self, view: &Period<'_>, _at: At) -> Result<(), BoxError> {
        let l = view.layer;
        self.fields = Some((
            l.field.clone(),
            view.previous.clone(),
            l.cycles_done,
            l.cycle.period_cycles,
        ));
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let Some((f, previous, cycles, period)) = &self.fields else {
            return Ok(Vec::new());
        };
        let mut files = Vec::new();
        if let Some(p) = &self.npz {
            let path = sink.dir.join(p);
            let shape = [f.ny, f.nx];
            let arrays: Vec<NpyArray> = [
                ("h", &f.h),
                ("h_previous_period", &previous.h),
                ("hu", &f.mx),
                ("hv", &f.my),
            ]
            .into_iter()
            .map(|(name, values)| NpyArray {
                name,
                shape: &shape,
                data: NpyData::F64(values),
            })
            .collect();
            write_npz(&path, &arrays)?;
            files.push(path);
        }
        for p in self.figures.iter().flatten() {
            let path = sink.dir.join(p);
            layer_figure(f, previous, *cycles, *period, self.title).save(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}
