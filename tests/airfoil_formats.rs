//! Airfoil file readers and writers: valid fixtures, every kind of malformed input (with the
//! file and line the error must name), and exact round trips.

use std::path::{Path, PathBuf};

use vbm::airfoil::format::{self, c81, fluent_dat, openfoam, own, xfoil, Format};
use vbm::airfoil::{Airfoil, Curve, Provenance};
use vbm::Error;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/airfoils")
        .join(name)
}

fn read(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).unwrap()
}

/// Asserts a parse error at `line` whose message contains `needle`, and that the message
/// names the file.
fn assert_parse_error<T>(result: vbm::Result<T>, file: &str, line: usize, needle: &str) {
    match result {
        Err(e @ Error::Parse { .. }) => {
            let Error::Parse {
                line: got,
                ref message,
                ..
            } = e
            else {
                unreachable!()
            };
            let text = e.to_string();
            assert_eq!(got, line, "wrong line in: {text}");
            assert!(
                message.contains(needle),
                "message {message:?} lacks {needle:?}"
            );
            assert!(text.starts_with(&format!("{file}:{line}: ")), "{text}");
        }
        Err(other) => panic!("expected a parse error at line {line}, got: {other}"),
        Ok(_) => panic!("expected a parse error at line {line}, got a table"),
    }
}

fn deg(a: &Airfoil, alpha: f64, re: f64, m: f64) -> (f64, f64, f64) {
    let s = a.lookup_deg(alpha, re, m);
    (s.cl, s.cd, a.cm_deg(alpha, re, m).0)
}

// ---------------------------------------------------------------- C81

#[test]
fn c81_reads_continuation_lines_merged_numbers_crlf_and_separate_grids() {
    let a = format::load(&fixture("sample.c81"), None).unwrap();
    assert_eq!(a.name(), "SAMPLE C81 SECTION");
    assert!(!a.cl().depends_on_reynolds());
    // Cl: 10 Mach numbers (the 10th on a continuation line), 5 angles.
    let cl: Vec<_> = a.cl().curves().collect();
    assert_eq!(cl.len(), 10);
    assert_eq!(cl[9].mach, Some(0.9));
    assert_eq!(cl[9].alpha_deg, &[-180.0, -10.0, 0.0, 10.0, 180.0]);
    // "10.0000-1.0000-1.1000...": numbers that run into each other, and the continuation value.
    assert_eq!(cl[0].value[3], -1.0);
    assert_eq!(cl[1].value[3], -1.1);
    assert_eq!(cl[9].value[3], -1.9);
    // Cd and Cm have their own Mach lists and α grids.
    let cd: Vec<_> = a.cd().curves().collect();
    assert_eq!(
        cd.iter().map(|c| c.mach.unwrap()).collect::<Vec<_>>(),
        vec![0.0, 0.5, 0.8]
    );
    assert_eq!(cd[0].alpha_deg, &[-180.0, 0.0, 10.0, 180.0]);
    let cm: Vec<_> = a.cm().unwrap().curves().collect();
    assert_eq!(cm.len(), 2);
    assert_eq!(cm[1].value, &[0.0, -0.1934, 0.0]);
    // Lookups at nodes are exact; Cl at Mach 0.45, α = 10° is the average of 0.4 and 0.5.
    assert_eq!(deg(&a, 10.0, 1e6, 0.8).0, -1.8);
    assert_eq!(deg(&a, 10.0, 1e6, 0.8).1, 0.038);
    assert_eq!(deg(&a, 0.0, 1e6, 0.7).2, -0.1934);
    let (cl_mid, _, _) = deg(&a, 10.0, 1e6, 0.45);
    assert!((cl_mid - (-1.45)).abs() < 1e-12, "{cl_mid}");
}

