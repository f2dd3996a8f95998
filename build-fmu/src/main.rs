//! `cargo run --release -p build-fmu [-- --update-model-description] [--native] [--out DIR]`
//!
//! Every FMU carries the binaries of every platform of [`PLATFORMS`]: `linux64`
//! (glibc 2.17), `win64` and `darwin64` (one universal x86_64 + arm64 dylib), built
//! with `cargo zigbuild` (zig from the project's `.venv/`, see [`zig_env`]), each
//! target once per run; ARM64 Linux is built too but not shipped in FMI 2.0 (see
//! [`PLATFORMS`]). `--native` builds this host's platform alone, linked against its
//! own C library (quick, for local work).
//!
//! Builds every FMU of the workspace and packages each as `target/fmu/<id>.fmu`.
//! An FMU crate is any workspace package with a `[package.metadata.fmu]` table:
//!
//! ```toml
//! [package.metadata.fmu]
//! describe = "describe-my-model"   # its binary that runs fmi_layer::describe_main
//! resources = "resources"          # optional: folder copied into resources/
//! # optional: the resource file that holds an FMU's parameter set, and one FMU per
//! # shipped set (name, file); its start values are that set's
//! params = "parameters.json"
//! variants = [{ name = "MyModel", params = "sets/a.json" }, { name = "MyModelB", params = "sets/b.json" }]
//! ```
//!
//! and an `[[example]]` of `crate-type = ["cdylib"]` that re-exports the library: the
//! FMU's binary (a target of its own so that cargo applies the release profile's LTO).
//!
//! `--params FILE.json --name NAME` builds just one FMU, `target/fmu/NAME.fmu`, of the
//! crate that declares `params`, with FILE as its parameter set (a user's own engine;
//! no checked-in description to compare with).
//!
//! `--out DIR` writes the FMUs and systems into DIR (and DIR/fmi3) instead of
//! `target/fmu/`, the folder of what ships: the tests build there, a user may too.
//!
//! The packager knows no model. For each FMU crate it builds that cdylib and the
//! describe binary in release mode, runs the describe binary (which writes
//! `modelDescription.xml` and `documentation/index.html` from the model's variable
//! table), checks the description against the checked-in
//! `modelDescription/<id>.xml` (with `--update-model-description` it rewrites it
//! instead), and zips
//! - `modelDescription.xml`, with `generationDateAndTime` from `SOURCE_DATE_EPOCH` or
//!   else the time of the last commit, so that a build is reproducible (the checked-in
//!   copy carries no date),
//! - `binaries/linux64/<id>.so`, `binaries/win64/<id>.dll`, `binaries/darwin64/<id>.dylib`
//!   (the crate's `[[example]]` of crate type cdylib),
//! - `resources/*` (when the crate has a resources folder),
//! - `documentation/index.html`.
//!
//! Every FMU is packaged twice: the FMI 2.0 one as `target/fmu/<id>.fmu`, the FMI 3.0
//! one as `target/fmu/fmi3/<id>.fmu` (its description from the describe binary's
//! `fmi3/` folder, checked against `modelDescription/fmi3/<id>.xml`, plus
//! `terminalsAndIcons/terminalsAndIcons.xml` when the model has terminals, and the
//! same binaries under the FMI 3.0 platform tuples `x86_64-linux`, `aarch64-linux`,
//! `x86_64-windows`, `x86_64-darwin`, `aarch64-darwin`).
//!
//! Then it packages every system of FMUs: a folder `fmu-src/systems/<Name>/` holding
//! an SSP 1.0 `SystemStructure.ssd` and any other files (e.g. an OSP
//! `OspSystemStructure.xml`) whose components name their FMU as
//! `source="resources/<id>.fmu"`. It writes `target/fmu/<Name>.ssp` (the folder's
//! files plus `resources/<id>.fmu`) and the same tree unpacked in
//! `target/fmu/<Name>/`, where the OSP file finds its FMUs. A system that needs an
//! FMU this workspace does not build is skipped with a warning; with `--params` no
//! system is packaged. Each system is packaged once per FMI version, the FMI 3.0 one
//! as `target/fmu/fmi3/<Name>.ssp` with the FMI 3.0 FMUs.

use serde_json::Value;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// One FMU crate of the workspace, from `cargo metadata`.
#[derive(Debug)]
struct FmuCrate {
    package: String,
    /// The FMU binary's target: the package's example of crate type cdylib
    /// (`lib<name>.so`, `<name>.dll`, `lib<name>.dylib`).
    lib_name: String,
    /// The describe binary's name.
    describe: String,
    /// Folder whose files go into `resources/`.
    resources: Option<PathBuf>,
    /// The resource file name of a parameter set (`params`).
    params: Option<String>,
    /// One FMU per entry; empty = one FMU under the model's own name.
    variants: Vec<Variant>,
}

