//! The `rgb2spec_opt` binary: everything is in [`pbrt::tools::rgb2spec_opt`].

fn main() {
    let args: Vec<String> = std::env::args_os()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    std::process::exit(pbrt::tools::rgb2spec_opt::main(args));
}