#[test]
fn c81_malformed_inputs_name_file_and_line() {
    let path = fixture("sample.c81");
    let file = path.display().to_string();
    let text = read("sample.c81");
    let lines: Vec<&str> = text.split("\r\n").collect();
    let join = |l: &[&str]| l.join("\r\n");

    // Truncated: the file ends inside the Cd block.
    assert_parse_error(
        c81::read(&join(&lines[..16]), &path),
        &file,
        17,
        "ends before",
    );
    // Wrong counts: the header promises 6 Cl angles; the 6th Cl row would be the Cd Mach line,
    // whose α field is blank.
    let mut wrong = lines.clone();
    let header = wrong[0].replace("10 5 3 4", "10 6 3 4");
    wrong[0] = &header;
    assert_parse_error(c81::read(&join(&wrong), &path), &file, 14, "not a number");
    // Non-numeric field: the 3rd value of the α = -10 row.
    let mut bad = lines.clone();
    let row = bad[5].replacen(" 1.1000", " 1.1x00", 1);
    bad[5] = &row;
    assert_parse_error(c81::read(&join(&bad), &path), &file, 6, "value 2 of 10");
    // Non-monotonic α: swap the α of the rows at -10 and 0.
    let mut swapped = lines.clone();
    let r1 = swapped[7].replacen("  .0000", "-20.000", 1);
    swapped[7] = &r1;
    assert_parse_error(
        c81::read(&join(&swapped), &path),
        &file,
        8,
        "does not increase",
    );
    // A line that is too short: the continuation line of the first Cl row loses its value.
    let mut short = lines.clone();
    short[4] = "       ";
    assert_parse_error(c81::read(&join(&short), &path), &file, 5, "missing");
    // A header without counts.
    assert_parse_error(
        c81::read("JUST A NAME\n", &path),
        &file,
        1,
        "six 2-digit counts",
    );
}

#[test]
fn c81_write_read_write_is_identical_and_exact_for_representable_values() {
    let a = format::load(&fixture("sample.c81"), None).unwrap();
    let text = c81::write(&a, &c81::WriteOptions::default()).unwrap();
    let b = c81::read(&text, Path::new("written.c81")).unwrap();
    assert_eq!(
        a.to_curves(),
        b.to_curves(),
        "values of 4 decimals come back exactly"
    );
    let again = c81::write(&b, &c81::WriteOptions::default()).unwrap();
    assert_eq!(text, again);
}

#[test]
fn c81_field_formatting_keeps_seven_characters() {
    for (v, s) in [
        (0.123456789, ".123457"),
        (-0.123456789, "-.12346"),
        (-180.0, "-180."),
        (12.5, "12.5"),
        (0.0, "0."),
        (1.5e9, "1.50e9"),
    ] {
        assert_eq!(c81::format_field(v), s);
        assert!(c81::format_field(v).len() <= 7);
    }
}

// ---------------------------------------------------------------- XFOIL

#[test]
fn xfoil_polar_found_by_content_with_re_mantissa_and_exponent() {
    let path = fixture("sample_xfoil66.pol");
    let polar = xfoil::read_polar(&read("sample_xfoil66.pol"), &path).unwrap();
    assert_eq!(polar.name, "NACA 0012");
    assert_eq!(polar.version.as_deref(), Some("6.96"));
    assert_eq!(polar.reynolds, Some(3.0e6));
    assert_eq!(polar.mach, 0.0);
    assert_eq!(polar.ncrit, Some(9.0));
    let alphas: Vec<f64> = polar.rows.iter().map(|r| r.alpha_deg).collect();
    assert_eq!(alphas, vec![-2.0, 0.0, 2.0], "rows are sorted by alpha");
    assert_eq!(polar.rows[2].cl, 0.22);
    assert_eq!(polar.rows[0].cd, 0.006);

    // The same data with leading junk lines and extra blank lines still parses.
    let shifted = format!("junk\n\n\n{}", read("sample_xfoil66.pol"));
    let again = xfoil::read_polar(&shifted, &path).unwrap();
    assert_eq!(
        again.rows,
        polar
            .rows
            .iter()
            .map(|r| xfoil::PolarRow {
                line: r.line + 3,
                ..*r
            })
            .collect::<Vec<_>>()
    );
}