/// One FMU of a crate: its name and the parameter file it ships.
#[derive(Clone, Debug)]
struct Variant {
    name: String,
    params: PathBuf,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("build-fmu lives inside the workspace")
        .to_path_buf()
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// The FMU crates of the workspace, in `cargo metadata` order.
fn fmu_crates(root: &Path) -> Result<Vec<FmuCrate>, String> {
    let out = cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("cargo metadata printed no JSON: {e}"))?;
    let mut crates = Vec::new();
    for p in meta["packages"].as_array().into_iter().flatten() {
        let fmu = &p["metadata"]["fmu"];
        if fmu.is_null() {
            continue;
        }
        let package = p["name"].as_str().unwrap_or_default().to_string();
        let ctx = |m: &str| format!("package {package}: {m}");
        let lib_name = p["targets"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|t| {
                t["kind"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "example"))
                    && t["crate_types"]
                        .as_array()
                        .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
            })
            .and_then(|t| t["name"].as_str())
            .ok_or_else(|| {
                ctx("[package.metadata.fmu] but no [[example]] with crate-type = [\"cdylib\"]")
            })?
            .replace('-', "_");
        let describe = fmu["describe"]
            .as_str()
            .ok_or_else(|| ctx("[package.metadata.fmu] needs describe = \"<bin>\""))?
            .to_string();
        let dir = Path::new(p["manifest_path"].as_str().unwrap_or_default())
            .parent()
            .map(Path::to_path_buf)
            .ok_or_else(|| ctx("no manifest path"))?;
        let resources = fmu["resources"].as_str().map(|r| dir.join(r));
        let params = fmu["params"].as_str().map(str::to_string);
        let mut variants = Vec::new();
        for v in fmu["variants"].as_array().into_iter().flatten() {
            match (v["name"].as_str(), v["params"].as_str()) {
                (Some(name), Some(file)) if params.is_some() => variants.push(Variant {
                    name: name.to_string(),
                    params: dir.join(file),
                }),
                _ => {
                    return Err(ctx(
                        "each variant needs name and params, and the crate params",
                    ))
                }
            }
        }
        crates.push(FmuCrate {
            package,
            lib_name,
            describe,
            resources,
            params,
            variants,
        });
    }
    if crates.is_empty() {
        return Err("no workspace package has [package.metadata.fmu]".into());
    }
    Ok(crates)
}

/// `modelIdentifier="…"` of the CoSimulation element.
fn model_identifier(xml: &str) -> Result<String, String> {
    let key = "modelIdentifier=\"";
    let start = xml
        .find(key)
        .ok_or("the model description has no modelIdentifier")?
        + key.len();
    let len = xml[start..]
        .find('"')
        .ok_or("unterminated modelIdentifier")?;
    Ok(xml[start..start + len].to_string())
}

/// The build's time [s since 1970, UTC]: `SOURCE_DATE_EPOCH`, else the last commit's
/// time, else none (outside a git checkout).
fn build_epoch(root: &Path) -> Option<i64> {
    if let Ok(v) = std::env::var("SOURCE_DATE_EPOCH") {
        return v.trim().parse().ok();
    }
    let out = Command::new("git")
        .args(["log", "-1", "--format=%ct"])
        .current_dir(root)
        .output()
        .ok()?;
    String::from_utf8(out.stdout).ok()?.trim().parse().ok()
}

/// `t` [s since 1970-01-01T00:00:00Z] as an xs:dateTime in UTC.
fn iso8601_utc(t: i64) -> String {
    let (days, secs) = (t.div_euclid(86_400), t.rem_euclid(86_400));
    // Civil date from days since the epoch (H. Hinnant, "chrono-Compatible Low-Level
    // Date Algorithms", days_from_civil inverted).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// The description with `generationDateAndTime` after `generationTool`.
fn with_generation_time(xml: &str, t: i64) -> Result<String, String> {
    let key = "generationTool=\"";
    let start = xml
        .find(key)
        .ok_or("the model description has no generationTool")?
        + key.len();
    let end = start
        + xml[start..]
            .find('"')
            .ok_or("unterminated generationTool")?
        + 1;
    Ok(format!(
        "{} generationDateAndTime=\"{}\"{}",
        &xml[..end],
        iso8601_utc(t),
        &xml[end..]
    ))
}

/// Files of `dir` (not recursive), sorted, as (`resources/<name>`, bytes).
fn resource_entries(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut names: Vec<PathBuf> = fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|p| {
            let data = fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let name = p.file_name().unwrap_or_default().to_string_lossy();
            Ok((format!("resources/{name}"), data))
        })
        .collect()
}

/// How the description of a packaged FMU is checked.
#[derive(Clone, Copy, PartialEq)]
enum Check {
    /// Against `modelDescription/<id>.xml`.
    CheckedIn,
    /// Rewrite `modelDescription/<id>.xml`.
    Update,
    /// Nothing to compare with (`--params`).
    None,
}

