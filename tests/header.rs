//! The committed header is exactly what cbindgen generates from the FFI module, and it
//! compiles alone as C99, C11 and C++11 with every warning an error.

mod support;

use std::path::Path;
use support::c;

fn version_block() -> String {
    format!(
        "\n/** Version of the library this header was generated with (from Cargo.toml). */\n\
         #define COOK_TORRANCE_VERSION_MAJOR {}\n\
         /** See COOK_TORRANCE_VERSION_MAJOR. */\n\
         #define COOK_TORRANCE_VERSION_MINOR {}\n\
         /** See COOK_TORRANCE_VERSION_MAJOR. */\n\
         #define COOK_TORRANCE_VERSION_PATCH {}\n\
         /** The version as a string literal. */\n\
         #define COOK_TORRANCE_VERSION_STRING \"{}\"\n\n\
         /** Marks functions whose status result must not be ignored. */\n\
         #if defined(__cplusplus) && __cplusplus >= 201703L\n\
         #  define COOK_TORRANCE_NODISCARD [[nodiscard]]\n\
         #elif defined(__GNUC__) || defined(__clang__)\n\
         #  define COOK_TORRANCE_NODISCARD __attribute__((warn_unused_result))\n\
         #else\n\
         #  define COOK_TORRANCE_NODISCARD\n\
         #endif\n",
        env!("CARGO_PKG_VERSION_MAJOR"),
        env!("CARGO_PKG_VERSION_MINOR"),
        env!("CARGO_PKG_VERSION_PATCH"),
        env!("CARGO_PKG_VERSION"),
    )
}

fn generate() -> Vec<u8> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    config.after_includes = Some(version_block());
    let mut fresh = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut fresh);
    fresh
}

#[test]
fn committed_header_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/cook_torrance.h");
    let fresh = generate();
    if std::env::var_os("BLESS").is_some() {
        std::fs::write(&path, &fresh).expect("write include/cook_torrance.h");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/cook_torrance.h is stale: run `make header` (BLESS=1 cargo test --test header)"
    );
}

#[test]
fn header_compiles_alone_as_c99_c11_and_cxx11() {
    let probe = "#include \"cook_torrance.h\"\nint main(void) { return 0; }\n";
    for (compiler, std) in [
        ("cc", "c99"),
        ("cc", "c11"),
        ("c++", "c++11"),
        ("c++", "c++17"),
    ] {
        c::syntax_check(compiler, std, probe);
    }
}

#[test]
fn status_functions_warn_when_the_result_is_ignored() {
    let probe = "#include \"cook_torrance.h\"\n\
                 int main(void) { cook_torrance_material m; cook_torrance_material_default(&m); return 0; }\n";
    let out = c::try_syntax_check("cc", "c99", probe);
    assert!(
        !out.status.success(),
        "ignoring a status should be an error under -Werror"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("warn_unused_result"));
}

#[test]
fn every_public_item_of_the_header_is_documented() {
    let header = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("include/cook_torrance.h"),
    )
    .expect("header");
    let lines: Vec<&str> = header.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let declares = line.starts_with("#define COOK_TORRANCE_")
            || line.starts_with("typedef struct")
            || (line.starts_with("COOK_TORRANCE_NODISCARD") || line.contains(" cook_torrance_"))
                && line.ends_with('(');
        let exempt = ["#define COOK_TORRANCE_NODISCARD", "#define COOK_TORRANCE_H"];
        if declares && !exempt.iter().any(|e| line.starts_with(e)) {
            let previous = lines[..i]
                .iter()
                .rev()
                .find(|l| !l.trim().is_empty())
                .copied();
            assert!(
                previous.is_some_and(|p| p.trim_end().ends_with("*/")),
                "line {} is not documented: {line}",
                i + 1
            );
        }
    }
}
