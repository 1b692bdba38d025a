//! The numerical null-space basis (faer) annihilates J and spans the same space as the corrected
//! analytic basis of the paper's Appendix B; the smooth projected basis stays in ker J.

mod common;

use elude::Chain;
use elude::inverse::linalg::null_space;
use elude::inverse::nullspace::project;
use elude::kinematics::forward::jacobian;
use nalgebra::DMatrix;

/// The corrected Appendix B basis (columns), `N₁₃ = −l₁l₂ s₂ − l₁l₃ s₂₃ − l₁l₄ s₂₃₄`.
fn appendix_b(l: &[f64; 4], q: &[f64]) -> DMatrix<f64> {
    let [l1, l2, l3, l4] = *l;
    let (s2, s3, s4) = (q[1].sin(), q[2].sin(), q[3].sin());
    let (s23, s34, s234) = ((q[1] + q[2]).sin(), (q[2] + q[3]).sin(), (q[1] + q[2] + q[3]).sin());
    let n1 = [
        -l2 * l3 * s3 - l2 * l4 * s34,
        l1 * l3 * s23 + l2 * l3 * s3 + l1 * l4 * s234 + l2 * l4 * s34,
        -l1 * l2 * s2 - l1 * l3 * s23 - l1 * l4 * s234,
        0.0,
    ];
    let n2 = [
        -l2 * l4 * s34 - l3 * l4 * s4,
        l1 * l4 * s234 + l2 * l4 * s34 + l3 * l4 * s4,
        0.0,
        -l1 * l2 * s2 - l1 * l3 * s23 - l1 * l4 * s234,
    ];
    DMatrix::from_fn(4, 2, |i, j| if j == 0 { n1[i] } else { n2[i] })
}

fn projector(n: &DMatrix<f64>) -> DMatrix<f64> {
    let g = (n.transpose() * n).try_inverse().unwrap();
    n * g * n.transpose()
}

fn position_jacobian(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    jacobian(chain, q).unwrap().rows(0, 2).into_owned()
}

#[test]
fn faer_basis_spans_the_corrected_appendix_b_basis() {
    let l = [0.7, 0.5, 0.4, 0.3];
    let chain = Chain::planar(&l, 0.05).unwrap();
    let mut rng = common::rng(21);
    let mut tested = 0;
    for _ in 0..200 {
        let q = common::uniform(&mut rng, 4, -3.0, 3.0);
        let j = position_jacobian(&chain, &q);
        let (n, rank) = null_space(&j).unwrap();
        assert_eq!(rank, 2);
        assert!((&j * &n).amax() < 1e-12, "J N = {}", (&j * &n).amax());
        let nb = appendix_b(&l, &q);
        assert!((&j * &nb).amax() < 1e-12, "J N_B = {}", (&j * &nb).amax());
        // Skip the algorithmic singularity of the analytic basis (N₁₃ = N₂₄ = 0).
        let smin = nb.clone().svd(false, false).singular_values.min();
        if smin < 1e-3 {
            continue;
        }
        // Same span: the analytic columns have no component outside span(N) (N orthonormal), and
        // the projectors agree.
        let outside = (&nb - &n * (n.transpose() * &nb)).amax() / nb.amax();
        assert!(outside < 1e-12, "analytic basis leaves span(N) by {outside:e} at {q:?}");
        let diff = (projector(&n) - projector(&nb)).amax();
        assert!(diff < 1e-12 / (smin * smin).min(1.0), "projectors differ by {diff:e} at {q:?}");
        tested += 1;
    }
    assert!(tested > 150);
}

#[test]
fn the_printed_appendix_b_slip_is_visible_with_unequal_links() {
    let l = [0.7, 0.5, 0.4, 0.3];
    let chain = Chain::planar(&l, 0.05).unwrap();
    let q = [0.3, 0.7, -0.4, 1.1];
    let j = position_jacobian(&chain, &q);
    let mut printed = appendix_b(&l, &q);
    // As printed: −l₁l₂ s₂ − l₂l₃ s₂₃ − l₁l₄ s₂₃₄.
    printed[(2, 0)] = -l[0] * l[1] * q[1].sin()
        - l[1] * l[2] * (q[1] + q[2]).sin()
        - l[0] * l[3] * (q[1] + q[2] + q[3]).sin();
    assert!((&j * &printed).amax() > 1e-3);
}

#[test]
fn projected_basis_annihilates_the_jacobian_of_a_spatial_chain() {
    let chain = common::spatial7();
    let mut rng = common::rng(22);
    for _ in 0..100 {
        let q = common::uniform(&mut rng, 7, -2.5, 2.5);
        let j = jacobian(&chain, &q).unwrap();
        let (n0, rank) = null_space(&j).unwrap();
        assert_eq!((rank, n0.ncols()), (6, 1));
        assert!((&j * &n0).amax() < 1e-12);
        // Carry N₀ to a nearby configuration through the smooth projector.
        let q2: Vec<f64> =
            q.iter().zip(common::uniform(&mut rng, 7, -0.01, 0.01)).map(|(a, b)| a + b).collect();
        let j2 = jacobian(&chain, &q2).unwrap();
        let mut v: Vec<f64> = n0.column(0).iter().copied().collect();
        project(j2.as_slice(), 6, &mut v).unwrap();
        let jv = &j2 * nalgebra::DVector::from_vec(v.clone());
        assert!(jv.amax() < 1e-12, "J(q2) N(q2) = {}", jv.amax());
        assert!(v.iter().map(|x| x * x).sum::<f64>().sqrt() > 0.5);
    }
}