/// Package one FMU of a built crate (a variant, or the crate's only FMU) in both FMI
/// versions; returns the .fmu paths (FMI 2.0's, FMI 3.0's).
fn package(
    c: &FmuCrate,
    variant: Option<&Variant>,
    root: &Path,
    describe_dir: &Path,
    binaries: &Binaries,
    out_dir: &Path,
    check: Check,
) -> Result<[PathBuf; 2], String> {
    let tag = variant.map_or(c.package.as_str(), |v| v.name.as_str());
    let stage = out_dir.join(format!(".{tag}.stage"));
    let _ = fs::remove_dir_all(&stage);
    let res_dir = stage.join("resources");
    fs::create_dir_all(&res_dir).map_err(|e| format!("{}: {e}", res_dir.display()))?;
    // resources/: the crate's folder, then the variant's parameter set.
    let mut resources = match &c.resources {
        Some(dir) => resource_entries(dir)?,
        None => Vec::new(),
    };
    if let (Some(v), Some(file)) = (variant, &c.params) {
        let data = fs::read(&v.params).map_err(|e| format!("{}: {e}", v.params.display()))?;
        resources.retain(|(n, _)| *n != format!("resources/{file}"));
        resources.push((format!("resources/{file}"), data));
    }
    for (name, data) in &resources {
        let p = stage.join(name);
        fs::write(&p, data).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    let describe = describe_dir.join(&c.describe);
    let mut cmd = Command::new(&describe);
    cmd.arg(&stage).arg("--resources").arg(&res_dir);
    if let Some(v) = variant {
        cmd.args(["--name", &v.name]);
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {}: {e}", describe.display()))?;
    if !status.success() {
        return Err(format!("{} failed", describe.display()));
    }
    let read = |p: PathBuf| fs::read(&p).map_err(|e| format!("{}: {e}", p.display()));
    let doc = read(stage.join("documentation/index.html"))?;
    let mut fmus = Vec::new();
    for (fmi, bins) in [(Fmi::V2, &binaries.fmi2), (Fmi::V3, &binaries.fmi3)] {
        let files = stage.join(fmi.subdir());
        let xml = String::from_utf8(read(files.join("modelDescription.xml"))?)
            .map_err(|_| "modelDescription.xml is not UTF-8".to_string())?;
        let id = model_identifier(&xml)?;
        let checked_in = root
            .join("modelDescription")
            .join(fmi.subdir())
            .join(format!("{id}.xml"));
        check_description(&checked_in, &xml, check, &c.package)?;
        let xml = match build_epoch(root) {
            Some(t) => with_generation_time(&xml, t)?,
            None => xml,
        };
        let mut entries: Vec<(String, Vec<u8>)> =
            vec![("modelDescription.xml".into(), xml.into_bytes())];
        for b in bins.iter() {
            entries.push((format!("binaries/{}/{id}.{}", b.dir, b.ext), b.data.clone()));
        }
        entries.push(("documentation/index.html".into(), doc.clone()));
        for extra in fmi.extras() {
            if let Ok(data) = fs::read(files.join(extra)) {
                entries.push((extra.to_string(), data));
            }
        }
        entries.extend(resources.iter().cloned());
        let dir = out_dir.join(fmi.subdir());
        fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let fmu = dir.join(format!("{id}.fmu"));
        let tmp = dir.join(format!("{id}.fmu.partial"));
        write_zip(&tmp, &entries)?;
        fs::rename(&tmp, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        fmus.push(fmu);
    }
    let _ = fs::remove_dir_all(&stage);
    let [fmi2, fmi3] = <[PathBuf; 2]>::try_from(fmus).map_err(|_| "two FMI versions")?;
    Ok([fmi2, fmi3])
}

/// Compare a generated description with its checked-in copy (or, with
/// `Check::Update`, rewrite the copy).
fn check_description(
    checked_in: &Path,
    xml: &str,
    check: Check,
    package: &str,
) -> Result<(), String> {
    if check == Check::Update {
        if let Some(dir) = checked_in.parent() {
            fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        fs::write(checked_in, xml).map_err(|e| format!("{}: {e}", checked_in.display()))?;
        eprintln!("build-fmu: wrote {}", checked_in.display());
    } else if check == Check::CheckedIn && fs::read_to_string(checked_in).unwrap_or_default() != xml
    {
        return Err(format!(
            "{} is not current with {package}'s variable table; run \
             `cargo run --release -p build-fmu -- --update-model-description` and commit it",
            checked_in.display(),
        ));
    }
    Ok(())
}

/// An FMI version the FMUs are packaged in.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// The folder of this version's files: in the describe binary's output, under
    /// `target/fmu/` and under `modelDescription/` (FMI 2.0: the top; FMI 3.0: `fmi3`).
    fn subdir(self) -> &'static str {
        match self {
            Fmi::V2 => "",
            Fmi::V3 => "fmi3",
        }
    }
    /// The optional files the describe binary may write for this version, by their
    /// path in the FMU.
    fn extras(self) -> &'static [&'static str] {
        match self {
            Fmi::V2 => &[],
            Fmi::V3 => &["terminalsAndIcons/terminalsAndIcons.xml"],
        }
    }
}

/// One platform an FMU can carry a binary for.
#[derive(Debug)]
struct Platform {
    /// The FMI 2.0 folder under `binaries/`; `None`: built (and tested) but not
    /// shipped, because FMI 2.0 names no folder for it.
    fmi2_dir: Option<&'static str>,
    /// The Rust targets as `cargo zigbuild` takes them (a `.2.17` suffix links against
    /// glibc 2.17); two make one universal Mach-O for FMI 2.0.
    targets: &'static [&'static str],
    /// The FMI 3.0 platform tuple of each target (FMI 3.0 has one folder per
    /// architecture, so the darwin slices ship apart there).
    fmi3_dirs: &'static [&'static str],
}

