//! The kernel against the golden tables of `reference/generate_goldens.py` (independent
//! mpmath references at 60 digits, from the exact binary inputs), each function under its
//! named error budget in `sss_spec_tests::budgets`.
//!
//! Run with `cargo test -p sss-spec-tests --test goldens -- --nocapture` to see the worst
//! error per function. Regenerate the tables with
//! `python3 spec-tests/reference/generate_goldens.py` (deterministic; the diff must be
//! empty unless the generator changed).

use sss_kernel::dipole::{
    sample_source_radius, source_ccdf, source_cdf, source_ring, source_term, Dipole, DipoleTerm,
};
use sss_kernel::flight::sample_free_flight;
use sss_kernel::fresnel::{
    diffuse_reflectance_exact, diffuse_reflectance_fit, fresnel_dielectric, fresnel_transmittance,
};
use sss_kernel::hybrid::{isotropic_weight, rda};
use sss_kernel::phase::{
    hg_eval, hg_eval_from_ends, hg_eval_one_minus_cos, invert_hg_cos, sample_hg_cos,
};
use sss_kernel::DiffuseFresnel;
use sss_spec_tests::budgets::{Tracker, BUDGETS};
use sss_spec_tests::golden::{Row, Table};

macro_rules! table {
    ($file:literal) => {
        Table::parse($file, include_str!(concat!("../reference/", $file)))
    };
}

fn all_tables() -> Vec<Table> {
    vec![
        table!("golden_medium.csv"),
        table!("golden_hg_eval.csv"),
        table!("hg_quantiles.csv"),
        table!("golden_free_flight.csv"),
        table!("golden_fresnel.csv"),
        table!("golden_f_dr.csv"),
        table!("golden_rd.csv"),
        table!("golden_rd_ring.csv"),
        table!("golden_rd_total.csv"),
        table!("golden_rda.csv"),
        table!("golden_source.csv"),
        table!("golden_radius.csv"),
        table!("golden_sample_radius.csv"),
        table!("golden_w_iso.csv"),
    ]
}

