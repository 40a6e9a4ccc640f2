//! Compiles the shipped models (models/<body>.safetensors + models/<body>.json) into the
//! binary, so the tool works from any directory. Writes `$OUT_DIR/builtin_models.rs`.

use std::fmt::Write;
use std::path::Path;

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let dir = Path::new(&manifest).join("models");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut stems: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "safetensors"))
                .filter(|p| p.with_extension("json").exists())
                .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
                .collect()
        })
        .unwrap_or_default();
    stems.sort();
    let mut src = String::from(
        "/// (stem, weights, metadata) of every model shipped in models/.\n\
         pub static BUILTIN_MODELS: &[(&str, &[u8], &[u8])] = &[\n",
    );
    for stem in &stems {
        let st = dir.join(format!("{stem}.safetensors"));
        let js = dir.join(format!("{stem}.json"));
        println!("cargo:rerun-if-changed={}", st.display());
        println!("cargo:rerun-if-changed={}", js.display());
        writeln!(
            src,
            "    ({stem:?}, include_bytes!({:?}), include_bytes!({:?})),",
            st.display().to_string(),
            js.display().to_string()
        )
        .unwrap();
    }
    src.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("builtin_models.rs");
    std::fs::write(out, src).unwrap();
}
