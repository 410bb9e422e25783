//! Generates `capi/include/gic.h` from the `gic-capi` crate with cbindgen
//! (configuration `capi/cbindgen.toml`).
//!
//! ```text
//! cargo run -p gic-capi-header            # write the header
//! cargo run -p gic-capi-header -- --check # exit 1 if the committed one is stale
//! ```

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let check = std::env::args().any(|a| a == "--check");
    let capi = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = match cbindgen::Config::from_file(capi.join("cbindgen.toml")) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("capi/cbindgen.toml: {e}");
            return ExitCode::FAILURE;
        }
    };
    let bindings = match cbindgen::Builder::new()
        .with_crate(&capi)
        .with_config(config)
        .generate()
    {
        Ok(b) => b,
        Err(e) => {
            eprintln!("cbindgen: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let header = capi.join("include").join("gic.h");
    if check {
        let committed = std::fs::read(&header).unwrap_or_default();
        if committed != generated {
            eprintln!(
                "capi/include/gic.h is stale: regenerate it with `cargo run -p gic-capi-header`"
            );
            return ExitCode::FAILURE;
        }
        println!("capi/include/gic.h is up to date");
    } else if let Err(e) = std::fs::write(&header, &generated) {
        eprintln!("{}: {e}", header.display());
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