/// The regression cases: rows of the tables that pin down an edge, each with its reason.
/// Every one must be present in its table (with the same reason in its `reason` column),
/// and every row with a `case` must be listed here.
const REGRESSIONS: &[(&str, &str)] = &[
    // golden_medium.csv
    ("golden_medium.csv", "ratio1"), // alpha' = 1/2: strong absorption, sigma_tr l' = 1.22
    ("golden_medium.csv", "dense"),  // sigma_t = 1e4: lengths of 1e-4
    ("golden_medium.csv", "thin"),   // sigma_t = 1e-2: lengths of 1e2
    ("golden_medium.csv", "sa0"),    // sigma_a = 0: sigma_tr = 0 branch, z/(4 pi d^3)
    ("golden_medium.csv", "ss0"),    // sigma_s = 0: alpha' = 0, R_d = 0 everywhere
    ("golden_medium.csv", "eta08"),  // eta < 0.998: the F_dr fit is negative, clamped to 0
    ("golden_medium.csv", "eta5"),   // eta > 3.9: the fit exceeds 1, clamped to F_DR_MAX
    ("golden_medium.csv", "eta35"),  // F_dr = 0.976: A = 82 amplifies F_dr's rounding 40x
    ("golden_medium.csv", "exact13"), // DiffuseFresnel::Exact: the hemispherical integral
    ("golden_medium.csv", "exact08"), // DiffuseFresnel::Exact with eta < 1: no TIR
    ("golden_medium.csv", "gneg"),   // g < 0: sigma_s' = 1.7 sigma_s > sigma_t
    // golden_hg_eval.csv
    ("golden_hg_eval.csv", "g0_iso"), // g = 0: exactly 1/(4 pi) for every cos
    ("golden_hg_eval.csv", "g_limit_peak"), // g = G_LIMIT at cos = 1: the largest value, 4.5e13
    ("golden_hg_eval.csv", "g_limit_back"), // g = G_LIMIT at cos = -1: the smallest, 1.2e-9
    ("golden_hg_eval.csv", "g_neg_limit_peak"), // g = -G_LIMIT at cos = -1: backward peak
    ("golden_hg_eval.csv", "peak_from_ends"), // 1 - cos = 1e-12 at g = 0.999999: cos rounds to 1
    // golden_free_flight.csv
    ("golden_free_flight.csv", "xi0"),    // xi = 0: t = 0 exactly
    ("golden_free_flight.csv", "xi_max"), // xi = 1 - 2^-24: the longest flight, 24 ln 2
    ("golden_free_flight.csv", "xi_min"), // xi = 2^-24: log1p keeps the digits 1 - xi rounds
    // golden_fresnel.csv
    ("golden_fresnel.csv", "matched_grazing"), // eta = 1 at grazing: F_r = 0, not 0/0
    ("golden_fresnel.csv", "grazing_in"),      // eta > 1, cos_i = 0: F_r = 1 (grazing)
    ("golden_fresnel.csv", "tir"),             // eta = 0.8, cos_i = 0.3 < cos_c: TIR
    ("golden_fresnel.csv", "normal"),          // normal incidence: ((eta-1)/(eta+1))^2
    ("golden_fresnel.csv", "near_matched"),    // eta = 1.0001: F_r = 2.5e-9, r_s, r_p cancel
    ("golden_fresnel.csv", "critical_below"),  // one ulp inside the critical cosine: TIR
    ("golden_fresnel.csv", "critical_above"),  // one ulp outside it: F_r = 0.998, steep
    // golden_f_dr.csv
    ("golden_f_dr.csv", "eta1"),          // eta = 1: fit 0.0016, exact 0
    ("golden_f_dr.csv", "fit_negative"),  // eta = 0.5: the fit is -3.6, clamped to 0
    ("golden_f_dr.csv", "fit_above_one"), // eta = 5: the fit is 1.07, clamped to F_DR_MAX
    // golden_rd.csv
    ("golden_rd.csv", "r0"),       // r = 0: z/d^3 with d = z
    ("golden_rd.csv", "r0_sa0"),   // r = 0 and sigma_a = 0: (1 + 0) e^0 / z^2
    ("golden_rd.csv", "far_tail"), // r = 100 l', absorbing: 6e-58 underflows f32 to 0, not NaN
    // golden_rd_ring.csv
    ("golden_rd_ring.csv", "thin_ring"), // 1e-4 l' wide: the closed form cancels, the kernel's must not
    ("golden_rd_ring.csv", "whole_plane"), // [0, inf): the ring integral is the total
    ("golden_rd_ring.csv", "empty_ring"), // r_a = r_b: exactly 0
    ("golden_rd_ring.csv", "tail_sa0"),  // sigma_tr = 0 tail: (z/2)/d_a, the slowest decay
    // golden_rda.csv
    ("golden_rda.csv", "min_depth_r0"), // z_ra = 1e-6 l', r = 0: the real term ~ 1/z^2 = 1e12
    ("golden_rda.csv", "z_mfp"),        // z_ra = l': R_da = R_d / alpha' (method §6's Choice)
    // golden_source.csv
    ("golden_source.csv", "sigma_tr0_r0"), // sigma_tr = 0, r = 0: z/(4 pi z^3), CDF 0
    ("golden_source.csv", "cdf_small"),    // r = 1e-8 z: CDF = 1e-16, expm1/log1p only
    // golden_radius.csv
    ("golden_radius.csv", "u1"), // u = 1 (xi = 0): r = 0 exactly
    ("golden_radius.csv", "sigma_tr0_far"), // sigma_tr = 0: d = z/u, r = 1e300
    ("golden_radius.csv", "deep"), // sigma_tr z = 1e18 > 1e17: tau = -ln u
    ("golden_radius.csv", "large_a_far"), // a e^a / u overflows f64; the log domain does not
    ("golden_radius.csv", "u_near_1"), // u = 1 - 1.1e-16: r = 1.5e-8, d - z must not cancel
    // golden_w_iso.csv
    ("golden_w_iso.csv", "ss0"), // sigma_s = 0: alpha' = 0, w_iso = 0
];

fn check_rows(table: &Table, tracker: &mut Tracker, mut f: impl FnMut(&Row, &mut Tracker)) {
    assert!(!table.is_empty(), "{} is empty", table.name());
    for row in table.rows() {
        f(&row, tracker);
    }
}

