//! The README's tables of defaults are the configuration's own: each is the block between
//! `<!-- defaults: NAME -->` and `<!-- end defaults -->`, and must equal what the code gives
//! (`fivebar::commands::common::defaults_tables`, which the help text reads too). After changing
//! a default or a description, rewrite them with `FIVEBAR_BLESS=1 cargo test --release --test
//! readme`.

use std::path::Path;

fn block(readme: &str, name: &str) -> Option<(usize, usize)> {
    let open = format!("<!-- defaults: {name} -->\n");
    let start = readme.find(&open)? + open.len();
    let end = start + readme[start..].find("<!-- end defaults -->")?;
    Some((start, end))
}

#[test]
fn the_readme_tables_of_defaults_are_the_configurations_own() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let mut readme = std::fs::read_to_string(&path).expect("README.md");
    let bless = std::env::var_os("FIVEBAR_BLESS").is_some();
    for (name, table) in fivebar::commands::common::defaults_tables() {
        let (start, end) = block(&readme, name)
            .unwrap_or_else(|| panic!("README.md has no block <!-- defaults: {name} -->"));
        if bless {
            readme.replace_range(start..end, &table);
        } else {
            assert_eq!(
                &readme[start..end],
                table,
                "README.md's defaults of {name} differ from the code's; rewrite them with \
                 FIVEBAR_BLESS=1 cargo test --release --test readme"
            );
        }
    }
    if bless {
        std::fs::write(&path, readme).expect("write README.md");
    }
    // The tables name real defaults: spot checks against the published set-up (stage2-jump.md
    // §8.3: σ0 0.1, λ 8, seed 5, λ1 0.55) and the README's prose (explore-refine with λ 16 and
    // the quarter-step confirmation, in 40 000 evaluations; docs/search.md).
    let [(_, optimize), (_, front)] = fivebar::commands::common::defaults_tables();
    for row in [
        "| `--sigma0` | `0.1` | same |",
        "| `--popsize` | `16` | `8` |",
        "| `--seed` | `5` | same |",
        "| `--lambda-distance` | `0.55` | same |",
        "| `--restarts` | `explore-refine` | `none` |",
        "| `--confirm-timestep` | `true` | `false` |",
        "| `--max-evals` | `40000` | `0` |",
        "| `--max-generations` | `1000` | same |",
        "| `--front-share` | `0.2` | `0` |",
        "| `--schedule` | `halving` | same |",
        "| `--scan` | `coarse` | same |",
    ] {
        assert!(optimize.contains(row), "{row} not in\n{optimize}");
    }
    assert!(front.contains("| `--max-evals` | `8000` |"), "{front}");
}
