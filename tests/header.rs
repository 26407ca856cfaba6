//! The committed header is exactly what cbindgen generates from the FFI module, and it
//! compiles alone as C99, C11 and C++11 with every warning an error.

mod support;

use cook_torrance::ffi::generated_declarations;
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

/// The header from the FFI module alone (`src/ffi/`, not the rest of the crate, whose public
/// items are not part of the C API), plus the declarations the FFI module generates with
/// macros, which cbindgen cannot expand: they are handed to it as text.
fn generate() -> Vec<u8> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    config.after_includes = Some(version_block());
    let generated = c::scratch("header").join("generated.rs");
    std::fs::write(&generated, generated_declarations()).expect("write");
    let mut fresh = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/ffi/mod.rs"))
        .with_src(&generated)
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

/// Every identifier a C header declares at file scope: macros, struct/enum/union tags, typedef
/// names, enumerators and functions (not struct fields or parameters, which live in their own
/// scopes). Comments and preprocessor conditionals are skipped; the header's own include guard
/// is left out.
fn declared_identifiers(header: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut code = String::new();
    let mut in_comment = false;
    for line in header.lines() {
        let mut rest = line;
        let mut kept = String::new();
        loop {
            if in_comment {
                match rest.find("*/") {
                    Some(end) => {
                        rest = &rest[end + 2..];
                        in_comment = false;
                    }
                    None => break,
                }
            } else if let Some(start) = rest.find("/*") {
                kept.push_str(&rest[..start]);
                rest = &rest[start + 2..];
                in_comment = true;
            } else {
                kept.push_str(rest.split("//").next().unwrap_or(""));
                break;
            }
        }
        let trimmed = kept.trim();
        if let Some(directive) = trimmed.strip_prefix('#') {
            let mut words = directive.split_whitespace();
            if words.next() == Some("define") {
                let name = words.next().expect("a macro name");
                names.push(name.split('(').next().unwrap().to_string());
            }
            continue;
        }
        code.push_str(&kept.replace("extern \"C\" {", ""));
        code.push('\n');
    }
    // Tokens: identifiers and single punctuation characters.
    let mut tokens: Vec<String> = Vec::new();
    let mut chars = code.chars().peekable();
    while let Some(&ch) = chars.peek() {
        if ch.is_alphanumeric() || ch == '_' {
            let mut word = String::new();
            while let Some(&c) = chars.peek().filter(|c| c.is_alphanumeric() || **c == '_') {
                word.push(c);
                chars.next();
            }
            tokens.push(word);
        } else {
            if !ch.is_whitespace() {
                tokens.push(ch.to_string());
            }
            chars.next();
        }
    }
    let is_ident = |t: &str| t.starts_with(|c: char| c.is_alphabetic() || c == '_');
    let mut depth = 0usize;
    let mut enum_body: Option<usize> = None;
    let mut statement: Vec<&str> = Vec::new();
    for (i, t) in tokens.iter().enumerate() {
        let next = tokens.get(i + 1).map(String::as_str);
        match t.as_str() {
            "struct" | "enum" | "union" if next.is_some_and(is_ident) => {
                names.push(next.unwrap().to_string());
                if t == "enum" {
                    enum_body = Some(depth + 1);
                }
            }
            "{" => depth += 1,
            "}" => {
                depth = depth.saturating_sub(1);
                if enum_body.is_some_and(|d| depth < d) {
                    enum_body = None;
                }
            }
            ";" if depth == 0 => {
                if statement.first() == Some(&"typedef") {
                    let name = statement.iter().rev().find(|w| is_ident(w)).unwrap();
                    names.push(name.to_string());
                }
                statement.clear();
                continue;
            }
            "(" if depth == 0 && statement.first() != Some(&"typedef") => {
                let name = statement.last().expect("a function name");
                if is_ident(name) && !names.contains(&name.to_string()) {
                    names.push(name.to_string());
                }
            }
            word if is_ident(word)
                && enum_body == Some(depth)
                && matches!(tokens[i - 1].as_str(), "{" | ",")
                && matches!(next, Some("=" | "," | "}")) =>
            {
                names.push(word.to_string());
            }
            _ => {}
        }
        if depth == 0 && t != "}" {
            statement.push(t);
        }
    }
    let mut unique = Vec::new();
    for name in names {
        if name != "COOK_TORRANCE_H" && !unique.contains(&name) {
            unique.push(name);
        }
    }
    unique
}

