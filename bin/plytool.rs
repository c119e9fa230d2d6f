//! The `plytool` binary: everything is in [`pbrt::tools::plytool`].

fn main() {
    let args: Vec<String> = std::env::args_os().skip(1).map(|a| a.to_string_lossy().into_owned()).collect();
    let (mut out, mut err) = (std::io::BufWriter::new(std::io::stdout().lock()), std::io::stderr().lock());
    let code = pbrt::tools::plytool::main(&args, &mut pbrt::tools::plytool::Ctx { out: &mut out, err: &mut err });
    use std::io::Write;
    let _ = out.flush();
    std::process::exit(code);
}
