//! `cargo xtask capi-header`: the C header of `crates/amble-capi`
//! (`include/amble.h`), generated with cbindgen from the crate's source and
//! its `cbindgen.toml`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The committed header, relative to the workspace root.
pub const HEADER: &str = "crates/amble-capi/include/amble.h";

/// The header as cbindgen generates it now.
pub fn generate(root: &Path) -> Result<String> {
    let dir = root.join("crates/amble-capi");
    let config_path = dir.join("cbindgen.toml");
    let config = cbindgen::Config::from_file(&config_path)
        .map_err(|e| anyhow::anyhow!("{}: {e}", config_path.display()))?;
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .context("cbindgen")?;
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).context("the generated header is not UTF-8")
}

/// Writes the header (or, with `check`, fails when the committed one
/// differs from the generated one).
pub fn run(root: &Path, check: bool) -> Result<()> {
    let path: PathBuf = root.join(HEADER);
    let header = generate(root)?;
    if check {
        let committed = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        if committed != header {
            bail!(
                "{} is not the header cbindgen generates from crates/amble-capi/src/lib.rs; run `cargo xtask capi-header`",
                path.display()
            );
        }
        println!("{} is up to date", path.display());
    } else {
        std::fs::write(&path, &header).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_committed_header_is_the_generated_one() {
        let root = crate::root();
        let committed = std::fs::read_to_string(root.join(super::HEADER)).expect("read amble.h");
        let generated = super::generate(&root).expect("generate amble.h");
        assert!(
            committed == generated,
            "{} is stale: run `cargo xtask capi-header`",
            super::HEADER
        );
    }
}
