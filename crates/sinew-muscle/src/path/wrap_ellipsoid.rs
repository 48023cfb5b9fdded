//! Wrapping over an ellipsoid (OpenSim `WrapEllipsoid`, after SIMM).
//!
//! Ellipsoid `Σ (xᵢ/aᵢ)² = 1` centred on the origin of the wrap frame. All
//! work is done in coordinates scaled by `f = 3/(a₁ + a₂ + a₃)`; results are
//! scaled back. For a segment `p₁ → p₂`:
//!
//! 1. `InsideRadius` if an end point is inside (`Σ (pᵢ/aᵢ)² − 1 < −10⁻⁴`);
//!    no wrap if `p₁`, `p₂` are (nearly) in the same direction from the
//!    centre or the segment does not cross the ellipsoid twice strictly
//!    between its ends. Otherwise the wrap is always `Mandatory`.
//! 2. A wrapping plane through `p₁`, `p₂` and a surface point `c₁` is chosen
//!    (`PathWrap` method):
//!    * *axial* ("Frans" technique): take the coordinate axis most parallel
//!      to the segment, the point `s_v` where the chord between the two
//!      intersection points crosses the plane where that coordinate is zero,
//!      and `c₁` = the surface point closest to `s_v` in that cross-section;
//!    * *midpoint*: `s_v` = chord midpoint, `c₁` = closest surface point;
//!    * *hybrid* (default): the axial result when the segment is nearly
//!      parallel to an axis (|cos| ≥ 0.9), the "fan" result (mean direction
//!      from 298 chord samples to their closest surface points, applied at
//!      the chord midpoint) when |cos| ≤ 0.7073, blended linearly in between,
//!      with the axial weight faded out when `s_v` falls near the chord's ends.
//!
//!    A quadrant constraint mirrors `c₁` to the active side (and, if the fan
//!    contributed, pulls it back towards the symmetry plane by the fan weight).
//! 3. Each tangent point `rᵢ` solves, by OpenSim's damped Gauss–Newton
//!    (Levenberg–Marquardt) iteration from `c₁` (at most 50 steps, stopping
//!    when the squared residual is below 10⁻⁸ in scaled units), the four
//!    equations: `rᵢ` in the wrapping plane, on the surface, and with `pᵢ` on
//!    the tangent plane at `rᵢ`.
//! 4. The path on the surface is the plane's cross-section between `r₁` and
//!    `r₂`, sampled by rays from the point where the plane meets the
//!    coordinate axis most normal to it, in `⌊|r₁ − r₂| / 1 mm⌋` (≤ 499)
//!    equal angle steps; its length is the sum of the chords. A constrained
//!    wrap that starts or ends the wrong way goes round the far side instead.
//!
//! The closest-point problems use D. Eberly's method (Graphics Gems IV):
//! Newton's method on the Lagrange-multiplier equation, with the planar
//! special cases for points on a coordinate plane, as OpenSim does. The
//! fan's 298 searches, most of a hybrid wrap's cost, run 16 side by side
//! (in AVX2 registers where the CPU has them), each with exactly the
//! operations of one search on its own, so the result is bit for bit
//! that of OpenSim's order, one sample at a time.
//!
//! Because the surface path is a polyline whose number of chords depends on
//! `|r₁ − r₂|`, the length has tiny jumps (≪ 10⁻⁶ m) where the count changes,
//! and its derivative is not exactly the force-based moment arm OpenSim
//! reports (see [`crate::path`]).
//!
//! Reference: OpenSim 4.6 `WrapEllipsoid::wrapLine`, `calcTangentPoint`,
//! `CalcDistanceOnEllipsoid`, `findClosestPoint`, `closestPointToEllipse`
//! (opensim-core, Apache-2.0); the behaviour is reproduced, the code is
//! Sinew's own.

use nalgebra::{Matrix4, Vector3, Vector4};

use super::WrapMethod;
use super::wrap::{Quadrant, WrapCode, WrapLine, dsign, unit_or_zero};

