//! The `pspec` binary: everything is in [`pbrt::tools::pspec`].

fn main() {
    let args: Vec<String> = std::env::args_os()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    std::process::exit(pbrt::tools::pspec::main(args));
}