/// Every platform of a full build, each built once per run (in one `cargo zigbuild`).
/// - linux64: x86_64 with glibc 2.17 symbols at most (the oldest glibc that Rust's
///   standard library supports: RHEL/CentOS 7, Ubuntu 14.04 and later).
/// - win64: x86_64-pc-windows-gnu (Windows 10 and later: Rust's standard library needs
///   `ProcessPrng` of bcryptprimitives.dll, the C runtime is the UCRT).
/// - darwin64: one universal binary of x86_64 and arm64 (macOS 11 and later, see
///   [`MACOS_DEPLOYMENT_TARGET`]). FMI 2.0 has a single macOS folder, and the importers
///   on Apple silicon (fmpy, fmu-manipulation-toolbox's container) load `darwin64` into
///   a native arm64 process, where an x86_64-only dylib does not load; the universal
///   binary serves those and the x86_64 processes (Intel Macs, Rosetta) alike.
///
/// The FMI 3.0 FMUs carry the same binaries (one binary exports the fmi2 and the fmi3
/// functions), under their platform tuples: `x86_64-linux`, `x86_64-windows`,
/// `x86_64-darwin` and `aarch64-darwin` (the two thin slices of the universal binary)
/// and `aarch64-linux`.
/// - aarch64-linux: ARM64 Linux, glibc 2.17. Not in the FMI 2.0 FMUs: FMI 2.0 names no
///   folder for it (fmpy on ARM64 Linux looks in `linux64`, the container runtime
///   knows only win64, linux64 and darwin64), so it would be dead weight there; the FMI
///   3.0 platform tuple `aarch64-linux` is its standard home.
const PLATFORMS: [Platform; 4] = [
    Platform {
        fmi2_dir: Some("linux64"),
        targets: &["x86_64-unknown-linux-gnu.2.17"],
        fmi3_dirs: &["x86_64-linux"],
    },
    Platform {
        fmi2_dir: Some("win64"),
        targets: &["x86_64-pc-windows-gnu"],
        fmi3_dirs: &["x86_64-windows"],
    },
    Platform {
        fmi2_dir: Some("darwin64"),
        targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        fmi3_dirs: &["x86_64-darwin", "aarch64-darwin"],
    },
    Platform {
        fmi2_dir: None,
        targets: &["aarch64-unknown-linux-gnu.2.17"],
        fmi3_dirs: &["aarch64-linux"],
    },
];

/// The oldest macOS the darwin64 binaries load on: 11 (Big Sur, the first with Apple
/// silicon), for both slices, because one `cargo zigbuild` builds both and
/// `MACOSX_DEPLOYMENT_TARGET` is one variable.
const MACOS_DEPLOYMENT_TARGET: &str = "11.0";

/// One binary of a packaged FMU: `binaries/<dir>/<id>.<ext>` (`dir` an FMI 2.0
/// folder or an FMI 3.0 platform tuple).
struct Binary {
    dir: &'static str,
    ext: &'static str,
    data: Vec<u8>,
}

/// The binaries of one FMU crate: its FMI 2.0 and its FMI 3.0 folders (the same
/// libraries, which export both versions' functions).
#[derive(Default)]
struct Binaries {
    fmi2: Vec<Binary>,
    fmi3: Vec<Binary>,
}

/// The FMI 2.0 folder of the build host's platform (`--native`).
fn host_fmi2_dir() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some("linux64"),
        ("windows", "x86_64") => Some("win64"),
        ("macos", _) => Some("darwin64"),
        _ => None,
    }
}

/// The FMI 3.0 platform tuple of the build host (`--native`).
fn host_fmi3_dir() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some("x86_64-linux"),
        ("linux", "aarch64") => Some("aarch64-linux"),
        ("windows", "x86_64") => Some("x86_64-windows"),
        ("macos", "x86_64") => Some("x86_64-darwin"),
        ("macos", "aarch64") => Some("aarch64-darwin"),
        _ => None,
    }
}

/// The shared-library file name of target `name` for a Rust target triple (or an
/// `std::env::consts::OS`).
fn library_file(triple: &str, name: &str) -> String {
    match extension(triple) {
        "dll" => format!("{name}.dll"),
        ext => format!("lib{name}.{ext}"),
    }
}

/// The shared-library extension of a platform: a Rust target triple, an
/// `std::env::consts::OS`, an FMI 2.0 folder or an FMI 3.0 platform tuple.
fn extension(platform: &str) -> &'static str {
    if ["apple", "macos", "darwin"]
        .iter()
        .any(|k| platform.contains(k))
    {
        "dylib"
    } else if platform.contains("win") {
        "dll"
    } else {
        "so"
    }
}