const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const NUM_FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
/// Fan samples whose closest points are searched side by side.
const FAN_LANES: usize = 16;
/// Target chord length of the surface path, m.
const SEGMENT_M: f64 = 0.001;
/// Values within this of zero count as zero in the closest-point special
/// cases (SIMM's `ROUNDOFF_ERROR`).
const ROUNDOFF: f64 = 2e-13;

pub(crate) fn wrap_line(p1_in: &Vector3<f64>, p2_in: &Vector3<f64>, dims: &Vector3<f64>, quadrant: Quadrant, method: WrapMethod) -> WrapLine {
    let factor = 3.0 / dims.sum();
    let p1 = p1_in * factor;
    let p2 = p2_in * factor;
    let a = dims * factor;
    let level = |p: &Vector3<f64>| p.component_div(&a).norm_squared() - 1.0;
    let p1e = level(&p1);
    let p2e = level(&p2);
    if p1e < -0.0001 || p2e < -0.0001 {
        return WrapLine::none(WrapCode::InsideRadius);
    }
    let p1p2 = p1 - p2;
    if (unit_or_zero(&p1).dot(&unit_or_zero(&p2)) - 1.0).abs() < 0.0001 {
        return WrapLine::none(WrapCode::NoWrap);
    }
    // Intersections p2 + λ (p1 − p2), λ ∈ (0, 1) both.
    let f1 = p1p2.component_div(&a);
    let f2 = p2.component_div(&a);
    let qa = f1.dot(&f1);
    let qb = 2.0 * f1.dot(&f2);
    let qc = f2.dot(&f2) - 1.0;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return WrapLine::none(WrapCode::NoWrap);
    }
    let l1 = (-qb + disc.sqrt()) / (2.0 * qa);
    let l2 = (-qb - disc.sqrt()) / (2.0 * qa);
    let inside = |l: f64| 0.0 < l && l < 1.0;
    if !(inside(l1) && inside(l2)) {
        return WrapLine::none(WrapCode::NoWrap);
    }
    let x1 = p2 + p1p2 * l1;
    let x2 = p2 + p1p2 * l2;
    let chord = x2 - x1;

    // ---- wrapping plane: the surface point c1 ----
    let mut mu = unit_or_zero(&p1p2).abs();
    let mut t = [0.0; 3];
    let mut sv_axis = [Vector3::zeros(); 3];
    let mut c1_axis = [Vector3::repeat(f64::NAN); 3];
    for i in 0..3 {
        t[i] = -x1[i] / chord[i];
        sv_axis[i] = x1 + chord * t[i];
        closest_point(&a, &sv_axis[i], Some(i), &mut c1_axis[i]);
    }
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }
    let mut c1 = Vector3::repeat(f64::NAN);
    let mut fan_weight = f64::NEG_INFINITY;
    match method {
        WrapMethod::Hybrid | WrapMethod::Axial => {
            if method == WrapMethod::Hybrid && mu[best] > MU_BLEND_MIN {
                // Fade the axial solution out when s_v nears the chord ends.
                let tb = t[best];
                let s = if !(0.0..=1.0).contains(&tb) {
                    0.0
                } else if tb < SV_BOUNDARY_BLEND {
                    tb / SV_BOUNDARY_BLEND
                } else if tb > 1.0 - SV_BOUNDARY_BLEND {
                    (1.0 - tb) / SV_BOUNDARY_BLEND
                } else {
                    1.0
                };
                if s < 1.0 {
                    mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
                }
            }
            if method == WrapMethod::Axial || mu[best] > MU_BLEND_MIN {
                c1 = c1_axis[best];
            }
            if method == WrapMethod::Hybrid && mu[best] < MU_BLEND_MAX {
                let mid = x1 + chord * 0.5;
                // (Output buffers start from what OpenSim's hold at this point;
                // they only matter if Newton's method fails.)
                let blade_sum = fan_blade_sum(&a, &x1, &chord, c1_axis[0]);
                let fan_target = mid + unit_or_zero(&blade_sum);
                if mu[best] <= MU_BLEND_MIN {
                    closest_point(&a, &fan_target, None, &mut c1);
                    fan_weight = 1.0;
                } else {
                    let w = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                    let mut c_fan = c1_axis[1];
                    closest_point(&a, &fan_target, None, &mut c_fan);
                    let blended = c1 * w + c_fan * (1.0 - w);
                    closest_point(&a, &blended, None, &mut c1);
                    fan_weight = 1.0 - w;
                }
            }
        }
        WrapMethod::Midpoint => {
            closest_point(&a, &(x1 + chord * 0.5), None, &mut c1);
        }
    }

    // Start the tangent-point search at c1 (axial: only if s_v is inside the
    // chord; otherwise at the intersection points).
    let use_c1 = method != WrapMethod::Axial || (t[best] > 0.0 && t[best] < 1.0);
    let (mut r1, mut r2) = if use_c1 { (c1, c1) } else { (x1, x2) };

    if quadrant.constrained() {
        let ax = quadrant.axis;
        if dsign(c1[ax]) != quadrant.sign {
            let original = c1[ax];
            c1[ax] = -c1[ax];
            r1 = c1;
            r2 = c1;
            // OpenSim only pulls the mirrored point back when the fan took
            // part (its test for "fan weight unset" can never succeed).
            if fan_weight > 0.0 {
                let w = fan_weight.min(1.0);
                let mid = 0.5 * (original + c1[ax]);
                c1[ax] += w * (mid - c1[ax]);
                let target = c1;
                closest_point(&a, &target, None, &mut c1);
            }
        }
    }

    let vs = unit_or_zero(&p1p2.cross(&(p1 - c1)));
    let vs4 = -vs.dot(&c1);
    tangent_point(p1e, &mut r1, &p1, &a, &vs, vs4);
    tangent_point(p2e, &mut r2, &p2, &a, &vs, vs4);

    let mut far_side = false;
    let mut path = surface_path(&r1, &r2, &a, &vs, vs4, far_side, factor);
    if quadrant.constrained() && path.points > 2 && !far_side {
        let wrong = |p: &Vector3<f64>, r: &Vector3<f64>, w: &Vector3<f64>| unit_or_zero(&(p - r)).dot(&unit_or_zero(&(w - r))) > 0.0;
        if wrong(&p1, &r1, &path.second) || wrong(&p2, &r2, &path.second_last) {
            far_side = true;
            path = surface_path(&r1, &r2, &a, &vs, vs4, far_side, factor);
        }
    }
    WrapLine { code: WrapCode::Mandatory, r1: r1 / factor, r2: r2 / factor, length: path.length / factor }
}

