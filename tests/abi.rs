//! The ABI as a C compiler and the dynamic linker see it: layouts agree with C, the shared
//! library exports exactly the contract's functions and has a SONAME, and it can be loaded
//! with dlopen and called through function pointers.

mod support;

use cook_torrance::ffi::*;
use cook_torrance::model::Material;
use std::collections::{BTreeSet, HashMap};
use std::ffi::{CStr, CString, c_char, c_void};
use std::mem::{align_of, offset_of, size_of};
use std::process::Command;
use support::c::{self, Link};

/// Every function of `shared/API.md`, and the additions: `cook_torrance_fresnel`,
/// `cook_torrance_isa_name`.
const CONTRACT_FUNCTIONS: [&str; 18] = [
    "cook_torrance_abi_version",
    "cook_torrance_version_string",
    "cook_torrance_status_str",
    "cook_torrance_last_error",
    "cook_torrance_material_default",
    "cook_torrance_material_preset",
    "cook_torrance_material_validate",
    "cook_torrance_eval",
    "cook_torrance_eval_terms",
    "cook_torrance_eval_batch",
    "cook_torrance_eval_batch_soa",
    "cook_torrance_eval_batch_indexed",
    "cook_torrance_image_write",
    "cook_torrance_sample",
    "cook_torrance_pdf",
    "cook_torrance_sample_batch",
    "cook_torrance_fresnel",
    "cook_torrance_isa_name",
];

fn c_layout() -> HashMap<String, usize> {
    let dir = c::scratch("layout");
    let src = c::manifest_dir().join("tests/c/layout.c");
    let fields: String = Material::FIELDS
        .iter()
        .map(|f| format!("FIELD(cook_torrance_material, {});", f.name))
        .collect();
    let define = format!("-DMATERIAL_FIELDS={fields}");
    let exe = c::build(&src, &dir, "layout", Link::Static, &["-std=c11", &define]);
    c::run_ok(&mut Command::new(exe))
        .lines()
        .map(|line| {
            let mut parts = line.split_whitespace();
            let (kind, name, value) = (
                parts.next().unwrap(),
                parts.next().unwrap(),
                parts.next().unwrap(),
            );
            (format!("{kind} {name}"), value.parse().unwrap())
        })
        .collect()
}

macro_rules! rust_layout {
    ($map:ident, $t:ident, [$($f:ident),*]) => {
        $map.insert(format!("sizeof {}", stringify!($t)), size_of::<$t>());
        $map.insert(format!("alignof {}", stringify!($t)), align_of::<$t>());
        $(
            $map.insert(format!("offsetof {}.{}", stringify!($t), stringify!($f)), offset_of!($t, $f));
        )*
    };
}

#[test]
fn layouts_agree_with_the_c_compiler_and_the_contract() {
    let mut rust = HashMap::new();
    rust_layout!(rust, cook_torrance_status, []);
    rust_layout!(rust, cook_torrance_vec3, [x, y, z]);
    rust_layout!(rust, cook_torrance_rgb, [r, g, b]);
    rust_layout!(rust, cook_torrance_material, []);
    for field in Material::FIELDS {
        // The model's offsets, which the FFI struct is asserted to share at compile time.
        let key = format!("offsetof cook_torrance_material.{}", field.name);
        rust.insert(key, field.offset);
    }
    rust_layout!(
        rust,
        cook_torrance_terms,
        [
            n_dot_l, n_dot_v, n_dot_h, v_dot_h, d, g, f, specular, diffuse
        ]
    );
    rust_layout!(rust, cook_torrance_vec3_soa, [x, y, z]);
    rust_layout!(rust, cook_torrance_rgb_soa, [r, g, b]);
    rust_layout!(rust, cook_torrance_sample_result, [l, weight, pdf, lobe]);
    let c = c_layout();
    assert_eq!(c.len(), rust.len(), "the C program reports every item");
    for (key, value) in &rust {
        assert_eq!(
            c.get(key),
            Some(value),
            "{key}: C {:?}, Rust {value}",
            c.get(key)
        );
    }
    // The sizes the contract states.
    let sizes = [
        ("cook_torrance_status", 4),
        ("cook_torrance_vec3", 12),
        ("cook_torrance_rgb", 12),
        ("cook_torrance_material", 88),
        ("cook_torrance_terms", 60),
        ("cook_torrance_sample_result", 32),
    ];
    for (name, size) in sizes {
        assert_eq!(c[&format!("sizeof {name}")], size, "{name}");
    }
    assert_eq!(c["alignof cook_torrance_material"], 4);
    // ABI 2 appends two fields: the 80 bytes of version 1 keep their offsets.
    assert_eq!(c["offsetof cook_torrance_material.k"], 68);
    assert_eq!(c["offsetof cook_torrance_material.roughness_y"], 80);
    assert_eq!(c["offsetof cook_torrance_material.multiscatter"], 84);
    let ptr = size_of::<*const f32>();
    assert_eq!(c["sizeof cook_torrance_vec3_soa"], 3 * ptr);
    assert_eq!(c["sizeof cook_torrance_rgb_soa"], 3 * ptr);
}