#[test]
fn regression_cases_are_listed_and_present() {
    let tables = all_tables();
    for &(file, case) in REGRESSIONS {
        let table = tables
            .iter()
            .find(|t| t.name() == file)
            .unwrap_or_else(|| panic!("no table {file}"));
        let row = table.rows().find(|r| r.case() == Some(case));
        let row = row.unwrap_or_else(|| panic!("{file}: regression case {case} missing"));
        assert!(
            !row.reason().is_empty(),
            "{file}: case {case} has no reason"
        );
    }
    for table in &tables {
        if table.name() == "hg_quantiles.csv" {
            continue; // the other generator's table has no case column
        }
        for row in table.rows() {
            if let Some(case) = row.case() {
                assert!(
                    REGRESSIONS.contains(&(table.name(), case)),
                    "{}: case {case} is not in REGRESSIONS",
                    row.location()
                );
            }
        }
    }
}

#[test]
fn every_budget_is_used_by_a_table() {
    // Run every table check into one tracker and see which budgets it used.
    let mut tracker = Tracker::new();
    medium_checks(&mut tracker);
    hg_checks(&mut tracker);
    flight_checks(&mut tracker);
    fresnel_checks(&mut tracker);
    dipole_checks(&mut tracker);
    source_checks(&mut tracker);
    let used: Vec<&str> = tracker.functions().collect();
    for budget in BUDGETS {
        assert!(
            used.contains(&budget.function),
            "budget {} is used by no table",
            budget.function
        );
    }
}

fn medium_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_medium.csv"), tracker, |row, t| {
        let m = row.medium();
        let label = row.label();
        let derived = [
            ("sigma_t", m.sigma_t()),
            ("albedo", m.albedo()),
            ("reduced_sigma_s", m.reduced_sigma_s()),
            ("reduced_sigma_t", m.reduced_sigma_t()),
            ("reduced_albedo", m.reduced_albedo()),
            ("transport_mfp", m.transport_mfp()),
            ("sigma_tr", m.sigma_tr()),
        ];
        for (column, got) in derived {
            t.check(
                "medium.derived",
                f64::from(got),
                row.value(column),
                &format!("{label} {column}"),
            );
        }
        for (column, got) in [
            ("mean_free_path", m.mean_free_path()),
            ("diffusion_coefficient", m.diffusion_coefficient()),
        ] {
            t.check(
                "medium.rounded_twice",
                f64::from(got),
                row.value(column),
                &format!("{label} {column}"),
            );
        }
        let f_dr = match m.diffuse_fresnel() {
            DiffuseFresnel::Fit => "f_dr.fit",
            DiffuseFresnel::Exact => "f_dr.exact",
        };
        t.check(
            f_dr,
            f64::from(m.diffuse_fresnel_reflectance()),
            row.value("f_dr"),
            &format!("{label} f_dr"),
        );
        t.check(
            "medium.boundary_a",
            f64::from(m.boundary_a()),
            row.value("boundary_a"),
            &format!("{label} A"),
        );
    });
}

#[test]
fn medium_derived_quantities() {
    let mut tracker = Tracker::new();
    medium_checks(&mut tracker);
    tracker.finish("golden_medium.csv");
}