#[test]
fn xfoil_699_polar_with_extra_columns_and_cpmin() {
    let text = "\n       XFOIL         Version 6.99\n\n Calculated polar for: NACA 23012\n\n \
        1 1 Reynolds number fixed          Mach number fixed\n\n xtrf =   1.000 (top)        1.000 (bottom)\n \
        Mach =   0.300     Re =     0.500 e 6     Ncrit =   9.000  9.000\n\n   \
        alpha    CL        CD       CDp       CM      Cpmin   Top_Xtr  Bot_Xtr  Top_Itr  Bot_Itr\n  \
        ------ -------- --------- --------- -------- -------- -------- -------- -------- --------\n   \
        1.000   0.2400   0.00700   0.00200  -0.0100  -0.6000   0.5000   0.8000  30.0000 170.0000\n";
    let polar = xfoil::read_polar(text, Path::new("p.pol")).unwrap();
    assert_eq!(polar.reynolds, Some(5.0e5));
    assert_eq!(polar.mach, 0.3);
    assert_eq!(polar.rows[0].cm, -0.01);
    assert_eq!(polar.rows[0].cp_min, Some(-0.6));
}

#[test]
fn xfoil_malformed_inputs_name_file_and_line() {
    let path = fixture("sample_xfoil66.pol");
    let file = path.display().to_string();
    let text = read("sample_xfoil66.pol");
    let lines: Vec<&str> = text.lines().collect();
    let parse = |t: String| xfoil::read_polar(&t, &path);
    // Truncated before the column names.
    assert_parse_error(parse(lines[..9].join("\n")), &file, 9, "no column header");
    // Truncated inside a row: too few numbers.
    let cut = format!("{}\n   1.000   0.1100", lines[..13].join("\n"));
    assert_parse_error(parse(cut), &file, 14, "expected 7 numbers");
    // Non-numeric field.
    let bad = text.replace("0.00550", "0.0O550");
    assert_parse_error(parse(bad), &file, 14, "not a row of numbers");
    // The same α twice with different values.
    let dup = text.replace("  -2.000  -0.2200", "   2.000  -0.2200");
    assert_parse_error(parse(dup), &file, 15, "appears twice");
    // Missing the dashed separator.
    let no_dash = text.replace(
        "  ------ -------- --------- --------- -------- -------- --------",
        "  nothing",
    );
    assert_parse_error(parse(no_dash), &file, 12, "dashed separator");
    // No Mach/Re line.
    let no_re = text.replace(
        " Mach =   0.000     Re =     3.000 e 6     Ncrit =   9.000",
        "",
    );
    assert_parse_error(parse(no_re), &file, 11, "Mach = ... Re =");
}

#[test]
fn xfoil_assembly_merges_sweeps_and_reports_what_did_not_converge() {
    let path = fixture("sample_xfoil66.pol");
    let text = read("sample_xfoil66.pol");
    let up = xfoil::read_polar(&text, &path).unwrap();
    let mut down = up.clone();
    down.rows.retain(|r| r.alpha_deg < 0.0);
    let assembly = xfoil::Assembly {
        name: Some("test".into()),
        sweep: Some((-4.0, 4.0, 1.0)),
        drop_supersonic: true,
        post_stall: None,
        provenance: Provenance::default(),
    };
    let (airfoil, report) =
        xfoil::assemble(&[(path.clone(), up), (path.clone(), down)], &assembly).unwrap();
    assert_eq!(
        report.not_converged,
        vec![(Some(3e6), 0.0, vec![-4.0, -3.0, -1.0, 1.0, 3.0, 4.0])]
    );
    assert_eq!(
        airfoil.provenance().tables[0].data_alpha_deg,
        Some([-2.0, 2.0])
    );
    assert_eq!(airfoil.provenance().source, "XFOIL 6.96");
}

