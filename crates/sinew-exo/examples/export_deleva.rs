//! Write the anthropometric model as an `.osim` file (input of
//! `tools/opensim_ref/exo_refs.py`):
//!
//! ```sh
//! cargo run -p sinew-exo --example export_deleva -- 1.75 75 tests/data/exo/deleva_male_175cm_75kg.osim
//! ```

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        return Err("usage: export_deleva HEIGHT_M MASS_KG OUT.osim".into());
    }
    let h: f64 = args[1].parse()?;
    let m: f64 = args[2].parse()?;
    let a = sinew_exo::anthropometry::build(h, m, sinew_exo::anthropometry::Sex::Male)?;
    sinew_exo::osim_export::write(
        &a.model,
        "Sinew anthropometric model: segment parameters of de Leva (1996) J Biomech 29:1223-1230 (Table 4, male); see crates/sinew-exo/src/anthropometry.rs",
        std::path::Path::new(&args[3]),
    )?;
    println!("{}: {} bodies, {} coordinates, {:.2} kg", args[3], a.model.bodies().len() - 1, a.model.nq(), a.model.total_mass_kg());
    Ok(())
}
