//! Stochastic Swift–Hohenberg model of the pre-onset granular layer.
//!
//! # Equation
//!
//! Standard form (Swift & Hohenberg, PRA 15, 319, 1977, with noise):
//!
//! ```text
//! ∂t ψ = εψ − (∇² + k0²)²ψ + g2 ψ² − g3 ψ³ + gs ∇·(|∇ψ|²∇ψ) + η,
//! <η(x,t) η(x',t')> = 2F δ(x − x') δ(t − t').
//! ```
//!
//! Goldman's form (Goldman, Swift & Swinney, PRL 92, 174302, 2004) is the same
//! equation re-parametrised, `τ0 ∂t ψ = [ε − ξ0²(∇² + k0²)²/(4k0²)]ψ + N(ψ) + η`
//! with `<ηη> = 2Fτ0 δδ`; the standard form is `τ0 = 1`, `ξ0 = 2k0`. The solver
//! integrates both as `∂t ψ = rψ − c(∇² + k0²)²ψ + … + η`, `<ηη> = 2d δδ`
//! ([`Coefficients`]).
//!
//! * `g2 ψ²` breaks ψ → −ψ and favours hexagons near onset.
//! * `g3 ψ³` alone gives stripes: in the amplitude equations of two modes at
//!   an angle θ, `Ȧ1 = εA1 − (β11|A1|² + β12|A2|²)A1`, the cubic term gives
//!   `β11 = 3g3`, `β12 = 6g3` for every θ, and `β12/β11 = 2 > 1` makes stripes the
//!   stable state and squares unstable.
//! * Square variant: the variational gradient term `gs ∇·(|∇ψ|²∇ψ)`
//!   (free energy `gs|∇ψ|⁴/4`), the kind of nonlinearity used in generalised
//!   Swift–Hohenberg models of square patterns (Gunaratne, Ouyang & Swinney,
//!   PRE 50, 2802, 1994). Projecting it on critical modes with `|k| = k0` gives
//!   `β11 = 3gs k0⁴` and `β12(θ) = gs k0⁴ (2 + 4cos²θ)`: the coupling is weakest
//!   for perpendicular modes, `β12(90°)/β11 = 2/3 < 1`, so squares are stable and
//!   stripes are not. With both terms, squares win when `gs k0⁴ > 3 g3`.
//!
//! # Numerics
//!
//! Pseudo-spectral on a periodic box (2D, or 1D with `ny = 1`), real FFTs
//! planned once ([`Transform`], on the grid shared with the shallow layer), nonlinear terms evaluated on the grid with
//! optional 2/3-rule dealiasing of the nonlinear term. The linear operator
//! `L(k) = r − c(k² − k0²)²` is integrated exactly by exponential time
//! differencing (Cox & Matthews, J. Comput. Phys. 176, 430, 2002): ETD1,
//! ETDRK2 and ETDRK4 ([`Scheme`]), with the φ-functions evaluated by the
//! contour integral of Kassam & Trefethen (2005) ([`phi`]). No step-size limit
//! comes from the stiff `k⁴` term.
//!
//! # Noise and the structure factor
//!
//! With `ψ̂(k) = ∫ ψ e^{−ik·x} d²x` on a box of area `V`, each Fourier mode of
//! the linear equation is an Ornstein–Uhlenbeck process
//! `dψ̂ = L ψ̂ dt + dW`, `<|dW|²> = 2dV dt`. After the deterministic step the
//! solver adds the exact OU increment over `h = dt`, of variance
//! `dV·(e^{2Lh} − 1)/L` per mode, so the linear problem's stationary statistics
//! are exact for every `dt`. The structure factor
//!
//! ```text
//! S(k) = <|ψ̂(k)|²>/V   →   S(k) = d/(−L(k)) = F/[−ε + ξ0²(k² − k0²)²/(4k0²)]
//! ```
//!
//! in linear theory, independent of the grid spacing (the grid noise has
//! variance `2d/(dV·dt)` per cell). In the standard form `S = F/(−ε + (k² − k0²)²)`:
//! the peak stays at k0, its height is `F/|ε|`, its full width at half maximum
//! `≈ √|ε|/k0`. With the cubic term the spectrum keeps this form, to one loop,
//! at a renormalised `ε_R = ε − 3g3<ψ²>` further from onset ([`hartree`]):
//! the ε a fit of it returns ([`fit`]).
//!
//! # Layout
//!
//! [`params`] (the equation, [`ShParams`], and the [`Numerics`]; the command
//! line fills the same structs), [`solver`] (the state and its ETD step),
//! [`run`] (what to run, [`run::RunSpec`], validated once; the loop; the job
//! [`run::ShJob`]), [`observe`] (the observers of a run), [`scene`] (the
//! TOML schema → a job), [`figures`] (the plots), [`fit`] (the linear
//! structure factor fitted to a measured spectrum, and the bare ε behind a
//! fitted one), [`hartree`] (the one-loop shift of ε by the cubic term,
//! predicted for a run) and [`phi`] (the φ-functions). The grid and its FFTs are shared with the shallow layer
//! ([`crate::analysis::grid`]).
//!
//! The model's one name is `swift-hohenberg`: the scene's `model` value and
//! the command `shaken swift-hohenberg` (alias `shaken sh`).

pub mod figures;
pub mod fit;
pub mod hartree;
pub mod observe;
pub mod params;
pub mod phi;
pub mod run;
pub mod scene;
pub mod solver;

pub use crate::analysis::grid::{Grid, Transform};
pub use params::{Coefficients, Form, FormName, Numerics, Scheme, ShParams};
pub use solver::{INITIAL_STREAM, NOISE_STREAM, Solver};

/// Errors of the Swift–Hohenberg model.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] crate::error::ParamError),
    /// A bad grid.
    #[error(transparent)]
    Grid(#[from] crate::analysis::grid::GridError),
    /// The field stopped being a number (or grew past what `f64` holds) during
    /// a run.
    #[error(
        "the run diverged: rms(psi) = {rms:e} at t = {time} (step {step}); the explicit nonlinear step is unstable at dt = {dt}: take a smaller dt, and check that g3 or gs saturates the growth"
    )]
    Diverged {
        /// Root-mean-square of ψ when the divergence was seen.
        rms: f64,
        /// Simulated time then.
        time: f64,
        /// Steps taken then.
        step: u64,
        /// The time step of the run.
        dt: f64,
    },
    /// An array of the wrong length.
    #[error("array has {got} values, the grid needs {want}")]
    Shape {
        /// Length given.
        got: usize,
        /// Length required.
        want: usize,
    },
}