#[test]
fn xfoil_sonic_cp_matches_the_isentropic_relation() {
    // Cp* = 2/(γM²)·[((2 + (γ−1)M²)/(γ+1))^(γ/(γ−1)) − 1]; tabulated values (γ = 1.4):
    // M = 0.5: −2.1334, M = 0.7: −0.7790, M = 0.8: −0.4346.
    for (m, expected) in [(0.5, -2.1334), (0.7, -0.7790), (0.8, -0.4346)] {
        assert!(
            (xfoil::sonic_cp(m) - expected).abs() < 5e-4,
            "M = {m}: {}",
            xfoil::sonic_cp(m)
        );
    }
    assert!((xfoil::sonic_cp(1.0)).abs() < 1e-15);
}

// ---------------------------------------------------------------- commercial VBM .dat

#[test]
fn dat_reads_tables_at_any_re_and_mach_with_comments() {
    let a = format::load(&fixture("sample.dat"), None).unwrap();
    assert_eq!(a.name(), "sample_section");
    let cl: Vec<_> = a.cl().curves().collect();
    assert_eq!(cl.len(), 2);
    assert_eq!((cl[0].reynolds, cl[0].mach), (Some(1e5), Some(0.1)));
    assert_eq!((cl[1].reynolds, cl[1].mach), (Some(1e6), Some(0.1)));
    assert_eq!(
        a.cd().curves().next().unwrap().value,
        &[0.022, 0.01, 0.2, 0.022]
    );
    // Linear in ln Re: at Re = √(1e5·1e6) the Cl at α = 0 is the mean of 0 and 0.1.
    let (cl0, _, _) = deg(&a, 0.0, (1e5f64 * 1e6).sqrt(), 0.1);
    assert!((cl0 - 0.05).abs() < 1e-12, "{cl0}");
}

#[test]
fn dat_malformed_inputs_name_file_and_line() {
    let path = fixture("sample.dat");
    let file = path.display().to_string();
    let text = read("sample.dat");
    let lines: Vec<&str> = text.lines().collect();
    let parse = |t: String| fluent_dat::read(&t, &path);
    assert_parse_error(
        parse(lines[..9].join("\n")),
        &file,
        9,
        "ends before row 4 of 5",
    );
    assert_parse_error(
        parse(text.replace("\n3\n", "\n4\n")),
        &file,
        26,
        "ends before table 4 of 4",
    );
    assert_parse_error(
        parse(text.replace("\n3\n", "\n2\n")),
        &file,
        20,
        "after the last of 2 tables",
    );
    assert_parse_error(
        parse(text.replace(" 5\n", " 6\n")),
        &file,
        12,
        "is the row count 6 right?",
    );
    assert_parse_error(
        parse(text.replace("       10.00  1.0000", "       10.00")),
        &file,
        10,
        "has one number",
    );
    assert_parse_error(
        parse(text.replace("-1.0000", "-1.O000")),
        &file,
        8,
        "not a number",
    );
    assert_parse_error(
        parse(text.replace("      -10.00 -1.0000", "      -190.00 -1.0000")),
        &file,
        8,
        "does not increase",
    );
    assert_parse_error(
        parse(text.replace("\ncd\n", "\ncx\n")),
        &file,
        12,
        "expected cl, cd or cm",
    );
}

// ---------------------------------------------------------------- OpenFOAM

#[test]
fn openfoam_lookup_profile_has_cd_before_cl() {
    let a = format::load(&fixture("sample_openfoam"), None).unwrap();
    assert_eq!(deg(&a, 10.0, 1e6, 0.3), (1.0, 0.02, 0.0));
    assert_eq!(deg(&a, -10.0, 1e6, 0.3), (-1.0, 0.02, 0.0));
    assert_eq!(deg(&a, 180.0, 1e6, 0.3), (0.0, 0.05, 0.0));
    assert!(!a.cl().depends_on_mach() && !a.cl().depends_on_reynolds());
    // A bare list without the dictionary.
    let bare = openfoam::read(
        "((-180 0.1 0) (0 0.01 0.2) (180 0.1 0))",
        Path::new("bare"),
        "bare",
    )
    .unwrap();
    assert_eq!(deg(&bare, 0.0, 1e6, 0.0), (0.2, 0.01, 0.0));
}