/// The defined symbols of the shared library as `nm` lists them (`-D`: the dynamic table
/// only): name, type letter and address.
fn symbols(dynamic: bool) -> Vec<(String, String, u64)> {
    let so = c::lib_dir().join("libcook_torrance.so");
    let mut nm = Command::new("nm");
    if dynamic {
        nm.arg("-D");
    }
    c::run_ok(nm.args(["--defined-only", "--format=posix"]).arg(&so))
        .lines()
        .filter_map(|l| {
            // name, type, address (hex), size.
            let mut fields = l.split_whitespace();
            let (name, kind) = (fields.next()?, fields.next()?);
            let address = u64::from_str_radix(fields.next()?, 16).ok()?;
            Some((name.to_owned(), kind.to_owned(), address))
        })
        .collect()
}

fn dynamic_symbols() -> BTreeSet<String> {
    symbols(true)
        .into_iter()
        .filter(|(_, kind, _)| kind != "U")
        .map(|(name, _, _)| name)
        .collect()
}

#[test]
fn the_shared_library_exports_the_contract_and_nothing_else() {
    let exported = dynamic_symbols();
    let contract: BTreeSet<String> = CONTRACT_FUNCTIONS.iter().map(|s| s.to_string()).collect();
    let missing: Vec<_> = contract.difference(&exported).collect();
    assert!(missing.is_empty(), "not exported: {missing:?}");
    let foreign: Vec<_> = exported
        .iter()
        .filter(|s| !s.starts_with("cook_torrance_"))
        .collect();
    assert!(
        foreign.is_empty(),
        "symbols outside the namespace leak: {foreign:?}"
    );
    // Every exported function is declared in the header.
    let header = std::fs::read_to_string(c::include_dir().join("cook_torrance.h")).unwrap();
    for s in &exported {
        assert!(
            header.contains(&format!(" {s}(")) || header.contains(&format!("*{s}(")),
            "{s} is not in the header"
        );
    }
}

/// Every function of the library begins on a 64-byte boundary (`.cargo/config.toml`: where
/// its loops fall in the processor's fetch windows does not depend on what else a program
/// links, README, Performance).
#[test]
fn the_library_s_functions_begin_on_cache_lines() {
    // The crate's functions, mangled or exported.
    let functions: Vec<(String, u64)> = symbols(false)
        .into_iter()
        .filter(|(name, kind, _)| {
            (name.starts_with("_ZN13cook_torrance") || name.starts_with("cook_torrance_"))
                && matches!(kind.as_str(), "t" | "T")
        })
        .map(|(name, _, address)| (name, address))
        .collect();
    assert!(
        functions.len() > 100,
        "only {} functions found",
        functions.len()
    );
    let unaligned: Vec<_> = functions.iter().filter(|(_, a)| a % 64 != 0).collect();
    assert!(
        unaligned.is_empty(),
        "{} of {} functions not on 64 bytes, e.g. {:?}",
        unaligned.len(),
        functions.len(),
        &unaligned[..unaligned.len().min(3)]
    );
}

#[test]
fn the_shared_library_has_a_soname() {
    let so = c::lib_dir().join("libcook_torrance.so");
    let dump = c::run_ok(Command::new("objdump").arg("-p").arg(&so));
    let want = c::soname();
    assert!(
        dump.lines()
            .any(|l| l.contains("SONAME") && l.trim_end().ends_with(&want)),
        "no SONAME {want}:\n{dump}"
    );
}

/// The shared library opened with dlopen.
struct Library(*mut c_void);

