//! The `fm` command-line tool.

fn main() {
    eprintln!("fm: not implemented yet");
    std::process::exit(2);
}
