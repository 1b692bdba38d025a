//! Forward kinematics of many configurations at once: the tip pose of each row of a joint matrix, as
//! a homogeneous transform.
//!
//! Frames and units as in [`super::forward`]: the tip frame in the base frame, metres and radians.
//! `qs` holds `m` configurations row by row (`m × n`, row-major); the result holds `m` transforms
//! `T = [R p; 0 0 0 1]`, each 4 × 4 row-major (16 numbers).
//!
//! [`LANES`] configurations go through the chain together in structure-of-arrays form (one `[f64;
//! LANES]` per matrix entry), so that the frame products compile to vector instructions; the
//! sines and cosines of all joints come first, two joints (`2 × LANES` angles) at a time, from the
//! vectorised [`super::trig::sin_cos_lanes`]. Each lane performs exactly the floating-point
//! operations of [`super::forward::forward_f64`], in the same order (the recursion
//! `p' = p + R·t_k`, `R' = R·R_k`, then the joint's rotation or translation, and the tip
//! placement), so the results are bit-identical to [`super::forward::tip_pose`]; only the
//! bookkeeping differs (no per-joint frames are stored). On x86-64 the kernel is also compiled for
//! AVX2 and for AVX-512 (`2 × LANES` configurations at a time), one chosen at run time by what the
//! CPU has (the same bits; on a 7-joint arm the AVX2 build runs about twice as fast as the baseline
//! SSE2 one, the AVX-512 build about 1.3× the AVX2 one).
//!
//! [`tip_transforms_parallel`] spreads large batches over rayon's threads in chunks of
//! [`PARALLEL_CHUNK`] rows; each row still goes through the same kernel, so the results are the same
//! bits whatever the split.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};

use crate::error::{Error, Result, check_finite};
use crate::model::chain::Chain;
use crate::scalar::{Mat3, axis_angle_sc};

/// Configurations computed together.
pub const LANES: usize = 4;

/// Rows per task of [`tip_transforms_parallel`] (a multiple of [`LANES`]; about 25 µs of work on a
/// 7-joint arm).
pub const PARALLEL_CHUNK: usize = 64 * LANES;

/// Fewest rows [`tip_transforms_parallel`] spreads over threads: below, waking the workers costs
/// more than it saves, and the batch runs on the calling thread.
pub const PARALLEL_MIN: usize = 8 * PARALLEL_CHUNK;

/// Joints whose sines and cosines are computed together (`GROUP × LANES` angles): two keep the
/// polynomial chains overlapping without running out of vector registers.
const GROUP: usize = 2;

/// The tip transforms of the `m = qs.len() / n` configurations in `qs` (`m × n`, row-major) into
/// `out` (`m × 16`, each transform row-major), on the calling thread. Errors (before anything is
/// written): `qs` not a whole number of rows, `out` of the wrong length, or a non-finite joint value.
pub fn tip_transforms(chain: &Chain, qs: &[f64], out: &mut [f64]) -> Result<()> {
    check_sizes(chain, qs, out)?;
    if !all_finite(qs) {
        check_finite("q", qs)?;
    }
    rows(chain, qs, out);
    Ok(())
}

/// [`tip_transforms`] with batches of at least [`PARALLEL_MIN`] rows spread over rayon's global
/// thread pool (smaller batches, or a pool of one thread, run on the calling thread alone). The rows
/// are handed out [`PARALLEL_CHUNK`] at a time to the calling thread and to the pool's workers, each
/// taking the next chunk when done with one: the calling thread works from the start, so a batch is
/// not slowed down when the workers are busy elsewhere (a loaded machine). The same bits as
/// [`tip_transforms`]. Errors as [`tip_transforms`]; after a non-finite value, `out` may be partly
/// written.
pub fn tip_transforms_parallel(chain: &Chain, qs: &[f64], out: &mut [f64]) -> Result<()> {
    let (n, m) = check_sizes(chain, qs, out)?;
    let helpers = rayon::current_num_threads().min(m.div_ceil(PARALLEL_CHUNK)).saturating_sub(1);
    if m < PARALLEL_MIN || helpers == 0 {
        return tip_transforms(chain, qs, out);
    }
    let chunks = Mutex::new(qs.chunks(PARALLEL_CHUNK * n).zip(out.chunks_mut(16 * PARALLEL_CHUNK)));
    let finite = AtomicBool::new(true);
    let work = || {
        loop {
            let next = chunks.lock().unwrap_or_else(PoisonError::into_inner).next();
            let Some((q, t)) = next else { break };
            if all_finite(q) {
                rows(chain, q, t);
            } else {
                finite.store(false, Ordering::Relaxed);
            }
        }
    };
    rayon::in_place_scope(|scope| {
        for _ in 0..helpers {
            scope.spawn(|_| work());
        }
        work();
    });
    if !finite.load(Ordering::Relaxed) {
        // Names the first non-finite value.
        check_finite("q", qs)?;
    }
    Ok(())
}

