//! Writes WastegateEngine's modelDescription.xml and documentation for `build-fmu`.
fn main() -> std::process::ExitCode {
    fmi_layer::describe_main::<wastegate_engine::model::WastegateEngine>()
}