/// Where cargo puts the release examples of `triple` (zigbuild drops the glibc suffix).
fn examples_dir(target_root: &Path, triple: &str) -> PathBuf {
    let triple = triple.split('.').next().unwrap_or(triple);
    target_root.join(triple).join("release/examples")
}

/// A universal ("fat") Mach-O of the thin Mach-O `slices`: the big-endian fat header,
/// one `fat_arch` per slice (its CPU type and subtype from the slice's own header), and
/// each slice at an offset aligned to 2^14 bytes (16 KiB, the arm64 page; what Apple's
/// `lipo` uses for arm64, more than x86_64 needs). The slices' bytes are unchanged, so
/// their code signatures stay valid.
fn universal_macho(slices: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    const FAT_MAGIC: u32 = 0xcafe_babe;
    const MH_MAGIC_64: u32 = 0xfeed_facf;
    const ALIGN_LOG2: u32 = 14;
    let align = 1usize << ALIGN_LOG2;
    let le32 = |b: &[u8], at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
    };
    let mut header = Vec::new();
    header.extend(FAT_MAGIC.to_be_bytes());
    header.extend((slices.len() as u32).to_be_bytes());
    let mut offset = align; // the header (8 + 20 per slice bytes) fits before it
    let mut body: Vec<u8> = Vec::new();
    for s in slices {
        if le32(s, 0) != Some(MH_MAGIC_64) {
            return Err("a darwin64 slice is not a 64-bit Mach-O".into());
        }
        let (cpu, sub) = (le32(s, 4).unwrap_or(0), le32(s, 8).unwrap_or(0));
        let (off, size) = (u32::try_from(offset), u32::try_from(s.len()));
        let (Ok(off), Ok(size)) = (off, size) else {
            return Err("a darwin64 slice is too large for a fat header".into());
        };
        for v in [cpu, sub, off, size, ALIGN_LOG2] {
            header.extend(v.to_be_bytes());
        }
        body.resize(offset - align, 0);
        body.extend(s);
        offset = (align + body.len()).div_ceil(align) * align;
    }
    header.resize(align, 0);
    header.extend(body);
    Ok(header)
}

/// Whether `program args…` runs and exits 0.
fn runs(program: &Path, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The environment that lets `cargo zigbuild` find zig: the project's own (the
/// ziglang package in `.venv/`, which `scripts/setup.sh` installs), else whatever
/// cargo-zigbuild finds itself (`CARGO_ZIGBUILD_ZIG_PATH`, `zig` or `python3 -m
/// ziglang` on PATH). `Err` is one line naming the fix.
fn zig_env(root: &Path) -> Result<Vec<(&'static str, PathBuf)>, String> {
    if !runs(Path::new("cargo-zigbuild"), &["--version"]) {
        return Err(
            "cargo-zigbuild not found: run `bash scripts/setup.sh` (installs it), \
                    or pass --native to build this host's platform alone"
                .into(),
        );
    }
    let chosen = ["CARGO_ZIGBUILD_ZIG_PATH", "CARGO_ZIGBUILD_PYTHON_PATH"];
    if chosen.iter().any(|v| std::env::var_os(v).is_some()) {
        return Ok(Vec::new());
    }
    let venv_python = root.join(".venv/bin/python");
    if runs(&venv_python, &["-m", "ziglang", "version"]) {
        return Ok(vec![("CARGO_ZIGBUILD_PYTHON_PATH", venv_python)]);
    }
    if runs(Path::new("zig"), &["version"])
        || runs(Path::new("python3"), &["-m", "ziglang", "version"])
    {
        return Ok(Vec::new());
    }
    Err(format!(
        "zig not found ({} -m ziglang, zig, python3 -m ziglang): run `bash scripts/setup.sh` \
         (installs the ziglang package of requirements.txt into .venv/), or pass --native to \
         build this host's platform alone",
        venv_python.display()
    ))
}

/// Runs one cargo build; `Err` if it fails.
fn cargo_build(args: &[&str], env: &[(&str, PathBuf)], root: &Path) -> Result<(), String> {
    let mut cmd = cargo();
    cmd.args(args).current_dir(root);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`cargo {}` failed", args.join(" ")))
    }
}

