//! `cargo run -p wastegate-engine --bin update-parameter-table`: rewrites the generated
//! parameter table of `docs/model.md` from `plant/parameters.rs` (see
//! `wastegate_engine::plant::parameter_table`).

use std::process::ExitCode;
use wastegate_engine::plant::parameter_table::updated;

fn main() -> ExitCode {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/model.md");
    let result = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|text| updated(&text).map(|new| (text, new)))
        .and_then(|(text, new)| {
            if new == text {
                Ok(false)
            } else {
                std::fs::write(&path, new)
                    .map(|_| true)
                    .map_err(|e| e.to_string())
            }
        });
    match result {
        Ok(changed) => {
            let what = if changed { "wrote" } else { "current:" };
            eprintln!("update-parameter-table: {what} {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("update-parameter-table: {}: {e}", path.display());
            ExitCode::FAILURE
        }
    }
}