fn hg_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_hg_eval.csv"), tracker, |row, t| {
        let g = row.f32_bits("g_bits");
        let x = row.f32_bits("x_bits");
        let (function, got) = match row.str("form") {
            "cos" => ("hg_eval", hg_eval(g, x)),
            "one_minus_cos" => ("hg_eval_one_minus_cos", hg_eval_one_minus_cos(g, x)),
            "one_plus_cos" => ("hg_eval_from_ends", hg_eval_from_ends(g, 2.0 - x, x)),
            other => panic!("{}: form {other}", row.location()),
        };
        t.check(
            function,
            f64::from(got),
            row.value("pdf"),
            &format!("{} g={g:e} x={x:e}", row.label()),
        );
    });
    // The other generator's quantile table (hg_reference.py), reused.
    check_rows(&table!("hg_quantiles.csv"), tracker, |row, t| {
        let g = row.f32_bits("g_bits_hex");
        let xi = row.f32_bits("xi_bits_hex");
        let label = format!("{} g={g:e} xi={xi:e}", row.location());
        let s = sample_hg_cos(g, xi);
        t.check(
            "sample_hg_cos.cos_theta",
            f64::from(s.cos_theta),
            row.value("cos_ref"),
            &label,
        );
        t.check(
            "sample_hg_cos.ends",
            f64::from(s.one_minus_cos),
            row.value("one_minus_cos_ref"),
            &format!("{label} a"),
        );
        t.check(
            "sample_hg_cos.ends",
            f64::from(s.one_plus_cos),
            row.value("one_plus_cos_ref"),
            &format!("{label} b"),
        );
        t.check(
            "sample_hg_cos.sin2_theta",
            f64::from(s.sin2_theta),
            row.value("sin2_ref"),
            &label,
        );
        t.check(
            "sample_hg.pdf",
            f64::from(hg_eval_from_ends(g, s.one_minus_cos, s.one_plus_cos)),
            row.value("pdf_ref"),
            &label,
        );
        let cos_f32 = row.f32_bits("cos_f32_bits_hex");
        t.check(
            "invert_hg_cos",
            f64::from(invert_hg_cos(g, cos_f32)),
            row.value("xi_at_cos_f32"),
            &format!("{label} cos={cos_f32:e}"),
        );
    });
}

#[test]
fn henyey_greenstein() {
    let mut tracker = Tracker::new();
    hg_checks(&mut tracker);
    tracker.finish("golden_hg_eval.csv, hg_quantiles.csv");
}

fn flight_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_free_flight.csv"), tracker, |row, t| {
        let sigma_t = row.f32_bits("sigma_t_bits");
        let xi = row.f32_bits("xi_bits");
        t.check(
            "sample_free_flight",
            f64::from(sample_free_flight(sigma_t, xi)),
            row.value("t"),
            &format!("{} sigma_t={sigma_t:e} xi={xi:e}", row.label()),
        );
    });
}

#[test]
fn free_flight() {
    let mut tracker = Tracker::new();
    flight_checks(&mut tracker);
    tracker.finish("golden_free_flight.csv");
}

fn fresnel_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_fresnel.csv"), tracker, |row, t| {
        let eta = row.f32_bits("eta_bits");
        let cos_i = row.f32_bits("cos_i_bits");
        let label = format!("{} eta={eta:e} cos_i={cos_i:e}", row.label());
        let terms = fresnel_dielectric(eta, cos_i);
        let want = row.value("reflectance");
        t.check(
            "fresnel.reflectance",
            f64::from(terms.reflectance),
            want,
            &label,
        );
        t.check(
            "fresnel.cos_t",
            f64::from(terms.cos_t),
            row.value("cos_t"),
            &label,
        );
        t.check(
            "fresnel.transmittance",
            f64::from(fresnel_transmittance(eta, cos_i)),
            1.0 - want,
            &label,
        );
    });
    check_rows(&table!("golden_f_dr.csv"), tracker, |row, t| {
        let eta = row.f32_bits("eta_bits");
        let label = format!("{} eta={eta:e}", row.label());
        t.check(
            "f_dr.fit",
            f64::from(diffuse_reflectance_fit(eta)),
            row.value("fit"),
            &label,
        );
        t.check(
            "f_dr.exact",
            f64::from(diffuse_reflectance_exact(eta)),
            row.value("exact"),
            &label,
        );
    });
}

#[test]
fn fresnel() {
    let mut tracker = Tracker::new();
    fresnel_checks(&mut tracker);
    tracker.finish("golden_fresnel.csv, golden_f_dr.csv");
}

