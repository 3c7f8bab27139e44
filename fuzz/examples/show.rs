//! Prints the automaton a `check` or `run` fuzz input stands for, to read a crash:
//! `cargo run --manifest-path fuzz/Cargo.toml --example show -- FILE`.

fn main() -> std::io::Result<()> {
    for path in std::env::args().skip(1) {
        let data = std::fs::read(&path)?;
        print!("{}", hexa_fuzz::fuzz_harness::automaton_source(&data));
    }
    Ok(())
}
