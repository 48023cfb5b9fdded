//! The markers' share of the Gauss–Newton normal equations `A = JᵀJ`,
//! `g = Jᵀr`, summed up the kinematic tree as the composite-rigid-body
//! algorithm sums inertias (Featherstone 2008, *Rigid Body Dynamics
//! Algorithms*, §6.2), without forming the Jacobian.
//!
//! # Derivation
//!
//! A marker `i` at `p` on body `b`, with residual `rᵢ = sᵢ (p − m̂ᵢ)`, has
//! the Jacobian column `sᵢ (ω × (p − o) + v)` for each axis `(ω, v)` of a
//! joint supporting `b` (`o` the joint's `M` origin, `v` its velocity per
//! unit rate). Written about a reference point `c` as the spatial motion
//! `S = (ω, u)`, `u = v + ω × (c − o)`, and with `p̃ = p − c`, the column is
//! `sᵢ X(p̃) S` with `X(p̃) = [−[p̃]×  1]`. Then
//!
//! ```text
//! Aₐᵦ = Σᵢ sᵢ² Sₐᵀ X(p̃ᵢ)ᵀX(p̃ᵢ) Sᵦ = Sₐᵀ W Sᵦ,
//! W   = Σᵢ mᵢ [ |p̃ᵢ|²1 − p̃ᵢp̃ᵢᵀ   [p̃ᵢ]× ]      (mᵢ = sᵢ²)
//!             [ [p̃ᵢ]×ᵀ           1    ]
//! gₐ  = Sₐᵀ f,   f = Σᵢ sᵢ (p̃ᵢ × rᵢ, rᵢ)
//! ```
//!
//! over the markers moved by both axes: those below the deeper of the two
//! joints. `W` is the spatial inertia, about `c` and in ground axes, of
//! point masses `mᵢ` at the markers, and `f` a spatial force; both are
//! additive over bodies, so one pass from the leaves to the root gives each
//! joint the sums over its subtree (`W` is kept as mass `m`, first moment
//! `h = Σ mᵢ p̃ᵢ` and rotational inertia `Θ`). With `F = W Sₐ =
//! (Θω + h × u, ω × h + m u)`, each entry is one 6-vector dot product
//! `Sᵦᵀ F`. The cost is a few operations per marker plus a few per pair of
//! axes on one branch, against `3 × axes` per marker for the Jacobian
//! itself and a dot product over the markers per entry for `JᵀJ`.
//!
//! `c` is the centroid of the observed markers, which keeps the sums'
//! terms (`|p̃|²`) close to the size of the entries they add up to.
//! Coupled coordinates fold into their independent variable through the
//! factors `∂q/∂x` the caller passes, as in the Jacobian.

use nalgebra::{DMatrix, Vector3};
use sinew_model::{Model, Workspace};

use crate::problem::MarkerInUse;

/// Marks a coordinate that is not an unknown (in `d_var`).
pub(crate) const NONE: usize = usize::MAX;

/// Per-worker buffers of [`add_markers`], sized for one model.
#[derive(Debug, Clone)]
pub(crate) struct Composite {
    /// Per body: `m`, `h` (3), `Θ` (xx, yy, zz, xy, xz, yz), `f` (angular 3,
    /// linear 3), first of the body's own markers, then of its subtree.
    sums: Vec<[f64; 16]>,
    /// Each joint's axes as one spatial motion per unknown:
    /// `var[start[j]..start[j + 1]]` and `s[…]` (ω then u).
    start: Vec<usize>,
    var: Vec<usize>,
    s: Vec<[f64; 6]>,
}

impl Composite {
    pub(crate) fn new(model: &Model) -> Self {
        let axes: usize = model.joints().iter().map(|j| j.axes.len().max(j.coordinates.len())).sum();
        Self {
            sums: vec![[0.0; 16]; model.bodies().len()],
            start: vec![0; model.joints().len() + 1],
            var: Vec::with_capacity(axes),
            s: Vec::with_capacity(axes),
        }
    }
}

/// What the markers contribute to the normal equations at one point.
pub(crate) struct MarkerRows<'a> {
    pub markers: &'a [MarkerInUse],
    /// Ground positions of the markers at the point (m).
    pub pos: &'a [Vector3<f64>],
    /// `sᵢ = √(wᵢ/W)`, zero for a marker without data.
    pub scale: &'a [f64],
    /// The residual vector; marker `i`'s rows are `3i..3i+3`.
    pub r: &'a [f64],
    /// `∂q_k/∂x = d_fac[k] e_{d_var[k]}` (`d_var[k]` = [`NONE`]: not moved
    /// by an unknown).
    pub d_var: &'a [usize],
    pub d_fac: &'a [f64],
}

