//! What E3 and E4 share: render one scene by several methods, take the column profile of
//! each, pool columns into bins, and compare each method with pure Monte Carlo bin by bin.

use serde::Serialize;

use super::film::Film;
use super::profile::{column_profile, Profile};
use super::{progress_bar, render, Pool, RenderMethod, Scene, Stop};

/// One method's render and its profile.
#[derive(Clone, Debug)]
pub struct MethodRun {
    /// The method.
    pub method: RenderMethod,
    /// Its film.
    pub film: Film,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The column profile pooled into bins.
    pub profile: Profile,
    /// The column profile, every column.
    pub columns: Profile,
}

/// Renders `scene` once per method (its settings' method replaced), each with its own
/// progress bar, and takes the binned column profile (`x_of_column` as in
/// [`column_profile`]).
#[must_use]
pub fn run_methods(
    scene: &Scene,
    methods: &[RenderMethod],
    pool: &Pool,
    quiet: bool,
    bins: usize,
    x_of_column: &dyn Fn(usize) -> f64,
) -> Vec<MethodRun> {
    methods
        .iter()
        .map(|&method| {
            let mut s = scene.clone();
            s.settings.method = method;
            let len = s.camera.pixels() * u64::from(s.settings.spp);
            let bar = progress_bar(len, &method.label(), quiet);
            let rendered = render(&s, pool, &bar, &Stop::never());
            bar.finish_and_clear();
            let columns = column_profile(&rendered.film, x_of_column);
            MethodRun {
                method,
                film: rendered.film,
                seconds: rendered.seconds,
                profile: bin_profile(&columns, bins),
                columns,
            }
        })
        .collect()
}

/// Pools consecutive columns into `bins` bins of equal width (the last may be narrower
/// if the width does not divide): means of the columns' values, standard errors
/// combined as independent (`sqrt(Σ se²) / n`). `bins` ≥ the column count keeps the
/// columns.
#[must_use]
pub fn bin_profile(p: &Profile, bins: usize) -> Profile {
    let w = p.x.len();
    if bins == 0 || bins >= w {
        return p.clone();
    }
    let per = w.div_ceil(bins);
    let mut out = Profile {
        x: vec![],
        value: vec![],
        stderr: vec![],
        directional: vec![],
        diffuse: vec![],
        events: vec![],
        k_ud: vec![],
    };
    for start in (0..w).step_by(per) {
        let r = start..(start + per).min(w);
        let n = r.len() as f64;
        let mean = |v: &[f64]| v[r.clone()].iter().sum::<f64>() / n;
        out.x.push(mean(&p.x));
        out.value.push(mean(&p.value));
        out.stderr.push(
            p.stderr[r.clone()]
                .iter()
                .map(|s| s * s)
                .sum::<f64>()
                .sqrt()
                / n,
        );
        out.directional.push(mean(&p.directional));
        out.diffuse.push(mean(&p.diffuse));
        out.events.push(mean(&p.events));
        out.k_ud.push(mean(&p.k_ud));
    }
    out
}

/// How a method's profile compares with a reference profile (pure MC), bin by bin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// Bins compared.
    pub bins: usize,
    /// The largest |difference| / combined standard error.
    pub max_abs_z: f64,
    /// The fraction of bins within 4 combined standard errors.
    pub within_4_sigma: f64,
    /// The largest |method / reference − 1| over the compared bins.
    pub max_rel_dev: f64,
    /// The signed relative deviation at that bin.
    pub max_rel_dev_signed: f64,
    /// The position of that bin.
    pub max_rel_dev_x: f64,
    /// The mean of method / reference − 1 over the compared bins.
    pub mean_rel_dev: f64,
}

/// Compares `test` with `reference` over the bins where `keep(x, reference value)` holds.
#[must_use]
pub fn agreement(
    test: &Profile,
    reference: &Profile,
    keep: &dyn Fn(f64, f64) -> bool,
) -> Agreement {
    let mut a = Agreement {
        bins: 0,
        max_abs_z: 0.0,
        within_4_sigma: 0.0,
        max_rel_dev: 0.0,
        max_rel_dev_signed: 0.0,
        max_rel_dev_x: f64::NAN,
        mean_rel_dev: 0.0,
    };
    let mut within = 0usize;
    for i in 0..test.x.len().min(reference.x.len()) {
        let (t, r) = (test.value[i], reference.value[i]);
        if !keep(reference.x[i], r) {
            continue;
        }
        a.bins += 1;
        let se = (test.stderr[i].powi(2) + reference.stderr[i].powi(2)).sqrt();
        let z = if se > 0.0 { (t - r).abs() / se } else { 0.0 };
        a.max_abs_z = a.max_abs_z.max(z);
        if z <= 4.0 {
            within += 1;
        }
        if r > 0.0 {
            let rel = t / r - 1.0;
            a.mean_rel_dev += rel;
            if rel.abs() > a.max_rel_dev {
                a.max_rel_dev = rel.abs();
                a.max_rel_dev_signed = rel;
                a.max_rel_dev_x = reference.x[i];
            }
        }
    }
    if a.bins > 0 {
        a.within_4_sigma = within as f64 / a.bins as f64;
        a.mean_rel_dev /= a.bins as f64;
    }
    a
}