fn dipole_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_rd.csv"), tracker, |row, t| {
        let dipole = Dipole::new(&row.medium());
        let r = row.f32_bits("r_bits");
        t.check(
            "rd",
            f64::from(dipole.rd(r)),
            row.value("rd"),
            &format!("{} r={r:e}", row.label()),
        );
    });
    check_rows(&table!("golden_rd_ring.csv"), tracker, |row, t| {
        let dipole = Dipole::new(&row.medium());
        let (r_a, r_b) = (row.f32_bits("r_a_bits"), row.f32_bits("r_b_bits"));
        t.check(
            "rd_ring",
            dipole.rd_ring(r_a, r_b),
            row.value("ring"),
            &format!("{} [{r_a:e}, {r_b:e})", row.label()),
        );
    });
    check_rows(&table!("golden_rd_total.csv"), tracker, |row, t| {
        let dipole = Dipole::new(&row.medium());
        t.check(
            "rd_total",
            dipole.rd_total(),
            row.value("rd_total"),
            &row.label(),
        );
        t.check(
            "pair_total",
            dipole.pair().total(),
            row.value("pair_total"),
            &row.label(),
        );
    });
    check_rows(&table!("golden_rda.csv"), tracker, |row, t| {
        let dipole = Dipole::new(&row.medium());
        let (z, r) = (row.f32_bits("z_ra_bits"), row.f32_bits("r_bits"));
        t.check(
            "rda",
            f64::from(rda(&dipole, r, z)),
            row.value("rda"),
            &format!("{} z_ra={z:e} r={r:e}", row.label()),
        );
    });
    check_rows(&table!("golden_sample_radius.csv"), tracker, |row, t| {
        let dipole = Dipole::new(&row.medium());
        let (xt, xr) = (row.f32_bits("xi_term_bits"), row.f32_bits("xi_radius_bits"));
        let label = format!("{} xi_term={xt:e} xi_radius={xr:e}", row.label());
        let s = dipole.sample_radius(xt, xr);
        let term = match s.term {
            DipoleTerm::Real => "real",
            DipoleTerm::Virtual => "virtual",
        };
        if term != row.str("term") {
            t.fail(format!(
                "sample_radius: {label}: term {term}, want {}",
                row.str("term")
            ));
        }
        t.check(
            "sample_radius",
            f64::from(s.radius),
            row.value("radius"),
            &label,
        );
    });
    check_rows(&table!("golden_w_iso.csv"), tracker, |row, t| {
        let m = row.medium();
        let w = row.f32_bits("weight_bits");
        t.check(
            "w_iso",
            f64::from(isotropic_weight(w, m.reduced_albedo())),
            row.value("w_iso"),
            &format!("{} w={w:e}", row.label()),
        );
    });
}

#[test]
fn dipole_of_media() {
    let mut tracker = Tracker::new();
    dipole_checks(&mut tracker);
    tracker.finish(
        "golden_rd.csv, golden_rd_ring.csv, golden_rd_total.csv, golden_rda.csv, \
         golden_sample_radius.csv, golden_w_iso.csv",
    );
}

fn source_checks(tracker: &mut Tracker) {
    check_rows(&table!("golden_source.csv"), tracker, |row, t| {
        let s = row.f64_bits("sigma_tr_bits");
        let z = row.f64_bits("z_bits");
        let r = row.f64_bits("r_bits");
        let r_b = row.f64_bits("r_b_bits");
        let label = format!("{} sigma_tr={s:e} z={z:e} r={r:e}", row.label());
        t.check(
            "source_term",
            source_term(s, z, r),
            row.value("term"),
            &label,
        );
        t.check(
            "source_ring",
            source_ring(s, z, r, r_b),
            row.value("ring"),
            &format!("{label} r_b={r_b:e}"),
        );
        t.check("source_cdf", source_cdf(s, z, r), row.value("cdf"), &label);
        t.check(
            "source_ccdf",
            source_ccdf(s, z, r),
            row.value("ccdf"),
            &label,
        );
    });
    check_rows(&table!("golden_radius.csv"), tracker, |row, t| {
        let s = row.f64_bits("sigma_tr_bits");
        let z = row.f64_bits("z_bits");
        let u = row.f64_bits("u_bits");
        t.check(
            "sample_source_radius",
            sample_source_radius(s, z, u),
            row.value("radius"),
            &format!("{} sigma_tr={s:e} z={z:e} u={u:e}", row.label()),
        );
    });
}

#[test]
fn source_terms_at_f64_inputs() {
    let mut tracker = Tracker::new();
    source_checks(&mut tracker);
    tracker.finish("golden_source.csv, golden_radius.csv");
}