/// [`tip_transforms`] by the portable build of the kernel ([`LANES`] configurations at a time, no
/// run-time choice of instructions): the reference the vector builds are tested against (the same
/// bits).
pub fn tip_transforms_portable(chain: &Chain, qs: &[f64], out: &mut [f64]) -> Result<()> {
    check_sizes(chain, qs, out)?;
    check_finite("q", qs)?;
    rows_portable::<LANES, { GROUP * LANES }>(chain, qs, out);
    Ok(())
}

/// `(n, m)` after checking that `qs` holds whole rows and `out` 16 numbers per row.
fn check_sizes(chain: &Chain, qs: &[f64], out: &[f64]) -> Result<(usize, usize)> {
    let n = chain.dof();
    if n == 0 || qs.len() % n != 0 {
        return Err(Error::Dimension {
            what: "joint matrix (a multiple of the joints)",
            expected: n,
            got: qs.len(),
        });
    }
    let m = qs.len() / n;
    if out.len() != 16 * m {
        return Err(Error::Dimension {
            what: "transforms (16 per configuration)",
            expected: 16 * m,
            got: out.len(),
        });
    }
    Ok((n, m))
}

/// Whether every value is finite: no early exit, so that the loop compiles to vector instructions
/// (the position of a bad value is found by [`check_finite`], on the error path only).
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// The transforms of the checked rows `qs` into `out`, by the widest vector instructions the CPU
/// has: the kernel is compiled for the baseline instruction set and, on x86-64, for AVX2 (4
/// configurations per register) and AVX-512 (8 configurations at a time), and picked at run time.
/// Every build performs the same IEEE operations on each configuration in the same order (Rust
/// does not fuse multiplies and adds on its own), so the choice changes the speed, never a bit.
fn rows(chain: &Chain, qs: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            #[allow(unsafe_code)]
            unsafe {
                return rows_avx512(chain, qs, out);
            }
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            #[allow(unsafe_code)]
            unsafe {
                return rows_avx2(chain, qs, out);
            }
        }
    }
    rows_portable::<LANES, { GROUP * LANES }>(chain, qs, out);
}

/// [`rows_portable`] on [`LANES`] configurations at a time, compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rows_avx2(chain: &Chain, qs: &[f64], out: &mut [f64]) {
    rows_portable::<LANES, { GROUP * LANES }>(chain, qs, out);
}

/// [`rows_portable`] on `2 × LANES` configurations at a time, compiled with AVX-512F enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn rows_avx512(chain: &Chain, qs: &[f64], out: &mut [f64]) {
    rows_portable::<{ 2 * LANES }, { GROUP * 2 * LANES }>(chain, qs, out);
}

/// `L` rows at a time; a remainder of fewer rows goes through the same kernel padded with
/// zero angles (so that every row gets the same operations, whatever the batch size).
#[inline(always)]
fn rows_portable<const L: usize, const G: usize>(chain: &Chain, qs: &[f64], out: &mut [f64]) {
    let n = chain.dof();
    let m = qs.len() / n;
    let full = m / L * L;
    let mut trig = vec![[[0.0; L]; 2]; n + GROUP];
    for (q, t) in qs[..full * n].chunks_exact(L * n).zip(out[..16 * full].chunks_exact_mut(16 * L)) {
        lanes::<L, G>(chain, q, &mut trig, t);
    }
    let rest = m - full;
    if rest == 0 {
        return;
    }
    let mut q = vec![0.0; L * n];
    q[..rest * n].copy_from_slice(&qs[full * n..]);
    let mut t = [[0.0; 16]; L];
    lanes::<L, G>(chain, &q, &mut trig, t.as_flattened_mut());
    out[16 * full..].copy_from_slice(&t.as_flattened()[..16 * rest]);
}

