//! Every shipped airfoil file loads, holds the Re/Mach coverage the project promises, records
//! its XFOIL settings, round-trips exactly and is physically sane at Re ≈ 1e6, low Mach. The
//! rotorcraft sections (NACA 0012, 23012) cover Re 1e5–5e6 and M 0–0.7; the small-propeller
//! one (NACA 4412) Re 5e4–4e5 at M = 0, checked at its highest Re.

use std::path::{Path, PathBuf};

use vbm::airfoil::format::{self, c81, own};
use vbm::airfoil::{summarize, Airfoil};

/// True for the small-propeller section: low Reynolds numbers, incompressible.
fn small_propeller(a: &Airfoil) -> bool {
    a.name().contains("4412")
}

/// The Reynolds number its sanity is checked at.
fn reference_reynolds(a: &Airfoil) -> f64 {
    if small_propeller(a) {
        4e5
    } else {
        1e6
    }
}

fn shipped() -> Vec<(PathBuf, Airfoil)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 2,
        "expected at least NACA 0012 and one cambered section in {dir:?}"
    );
    files
        .into_iter()
        .map(|p| {
            let a = format::load(&p, None).unwrap_or_else(|e| panic!("{e}"));
            (p, a)
        })
        .collect()
}

#[test]
fn shipped_files_cover_reynolds_and_mach_and_record_xfoil_settings() {
    for (path, a) in shipped() {
        let mut res: Vec<f64> = a.cl().curves().map(|c| c.reynolds.unwrap()).collect();
        let mut machs: Vec<f64> = a.cl().curves().map(|c| c.mach.unwrap()).collect();
        for v in [&mut res, &mut machs] {
            v.sort_by(|x, y| x.partial_cmp(y).unwrap());
            v.dedup();
        }
        if small_propeller(&a) {
            assert!(
                res.len() >= 3 && res[0] <= 5e4 && *res.last().unwrap() >= 4e5,
                "{path:?}: Re {res:?}"
            );
            assert_eq!(machs, [0.0], "{path:?}: M {machs:?}");
        } else {
            assert!(
                res.len() >= 3 && res[0] <= 1e5 && *res.last().unwrap() >= 5e6,
                "{path:?}: Re {res:?}"
            );
            assert!(
                machs.len() >= 4 && machs[0] == 0.0 && *machs.last().unwrap() <= 0.8,
                "{path:?}: M {machs:?}"
            );
        }
        let p = a.provenance();
        assert!(p.source.starts_with("XFOIL 6.99"), "{path:?}: {}", p.source);
        for key in ["ncrit", "panels", "iterations"] {
            assert!(p.settings.contains_key(key), "{path:?} lacks setting {key}");
        }
        assert!(p.post_stall.is_some());
        assert_eq!(
            p.tables.len(),
            res.len() * machs.len(),
            "{path:?}: one origin record per table"
        );
        for curve in a
            .cl()
            .curves()
            .chain(a.cd().curves())
            .chain(a.cm().unwrap().curves())
        {
            assert!(
                curve.is_full_circle(),
                "{path:?}: a curve does not span ±180°"
            );
            assert_eq!(
                curve.value[0],
                curve.value[curve.value.len() - 1],
                "{path:?}: not periodic"
            );
        }
    }
}

#[test]
fn shipped_files_are_physically_sane_at_re_1e6_low_mach() {
    for (path, a) in shipped() {
        let re = reference_reynolds(&a);
        let s = summarize(&a)
            .into_iter()
            .find(|s| s.reynolds == Some(re) && s.mach == Some(0.0))
            .unwrap();
        assert!(
            (5.5..=7.5).contains(&s.lift_slope_per_rad),
            "{path:?}: lift slope {}",
            s.lift_slope_per_rad
        );
        assert!(
            (0.004..=0.02).contains(&s.cd_min.0),
            "{path:?}: Cd_min {:?}",
            s.cd_min
        );
        assert!(
            (1.0..=1.8).contains(&s.cl_max.0),
            "{path:?}: Cl_max {:?}",
            s.cl_max
        );
        if a.name().contains("0012") {
            assert!(
                s.cl_at_zero.abs() < 1e-3,
                "{path:?}: symmetric section Cl(0) = {}",
                s.cl_at_zero
            );
            let up = a.lookup_deg(6.0, 1e6, 0.0);
            let down = a.lookup_deg(-6.0, 1e6, 0.0);
            assert!(
                (up.cl + down.cl).abs() < 2e-3 && (up.cd - down.cd).abs() < 2e-4,
                "{path:?}: not symmetric"
            );
        } else {
            assert!(
                s.cl_at_zero > 0.05,
                "{path:?}: cambered section Cl(0) = {}",
                s.cl_at_zero
            );
        }
    }
}

#[test]
fn shipped_files_round_trip_exactly_and_convert_to_c81() {
    for (path, a) in shipped() {
        let text = own::write(&a);
        let stored = std::fs::read_to_string(&path).unwrap();
        let first_difference = text
            .lines()
            .zip(stored.lines())
            .enumerate()
            .find(|(_, (w, s))| w != s);
        if let Some((i, (rewritten, stored))) = first_difference {
            panic!("{path:?} is not in canonical form: line {} is {stored:?}, rewriting gives {rewritten:?}", i + 1);
        }
        assert_eq!(
            text.len(),
            stored.len(),
            "{path:?} is not in canonical form"
        );
        let b = own::read(&text, &path).unwrap();
        assert_eq!(a.to_curves(), b.to_curves());
        // C81 holds one Re and ≤ 99 angles: written at Re = 1e6 on the rotor grid (77 angles,
        // 1° steps over ±20°), since the XFOIL grids hold more.
        let options = c81::WriteOptions {
            reynolds: Some(1e6),
            alpha_deg: None,
        };
        let text = c81::write(&a, &options).unwrap();
        let c = c81::read(&text, Path::new("converted.c81")).unwrap();
        assert_eq!(
            c.cl().curves().next().unwrap().alpha_deg,
            &c81::rotor_alpha_grid()[..]
        );
        // At grid angles and tabulated Mach numbers the C81 values are the table's, to 7 digits.
        let (x, y) = (a.lookup_deg(4.0, 1e6, 0.3), c.lookup_deg(4.0, 1e6, 0.3));
        assert!(
            (x.cl - y.cl).abs() < 1e-4 && (x.cd - y.cd).abs() < 1e-5,
            "{x:?} vs {y:?}"
        );
        let err = c81::write(&a, &c81::WriteOptions::default()).unwrap_err();
        assert!(err.contains("Reynolds"), "{err}");
    }
}