/// Builds the describe binaries (for this host) and the FMU binaries of `crates`,
/// for every platform or (`native`) for this host's alone; returns the describe
/// binaries' folder and, per crate, its binaries.
fn build(
    crates: &[FmuCrate],
    native: bool,
    root: &Path,
    target_root: &Path,
) -> Result<(PathBuf, Vec<Binaries>), String> {
    let mut packages = Vec::new();
    for c in crates {
        packages.extend(["-p", c.package.as_str()]);
    }
    let read = |p: PathBuf| fs::read(&p).map_err(|e| format!("{}: {e}", p.display()));
    if native {
        let dir = host_fmi2_dir().ok_or("--native: FMI 2.0 names no folder for this host")?;
        let dir3 =
            host_fmi3_dir().ok_or("--native: FMI 3.0 names no platform tuple for this host")?;
        let mut args = vec!["build", "--release", "--bins", "--examples"];
        args.extend(&packages);
        cargo_build(&args, &[], root)?;
        let release = target_root.join("release");
        let mut binaries = Vec::new();
        for c in crates {
            let file = library_file(std::env::consts::OS, &c.lib_name);
            let data = read(release.join("examples").join(file))?;
            binaries.push(Binaries {
                fmi2: vec![Binary {
                    dir,
                    ext: extension(dir),
                    data: data.clone(),
                }],
                fmi3: vec![Binary {
                    dir: dir3,
                    ext: extension(dir3),
                    data,
                }],
            });
        }
        return Ok((release, binaries));
    }
    let mut env = zig_env(root)?;
    env.push(("MACOSX_DEPLOYMENT_TARGET", MACOS_DEPLOYMENT_TARGET.into()));
    // The describe binaries run here: linux64's target, whose dependencies the FMU
    // binaries share.
    let host = PLATFORMS[0].targets[0];
    let mut args = vec!["zigbuild", "--release", "--bins", "--target", host];
    args.extend(&packages);
    cargo_build(&args, &env, root)?;
    // Every platform's binaries in one cargo run, so that cargo builds the targets
    // side by side.
    let mut args = vec!["zigbuild", "--release", "--examples"];
    for p in &PLATFORMS {
        for t in p.targets {
            args.extend(["--target", t]);
        }
    }
    args.extend(&packages);
    cargo_build(&args, &env, root)?;
    let mut binaries = Vec::new();
    for c in crates {
        let mut of_crate = Binaries::default();
        for p in &PLATFORMS {
            let mut slices = Vec::new();
            for (t, dir3) in p.targets.iter().zip(p.fmi3_dirs) {
                let file = library_file(t, &c.lib_name);
                let data = read(examples_dir(target_root, t).join(file))?;
                of_crate.fmi3.push(Binary {
                    dir: dir3,
                    ext: extension(dir3),
                    data: data.clone(),
                });
                slices.push(data);
            }
            let Some(dir) = p.fmi2_dir else { continue };
            let data = if slices.len() == 1 {
                slices.remove(0)
            } else {
                universal_macho(&slices)?
            };
            of_crate.fmi2.push(Binary {
                dir,
                ext: extension(dir),
                data,
            });
        }
        binaries.push(of_crate);
    }
    let describe_dir = target_root
        .join(host.split('.').next().unwrap_or(host))
        .join("release");
    Ok((describe_dir, binaries))
}

