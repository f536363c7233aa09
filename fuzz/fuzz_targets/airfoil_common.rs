// Any text as an airfoil file of one format: an error naming the file, or a table whose
// lookups are finite everywhere; never a panic. (Included by the per-format targets and by
// tests/fuzz_corpus.rs, which replays their corpora.)
use std::path::Path;

use vbm::airfoil::format::{parse, Format};

pub fn check(data: &[u8], format: Format) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse(text, Path::new("fuzz.txt"), format) {
        Err(e) => assert!(e.to_string().contains("fuzz.txt"), "{e}"),
        Ok(airfoil) => {
            for alpha in [-200.0, -180.0, -90.0, -10.0, 0.0, 7.3, 90.0, 180.0, 1e6] {
                for (re, mach) in [(0.0, 0.0), (1e5, 0.3), (1e9, 2.0), (-1.0, -1.0)] {
                    let c = airfoil.lookup_deg(alpha, re, mach);
                    assert!(
                        c.cl.is_finite() && c.cd.is_finite(),
                        "{alpha} {re} {mach}: {c:?}"
                    );
                }
            }
        }
    }
}
