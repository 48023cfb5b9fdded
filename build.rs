fn main() {
    println!("cargo:rustc-link-arg-bin=sinew=-no-pie");
}
