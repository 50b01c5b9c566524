//! Rewrites `assets/thermal/ma2.csv` and `ma4.csv` from [`trajectory::reconstructed_profile`].
//!
//! `cargo run -p trajectory --example regenerate_thermal_tables`

use std::path::Path;

fn main() -> std::io::Result<()> {
    let repo_root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (mach, t_max_k, relative) in trajectory::thermal::RECONSTRUCTED_TABLES {
        let path = repo_root.join(relative);
        std::fs::write(&path, trajectory::reconstructed_table_csv(mach, t_max_k))?;
        println!("wrote {relative}");
    }
    Ok(())
}