/// `r · b` per lane for a constant `b` (the order of [`crate::scalar::mat_mul_f64`]).
#[inline(always)]
fn mul_const<const L: usize>(r: &[[[f64; L]; 3]; 3], b: &Mat3<f64>) -> [[[f64; L]; 3]; 3] {
    let mut out = [[[0.0; L]; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for l in 0..L {
                out[i][j][l] = r[i][0][l] * b[0][j] + r[i][1][l] * b[1][j] + r[i][2][l] * b[2][j];
            }
        }
    }
    out
}

/// `p + r · t` per lane (the order of [`crate::scalar::mat_vec`] then the sum).
#[inline(always)]
fn advance<const L: usize>(p: &mut [[f64; L]; 3], r: &[[[f64; L]; 3]; 3], t: &[f64; 3]) {
    for i in 0..3 {
        for l in 0..L {
            p[i][l] += r[i][0][l] * t[0] + r[i][1][l] * t[1] + r[i][2][l] * t[2];
        }
    }
}

/// `L` configurations (`q`: `L × n`) into `out` (`L × 16`); `trig` (`n + GROUP` entries) is
/// scratch for the sines and cosines.
#[inline(always)]
fn lanes<const L: usize, const G: usize>(
    chain: &Chain,
    q: &[f64],
    trig: &mut [[[f64; L]; 2]],
    out: &mut [f64],
) {
    const { assert!(G == GROUP * L) };
    let n = chain.dof();
    // Every joint's sine and cosine first, GROUP joints at a time: independent of the frames, so the
    // polynomial chains of several joints overlap in the pipeline.
    for k in (0..n).step_by(GROUP) {
        let x: [f64; G] = std::array::from_fn(|i| {
            let (j, l) = (k + i / L, i % L);
            if j < n { q[l * n + j] } else { 0.0 }
        });
        let (s, c) = super::trig::sin_cos_lanes(&x);
        for h in 0..GROUP {
            trig[k + h][0].copy_from_slice(&s[h * L..(h + 1) * L]);
            trig[k + h][1].copy_from_slice(&c[h * L..(h + 1) * L]);
        }
    }
    let mut r = [[[0.0; L]; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        row[i] = [1.0; L];
    }
    let mut p = [[0.0; L]; 3];
    for (k, seg) in chain.segments().iter().enumerate() {
        advance(&mut p, &r, &seg.placement.trans);
        if !seg.rot_identity {
            r = mul_const(&r, &seg.placement.rot);
        }
        if seg.prismatic {
            for i in 0..3 {
                for l in 0..L {
                    let a = r[i][0][l] * seg.axis[0] + r[i][1][l] * seg.axis[1] + r[i][2][l] * seg.axis[2];
                    p[i][l] += q[l * n + k] * a;
                }
            }
            continue;
        }
        let [s, c] = trig[k];
        if let Some((a, b, sign)) = seg.principal {
            for row in r.iter_mut() {
                for l in 0..L {
                    let (ra, rb, sl) = (row[a][l], row[b][l], s[l] * sign);
                    row[a][l] = ra * c[l] + rb * sl;
                    row[b][l] = rb * c[l] - ra * sl;
                }
            }
        } else {
            let mut next = [[[0.0; L]; 3]; 3];
            for l in 0..L {
                let m = axis_angle_sc(&seg.axis, s[l], c[l]);
                for i in 0..3 {
                    for j in 0..3 {
                        next[i][j][l] = r[i][0][l] * m[0][j] + r[i][1][l] * m[1][j] + r[i][2][l] * m[2][j];
                    }
                }
            }
            r = next;
        }
    }
    let tip = chain.tip_placement();
    let t = tip.trans;
    let mut pt = p;
    for i in 0..3 {
        for l in 0..L {
            pt[i][l] = p[i][l] + (r[i][0][l] * t[0] + r[i][1][l] * t[1] + r[i][2][l] * t[2]);
        }
    }
    let rt = mul_const(&r, &tip.rot);
    for (l, o) in out.chunks_exact_mut(16).enumerate() {
        for i in 0..3 {
            for j in 0..3 {
                o[4 * i + j] = rt[i][j][l];
            }
            o[4 * i + 3] = pt[i][l];
        }
        o[12..].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    }
}
