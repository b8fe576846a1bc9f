//! Build script: bindgen over the project's own `vendor-headers/wrapper.h` (which includes the
//! system `<mujoco/mujoco.h>`), compile the C shim, and link the system `libmujoco`.
//!
//! Every failure here ends the build with one line naming the Debian package that is missing.

use std::env;
use std::path::{Path, PathBuf};
use std::process;

const INSTALL_HINT: &str =
    "install the Debian packages: apt-get install libmujoco-dev libmujoco-samples libclang-dev";

fn fail(msg: &str) -> ! {
    // cargo shows build-script stderr; keep it to one line.
    eprintln!("error: fivebar build: {msg}; {INSTALL_HINT}");
    process::exit(1);
}

fn find_include_dir() -> PathBuf {
    let candidates = ["/usr/include", "/usr/local/include"];
    for c in candidates {
        if Path::new(c).join("mujoco/mujoco.h").is_file() {
            return PathBuf::from(c);
        }
    }
    fail("MuJoCo headers not found (<mujoco/mujoco.h>, package libmujoco-dev)")
}

fn find_library() -> PathBuf {
    let candidates = [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
        "/usr/local/lib",
    ];
    for c in candidates {
        if Path::new(c).join("libmujoco.so").exists() {
            return PathBuf::from(c);
        }
    }
    fail("libmujoco.so not found (package libmujoco-dev)")
}

fn main() {
    println!("cargo:rerun-if-changed=vendor-headers/wrapper.h");
    println!("cargo:rerun-if-changed=vendor-headers/shim.c");
    println!("cargo:rerun-if-changed=build.rs");

    let include = find_include_dir();
    let libdir = find_library();

    // Refuse anything but the 2.2.2 headers before bindgen gets a chance to produce odd errors.
    let header = std::fs::read_to_string(include.join("mujoco/mujoco.h"))
        .unwrap_or_else(|e| fail(&format!("cannot read mujoco.h: {e}")));
    if !header.contains("#define mjVERSION_HEADER 222") {
        fail("the installed MuJoCo headers are not version 2.2.2 (mjVERSION_HEADER != 222)");
    }

    cc::Build::new()
        .file("vendor-headers/shim.c")
        .include("vendor-headers")
        .include(&include)
        .flag_if_supported("-std=c11")
        .warnings(true)
        .compile("fivebar_shim");

    println!("cargo:rustc-link-search=native={}", libdir.display());
    println!("cargo:rustc-link-lib=dylib=mujoco");

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let bindings = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header("vendor-headers/wrapper.h")
            .clang_arg(format!("-I{}", include.display()))
            .clang_arg("-Ivendor-headers")
            .allowlist_function("mj_.*")
            .allowlist_function("mju_.*")
            .allowlist_function("fb_.*")
            .allowlist_type("mj.*")
            .allowlist_var("mj.*")
            .allowlist_var("FB_.*")
            .derive_default(false)
            .layout_tests(false)
            .generate()
    });
    match bindings {
        Ok(Ok(b)) => b
            .write_to_file(out.join("bindings.rs"))
            .unwrap_or_else(|e| fail(&format!("cannot write bindings: {e}"))),
        Ok(Err(e)) => fail(&format!("bindgen could not read the MuJoCo headers: {e}")),
        Err(_) => fail("bindgen could not load libclang (package libclang-dev)"),
    }
}
