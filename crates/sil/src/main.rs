fn main() { eprintln!("ndo-smc-sil: not implemented yet"); std::process::exit(1) }
