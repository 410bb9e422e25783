//! The shared library's soname: `libgic.so.0` (the ABI's major version), so
//! that a program linked against it keeps loading `libgic.so.0.*`.
fn main() {
    let target = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target == "linux" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libgic.so.0");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