#[test]
fn openfoam_malformed_inputs_name_file_and_line() {
    let path = fixture("sample_openfoam");
    let file = path.display().to_string();
    let text = read("sample_openfoam");
    let parse = |t: String| openfoam::read(&t, &path, "p");
    assert_parse_error(
        parse(text.replace("(-10  0.02 -1.0)", "(-10  0.02)")),
        &file,
        10,
        "expected 3",
    );
    assert_parse_error(
        parse(text.replace("(0    0.01 0)", "(0    0.01 zero)")),
        &file,
        11,
        "not a number",
    );
    assert_parse_error(
        parse(text.replace("(10   0.02 1.0)", "(-20   0.02 1.0)")),
        &file,
        12,
        "does not increase",
    );
    let truncated: String = text.lines().take(11).collect::<Vec<_>>().join("\n");
    assert_parse_error(parse(truncated), &file, 11, "ends inside the data list");
}

// ---------------------------------------------------------------- vbm's own format

fn small_table() -> Airfoil {
    let curve = |re: f64, m: f64, scale: f64| Curve {
        reynolds: Some(re),
        mach: Some(m),
        alpha_deg: vec![-180.0, -10.0, 0.0, 0.1, 10.0, 180.0],
        value: vec![0.0, -1.1 * scale, 0.0, 0.011 * scale, 1.1 * scale, 0.0],
    };
    let cl = vec![
        curve(1e5, 0.0, 1.0),
        curve(1e5, 0.5, 1.2),
        curve(1e6, 0.0, 1.1),
        curve(1e6, 0.5, 1.3),
    ];
    let cd = vec![Curve {
        reynolds: Some(1e6),
        mach: Some(0.0),
        alpha_deg: vec![-180.0, 0.0, 180.0],
        value: vec![0.05, 1.0 / 3.0, 0.05],
    }];
    let provenance = Provenance {
        source: "hand-made".into(),
        notes: vec!["test".into()],
        ..Provenance::default()
    };
    Airfoil::new("small", cl, cd, Vec::new(), provenance).unwrap()
}

#[test]
fn own_format_round_trip_is_exact() {
    let a = small_table();
    let text = own::write(&a);
    let b = own::read(&text, Path::new("small.json")).unwrap();
    assert_eq!(a.to_curves(), b.to_curves());
    assert_eq!(a.name(), b.name());
    assert_eq!(a.provenance(), b.provenance());
    assert_eq!(own::write(&b), text);
    assert_eq!(Format::detect(&text), Format::Vbm);
}

#[test]
fn own_format_malformed_inputs_name_file_and_line() {
    let a = small_table();
    let text = own::write(&a);
    let path = Path::new("small.json");
    let file = "small.json";
    let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    // Truncated.
    let cut: String = text.lines().take(30).collect::<Vec<_>>().join("\n");
    assert_parse_error(own::read(&cut, path), file, 30, "EOF");
    // Non-numeric value.
    let l = line_of("[-10.0, -1.1]");
    assert_parse_error(
        own::read(&text.replacen("[-10.0, -1.1]", "[-10.0, \"x\"]", 1), path),
        file,
        l,
        "invalid type",
    );
    // Non-monotonic α, reported at the row that breaks the order.
    let l = line_of("[0.1, 0.011]");
    assert_parse_error(
        own::read(&text.replacen("[0.1, 0.011]", "[-0.1, 0.011]", 1), path),
        file,
        l,
        "does not increase",
    );
    // Wrong count in a row.
    let l = line_of("[0.1, 0.011]");
    assert_parse_error(
        own::read(&text.replacen("[0.1, 0.011]", "[0.1]", 1), path),
        file,
        l,
        "length 2",
    );
    // Unknown key, named with the valid ones.
    let l = line_of("\"mach\": 0.5");
    assert_parse_error(
        own::read(&text.replacen("\"mach\": 0.5", "\"mahc\": 0.5", 1), path),
        file,
        l,
        "unknown field `mahc`",
    );
}