/// Summary of the sampled surface path (scaled units).
struct SurfacePath {
    length: f64,
    points: usize,
    /// The second and second-to-last sample (for the wrong-way test).
    second: Vector3<f64>,
    second_last: Vector3<f64>,
}

/// Length of the plane section of the ellipsoid from `r1` to `r2` (scaled
/// units), sampled as a polyline.
fn surface_path(r1: &Vector3<f64>, r2: &Vector3<f64>, a: &Vector3<f64>, vs: &Vector3<f64>, vs4: f64, far_side: bool, factor: f64) -> SurfacePath {
    let len_m = (r1 - r2).norm() / factor;
    if len_m < SEGMENT_M {
        return SurfacePath { length: len_m * factor, points: 2, second: *r2, second_last: *r1 };
    }
    let n_seg = ((len_m / SEGMENT_M) as usize).min(499);
    // Ray origin: where the plane meets the coordinate axis most normal to it.
    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut a0 = Vector3::zeros();
    a0[imax] = -vs4 / vs[imax];
    let e1 = unit_or_zero(&(r1 - a0));
    let e2 = unit_or_zero(&(r2 - a0));
    let phi0 = e1.dot(&e2).acos();
    let dphi = if far_side { -(2.0 * std::f64::consts::PI - phi0) / n_seg as f64 } else { phi0 / n_seg as f64 };
    let normal = unit_or_zero(&e1.cross(&e2));
    let ey = normal.cross(&e1);
    let g = a0.component_div(a);
    let gg = g.dot(&g) - 1.0;
    let mut prev = *r1;
    let mut length = 0.0;
    let mut second = *r2;
    let mut second_last = *r1;
    for i in 0..n_seg - 1 {
        let phi = (i + 1) as f64 * dphi;
        let dir = e1 * phi.cos() + ey * phi.sin();
        let h = dir.component_div(a);
        let qa = h.dot(&h);
        let qb = 2.0 * h.dot(&g);
        let reach = (-qb + (qb * qb - 4.0 * qa * gg).sqrt()) / (2.0 * qa);
        let s = a0 + dir * reach;
        if i == 0 {
            second = s;
        }
        second_last = s;
        length += (s - prev).norm();
        prev = s;
    }
    length += (r2 - prev).norm();
    SurfacePath { length, points: n_seg + 1, second, second_last }
}