/// Add the markers' `JᵀJ` (into the lower triangle of `a`, when given)
/// and `Jᵀr` (into `g`) at the kinematics `ws`.
pub(crate) fn add_markers(model: &Model, ws: &Workspace, rows: &MarkerRows<'_>, buf: &mut Composite, mut a: Option<&mut DMatrix<f64>>, g: &mut [f64]) {
    let MarkerRows { markers, pos, scale, r, d_var, d_fac } = *rows;
    let mut c = Vector3::zeros();
    let mut seen = 0.0;
    for (p, &s) in pos.iter().zip(scale) {
        if s != 0.0 {
            c += p;
            seen += 1.0;
        }
    }
    if seen == 0.0 {
        return;
    }
    c /= seen;
    let sums = &mut buf.sums;
    for b in sums.iter_mut() {
        *b = [0.0; 16];
    }
    for (i, mk) in markers.iter().enumerate() {
        let s = scale[i];
        if s == 0.0 {
            continue;
        }
        let x = pos[i] - c;
        let ri = Vector3::new(r[3 * i], r[3 * i + 1], r[3 * i + 2]);
        let m = s * s;
        let xr = x.cross(&ri) * s;
        let b = &mut sums[mk.body.get()];
        // The mass also marks the bodies with markers below them.
        b[0] += m;
        if a.is_some() {
            b[1] += m * x.x;
            b[2] += m * x.y;
            b[3] += m * x.z;
            b[4] += m * (x.y * x.y + x.z * x.z);
            b[5] += m * (x.x * x.x + x.z * x.z);
            b[6] += m * (x.x * x.x + x.y * x.y);
            b[7] -= m * x.x * x.y;
            b[8] -= m * x.x * x.z;
            b[9] -= m * x.y * x.z;
        }
        b[10] += xr.x;
        b[11] += xr.y;
        b[12] += xr.z;
        b[13] += s * ri.x;
        b[14] += s * ri.y;
        b[15] += s * ri.z;
    }
    // Leaves to root (joints are in topological order).
    let joints = model.joints();
    for j in joints.iter().rev() {
        let child = sums[j.child.get()];
        if child[0] != 0.0 {
            let parent = &mut sums[j.parent.get()];
            for (p, ch) in parent.iter_mut().zip(child) {
                *p += ch;
            }
        }
    }
    // Each joint's axes about `c`, summed per unknown.
    let (start, var, sv) = (&mut buf.start, &mut buf.var, &mut buf.s);
    var.clear();
    sv.clear();
    for (ji, cols) in ws.columns.iter().enumerate() {
        let first = var.len();
        start[ji] = first;
        let oc = c - ws.o_m[ji];
        for col in cols {
            let v = d_var[col.coord.get()];
            if v == NONE {
                continue;
            }
            let f = d_fac[col.coord.get()];
            let w = col.w * f;
            let u = (col.v + col.w.cross(&oc)) * f;
            match var[first..].iter().position(|&e| e == v) {
                Some(k) => {
                    let e = &mut sv[first + k];
                    for k in 0..3 {
                        e[k] += w[k];
                        e[3 + k] += u[k];
                    }
                }
                None => {
                    var.push(v);
                    sv.push([w.x, w.y, w.z, u.x, u.y, u.z]);
                }
            }
        }
    }
    start[ws.columns.len()] = var.len();
    for (ji, j) in joints.iter().enumerate() {
        let b = &sums[j.child.get()];
        if b[0] == 0.0 {
            continue;
        }
        for ea in start[ji]..start[ji + 1] {
            let va = var[ea];
            let sa = &sv[ea];
            g[va] += sa[0] * b[10] + sa[1] * b[11] + sa[2] * b[12] + sa[3] * b[13] + sa[4] * b[14] + sa[5] * b[15];
            let Some(a) = a.as_deref_mut() else { continue };
            let (nn, a) = (a.nrows(), a.as_mut_slice());
            let (w, u) = (Vector3::new(sa[0], sa[1], sa[2]), Vector3::new(sa[3], sa[4], sa[5]));
            let h = Vector3::new(b[1], b[2], b[3]);
            let top =
                Vector3::new(b[4] * w.x + b[7] * w.y + b[8] * w.z, b[7] * w.x + b[5] * w.y + b[9] * w.z, b[8] * w.x + b[9] * w.y + b[6] * w.z) + h.cross(&u);
            let bottom = w.cross(&h) + u * b[0];
            let f = [top.x, top.y, top.z, bottom.x, bottom.y, bottom.z];
            // The axes on the branch from the root down to this one; each
            // unordered pair once.
            for &jk in model.support(j.child) {
                let end = if jk == ji { ea + 1 } else { start[jk + 1] };
                for eb in start[jk]..end {
                    let vb = var[eb];
                    let sb = &sv[eb];
                    let t = sb[0] * f[0] + sb[1] * f[1] + sb[2] * f[2] + sb[3] * f[3] + sb[4] * f[4] + sb[5] * f[5];
                    if eb == ea {
                        a[va + va * nn] += t;
                    } else if va == vb {
                        // Two axes of one unknown (a coupled coordinate in
                        // another joint): the cross term counts twice.
                        a[va + va * nn] += 2.0 * t;
                    } else {
                        a[va.max(vb) + va.min(vb) * nn] += t;
                    }
                }
            }
        }
    }
}

/// The markers' rows of the dense Jacobian `∂r/∂x` (for tests and
/// diagnostics; the solver itself never forms it).
pub(crate) fn marker_jacobian(model: &Model, ws: &Workspace, rows: &MarkerRows<'_>, jac: &mut DMatrix<f64>) {
    let MarkerRows { markers, pos, scale, d_var, d_fac, .. } = *rows;
    for (i, mk) in markers.iter().enumerate() {
        let s = scale[i];
        if s == 0.0 {
            continue;
        }
        for &ji in model.support(mk.body) {
            for col in &ws.columns[ji] {
                let v = d_var[col.coord.get()];
                if v == NONE {
                    continue;
                }
                let dk = (col.w.cross(&(pos[i] - ws.o_m[ji])) + col.v) * (s * d_fac[col.coord.get()]);
                for row in 0..3 {
                    jac[(3 * i + row, v)] += dk[row];
                }
            }
        }
    }
}
