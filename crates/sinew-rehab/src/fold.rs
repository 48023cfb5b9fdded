//! Folding generalised forces onto the independent coordinates.
//!
//! A CoordinateCouplerConstraint makes `q_d = s · f(q_i)`. The power of the
//! generalised forces is `Σ_j τ_j q̇_j`, and `q̇_d = g q̇_i` with
//! `g = s f'(q_i)`, so a device driving only the independent coordinates
//! must supply `τ̃_i = τ_i + g τ_d` (virtual work; applied last coupler
//! first so chains of couplers resolve).

use sinew_model::CoordIndex;
use sinew_model::Model;

/// `τ` over the coordinates `coords` (ID column order), `[frame][k]`, with
/// `q` `[frame][model coordinate]`. Returns the independent coordinates (model
/// indices, in `coords` order) and `τ̃` `[frame][k]`, N·m or N.
pub fn fold_generalised_forces(model: &Model, coords: &[CoordIndex], tau: &[Vec<f64>], q: &[Vec<f64>]) -> (Vec<CoordIndex>, Vec<Vec<f64>>) {
    let dependent: Vec<CoordIndex> = model.couplers().iter().map(|c| c.dependent).collect();
    let indep: Vec<CoordIndex> = coords.iter().copied().filter(|c| !dependent.contains(c)).collect();
    let out = tau
        .iter()
        .zip(q)
        .map(|(row, qf)| {
            let mut full = vec![0.0; model.nq()];
            for (k, &c) in coords.iter().enumerate() {
                full[c] = row[k];
            }
            for c in model.couplers().iter().rev() {
                let g = c.scale_factor * c.function.deriv(qf[c.independent]);
                full[c.independent] += g * full[c.dependent];
                full[c.dependent] = 0.0;
            }
            indep.iter().map(|&c| full[c]).collect()
        })
        .collect();
    (indep, out)
}