/// OpenSim's damped Gauss–Newton solve for a tangent point (scaled units):
/// unknowns `θ = (r, d)`, residuals
///
/// ```text
/// e₀ = v·r + v₄                     (r in the wrapping plane)
/// e₁ = Σ (rᵢ/aᵢ)² − 1              (r on the surface)
/// e₂ = n(r)·r + d,  e₃ = n(r)·p + d  (p on the tangent plane at r),
/// ```
///
/// `n(r) = 2 r/a²`. Each step solves `(JJᵀ + α diag) δ = −J e / 16` scaled by
/// `1 − cos¹⁰⁰` of the angle at `p`, raising the damping 4× until the sum of
/// squares drops, then doubling the step while it keeps dropping.
fn tangent_point(pe: f64, r: &mut Vector3<f64>, p: &Vector3<f64>, a: &Vector3<f64>, vs: &Vector3<f64>, vs4: f64) {
    if pe.abs() < 0.0001 {
        *r = *p;
        return;
    }
    let a2 = a.component_mul(a);
    let residual = |r: &Vector3<f64>, d: f64| -> Vector4<f64> {
        let nr = (r * 2.0).component_div(&a2);
        Vector4::new(vs.dot(r) + vs4, r.component_div(a).norm_squared() - 1.0, nr.dot(r) + d, nr.dot(p) + d)
    };
    let mut d = -((*r * 2.0).component_div(&a2)).dot(r);
    let mut e = residual(r, d);
    let mut ssq = e.norm_squared();
    let mut ssqo = ssq;
    let mut alpha = 0.01;
    let pm = unit_or_zero(p);
    let mut nit = 0;
    while ssq > 1e-8 && nit < 50 {
        nit += 1;
        // jac[(i, j)] = ∂e_j/∂θ_i.
        let mut jac = Matrix4::zeros();
        for i in 0..3 {
            jac[(i, 0)] = vs[i];
            jac[(i, 1)] = 2.0 * r[i] / a2[i];
            jac[(i, 2)] = 4.0 * r[i] / a2[i];
            jac[(i, 3)] = 2.0 * p[i] / a2[i];
        }
        jac[(3, 2)] = 1.0;
        jac[(3, 3)] = 1.0;
        let pcos = unit_or_zero(&(p - *r)).dot(&pm);
        let damp = if pcos > 0.1 { 1.0 - pcos.powi(100) } else { 1.0 };
        let v = -(jac * e);
        let mut h = jac * jac.transpose();
        let diag = h.diagonal();
        let mut step = Vector4::zeros();
        let mut tries = 0;
        while ssq >= ssqo && tries < 1000 {
            for i in 0..4 {
                h[(i, i)] = diag[i] * (1.0 + alpha);
            }
            let inv = h.try_inverse().unwrap_or_else(|| Matrix4::repeat(f64::NAN));
            step = inv * v * (damp / 16.0);
            *r += step.fixed_rows::<3>(0);
            d += step[3];
            e = residual(r, d);
            ssqo = ssq;
            ssq = e.norm_squared();
            alpha *= 4.0;
            tries += 1;
        }
        alpha /= 8.0;
        let mut scale = 0.5;
        tries = 0;
        while ssq <= ssqo && tries < 1000 {
            scale *= 2.0;
            *r += step.fixed_rows::<3>(0) * scale;
            d += step[3] * scale;
            e = residual(r, d);
            ssqo = ssq;
            ssq = e.norm_squared();
            tries += 1;
        }
        *r -= step.fixed_rows::<3>(0) * scale;
        d -= step[3] * scale;
        e = residual(r, d);
        ssq = e.norm_squared();
        ssqo = ssq;
    }
}