impl Library {
    fn open() -> Self {
        let path =
            CString::new(c::lib_dir().join("libcook_torrance.so").to_str().unwrap()).unwrap();
        let handle = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!handle.is_null(), "dlopen: {:?}", unsafe {
            CStr::from_ptr(libc::dlerror())
        });
        Library(handle)
    }

    /// The address of `name`, as a function pointer of type `F`.
    unsafe fn get<F: Copy>(&self, name: &str) -> F {
        let symbol = CString::new(name).unwrap();
        let p = unsafe { libc::dlsym(self.0, symbol.as_ptr()) };
        assert!(!p.is_null(), "dlsym {name}");
        assert_eq!(size_of::<F>(), size_of::<*mut c_void>());
        unsafe { std::mem::transmute_copy(&p) }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        unsafe { libc::dlclose(self.0) };
    }
}

#[test]
fn calls_through_dlopen_and_function_pointers() {
    type Version = unsafe extern "C" fn() -> u32;
    type VersionString = unsafe extern "C" fn() -> *const c_char;
    type Preset = unsafe extern "C" fn(*const c_char, *mut cook_torrance_material) -> u32;
    type Eval = unsafe extern "C" fn(
        *const cook_torrance_material,
        cook_torrance_vec3,
        cook_torrance_vec3,
        cook_torrance_vec3,
        *mut cook_torrance_rgb,
    ) -> u32;
    type Batch = unsafe extern "C" fn(
        *const cook_torrance_material,
        *const cook_torrance_vec3,
        *const cook_torrance_vec3,
        *const cook_torrance_vec3,
        *mut cook_torrance_rgb,
        usize,
    ) -> u32;
    type LastError = unsafe extern "C" fn(*mut c_char, usize) -> usize;

    let lib = Library::open();
    unsafe {
        assert_eq!(
            lib.get::<Version>("cook_torrance_abi_version")(),
            COOK_TORRANCE_ABI_VERSION
        );
        let v = CStr::from_ptr(lib.get::<VersionString>("cook_torrance_version_string")());
        assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));

        let mut gold = std::mem::zeroed::<cook_torrance_material>();
        assert_eq!(
            lib.get::<Preset>("cook_torrance_material_preset")(c"gold".as_ptr(), &mut gold),
            0
        );
        let n = cook_torrance_vec3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        };
        let l = cook_torrance_vec3 {
            x: 0.4,
            y: 0.0,
            z: 1.0,
        };
        let v = cook_torrance_vec3 {
            x: -0.3,
            y: 0.1,
            z: 1.0,
        };
        let mut through_dlopen = cook_torrance_rgb::default();
        assert_eq!(
            lib.get::<Eval>("cook_torrance_eval")(&gold, n, l, v, &mut through_dlopen),
            0
        );
        let mut linked = cook_torrance_rgb::default();
        assert_eq!(
            cook_torrance_eval(&gold, n, l, v, &mut linked),
            cook_torrance_status::Ok
        );
        assert_eq!(through_dlopen, linked);
        assert!(
            through_dlopen.r > through_dlopen.b,
            "gold is red: {through_dlopen:?}"
        );

        let mut out = [cook_torrance_rgb::default(); 3];
        let batch = lib.get::<Batch>("cook_torrance_eval_batch");
        assert_eq!(
            batch(
                &gold,
                [n; 3].as_ptr(),
                [l; 3].as_ptr(),
                [v; 3].as_ptr(),
                out.as_mut_ptr(),
                3
            ),
            0
        );
        assert_eq!(out, [linked; 3]);
        // The library's own thread-local error, reached through its own function.
        assert_eq!(
            batch(
                std::ptr::null(),
                [n; 1].as_ptr(),
                [l; 1].as_ptr(),
                [v; 1].as_ptr(),
                out.as_mut_ptr(),
                1
            ),
            1
        );
        let mut buf = [0 as c_char; 128];
        let len = lib.get::<LastError>("cook_torrance_last_error")(buf.as_mut_ptr(), buf.len());
        assert_eq!(CStr::from_ptr(buf.as_ptr()).to_bytes().len(), len);
        assert_eq!(
            CStr::from_ptr(buf.as_ptr()).to_str().unwrap(),
            "cook_torrance_eval_batch: m is NULL"
        );
    }
}
