//! Observers: what a run measures, one shape for every model.
//!
//! A run advances its model through intervals (a drive cycle for the layer
//! models, an output interval for the field models). Before each interval it
//! asks every observer for the moments within it at which it wants a sample
//! ([`Observer::moments`], fractions of the interval), advances the model to
//! each in turn and hands the observer a view of the state there
//! ([`Observer::sample`]); an event-driven model can also show each event to
//! the observers that ask for events ([`Observer::event`]). At a checkpoint
//! and at the end each observer writes its files ([`Observer::write`]).
//!
//! A model builds only the observers its scene asks for, so an observable
//! nobody asked for is never sampled and costs nothing, and a run with no
//! event observer runs its event loop without a callback.

use crate::output::Provenance;
use crate::scene::BoxError;
use std::any::Any;
use std::path::{Path, PathBuf};

/// Where in the run a sample is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct At {
    /// The interval (cycle) it falls in, counted from the run's start.
    pub interval: u64,
    /// Which of the observer's moments in that interval.
    pub moment: usize,
    /// Its place in the interval, a fraction in `[0, 1]`.
    pub fraction: f64,
}

/// Where an observer writes: the run directory, a suffix for the segment's
/// file names (`-from-000040` for a resumed run, empty otherwise) and the
/// provenance every file's header carries.
#[derive(Debug, Clone, Copy)]
pub struct Sink<'a> {
    /// The run directory.
    pub dir: &'a Path,
    /// Appended to each file's stem.
    pub suffix: &'a str,
    /// The run's provenance; each file sets its own `what`.
    pub provenance: &'a Provenance,
}

impl Sink<'_> {
    /// `dir/STEM SUFFIX.EXT`.
    pub fn path(&self, stem: &str, ext: &str) -> PathBuf {
        self.dir.join(format!("{stem}{}.{ext}", self.suffix))
    }

    /// The run's provenance, saying that the file holds `what`.
    pub fn provenance(&self, what: &str) -> Provenance {
        let mut p = self.provenance.clone();
        p.what = what.to_string();
        p
    }
}

/// One measurement of a run. `V` is the model's view of its state at a
/// sample, `E` what the model shows of each event (`()` for models without
/// events). A run that needs more of one observer than the trait says (a
/// detector's state to carry across a checkpoint) finds it by type
/// ([`Observers::find`]).
pub trait Observer<V: ?Sized, E: ?Sized = ()>: Any + Send {
    /// The fractions of interval `interval` at which to sample, ascending
    /// (none by default: an observer of events alone).
    fn moments(&self, _interval: u64) -> Vec<f64> {
        Vec::new()
    }

    /// Records the state `view` at `at`.
    fn sample(&mut self, _view: &V, _at: At) -> Result<(), BoxError> {
        Ok(())
    }

    /// Whether this observer wants every event shown to it.
    fn wants_events(&self) -> bool {
        false
    }

    /// Records one event.
    fn event(&mut self, _event: &E) {}

    /// Writes everything recorded so far; returns the files written.
    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError>;

    /// Lines for the run's report (none by default).
    fn report(&self) -> Vec<String> {
        Vec::new()
    }
}

/// The observers of one run, in the order the scene lists them.
pub struct Observers<V: ?Sized + 'static, E: ?Sized + 'static = ()> {
    list: Vec<Box<dyn Observer<V, E>>>,
}

impl<V: ?Sized + 'static, E: ?Sized + 'static> Default for Observers<V, E> {
    fn default() -> Self {
        Self { list: Vec::new() }
    }
}

impl<V: ?Sized + 'static, E: ?Sized + 'static> Observers<V, E> {
    /// Adds `obs` if it is there (an observable the scene asked for).
    pub fn add(&mut self, obs: Option<Box<dyn Observer<V, E>>>) {
        self.list.extend(obs);
    }

    /// Whether no observer was asked for.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The samples of interval `interval`, in time order: (fraction,
    /// observer, moment). Ties keep the observers' order.
    pub fn schedule(&self, interval: u64) -> Vec<(f64, usize, usize)> {
        let mut s: Vec<(f64, usize, usize)> = self
            .list
            .iter()
            .enumerate()
            .flat_map(|(o, obs)| {
                obs.moments(interval)
                    .into_iter()
                    .enumerate()
                    .map(move |(k, x)| (x, o, k))
            })
            .collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        s
    }

    /// Hands `view` to observer `observer` as its sample `moment` of
    /// `interval`, taken at `fraction`.
    pub fn sample(
        &mut self,
        observer: usize,
        view: &V,
        interval: u64,
        moment: usize,
        fraction: f64,
    ) -> Result<(), BoxError> {
        self.list[observer].sample(
            view,
            At {
                interval,
                moment,
                fraction,
            },
        )
    }

    /// Whether any observer wants the events.
    pub fn want_events(&self) -> bool {
        self.list.iter().any(|o| o.wants_events())
    }

    /// Shows `event` to every observer that wants events.
    pub fn event(&mut self, event: &E) {
        for o in &mut self.list {
            if o.wants_events() {
                o.event(event);
            }
        }
    }

    /// The observer of type `T`, if the run has one.
    pub fn find<T: Any>(&self) -> Option<&T> {
        self.list.iter().find_map(|o| {
            let any: &dyn Any = o.as_ref();
            any.downcast_ref::<T>()
        })
    }

    /// Every observer's report lines, in order.
    pub fn report(&self) -> Vec<String> {
        self.list.iter().flat_map(|o| o.report()).collect()
    }

    /// Has every observer write; returns the files written.
    pub fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut files = Vec::new();
        for o in &self.list {
            files.extend(o.write(sink)?);
        }
        Ok(files)
    }
}

/// For a model that advances whole intervals (a time step, an orbit period)
/// and holds its observers one by one, to read their results back: hands
/// `observer` the state `view` at the end of interval `interval`, once for
/// each moment it asks for.
pub fn sample_at_end<V: ?Sized, E: ?Sized, O: Observer<V, E> + ?Sized>(
    observer: &mut O,
    view: &V,
    interval: u64,
) -> Result<(), BoxError> {
    for (moment, fraction) in observer.moments(interval).into_iter().enumerate() {
        observer.sample(
            view,
            At {
                interval,
                moment,
                fraction,
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Every(Vec<f64>, Vec<(u64, usize)>);

    impl Observer<f64> for Every {
        fn moments(&self, _: u64) -> Vec<f64> {
            self.0.clone()
        }
        fn sample(&mut self, _: &f64, at: At) -> Result<(), BoxError> {
            self.1.push((at.interval, at.moment));
            Ok(())
        }
        fn write(&self, _: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
            Ok(Vec::new())
        }
    }

    #[test]
    fn the_schedule_is_in_time_order_and_ties_keep_the_observers_order() {
        let mut obs: Observers<f64> = Observers::default();
        obs.add(Some(Box::new(Every(vec![0.0, 0.5], Vec::new()))));
        obs.add(None);
        obs.add(Some(Box::new(Every(vec![0.25, 0.5], Vec::new()))));
        let s = obs.schedule(3);
        assert_eq!(s, vec![(0.0, 0, 0), (0.25, 1, 0), (0.5, 0, 1), (0.5, 1, 1)]);
        assert!(!obs.want_events());
        assert!(obs.find::<Every>().is_some() && obs.find::<u8>().is_none());
        for &(x, o, k) in &s {
            obs.sample(o, &1.0, 3, k, x).unwrap();
        }
    }
}