/// Closest point of the ellipsoid with semi-axes `a` to `p` (Eberly), written
/// to `out`. `special` forces the planar case in the plane `x_special = p_special`;
/// with `None` a coordinate within 2·10⁻¹³ of zero selects it (the plane
/// whose ellipse has the smallest radii sum). When Newton's method does not
/// converge in 64 steps `out` is left unchanged, as in OpenSim.
fn closest_point(a: &Vector3<f64>, p: &Vector3<f64>, special: Option<usize>, out: &mut Vector3<f64>) {
    let axis = special.or_else(|| {
        let mut pick = None;
        let mut min_sum = f64::INFINITY;
        for i in 0..3 {
            if p[i].abs() <= ROUNDOFF {
                let sum = a.sum() - a[i];
                if min_sum > sum {
                    min_sum = sum;
                    pick = Some(i);
                }
            }
        }
        pick
    });
    if let Some(i) = axis {
        // The planar problem in the other two axes, in cyclic order.
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let (x, y) = closest_point_ellipse(a[j], a[k], p[j], p[k]);
        out[i] = p[i];
        out[j] = x;
        out[k] = y;
        return;
    }
    let a2 = a.component_mul(a);
    let pp = p.component_mul(p);
    let k = a2.component_mul(&pp); // a²u², b²v², c²w²
    let inside = p.component_div(a).norm_squared() < 1.0;
    let mut t = if inside { 0.0 } else { a.max() * p.norm() };
    for _ in 0..64 {
        let (pa, qb, rc) = (t + a2[0], t + a2[1], t + a2[2]);
        let (p2, q2, r2) = (pa * pa, qb * qb, rc * rc);
        let f = p2 * q2 * r2 - k[0] * q2 * r2 - k[1] * p2 * r2 - k[2] * p2 * q2;
        if f.abs() < 1e-9 {
            *out = Vector3::new(a2[0] * p[0] / pa, a2[1] * p[1] / qb, a2[2] * p[2] / rc);
            return;
        }
        let (pq, pr, qr) = (pa * qb, pa * rc, qb * rc);
        let pqr = pa * qb * rc;
        let fp = 2.0 * (pqr * (qr + pr + pq) - k[0] * qr * (qb + rc) - k[1] * pr * (pa + rc) - k[2] * pq * (pa + qb));
        t -= f / fp;
    }
}

/// The sum of the unit directions from the chord samples `x₁ + (i/300) c`,
/// `i = 1 … 298`, to their closest surface points (the "fan"). Where
/// Newton's method fails for a sample, the previous sample's point is used
/// (`c` before the first), as OpenSim's buffer does. The samples are
/// searched [`FAN_LANES`] at a time, each exactly as one at a time.
fn fan_blade_sum(a: &Vector3<f64>, x1: &Vector3<f64>, chord: &Vector3<f64>, c: Vector3<f64>) -> Vector3<f64> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { fan_blade_sum_avx2(a, x1, chord, c) };
    }
    fan_blade_sum_body(a, x1, chord, c)
}