fn has_prefix(name: &str) -> bool {
    name.starts_with("cook_torrance_") || name.starts_with("COOK_TORRANCE_")
}

#[test]
fn the_header_declares_only_prefixed_names() {
    let header = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("include/cook_torrance.h"),
    )
    .expect("header");
    let names = declared_identifiers(&header);
    // The scan sees every kind of declaration (else it would pass vacuously).
    for expected in [
        "COOK_TORRANCE_VERSION_MAJOR",
        "COOK_TORRANCE_NODISCARD",
        "COOK_TORRANCE_FORM_PHYSICAL",
        "cook_torrance_status",
        "COOK_TORRANCE_STATUS_OK",
        "COOK_TORRANCE_STATUS_PANIC",
        "cook_torrance_material",
        "cook_torrance_sample_result",
        "cook_torrance_eval",
        "cook_torrance_image_write",
        "cook_torrance_last_error",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} not found in {names:?}"
        );
    }
    let stray: Vec<&String> = names.iter().filter(|n| !has_prefix(n)).collect();
    assert!(
        stray.is_empty(),
        "the header declares names without the prefix: {stray:?}"
    );
}

#[test]
fn the_prefix_scan_finds_unprefixed_declarations() {
    let leaky = "/* c */\n#define EXP_FLUSH -69.0\n#define COOK_TORRANCE_OK(x) x\n\
                 enum Isa\n#if defined(__cplusplus)\n  : uint32_t\n#endif\n {\n    ISA_PORTABLE = 0,\n    \
                 ISA_AVX2 = 1,\n};\ntypedef uint32_t Isa;\ntypedef struct point { float x; } point;\n\
                 extern \"C\" {\nint helper(int a, float b);\n\
                 cook_torrance_status cook_torrance_fine(const struct point *p);\n}\n";
    let names = declared_identifiers(leaky);
    let stray: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| !has_prefix(n))
        .collect();
    assert_eq!(
        stray,
        [
            "EXP_FLUSH",
            "Isa",
            "ISA_PORTABLE",
            "ISA_AVX2",
            "point",
            "helper"
        ]
    );
    assert!(names.iter().any(|n| n == "cook_torrance_fine"));
}

/// The `#define COOK_TORRANCE_{group}_* value` constants of the header.
fn header_constants(header: &str, group: &str) -> Vec<(String, u32)> {
    let prefix = format!("#define COOK_TORRANCE_{group}_");
    header
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter(|l| l.starts_with(&prefix["#define ".len()..]))
        .map(|rest| {
            let (name, value) = rest.split_once(' ').expect("a value");
            (name.to_string(), value.trim().parse().expect("an integer"))
        })
        .collect()
}

#[test]
fn the_header_has_one_constant_per_model_enumeration_value() {
    use cook_torrance::model::{Distribution, Form, Fresnel, Lobe, Masking};
    let header = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("include/cook_torrance.h"),
    )
    .expect("header");
    fn values<T: Copy>(
        all: &[T],
        c_name: fn(T) -> &'static str,
        value: fn(T) -> u32,
    ) -> Vec<(String, u32)> {
        all.iter()
            .map(|&v| (c_name(v).to_string(), value(v)))
            .collect()
    }
    let groups = [
        ("FORM", values(Form::ALL, Form::c_name, |v| v as u32)),
        (
            "DISTRIBUTION",
            values(Distribution::ALL, Distribution::c_name, |v| v as u32),
        ),
        (
            "MASKING",
            values(Masking::ALL, Masking::c_name, |v| v as u32),
        ),
        (
            "FRESNEL",
            values(Fresnel::ALL, Fresnel::c_name, |v| v as u32),
        ),
        ("LOBE", values(Lobe::ALL, Lobe::c_name, |v| v as u32)),
    ];
    for (group, model) in groups {
        assert!(!model.is_empty());
        assert_eq!(
            header_constants(&header, group),
            model,
            "COOK_TORRANCE_{group}_*"
        );
    }
}
