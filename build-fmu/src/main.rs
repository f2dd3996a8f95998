//! `cargo run --release -p build-fmu [-- --update-model-description]`
//!
//! Builds the `fmu-src` cdylib in release mode and packages
//! `target/fmu/WastegateEngine.fmu`:
//! - `modelDescription.xml`, generated from the model's variable table; the checked-in
//!   copy `modelDescription/modelDescription.xml` must be identical (with
//!   `--update-model-description` it is rewritten instead),
//! - `binaries/linux64/WastegateEngine.so`,
//! - `resources/*.json` (the parameter sets),
//! - `documentation/index.html`, generated from the same table.

mod doc;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use wastegate_engine::fmi2::{self, Model};
use wastegate_engine::model::WastegateEngine;

type M = WastegateEngine;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("build-fmu lives inside the workspace")
        .to_path_buf()
}

fn run() -> Result<PathBuf, String> {
    let update = std::env::args().any(|a| a == "--update-model-description");
    let root = workspace_root();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));

    fmi2::variables::validate_table(&M::variables(), M::units())
        .map_err(|e| format!("the variable table is inconsistent: {e}"))?;
    let xml = fmi2::model_description::<M>();
    let checked_in = root.join("modelDescription/modelDescription.xml");
    if update {
        fs::write(&checked_in, &xml).map_err(|e| format!("{}: {e}", checked_in.display()))?;
        eprintln!("build-fmu: wrote {}", checked_in.display());
    } else {
        let current = fs::read_to_string(&checked_in).unwrap_or_default();
        if current != xml {
            return Err(format!(
                "{} is not current with the variable table; run \
                 `cargo run --release -p build-fmu -- --update-model-description` and commit it",
                checked_in.display()
            ));
        }
    }

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", "fmu-src", "--lib"])
        .current_dir(&root)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build of fmu-src failed".into());
    }
    let so = target.join("release/libwastegate_engine.so");
    let binary =
        fs::read(&so).map_err(|e| format!("{}: {e} (was the cdylib built?)", so.display()))?;

    let resources_dir = root.join("fmu-src/resources");
    let mut resources = Vec::new();
    for name in wastegate_engine::model::PARAMETER_SETS {
        let p = resources_dir.join(format!("{name}.json"));
        let text = fs::read(&p).map_err(|e| format!("missing resource {}: {e}", p.display()))?;
        resources.push((format!("resources/{name}.json"), text));
    }

    let id = M::info().model_identifier;
    let out_dir = target.join("fmu");
    fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let fmu = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!("{id}.fmu.partial"));
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (format!("binaries/linux64/{id}.so"), binary),
        (
            "documentation/index.html".into(),
            doc::index_html::<M>().into_bytes(),
        ),
    ];
    entries.extend(resources);
    write_zip(&tmp, &entries)?;
    fs::rename(&tmp, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    Ok(fmu)
}

fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    use zip::write::SimpleFileOptions;
    let file = fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let err = |e: zip::result::ZipError| format!("writing {}: {e}", path.display());
    for (name, data) in entries {
        zip.start_file(name.as_str(), options).map_err(err)?;
        zip.write_all(data)
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    zip.finish().map_err(err)?;
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(fmu) => {
            let size = fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0);
            println!("build-fmu: wrote {} ({size} bytes)", fmu.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("build-fmu: error: {e}");
            ExitCode::FAILURE
        }
    }
}