/// [`fan_blade_sum`] compiled for AVX2: the lanes' arithmetic in 256-bit
/// registers, the same operations (no fused multiply-adds) and so the same
/// bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fan_blade_sum_avx2(a: &Vector3<f64>, x1: &Vector3<f64>, chord: &Vector3<f64>, c: Vector3<f64>) -> Vector3<f64> {
    fan_blade_sum_body(a, x1, chord, c)
}

/// The work of [`fan_blade_sum`], inlined into each of its compilations.
#[inline(always)]
fn fan_blade_sum_body(a: &Vector3<f64>, x1: &Vector3<f64>, chord: &Vector3<f64>, mut c: Vector3<f64>) -> Vector3<f64> {
    let mut blade_sum = Vector3::zeros();
    let mut i = 1;
    while i < NUM_FAN_SAMPLES - 1 {
        let n = (NUM_FAN_SAMPLES - 1 - i).min(FAN_LANES);
        let mut s = [Vector3::zeros(); FAN_LANES];
        for (l, sl) in s.iter_mut().enumerate().take(n) {
            *sl = x1 + chord * ((i + l) as f64 / NUM_FAN_SAMPLES as f64);
        }
        if s[..n].iter().any(|p| p.iter().any(|x| x.abs() <= ROUNDOFF)) {
            for sl in &s[..n] {
                closest_point(a, sl, None, &mut c);
                blade_sum += unit_or_zero(&(c - sl));
            }
        } else {
            let found = closest_points(a, &s, n);
            // The points (a failed search keeps the one before), then the
            // unit directions side by side (as `unit_or_zero`), then their
            // sum in sample order.
            let (mut dx, mut dy, mut dz) = ([0.0; FAN_LANES], [0.0; FAN_LANES], [0.0; FAN_LANES]);
            for l in 0..n {
                if let Some(x) = found[l] {
                    c = x;
                }
                (dx[l], dy[l], dz[l]) = (c.x - s[l].x, c.y - s[l].y, c.z - s[l].z);
            }
            for l in 0..FAN_LANES {
                let norm = (dx[l] * dx[l] + dy[l] * dy[l] + dz[l] * dz[l]).sqrt();
                let keep = norm >= f64::EPSILON;
                (dx[l], dy[l], dz[l]) = if keep { (dx[l] / norm, dy[l] / norm, dz[l] / norm) } else { (0.0, 0.0, 0.0) };
            }
            for l in 0..n {
                blade_sum += Vector3::new(dx[l], dy[l], dz[l]);
            }
        }
        i += n;
    }
    blade_sum
}

