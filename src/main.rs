fn main() -> std::process::ExitCode {
    ballpass::cli::main()
}
