//! Writes BoostReference's modelDescription.xml and documentation for `build-fmu`.
fn main() -> std::process::ExitCode {
    fmi_layer::describe_main::<boost_reference::model::BoostReference>()
}
