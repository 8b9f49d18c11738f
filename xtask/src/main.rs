//! Project automation: `cargo xtask eval --dataset NAME ...` (issue 4).

fn main() {
    eprintln!("xtask: no subcommand is implemented yet (evaluation tables arrive with issue 4)");
    std::process::exit(2);
}
