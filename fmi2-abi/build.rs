fn main() {
    println!("cargo:rerun-if-changed=c/host_logger.c");
    cc::Build::new()
        .file("c/host_logger.c")
        .warnings(true)
        .compile("fmi2_abi_host_logger");
}
