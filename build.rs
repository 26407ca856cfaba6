//! Gives the shared library a SONAME (`libcook_torrance.so.0.<minor>` below 1.0,
//! `libcook_torrance.so.<major>` after, the rule cargo-c uses) and tells dependent build
//! scripts where the header is.

fn main() {
    let major: u32 = env("CARGO_PKG_VERSION_MAJOR")
        .parse()
        .expect("major version");
    let minor = env("CARGO_PKG_VERSION_MINOR");
    let sover = if major == 0 {
        format!("0.{minor}")
    } else {
        major.to_string()
    };
    if env("CARGO_CFG_TARGET_OS") == "linux" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libcook_torrance.so.{sover}");
    }
    println!("cargo:include={}/include", env("CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-changed=build.rs");
}

fn env(name: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| panic!("{name} is set by cargo"))
}