#[test]
fn format_names_parse_and_unknown_names_list_the_valid_ones() {
    assert_eq!("c81".parse::<Format>(), Ok(Format::C81));
    let err = "csv".parse::<Format>().unwrap_err();
    assert!(err.contains("vbm, c81, xfoil, dat, openfoam"), "{err}");
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let err = format::load(Path::new("/no/such/airfoil.json"), None).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(
        err.to_string().starts_with("/no/such/airfoil.json: "),
        "{err}"
    );
}

/// Found by the `airfoil_c81` fuzz target: a wide-format header announcing 5.3e11 Mach numbers
/// made the reader reserve 4 GB before reading a single value. Counts from a file are never
/// trusted for an allocation; the file is simply too short.
#[test]
fn absurd_counts_are_errors_not_allocations() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz/c81_huge_count.c81");
    let text = std::fs::read_to_string(&path).unwrap();
    let error = format::parse(&text, &path, Format::C81).unwrap_err();
    assert!(error.to_string().contains("c81_huge_count.c81"), "{error}");
    let dat = "huge\n1\ncl\n1e6\n0.3\n4000000000\n0 0\n";
    let error = format::parse(dat, Path::new("huge.dat"), Format::FluentDat).unwrap_err();
    assert!(error.to_string().contains("huge.dat"), "{error}");
}

#[test]
fn a_polar_in_plain_columns_loads_as_users_have_it_in_degrees_or_radians() {
    // The shipped NACA 0012 (XFOIL) at Re = 1e6 and its lowest Mach number, written as a
    // QBlade/CCBlade user's polar: whitespace columns in degrees with an "Re" header, and
    // comma columns in radians with a named header; both read back to the table's values.
    let shipped = format::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("airfoils/naca0012.json"),
        None,
    )
    .unwrap();
    let curve = |k: usize| {
        let curves = shipped.to_curves();
        let lowest_mach = |c: &&Curve| c.reynolds == Some(1e6) && c.mach.unwrap_or(0.0) < 0.15;
        curves[k].iter().find(lowest_mach).unwrap().clone()
    };
    let (cl, cd) = (curve(0), curve(1));
    let mut degrees = String::from("NACA 0012, XFOIL\nRe = 1.0e6\n");
    let mut radians = String::from("# exported\nalpha_rad, cl, cd\n");
    for k in 0..cl.alpha_deg.len() {
        let a = cl.alpha_deg[k];
        let Some(j) = cd.alpha_deg.iter().position(|x| *x == a) else {
            continue;
        };
        let d = cd.value[j];
        degrees += &format!("{a:>10.4} {:>12.6} {:>12.6}\n", cl.value[k], d);
        radians += &format!("{},{},{}\n", a.to_radians(), cl.value[k], d);
    }
    let dir = std::env::temp_dir().join("vbm_columns_test");
    std::fs::create_dir_all(&dir).unwrap();
    for (text, unit) in [(&degrees, "degrees"), (&radians, "radians")] {
        let path = dir.join(format!("naca0012_{unit}.txt"));
        std::fs::write(&path, text).unwrap();
        assert_eq!(Format::detect(text), Format::Columns, "{unit}");
        let foil = format::load(&path, None).unwrap();
        assert!(
            foil.provenance().notes[0].contains(unit),
            "{:?}",
            foil.provenance()
        );
        for alpha in [-8.0, 0.0, 4.0, 10.0] {
            let (want, got) = (deg(&shipped, alpha, 1e6, 0.0), deg(&foil, alpha, 1e6, 0.0));
            assert!(
                (want.0 - got.0).abs() < 1e-6,
                "{unit} α {alpha}: Cl {got:?} vs {want:?}"
            );
            assert!(
                (want.1 - got.1).abs() < 1e-6,
                "{unit} α {alpha}: Cd {got:?} vs {want:?}"
            );
        }
    }
    // The degree table states its Reynolds number; the radian one has none.
    let at = |name: &str| {
        let foil = format::load(&dir.join(name), None).unwrap();
        foil.to_curves()[0][0].reynolds
    };
    assert_eq!(at("naca0012_degrees.txt"), Some(1e6));
    assert_eq!(at("naca0012_radians.txt"), None);
}