/// The system folders `fmu-src/systems/*/` that hold a `SystemStructure.ssd`, sorted.
fn system_dirs(root: &Path) -> Result<Vec<PathBuf>, String> {
    let dir = root.join("fmu-src/systems");
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut dirs: Vec<PathBuf> = fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("SystemStructure.ssd").is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// Every file under `dir`, recursively and sorted, as (path relative to `dir` with
/// `/` separators, bytes).
fn tree_entries(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))? {
            let p = e.map_err(|e| format!("{}: {e}", d.display()))?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap_or(&p);
                let name: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                let data = fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                out.push((name.join("/"), data));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The FMUs a system file names: every `source="resources/<id>.fmu"`, as `<id>`.
fn fmu_sources(text: &str) -> Vec<String> {
    let key = "source=\"resources/";
    let mut ids = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find(key) {
        rest = &rest[i + key.len()..];
        let Some(end) = rest.find('"') else { break };
        if let Some(id) = rest[..end].strip_suffix(".fmu") {
            if !ids.iter().any(|x| x == id) {
                ids.push(id.to_string());
            }
        }
        rest = &rest[end..];
    }
    ids
}

/// Package the system in `dir` with the FMUs of `built` (model identifiers);
/// returns the .ssp path, or None (with a warning) when it needs another FMU.
fn package_system(dir: &Path, out_dir: &Path, built: &[String]) -> Result<Option<PathBuf>, String> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{}: no folder name", dir.display()))?;
    let mut entries = tree_entries(dir)?;
    let mut ids: Vec<String> = Vec::new();
    for (_, data) in &entries {
        for id in fmu_sources(&String::from_utf8_lossy(data)) {
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
    }
    if let Some(missing) = ids.iter().find(|id| !built.contains(id)) {
        eprintln!(
            "build-fmu: warning: system {name} skipped: it needs {missing}.fmu, which no FMU \
             crate of this workspace builds"
        );
        return Ok(None);
    }
    for id in &ids {
        let fmu = out_dir.join(format!("{id}.fmu"));
        let data = fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        entries.push((format!("resources/{id}.fmu"), data));
    }
    let tree = out_dir.join(&name);
    let _ = fs::remove_dir_all(&tree);
    for (rel, data) in &entries {
        let path = tree.join(rel);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        fs::write(&path, data).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let ssp = out_dir.join(format!("{name}.ssp"));
    let tmp = out_dir.join(format!("{name}.ssp.partial"));
    write_zip(&tmp, &entries)?;
    fs::rename(&tmp, &ssp).map_err(|e| format!("{}: {e}", ssp.display()))?;
    Ok(Some(ssp))
}

fn run() -> Result<Vec<PathBuf>, String> {
    let (mut update, mut native) = (false, false);
    let (mut user_params, mut user_name) = (None, None);
    let mut user_out: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--update-model-description" => update = true,
            "--native" => native = true,
            "--params" => user_params = args.next().map(PathBuf::from),
            "--name" => user_name = args.next(),
            "--out" => match args.next() {
                Some(dir) => user_out = Some(PathBuf::from(dir)),
                None => return Err("--out needs a folder".into()),
            },
            _ => {
                return Err(format!(
                    "unknown argument {a:?} (known: --update-model-description, --native, \
                     --params FILE.json --name NAME, --out DIR)"
                ))
            }
        }
    }
    let root = workspace_root();
    let target_root = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let mut crates = fmu_crates(&root)?;
    // --params FILE --name NAME: one FMU of the crate that takes parameter files.
    let user = match (user_params, user_name) {
        (None, None) => None,
        (Some(file), Some(name)) => {
            let file = file
                .canonicalize()
                .map_err(|e| format!("--params {}: {e}", file.display()))?;
            crates.retain(|c| c.params.is_some());
            if crates.len() != 1 {
                return Err(format!(
                    "--params needs exactly one FMU crate with `params` in its \
                     [package.metadata.fmu]; found {}",
                    crates.len()
                ));
            }
            Some(Variant { name, params: file })
        }
        _ => return Err("--params FILE.json and --name NAME go together".into()),
    };
    let (describe_dir, binaries) = build(&crates, native, &root, &target_root)?;
    let out_dir = user_out.unwrap_or_else(|| target_root.join("fmu"));
    fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let check = if update {
        Check::Update
    } else {
        Check::CheckedIn
    };
    // Per FMI version, the FMUs packaged.
    let (mut fmi2, mut fmi3) = (Vec::new(), Vec::new());
    for (c, bins) in crates.iter().zip(&binaries) {
        let dir = describe_dir.as_path();
        let packaged = match &user {
            Some(v) => vec![package(
                c,
                Some(v),
                &root,
                dir,
                bins,
                &out_dir,
                Check::None,
            )?],
            None if c.variants.is_empty() => {
                vec![package(c, None, &root, dir, bins, &out_dir, check)?]
            }
            None => c
                .variants
                .iter()
                .map(|v| package(c, Some(v), &root, dir, bins, &out_dir, check))
                .collect::<Result<_, _>>()?,
        };
        for [two, three] in packaged {
            fmi2.push(two);
            fmi3.push(three);
        }
    }
    let mut fmus = Vec::new();
    for (fmi, of_version) in [(Fmi::V2, fmi2), (Fmi::V3, fmi3)] {
        // The systems need the workspace's own FMUs: not packaged for a user's FMU.
        // Each version's system holds that version's FMUs.
        let built: Vec<String> = of_version
            .iter()
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect();
        fmus.extend(of_version);
        if user.is_none() {
            for dir in system_dirs(&root)? {
                let systems = out_dir.join(fmi.subdir());
                fmus.extend(package_system(&dir, &systems, &built)?);
            }
        }
    }
    Ok(fmus)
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

#[cfg(test)]
mod system_tests {
    use super::*;

    #[test]
    fn fmu_sources_are_the_resources_fmus_once_each_in_order() {
        let ssd = r#"<ssd:Component name="a" source="resources/A.fmu"/>
            <ssd:ParameterBinding source="resources/p.ssv"/>
            <Simulator name="b" source="resources/B.fmu"/>
            <Simulator name="c" source="resources/A.fmu"/>
            <Simulator name="d" source="elsewhere/C.fmu"/>"#;
        assert_eq!(fmu_sources(ssd), ["A", "B"]);
        assert!(fmu_sources(r#"source="resources/unterminated.fmu"#).is_empty());
    }

    #[test]
    fn a_system_is_packaged_with_its_fmus_or_skipped_without_them() {
        let base = std::env::temp_dir().join(format!("build-fmu-sys-{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        let (sys, out) = (base.join("Loop"), base.join("out"));
        fs::create_dir_all(sys.join("extra")).unwrap();
        fs::create_dir_all(&out).unwrap();
        fs::write(
            sys.join("SystemStructure.ssd"),
            r#"source="resources/A.fmu""#,
        )
        .unwrap();
        fs::write(sys.join("extra/notes.txt"), "x").unwrap();
        fs::write(out.join("A.fmu"), "fmu bytes").unwrap();
        assert_eq!(package_system(&sys, &out, &["B".into()]).unwrap(), None);
        let ssp = package_system(&sys, &out, &["A".into()]).unwrap().unwrap();
        assert_eq!(ssp, out.join("Loop.ssp"));
        let mut ar = zip::ZipArchive::new(fs::File::open(&ssp).unwrap()).unwrap();
        let names: Vec<String> = (0..ar.len())
            .map(|i| ar.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        assert_eq!(
            names,
            ["SystemStructure.ssd", "extra/notes.txt", "resources/A.fmu"]
        );
        assert_eq!(
            fs::read(out.join("Loop/resources/A.fmu")).unwrap(),
            b"fmu bytes"
        );
        fs::remove_dir_all(&base).unwrap();
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(fmus) => {
            for fmu in fmus {
                let size = fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0);
                println!("build-fmu: wrote {} ({size} bytes)", fmu.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("build-fmu: error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_utc_calendar_dates() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year), 12:34:56.
        assert_eq!(iso8601_utc(951_827_696), "2000-02-29T12:34:56Z");
        assert_eq!(iso8601_utc(1_798_761_599), "2026-12-31T23:59:59Z");
        assert_eq!(iso8601_utc(-1), "1969-12-31T23:59:59Z");
    }

    /// A thin 64-bit Mach-O header (magic, CPU type, subtype) padded to `len` bytes.
    fn thin(cpu: u32, sub: u32, len: usize) -> Vec<u8> {
        let mut b = Vec::new();
        for v in [0xfeed_facf_u32, cpu, sub] {
            b.extend(v.to_le_bytes());
        }
        b.resize(len, 0xab);
        b
    }

    #[test]
    fn a_universal_macho_holds_each_slice_aligned_with_its_cpu() {
        let be = |b: &[u8], at: usize| u32::from_be_bytes(b[at..at + 4].try_into().unwrap());
        let (x86, arm) = (thin(0x0100_0007, 3, 20_000), thin(0x0100_000c, 0, 5_000));
        let fat = universal_macho(&[x86.clone(), arm.clone()]).unwrap();
        assert_eq!((be(&fat, 0), be(&fat, 4)), (0xcafe_babe, 2));
        // fat_arch: cputype, cpusubtype, offset, size, align (log2)
        let arch = |i: usize| -> [u32; 5] { std::array::from_fn(|k| be(&fat, 8 + 20 * i + 4 * k)) };
        assert_eq!(arch(0), [0x0100_0007, 3, 16_384, 20_000, 14]);
        // 16 384 + 20 000 rounded up to the next 16 KiB
        assert_eq!(arch(1), [0x0100_000c, 0, 49_152, 5_000, 14]);
        assert_eq!(&fat[16_384..36_384], &x86[..]);
        assert_eq!(&fat[49_152..], &arm[..]);
        assert!(universal_macho(&[vec![0; 64]]).is_err(), "not a Mach-O");
    }

    #[test]
    fn library_files_are_named_per_platform() {
        assert_eq!(library_file("x86_64-pc-windows-gnu", "m_fmu"), "m_fmu.dll");
        assert_eq!(
            library_file("aarch64-apple-darwin", "m_fmu"),
            "libm_fmu.dylib"
        );
        assert_eq!(library_file("macos", "m_fmu"), "libm_fmu.dylib");
        assert_eq!(
            library_file("aarch64-unknown-linux-gnu.2.17", "m_fmu"),
            "libm_fmu.so"
        );
        let root = Path::new("/t");
        assert_eq!(
            examples_dir(root, "x86_64-unknown-linux-gnu.2.17"),
            Path::new("/t/x86_64-unknown-linux-gnu/release/examples")
        );
        // Every shipped folder has its extension; one target per platform but darwin64.
        for p in &PLATFORMS {
            let n = if p.fmi2_dir == Some("darwin64") { 2 } else { 1 };
            assert_eq!(p.targets.len(), n, "{p:?}");
            // One FMI 3.0 tuple per target, of the target's OS and architecture.
            assert_eq!(p.fmi3_dirs.len(), n, "{p:?}");
            for (t, d) in p.targets.iter().zip(p.fmi3_dirs) {
                let (arch, os) = d.split_once('-').unwrap();
                let os = if os == "darwin" { "apple" } else { os };
                assert!(t.starts_with(arch) && t.contains(os), "{t} {d}");
                assert_eq!(extension(t), extension(d));
            }
        }
        assert_eq!(
            PLATFORMS
                .iter()
                .flat_map(|p| p.fmi3_dirs.iter().copied())
                .collect::<Vec<_>>(),
            [
                "x86_64-linux",
                "x86_64-windows",
                "x86_64-darwin",
                "aarch64-darwin",
                "aarch64-linux"
            ]
        );
        assert_eq!(Fmi::V3.subdir(), "fmi3");
        assert_eq!(Fmi::V2.subdir(), "");
        assert_eq!(
            PLATFORMS
                .iter()
                .filter_map(|p| p.fmi2_dir)
                .map(extension)
                .collect::<Vec<_>>(),
            ["so", "dll", "dylib"]
        );
    }

    #[test]
    fn generation_time_goes_after_the_tool() {
        let x = with_generation_time(r#"<a generationTool="t 1" b="c">"#, 0).unwrap();
        assert_eq!(
            x,
            r#"<a generationTool="t 1" generationDateAndTime="1970-01-01T00:00:00Z" b="c">"#
        );
        assert_eq!(
            model_identifier(r#"<C modelIdentifier="M"/>"#).unwrap(),
            "M"
        );
    }
}