/// [`closest_point`] of the first `n` (≤ `L`) of `p`, none of them on a
/// coordinate plane (no special axis): the same operations for each point,
/// with the `L` Newton searches interleaved so that their divisions
/// overlap. `None` where Newton's method does not converge (the caller keeps
/// its previous point, as [`closest_point`] leaves `out`).
#[inline(always)]
fn closest_points<const L: usize>(a: &Vector3<f64>, p: &[Vector3<f64>; L], n: usize) -> [Option<Vector3<f64>>; L] {
    let a2 = a.component_mul(a);
    // Per lane (structure of arrays, so that the lanes' arithmetic runs
    // side by side): k = a²u², b²v², c²w² and the Newton variable t.
    let (mut k0, mut k1, mut k2) = ([0.0; L], [0.0; L], [0.0; L]);
    let mut t = [0.0; L];
    let mut active = [false; L];
    let mut converged = [false; L];
    let a_max = a.max();
    for l in 0..L {
        let (x, y, z) = (p[l].x, p[l].y, p[l].z);
        (k0[l], k1[l], k2[l]) = (a2[0] * (x * x), a2[1] * (y * y), a2[2] * (z * z));
        let (xa, ya, za) = (x / a[0], y / a[1], z / a[2]);
        let inside = xa * xa + ya * ya + za * za < 1.0;
        t[l] = if inside { 0.0 } else { a_max * (x * x + y * y + z * z).sqrt() };
        active[l] = l < n;
    }
    for _ in 0..64 {
        let (mut pa, mut qb, mut rc, mut f) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            (pa[l], qb[l], rc[l]) = (t[l] + a2[0], t[l] + a2[1], t[l] + a2[2]);
            let (p2, q2, r2) = (pa[l] * pa[l], qb[l] * qb[l], rc[l] * rc[l]);
            f[l] = p2 * q2 * r2 - k0[l] * q2 * r2 - k1[l] * p2 * r2 - k2[l] * p2 * q2;
        }
        let mut any = false;
        for l in 0..L {
            let now = active[l] && f[l].abs() < 1e-9;
            converged[l] |= now;
            active[l] &= !now;
            any |= active[l];
        }
        if !any {
            break;
        }
        for l in 0..L {
            let (pq, pr, qr) = (pa[l] * qb[l], pa[l] * rc[l], qb[l] * rc[l]);
            let pqr = pa[l] * qb[l] * rc[l];
            let fp = 2.0 * (pqr * (qr + pr + pq) - k0[l] * qr * (qb[l] + rc[l]) - k1[l] * pr * (pa[l] + rc[l]) - k2[l] * pq * (pa[l] + qb[l]));
            let next = t[l] - f[l] / fp;
            // Finished lanes keep their t, so the point below is computed
            // from the t at which the lane converged.
            t[l] = if active[l] { next } else { t[l] };
        }
    }
    let mut out = [None; L];
    for l in 0..L {
        if converged[l] {
            let (pa, qb, rc) = (t[l] + a2[0], t[l] + a2[1], t[l] + a2[2]);
            out[l] = Some(Vector3::new(a2[0] * p[l][0] / pa, a2[1] * p[l][1] / qb, a2[2] * p[l][2] / rc));
        }
    }
    out
}

/// Closest point of the ellipse `(x/a)² + (y/b)² = 1` to `(u, v)` (Eberly,
/// with OpenSim's handling of points on the axes).
fn closest_point_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let near_u = u.abs() <= ROUNDOFF;
    let near_v = v.abs() <= ROUNDOFF;
    let (a2, b2) = (a * a, b * b);
    if near_u && near_v {
        return if a < b { (if u < 0.0 { -a } else { a }, v) } else { (u, if v < 0.0 { -b } else { b }) };
    }
    if near_u {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let yb = y / b;
        return (a * (1.0 - yb * yb).abs().sqrt(), y);
    }
    if near_v {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xa = x / a;
        return (x, b * (1.0 - xa * xa).abs().sqrt());
    }
    let (ku, kv) = (a2 * u * u, b2 * v * v);
    let inside = (u / a) * (u / a) + (v / b) * (v / b) < 1.0;
    let mut t = if inside { 0.0 } else { a.max(b) * (u * u + v * v).sqrt() };
    let (mut p, mut q) = (t + a2, t + b2);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - ku * q * q - kv * p * p;
        if f.abs() < 1e-9 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - ku * q - kv * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pseudo-random numbers uniform in `[-half, half)` (xorshift, fixed seed).
    fn uniform(mut seed: u64, half: f64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * half
        }
    }

    /// Several at a time gives every point bit for bit as one at a time,
    /// converged or not.
    #[test]
    fn closest_points_side_by_side_equal_closest_point() {
        let a = Vector3::new(1.3, 0.7, 0.9);
        let mut next = uniform(0x2545F4914F6CDD1D, 2.0);
        for _ in 0..500 {
            let p = [0; FAN_LANES].map(|_| Vector3::new(next(), next(), next()));
            for n in 1..=FAN_LANES {
                let got = closest_points(&a, &p, n);
                for l in 0..FAN_LANES {
                    let mut c = Vector3::repeat(f64::NAN);
                    closest_point(&a, &p[l], None, &mut c);
                    match got[l] {
                        Some(x) => assert_eq!(x, c, "point {l} of {n}"),
                        None if l < n => assert!(c.iter().all(|v| v.is_nan()), "point {l} of {n}: converged one at a time only"),
                        None => {}
                    }
                }
            }
        }
    }

    /// The fan, searched side by side (and, where the CPU has it, with
    /// AVX2), gives the bits of OpenSim's one sample at a time: chords
    /// through the ellipsoid, chords in a coordinate plane (the planar
    /// special case) and chords outside it.
    #[test]
    fn fan_side_by_side_is_one_sample_at_a_time() {
        let a = Vector3::new(0.8, 1.4, 0.8);
        let one_at_a_time = |x1: &Vector3<f64>, chord: &Vector3<f64>, mut c: Vector3<f64>| {
            let mut sum = Vector3::zeros();
            for i in 1..NUM_FAN_SAMPLES - 1 {
                let s = x1 + chord * (i as f64 / NUM_FAN_SAMPLES as f64);
                closest_point(&a, &s, None, &mut c);
                sum += unit_or_zero(&(c - s));
            }
            sum
        };
        let mut next = uniform(0x9E3779B97F4A7C15, 1.0);
        for k in 0..300 {
            let mut x1 = Vector3::new(next(), next(), next()) * (if k % 3 == 2 { 3.0 } else { 0.9 });
            let mut x2 = Vector3::new(next(), next(), next()) * (if k % 3 == 2 { 3.0 } else { 0.9 });
            if k % 5 == 0 {
                // In the plane x = 0.
                (x1.x, x2.x) = (0.0, 0.0);
            }
            let chord = x2 - x1;
            let c = Vector3::new(next(), next(), next());
            let want = one_at_a_time(&x1, &chord, c);
            assert_eq!(fan_blade_sum(&a, &x1, &chord, c), want, "chord {k}");
            assert_eq!(fan_blade_sum_body(&a, &x1, &chord, c), want, "chord {k} (baseline instructions)");
        }
    }

    #[test]
    fn closest_point_on_a_sphere_is_radial() {
        let a = Vector3::new(1.0, 1.0, 1.0);
        let p = Vector3::new(0.8, -1.1, 0.6);
        let mut c = Vector3::zeros();
        closest_point(&a, &p, None, &mut c);
        assert!((c - p.normalize()).norm() < 1e-9, "{c}");
    }

    #[test]
    fn closest_point_on_an_ellipsoid_has_normal_through_p() {
        let a = Vector3::new(1.3, 0.7, 0.9);
        let p = Vector3::new(0.9, 1.0, -0.7);
        let mut c = Vector3::zeros();
        closest_point(&a, &p, None, &mut c);
        assert!((c.component_div(&a).norm_squared() - 1.0).abs() < 1e-9);
        let n = c.component_div(&a.component_mul(&a));
        assert!(n.normalize().cross(&(p - c).normalize()).norm() < 1e-8);
    }

    /// For a sphere-shaped ellipsoid and a segment in a coordinate plane the
    /// wrap is the great-circle arc (up to the polyline's chord error).
    #[test]
    fn spherical_ellipsoid_gives_the_arc() {
        let r = 0.05;
        let dims = Vector3::new(r, r, r);
        let p1 = Vector3::new(-0.2, 0.02, 0.0);
        let p2 = Vector3::new(0.2, 0.02, 0.0);
        let w = wrap_line(&p1, &p2, &dims, Quadrant::ALL, WrapMethod::Midpoint);
        assert_eq!(w.code, WrapCode::Mandatory);
        let d = p1.norm();
        let arc = r * (p1.angle(&p2) - 2.0 * (r / d).acos());
        // The chord error of ~1 mm chords on a 5 cm radius is ~arc·h²/(24 r²).
        assert!((w.length - arc).abs() < 2e-5, "{} vs {arc}", w.length);
        assert!((w.r1.norm() - r).abs() < 1e-5);
    }
}
